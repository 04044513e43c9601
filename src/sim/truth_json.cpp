// truth.json: the obstacles of a scene in the detection JSON's field names.
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "relief/error.hpp"
#include "relief/sim/sequence.hpp"

namespace relief::sim {

namespace {

using Json = nlohmann::ordered_json;  // keeps "type" first, as a reader expects

Json xy(const Eigen::Vector2d& p) { return Json::array({p.x(), p.y()}); }

void put_edge(Json& j, const HoleEdge& edge) {
  j["edge_center"] = xy(edge.center);
  j["edge"] = Json::array({xy(edge.ends[0]), xy(edge.ends[1])});
  j["normal_yaw"] = edge.normal_yaw;
  j["edge_width"] = edge.width;
  j["base_height"] = edge.base_height;
}

// Reads a field and names it in any error: "truth.json: obstacles[2].depth: ...".
class Reader {
 public:
  Reader(const Json& json, std::string where) : json_(json), where_(std::move(where)) {}

  const Json& at(const std::string& key) const {
    if (!json_.is_object() || !json_.contains(key)) fail(key, "missing");
    return json_.at(key);
  }
  double number(const std::string& key) const {
    const Json& j = at(key);
    if (!j.is_number()) fail(key, "expected a number");
    return j.get<double>();
  }
  std::uint64_t unsigned_number(const std::string& key) const {
    const Json& j = at(key);
    if (!j.is_number_unsigned()) fail(key, "expected a non-negative integer");
    return j.get<std::uint64_t>();
  }
  bool has(const std::string& key) const { return json_.is_object() && json_.contains(key); }
  std::string text(const std::string& key) const {
    const Json& j = at(key);
    if (!j.is_string()) fail(key, "expected a string");
    return j.get<std::string>();
  }
  Eigen::VectorXd numbers(const std::string& key, int count) const {
    return numbers_of(at(key), key, count);
  }
  Eigen::VectorXd numbers_of(const Json& j, const std::string& key, int count) const {
    if (!j.is_array() || int(j.size()) != count)
      fail(key, "expected " + std::to_string(count) + " numbers");
    Eigen::VectorXd out(count);
    for (int i = 0; i < count; ++i) {
      if (!j[i].is_number()) fail(key, "expected " + std::to_string(count) + " numbers");
      out[i] = j[i].get<double>();
    }
    return out;
  }
  std::vector<Eigen::Vector2d> points(const std::string& key, int count) const {
    const Json& j = at(key);
    if (!j.is_array() || int(j.size()) != count)
      fail(key, "expected " + std::to_string(count) + " [x, y] pairs");
    std::vector<Eigen::Vector2d> out;
    for (int i = 0; i < count; ++i) out.push_back(numbers_of(j[i], key, 2));
    return out;
  }
  HoleEdge edge() const {
    HoleEdge edge;
    edge.center = numbers("edge_center", 2);
    const auto ends = points("edge", 2);
    edge.ends = {ends[0], ends[1]};
    edge.normal_yaw = number("normal_yaw");
    edge.width = number("edge_width");
    edge.base_height = number("base_height");
    return edge;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw Error(where_ + (key.empty() ? "" : "." + key) + ": " + problem);
  }

 private:
  const Json& json_;
  std::string where_;
};

}  // namespace

std::string truth_to_json(const TruthRecord& record) {
  Json obstacles = Json::array();
  for (std::size_t k = 0; k < record.truth.positives.size(); ++k) {
    const PositiveObstacle& box = record.truth.positives[k];
    Json j;
    j["type"] = "positive";
    if (k < record.truth.positive_kinds.size() && !record.truth.positive_kinds[k].empty())
      j["kind"] = record.truth.positive_kinds[k];
    j["center"] = Json::array({box.center.x(), box.center.y(), box.center.z()});
    j["length"] = box.length;
    j["width"] = box.width;
    j["height"] = box.height;
    j["yaw"] = box.yaw;
    j["footprint"] = Json::array();
    for (const auto& corner : box.footprint) j["footprint"].push_back(xy(corner));
    j["ground_height"] = box.ground_height;
    obstacles.push_back(j);
  }
  for (const NegativeObstacle& hole : record.truth.negatives) {
    Json j;
    j["type"] = "negative";
    put_edge(j, hole.edge);
    j["depth"] = hole.depth;
    obstacles.push_back(j);
  }
  for (const Trench& trench : record.truth.trenches) {
    Json j;
    j["type"] = "trench";
    put_edge(j, trench.edge);
    j["span"] = trench.span;
    j["depth"] = trench.depth ? Json(*trench.depth) : Json(nullptr);
    obstacles.push_back(j);
  }
  Json root;
  root["obstacles"] = obstacles;
  root["scene"] = record.scene;
  root["seed"] = record.seed;
  root["sensor"] = record.sensor;
  root["sensor_height"] = record.sensor_height;
  root["scan_seed"] = record.scan_seed;
  root["frame_rate"] = record.frame_rate;
  root["pose_covariance_diagonal"] = record.pose_covariance_diagonal;
  return root.dump(2) + "\n";
}

TruthRecord parse_truth_json(const std::string& text, const std::string& name) {
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw Error(name + ": not valid JSON (" + e.what() + ")");
  }
  const Reader top(root, name);
  TruthRecord record;
  record.scene = top.text("scene");
  record.seed = top.unsigned_number("seed");
  record.sensor = top.text("sensor");
  record.sensor_height = top.number("sensor_height");
  record.scan_seed = top.unsigned_number("scan_seed");
  record.frame_rate = top.number("frame_rate");
  const Eigen::VectorXd diagonal = top.numbers("pose_covariance_diagonal", 6);
  for (int i = 0; i < 6; ++i) record.pose_covariance_diagonal[i] = diagonal[i];

  const Json& obstacles = top.at("obstacles");
  if (!obstacles.is_array()) top.fail("obstacles", "expected an array");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Reader o(obstacles[i], name + ".obstacles[" + std::to_string(i) + "]");
    const std::string type = o.text("type");
    if (type == "positive") {
      PositiveObstacle box;
      box.center = o.numbers("center", 3);
      box.length = o.number("length");
      box.width = o.number("width");
      box.height = o.number("height");
      box.yaw = o.number("yaw");
      const auto footprint = o.points("footprint", 4);
      std::copy(footprint.begin(), footprint.end(), box.footprint.begin());
      box.ground_height = o.number("ground_height");
      // "kind" is optional: truth files from other tools may not say what an obstacle is.
      record.truth.add_positive(box, o.has("kind") ? o.text("kind") : std::string());
    } else if (type == "negative") {
      NegativeObstacle hole;
      hole.edge = o.edge();
      hole.depth = o.number("depth");
      record.truth.negatives.push_back(hole);
    } else if (type == "trench") {
      Trench trench;
      trench.edge = o.edge();
      trench.span = o.number("span");
      if (!o.at("depth").is_null()) trench.depth = o.number("depth");
      record.truth.trenches.push_back(trench);
    } else {
      o.fail("type", "unknown obstacle type '" + type + "' (positive, negative, trench)");
    }
  }
  return record;
}

void write_truth_json(const std::filesystem::path& path, const TruthRecord& record) {
  std::ofstream file(path, std::ios::binary);
  file << truth_to_json(record);
  if (!file.good()) throw Error("cannot write " + path.string());
}

TruthRecord read_truth_json(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error("cannot open " + path.string());
  std::ostringstream text;
  text << file.rdbuf();
  return parse_truth_json(text.str(), path.string());
}

}  // namespace relief::sim
