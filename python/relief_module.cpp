// relief's Python module (docs/python.md): the Pipeline over numpy arrays without copying the
// points, the obstacles as typed objects with the JSON's field names, map layers as arrays, the
// file readers and the simulator.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/filesystem.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cli/json_output.hpp"
#include "relief/io/cloud_io.hpp"
#include "relief/io/config_io.hpp"
#include "relief/io/sequence_io.hpp"
#include "relief/relief.hpp"
#include "relief/sim/sequence.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace relief::python {
namespace {

// ---- arrays ------------------------------------------------------------------------------------

// A numpy array that owns `values` (moved, not copied), shaped `shape`.
template <typename T>
nb::ndarray<nb::numpy, T> owned_array(std::vector<T>&& values, std::initializer_list<std::size_t> shape) {
  auto* heap = new std::vector<T>(std::move(values));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::ndarray<nb::numpy, T>(heap->data(), shape, owner);
}

nb::ndarray<nb::numpy, double> vector_array(const double* values, std::size_t n) {
  return owned_array(std::vector<double>(values, values + n), {n});
}

template <std::size_t N>
nb::ndarray<nb::numpy, double> corners_array(const std::array<Eigen::Vector2d, N>& corners) {
  std::vector<double> values;
  for (const Eigen::Vector2d& c : corners) values.insert(values.end(), {c.x(), c.y()});
  return owned_array(std::move(values), {N, 2});
}

nb::ndarray<nb::numpy, double> matrix_array(const Eigen::Matrix4d& m) {
  std::vector<double> values(16);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) values[std::size_t(4 * r + c)] = m(r, c);
  return owned_array(std::move(values), {4, 4});
}

// The points of an (N, >= 3) float32 or float64 array whose x y z are consecutive in each row:
// C order, or rows of a wider array (rows[:, :3] of x y z intensity). Nothing is copied; the
// view lives as long as the array argument of the call that made it.
PointCloudView points_view(nb::handle points) {
  nb::ndarray<nb::ro, nb::device::cpu> a;
  if (!nb::try_cast(points, a, false))
    throw nb::value_error("points: expected a numpy array (or another array on the CPU) of x y z rows");
  const bool f32 = a.dtype() == nb::dtype<float>(), f64 = a.dtype() == nb::dtype<double>();
  if (!f32 && !f64) throw nb::value_error("points: expected a float32 or float64 array");
  if (a.ndim() != 2 || a.shape(1) < 3)
    throw nb::value_error(("points: expected an (N, >=3) array of x y z rows, got " + std::to_string(a.ndim()) +
                           " dimensions" + (a.ndim() == 2 ? " with " + std::to_string(a.shape(1)) + " columns" : ""))
                              .c_str());
  const std::size_t count = a.shape(0), item = a.itemsize();
  if (count > 0 && a.shape(1) > 1 && a.stride(1) != 1)
    throw nb::value_error(
        "points: x y z must be consecutive in each row (a column stride of one element); pass "
        "np.ascontiguousarray(points)");
  // A single row has no row stride to speak of: numpy may report anything.
  const std::int64_t row = count > 1 ? a.stride(0) : std::int64_t(a.shape(1));
  if (row < 3)
    throw nb::value_error(("points: a row stride of " + std::to_string(row) +
                           " elements (rows overlap or run backwards); pass np.ascontiguousarray(points)")
                              .c_str());
  return PointCloudView(a.data(), count, std::size_t(row) * item, f64 ? PointScalar::float64 : PointScalar::float32);
}

// A float64 matrix from any array-like whose shape is one of `shapes`, or ValueError naming `what`.
Eigen::MatrixXd matrix_from(nb::handle value, std::initializer_list<std::pair<int, int>> shapes, const char* what) {
  nb::object numpy = nb::module_::import_("numpy");
  nb::object array = numpy.attr("asarray")(value, "dtype"_a = numpy.attr("float64"));
  const auto shape = nb::cast<std::vector<int>>(array.attr("shape"));
  std::string expected;
  for (auto [rows, cols] : shapes) {
    if (shape == std::vector<int>{rows, cols}) {
      Eigen::MatrixXd m(rows, cols);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) m(r, c) = nb::cast<double>(array.attr("item")(r, c));
      return m;
    }
    expected += (expected.empty() ? "" : " or ") + std::to_string(rows) + "x" + std::to_string(cols);
  }
  throw nb::value_error((std::string(what) + ": expected a " + expected + " array, got shape " +
                         nb::cast<std::string>(nb::repr(array.attr("shape"))))
                            .c_str());
}

// The pose of a call: T_world_sensor as 4x4 (or its top 3x4), the 6x6 covariance of x y z roll
// pitch yaw, or the configured pose noise without one (as `relief detect` gives poses.txt).
Pose pose_from(nb::handle transform, double stamp, nb::handle covariance, const Config& config) {
  Pose pose;
  const Eigen::MatrixXd t = matrix_from(transform, {{4, 4}, {3, 4}}, "T_world_sensor");
  if (t.rows() == 4 && !(t(3, 0) == 0 && t(3, 1) == 0 && t(3, 2) == 0 && t(3, 3) == 1))
    throw nb::value_error("T_world_sensor: the last row of a 4x4 transform must be 0 0 0 1");
  pose.T_world_sensor.matrix().topRows<3>() = t.topRows<3>();
  pose.covariance = covariance.is_none() ? default_pose_covariance(config.pose)
                                         : Eigen::Matrix<double, 6, 6>(matrix_from(covariance, {{6, 6}}, "covariance"));
  pose.stamp = stamp;
  try {
    validate(pose);
  } catch (const Error& e) {
    throw nb::value_error(e.what());
  }
  return pose;
}

// ---- configuration -----------------------------------------------------------------------------

// A Python value as set_parameter text: numbers with every digit, lists joined by commas.
std::string parameter_text(nb::handle value) {
  if (nb::isinstance<nb::str>(value)) return nb::cast<std::string>(value);
  if (nb::isinstance<nb::bool_>(value)) return nb::cast<bool>(value) ? "true" : "false";
  // int, and numpy's integers (which are not int but have __index__).
  if (PyIndex_Check(value.ptr())) return nb::cast<std::string>(nb::repr(nb::int_(value)));
  if (nb::isinstance<nb::list>(value) || nb::isinstance<nb::tuple>(value)) {
    std::string text;
    for (nb::handle item : value) text += (text.empty() ? "" : ",") + parameter_text(item);
    return text;
  }
  // float, numpy scalars: repr is the shortest text that reads back as the same double.
  return nb::cast<std::string>(nb::repr(nb::float_(value)));
}

// As `relief detect --sensor S --config F --set key=value...`: the sensor preset, then the
// YAML file, then the keys in order. ValueError naming the key.
Config config_from(nb::handle keys, const std::optional<std::string>& sensor,
                   const std::optional<std::filesystem::path>& config_file) {
  Config config;
  try {
    if (sensor) config.sensor = SensorModel::preset(*sensor);
    if (config_file) io::load_config(*config_file, config);
    if (!keys.is_none()) {
      if (!nb::isinstance<nb::dict>(keys)) throw nb::value_error("config: expected a dict of 'section.key': value");
      for (auto [key, value] : nb::cast<nb::dict>(keys)) {
        if (!nb::isinstance<nb::str>(key)) throw nb::value_error("config: keys are strings such as 'ground.th_dist'");
        set_parameter(config, nb::cast<std::string>(key), parameter_text(value));
      }
    }
    validate(config);
  } catch (const Error& e) {
    throw nb::value_error(e.what());
  }
  return config;
}

// ---- results -----------------------------------------------------------------------------------

nb::object json_value(const nlohmann::json& j) {
  return nb::module_::import_("json").attr("loads")(cli::json_text(j));
}

template <typename Record>
void bind_crossing(nb::class_<Record>& c) {
  c.def_prop_ro("cells", [](const Record& r) { return r.cells; })
      .def_prop_ro("crossable", [](const Record& r) { return r.crossing.crossable; })
      .def_prop_ro("reason", [](const Record& r) { return r.crossing.reason; })
      .def("to_dict", [](const Record& r) { return json_value(cli::to_json(r)); },
           "The obstacle as in the `obstacles` of `relief detect`'s JSON (docs/json.md).");
}

template <typename Record>
void bind_edge(nb::class_<Record>& c) {
  c.def_prop_ro("edge_center", [](const Record& r) { return vector_array(r.edge.center.data(), 2); }, nb::rv_policy::move)
      .def_prop_ro("edge", [](const Record& r) { return corners_array(r.edge.ends); }, nb::rv_policy::move)
      .def_prop_ro("normal_yaw", [](const Record& r) { return r.edge.normal_yaw; })
      .def_prop_ro("edge_width", [](const Record& r) { return r.edge.width; })
      .def_prop_ro("base_height", [](const Record& r) { return r.edge.base_height; });
}

nb::dict timing_dict(const StageTimings& timing) {
  nb::dict d;
  timing.for_each([&](const char* stage, double ms) { d[stage] = ms; });
  return d;
}

nb::dict counters_dict(const FrameCounters& counters) {
  nb::dict d;
  counters.for_each([&](const char* name, std::int64_t value) { d[name] = value; });
  return d;
}

// ---- map ----------------------------------------------------------------------------------------

const char* const kLayerNames[kLayerCount] = {"height",   "variance",  "free_height", "free_crossing", "offset_x",
                                              "offset_y", "moment_xx", "moment_xy",   "moment_yy"};

nb::dict map_layers(const Pipeline& pipeline) {
  const ElevationMap& map = pipeline.map();
  const DetectionLayers& detection = pipeline.layers();
  const std::size_t n = std::size_t(map.size());
  nb::dict layers;
  for (int l = 0; l < kLayerCount; ++l) layers[kLayerNames[l]] = owned_array(map.layer(Layer(l)), {n, n});
  // The detection layers describe the map of the last frame, which is this map.
  std::vector<std::uint8_t> cls(detection.cls.size());
  for (std::size_t i = 0; i < cls.size(); ++i) cls[i] = std::uint8_t(detection.cls[i]);
  layers["ground"] = owned_array(std::vector<float>(detection.ground), {n, n});
  layers["class"] = owned_array(std::move(cls), {n, n});
  layers["label"] = owned_array(std::vector<std::int32_t>(detection.label), {n, n});
  layers["cost"] = owned_array(std::vector<std::int8_t>(detection.cost), {n, n});
  return layers;
}

nb::dict map_info(const Pipeline& pipeline) {
  const ElevationMap& map = pipeline.map();
  const Eigen::Vector2i o = map.origin_index();
  const double r = map.resolution();
  nb::dict info;
  info["resolution"] = r;
  info["size"] = map.size();
  info["origin_index"] = nb::make_tuple(o.x(), o.y());
  info["height_origin"] = map.height_origin();
  // For matplotlib's imshow(..., origin="lower", extent=...): the map's outer edges, world x y.
  info["extent"] = nb::make_tuple(o.x() * r, (o.x() + map.size()) * r, o.y() * r, (o.y() + map.size()) * r);
  info["known_cells"] = map.known_cells();
  return info;
}

// ---- files and the simulator ----------------------------------------------------------------------

nb::object truth_obstacles(const sim::TruthRecord& record) {
  return nb::module_::import_("json").attr("loads")(sim::truth_to_json(record))["obstacles"];
}

struct CloudFile {
  nb::object points;  // (N, channels) float32
  std::vector<std::string> fields;
  std::vector<double> viewpoint;
};

CloudFile cloud_file(io::Cloud&& cloud) {
  const std::size_t n = cloud.size(), c = cloud.channels();
  CloudFile out;
  out.fields = cloud.fields;
  out.viewpoint.assign(cloud.viewpoint.begin(), cloud.viewpoint.end());
  out.points = nb::cast(owned_array(std::move(cloud.data), {n, c}));
  return out;
}

// A sequence folder as `relief detect --sequence` reads it: the clouds in name order, a pose per
// cloud, stamps 0.1 s apart, and truth.json when the simulator wrote one.
nb::dict read_sequence(const std::filesystem::path& dir, std::size_t max_points) {
  io::ReadLimits limits;
  limits.max_points = max_points;
  const auto [files, poses] = io::read_sequence_files(dir);
  nb::list clouds, pose_list, stamps, names, true_poses;
  for (std::size_t i = 0; i < files.size(); ++i) {
    clouds.append(cloud_file(io::read_cloud(files[i], limits)).points);
    pose_list.append(matrix_array(poses[i].matrix()));
    stamps.append(io::kSequenceFramePeriod * double(i));
    names.append(files[i].string());
  }
  if (std::filesystem::exists(dir / "poses_true.txt"))
    for (const auto& pose : io::read_poses(dir / "poses_true.txt")) true_poses.append(matrix_array(pose.matrix()));
  nb::dict out;
  out["clouds"] = clouds;
  out["poses"] = pose_list;
  out["stamps"] = stamps;
  out["files"] = names;
  out["true_poses"] = true_poses;
  out["truth"] = std::filesystem::exists(dir / "truth.json")
                     ? truth_obstacles(sim::read_truth_json(dir / "truth.json"))
                     : nb::none();
  return out;
}

// As `relief simulate`: the same scans, poses and truth that it writes for these arguments.
nb::dict simulate(const std::string& scene, std::uint64_t seed, const std::string& sensor, int frames,
                  double sensor_height, double speed, std::optional<double> range_sigma, double pose_sigma,
                  double angle_sigma, int glitch_frame, bool body) {
  sim::SimulateOptions s;
  s.scene = scene;
  s.seed = seed;
  s.sensor = sensor;
  s.scan_seed = seed;
  s.range_sigma = range_sigma;
  s.trajectory.frames = frames;
  s.trajectory.sensor_height = sensor_height;
  s.trajectory.speed = speed;
  s.trajectory.position_sigma = pose_sigma;
  s.trajectory.angle_sigma = angle_sigma;
  s.trajectory.glitch_frame = glitch_frame;
  s.trajectory.noise_seed = seed;
  s.ego_body = body;
  sim::SimulatedSequence drive;
  {
    nb::gil_scoped_release release;
    drive = sim::simulate(s);
  }
  nb::list scans, surfaces, poses, true_poses, covariances, stamps;
  for (std::size_t i = 0; i < drive.scans.size(); ++i) {
    sim::Scan& scan = drive.scans[i];
    const std::size_t n = scan.size();
    std::vector<std::uint8_t> surface(n);
    for (std::size_t k = 0; k < n; ++k) surface[k] = std::uint8_t(scan.surface[k]);
    scans.append(owned_array(std::move(scan.xyzi), {n, 4}));
    surfaces.append(owned_array(std::move(surface), {n}));
    const Pose& pose = drive.trajectory.poses[i];
    poses.append(matrix_array(pose.T_world_sensor.matrix()));
    true_poses.append(matrix_array(drive.trajectory.true_poses[i].matrix()));
    std::vector<double> cov;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) cov.push_back(pose.covariance(r, c));
    covariances.append(owned_array(std::move(cov), {6, 6}));
    stamps.append(pose.stamp);
  }
  nb::dict out;
  out["scans"] = scans;
  out["surfaces"] = surfaces;
  out["poses"] = poses;
  out["true_poses"] = true_poses;
  out["covariances"] = covariances;
  out["stamps"] = stamps;
  out["truth"] = truth_obstacles(drive.truth);
  out["sensor_height"] = drive.trajectory.sensor_height;
  return out;
}

}  // namespace
}  // namespace relief::python

NB_MODULE(_relief, m) {
  using namespace relief;
  using namespace relief::python;
  m.doc() = "relief: obstacle detection on a robot-centric elevation map (docs/python.md)";
  nb::exception<Error>(m, "Error", PyExc_RuntimeError);

  nb::class_<PositiveObstacle> positive(m, "Positive", "A positive obstacle: a 3-D box over the ground.");
  positive.def_prop_ro("center", [](const PositiveObstacle& b) { return vector_array(b.center.data(), 3); }, nb::rv_policy::move)
      .def_prop_ro("length", [](const PositiveObstacle& b) { return b.length; })
      .def_prop_ro("width", [](const PositiveObstacle& b) { return b.width; })
      .def_prop_ro("height", [](const PositiveObstacle& b) { return b.height; })
      .def_prop_ro("yaw", [](const PositiveObstacle& b) { return b.yaw; })
      .def_prop_ro("footprint", [](const PositiveObstacle& b) { return corners_array(b.footprint); }, nb::rv_policy::move)
      .def_prop_ro("ground_height", [](const PositiveObstacle& b) { return b.ground_height; })
      .def_prop_ro("length_is_lower_bound", [](const PositiveObstacle& b) { return b.length_is_lower_bound; })
      .def_prop_ro("width_is_lower_bound", [](const PositiveObstacle& b) { return b.width_is_lower_bound; })
      .def_prop_ro("height_is_lower_bound", [](const PositiveObstacle& b) { return b.height_is_lower_bound; })
      .def("__repr__", [](const PositiveObstacle& b) {
        char text[160];
        std::snprintf(text, sizeof(text), "relief.Positive(center=(%.2f, %.2f, %.2f), %.2f x %.2f x %.2f m, yaw %.2f)",
                      b.center.x(), b.center.y(), b.center.z(), b.length, b.width, b.height, b.yaw);
        return std::string(text);
      });
  bind_crossing(positive);

  nb::class_<NegativeObstacle> negative(m, "Negative", "A negative obstacle (pit, drop-off): its near edge and depth.");
  bind_edge(negative);
  negative.def_prop_ro("depth", [](const NegativeObstacle& h) { return h.depth; })
      .def_prop_ro("depth_is_lower_bound", [](const NegativeObstacle& h) { return h.depth_is_lower_bound; })
      .def("__repr__", [](const NegativeObstacle& h) {
        char text[160];
        std::snprintf(text, sizeof(text), "relief.Negative(edge_center=(%.2f, %.2f), width %.2f m, depth %.2f m%s)",
                      h.edge.center.x(), h.edge.center.y(), h.edge.width, h.depth,
                      h.depth_is_lower_bound ? " or more" : "");
        return std::string(text);
      });
  bind_crossing(negative);

  nb::class_<Trench> trench(m, "Trench", "A trench: its near edge and span across.");
  bind_edge(trench);
  trench.def_prop_ro("span", [](const Trench& t) { return t.span; })
      .def_prop_ro("depth", [](const Trench& t) { return t.depth; }, "m, or None when the bottom was not seen")
      .def("__repr__", [](const Trench& t) {
        char text[160];
        std::snprintf(text, sizeof(text), "relief.Trench(edge_center=(%.2f, %.2f), width %.2f m, span %.2f m)",
                      t.edge.center.x(), t.edge.center.y(), t.edge.width, t.span);
        return std::string(text);
      });
  bind_crossing(trench);

  nb::class_<FrameResult>(m, "Frame", "What one frame found, with its stage timings and counters.")
      .def_prop_ro("positives", [](const FrameResult& f) { return f.positives; }, nb::rv_policy::move)
      .def_prop_ro("negatives", [](const FrameResult& f) { return f.negatives; }, nb::rv_policy::move)
      .def_prop_ro("trenches", [](const FrameResult& f) { return f.trenches; }, nb::rv_policy::move)
      .def_prop_ro("timing_ms", [](const FrameResult& f) { return timing_dict(f.timing_ms); })
      .def_prop_ro("counters", [](const FrameResult& f) { return counters_dict(f.counters); })
      .def_prop_ro("warnings", [](const FrameResult& f) { return f.warnings; })
      .def(
          "to_dict",
          [](const FrameResult& f, int index, const std::string& source) {
            return json_value(cli::frame_json(index, source, f));
          },
          "index"_a = 0, "source"_a = "", "One entry of the `frames` of `relief detect`'s JSON (docs/json.md).")
      .def("__repr__", [](const FrameResult& f) {
        return "relief.Frame(" + std::to_string(f.positives.size()) + " positive, " +
               std::to_string(f.negatives.size()) + " negative, " + std::to_string(f.trenches.size()) + " trenches)";
      });

  nb::class_<Pipeline>(m, "Pipeline", "One robot's map and detector (relief::Pipeline).")
      .def(
          "__init__",
          [](Pipeline* self, nb::handle config, std::optional<std::string> sensor,
             std::optional<std::filesystem::path> config_file) {
            const Config c = config_from(config, sensor, config_file);
            new (self) Pipeline(c);
          },
          "config"_a = nb::none(), "sensor"_a = nb::none(), "config_file"_a = nb::none(),
          "config: {'section.key': value} as in `relief config --dump`; sensor: a preset name (vlp16, "
          "hdl32, hdl64, os1-64, os1-128) as `relief detect --sensor`; config_file: a YAML file. Applied "
          "in the order sensor, file, keys.")
      .def(
          "process",
          [](Pipeline& self, nb::handle points, nb::handle T_world_sensor, double stamp,
             nb::handle covariance) {
            const PointCloudView view = points_view(points);
            const Pose pose = pose_from(T_world_sensor, stamp, covariance, self.config());
            nb::gil_scoped_release release;
            return self.process(view, pose);
          },
          "points"_a, "T_world_sensor"_a, "stamp"_a = 0.0, "covariance"_a = nb::none(),
          "Integrates one scan, (N, >=3) float32 or float64 x y z rows in the sensor frame (read in place, "
          "never copied), taken at the 4x4 pose T_world_sensor, and detects obstacles. Without a 6x6 "
          "covariance (x y z roll pitch yaw) the pose gets pose.position_sigma / angle_sigma.")
      .def(
          "detect",
          [](Pipeline& self, nb::handle T_world_sensor, double stamp, nb::handle covariance) {
            const Pose pose = pose_from(T_world_sensor, stamp, covariance, self.config());
            nb::gil_scoped_release release;
            return self.detect(pose);
          },
          "T_world_sensor"_a, "stamp"_a = 0.0, "covariance"_a = nb::none(),
          "Runs only the detection stages on the current map, seen from the pose.")
      .def("map_layers", &map_layers,
           "The map's layers as (size, size) arrays indexed [iy, ix] (docs/python.md): height, variance, "
           "free_height, free_crossing, offset_x, offset_y, moment_xx, moment_xy, moment_yy (float32, heights "
           "from map_info()['height_origin'], NaN unknown), ground (float32), class (uint8: 0 unknown, 1 ground, "
           "2 above, 3 below), label (int32 cluster, -1 none) and cost (int8, the planner grid: 0 free, 100 "
           "lethal, grid.crossable_cost, grid.unknown_cost for unseen cells).")
      .def("map_info", &map_info, "resolution, size, origin_index, height_origin, extent, known_cells")
      .def("config", [](const Pipeline& self) {
        nb::dict d;
        for (const ParameterInfo& p : parameter_table()) d[p.key.c_str()] = get_parameter(self.config(), p.key);
        return d;
      }, "Every parameter's value as text, by key.");

  m.def("parameters", [] {
    nb::list out;
    for (const ParameterInfo& p : parameter_table())
      out.append(nb::make_tuple(p.key, p.default_value, p.description));
    return out;
  }, "Every configuration key with its default and meaning, as (key, default, description).");

  nb::class_<CloudFile>(m, "Cloud", "A point-cloud file's points: (N, channels) float32 rows and the field names.")
      .def_ro("points", &CloudFile::points)
      .def_ro("fields", &CloudFile::fields)
      .def_ro("viewpoint", &CloudFile::viewpoint, "PCD VIEWPOINT tx ty tz qw qx qy qz");
  m.def(
      "read_cloud",
      [](const std::filesystem::path& path, std::size_t max_points) {
        io::ReadLimits limits;
        limits.max_points = max_points;
        return cloud_file(io::read_cloud(path, limits));
      },
      "path"_a, "max_points"_a = std::size_t(InputConfig{}.max_points),
      "Reads a .pcd, .ply or KITTI .bin file; relief.Error naming the file and position when it is bad.");
  m.def("read_sequence", &read_sequence, "dir"_a, "max_points"_a = std::size_t(InputConfig{}.max_points),
        "A KITTI-layout folder as `relief detect --sequence` reads it: dict of clouds, poses (4x4), stamps "
        "(0.1 s apart), files, true_poses (poses_true.txt, else empty) and truth (truth.json's obstacles, "
        "else None).");
  m.def("simulate", &simulate, "scene"_a = "regular", "seed"_a = 1, "sensor"_a = "os1-64", "frames"_a = 10,
        "sensor_height"_a = 0.8, "speed"_a = 2.0, "range_sigma"_a = nb::none(), "pose_sigma"_a = 0.0,
        "angle_sigma"_a = 0.0, "glitch_frame"_a = -1, "body"_a = false,
        "A simulated drive as `relief simulate` writes it (speed in m/s; `--speed` is m per frame at 10 Hz): "
        "dict of scans ((N, 4) float32 x y z intensity, sensor frame), surfaces (uint8 per point: 0 terrain, "
        "1 obstacle, 2 body, 3 moving), poses (reported, 4x4), true_poses, covariances (6x6), stamps, truth "
        "(obstacles as in truth.json) and sensor_height.");
  m.def("scene_names", [] { return sim::preset_names(); });
  m.def("sensor_names", [] { return sim::LidarModel::preset_names(); });
  m.def(
      "_points_view",
      [](nb::handle points) {
        const PointCloudView view = points_view(points);
        return nb::make_tuple(reinterpret_cast<std::uintptr_t>(view.data()), view.size(), view.stride(),
                              view.scalar() == PointScalar::float64 ? "float64" : "float32");
      },
      "For tests: the address, count, byte stride and scalar type that process() reads the points at.");
}
