#include "cli/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#include <stb_easy_font.h>

#include "io/file_bytes.hpp"
#include "relief/error.hpp"

namespace relief::cli {

namespace {

// A pixel coordinate as int: far-off coordinates (1e308 from a JSON) become a value well off the
// canvas instead of an int overflow; NaN goes off the canvas too.
int to_pixel(double v) {
  if (!(v > -1e6)) return -1000000;
  return v < 1e6 ? int(std::lround(v)) : 1000000;
}

// Liang-Barsky: clips the segment to [lo, hi]² in place; false when nothing of it is inside.
bool clip(double& x0, double& y0, double& x1, double& y1, double lo, double hi_x, double hi_y) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return false;
  const double dx = x1 - x0, dy = y1 - y0;
  double t0 = 0, t1 = 1;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {x0 - lo, hi_x - x0, y0 - lo, hi_y - y0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  x1 = x0 + t1 * dx;
  y1 = y0 + t1 * dy;
  x0 += t0 * dx;
  y0 += t0 * dy;
  return true;
}

struct Rgb {
  unsigned char r, g, b;
};

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), pixels_(std::size_t(w) * h * 3, 255) {}
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    unsigned char* p = &pixels_[(std::size_t(y) * w_ + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void fill(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) set(x, y, c);
  }
  void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 2) {
    // Only the part on the canvas is stepped: a 1e8 m footprint costs as much as a 1 m one.
    if (!clip(x0, y0, x1, y1, -thickness, w_ + thickness, h_ + thickness)) return;
    const int steps = int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double t = double(s) / steps;
      const int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
      for (int dy = -thickness / 2; dy <= thickness / 2; ++dy)
        for (int dx = -thickness / 2; dx <= thickness / 2; ++dx) set(x + dx, y + dy, c);
    }
  }
  // Text from stb_easy_font's quads, scaled up and with a light halo for legibility.
  void text(int x, int y, const std::string& s, Rgb c, int scale = 2) {
    static char buffer[99999];
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(s.c_str()), nullptr, buffer, sizeof(buffer));
    const float* v = reinterpret_cast<const float*>(buffer);
    for (Rgb colour : {Rgb{255, 255, 255}, c}) {
      const int halo = colour.r == 255 && colour.g == 255 && colour.b == 255 ? 1 : 0;
      for (int q = 0; q < quads; ++q) {
        const float* quad = v + q * 16;  // 4 vertices of x, y, z, colour
        const int qx0 = int(quad[0] * scale), qy0 = int(quad[1] * scale);
        const int qx1 = int(quad[8] * scale), qy1 = int(quad[9] * scale);
        fill(x + qx0 - halo, y + qy0 - halo, x + qx1 + halo, y + qy1 + halo, colour);
      }
    }
  }
  // Encoded in memory, so that the file is written (and its errors caught) by write_file_bytes:
  // stbi_write_png ignores the result of fclose, and with it a full disk.
  std::string png() const {
    std::string out;
    const auto append = [](void* to, void* data, int size) {
      static_cast<std::string*>(to)->append(static_cast<const char*>(data), std::size_t(size));
    };
    if (!stbi_write_png_to_func(append, &out, w_, h_, 3, pixels_.data(), w_ * 3))
      throw Error("cannot encode the PNG");
    return out;
  }

 private:
  int w_, h_;
  std::vector<unsigned char> pixels_;
};

// A perceptually ordered colour ramp (dark blue -> teal -> yellow), sampled at t in [0, 1].
Rgb ramp(double t) {
  static const Rgb stops[] = {{48, 18, 120}, {33, 102, 172}, {32, 164, 134}, {122, 209, 81}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, int(t));
  const double f = t - i;
  const auto mix = [&](unsigned char a, unsigned char b) { return (unsigned char)(a + f * (b - a)); };
  return {mix(stops[i].r, stops[i + 1].r), mix(stops[i].g, stops[i + 1].g), mix(stops[i].b, stops[i + 1].b)};
}

}  // namespace

std::string encode_png(const RenderInput& input, int max_ppc) {
  const Grid& grid = input.grid;
  const int n = grid.size, legend_h = 70;
  if (n < 1 || n > kMaxRenderPixels || input.height.size() != std::size_t(n) * std::size_t(n))
    throw Error("render: a map of " + std::to_string(n) + " cells a side cannot be drawn (1 to " +
                std::to_string(kMaxRenderPixels) + ")");
  const int ppc = std::clamp(kMaxRenderPixels / n, 1, std::max(1, max_ppc));
  Canvas canvas(n * ppc, n * ppc + legend_h);
  double lo = 1e300, hi = -1e300;
  for (float h : input.height)
    if (h == h) {
      lo = std::min(lo, double(h));
      hi = std::max(hi, double(h));
    }
  if (lo > hi) lo = hi = 0;
  if (hi - lo < 0.2) hi = lo + 0.2;
  // World x to the right, world y up: row 0 of the image is the map's largest y.
  const auto px = [&](const Eigen::Vector2d& xy) {
    const double fx = xy.x() / grid.resolution - grid.origin.x();
    const double fy = xy.y() / grid.resolution - grid.origin.y();
    return Eigen::Vector2d(fx * ppc, (n - fy) * ppc);
  };
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const float h = input.height[grid.index(ix, iy)];
      Rgb c{60, 60, 60};
      if (h == h) {
        // Hillshade from the north-west with the neighbours' heights.
        const auto at = [&](int x, int y) {
          const float v = grid.contains(x, y) ? input.height[grid.index(x, y)] : h;
          return v == v ? double(v) : double(h);
        };
        const double gx = (at(ix + 1, iy) - at(ix - 1, iy)) / (2 * grid.resolution);
        const double gy = (at(ix, iy + 1) - at(ix, iy - 1)) / (2 * grid.resolution);
        const double shade = std::clamp(0.75 + 0.25 * (-gx + gy) / std::sqrt(1 + gx * gx + gy * gy), 0.35, 1.0);
        const Rgb base = ramp((h - lo) / (hi - lo));
        c = {(unsigned char)(base.r * shade), (unsigned char)(base.g * shade), (unsigned char)(base.b * shade)};
      }
      canvas.fill(ix * ppc, (n - 1 - iy) * ppc, (ix + 1) * ppc, (n - iy) * ppc, c);
    }
  const Rgb red{230, 40, 40}, cyan{0, 230, 255}, magenta{255, 60, 220}, white{255, 255, 255};
  char label[128];
  for (const auto& box : input.obstacles.positives) {
    for (int k = 0; k < 4; ++k) {
      const auto a = px(box.footprint[k]), b = px(box.footprint[(k + 1) % 4]);
      canvas.line(a.x(), a.y(), b.x(), b.y(), red, 3);
    }
    const auto at_least = [](bool bound) { return bound ? ">=" : ""; };
    std::snprintf(label, sizeof(label), "%s%.2fx%s%.2fx%s%.2f", at_least(box.length_is_lower_bound), box.length,
                  at_least(box.width_is_lower_bound), box.width, at_least(box.height_is_lower_bound), box.height);
    const auto c = px(box.center.head<2>());
    canvas.text(to_pixel(c.x()) + 8, to_pixel(c.y()) - 8, label, red);
  }
  const auto draw_edge = [&](const HoleEdge& e, Rgb colour, const std::string& text, double span) {
    const auto a = px(e.ends[0]), b = px(e.ends[1]);
    canvas.line(a.x(), a.y(), b.x(), b.y(), colour, 4);
    const Eigen::Vector2d normal(std::cos(e.normal_yaw), std::sin(e.normal_yaw));
    const auto c0 = px(e.center), c1 = px(e.center + normal * std::max(span, 0.4));
    canvas.line(c0.x(), c0.y(), c1.x(), c1.y(), colour, 2);
    canvas.text(to_pixel(c1.x()) + 6, to_pixel(c1.y()), text, colour);
  };
  for (const auto& hole : input.obstacles.negatives) {
    std::snprintf(label, sizeof(label), "depth %s%.2f", hole.depth_is_lower_bound ? ">=" : "", hole.depth);
    draw_edge(hole.edge, cyan, label, 0.4);
  }
  for (const auto& trench : input.obstacles.trenches) {
    std::snprintf(label, sizeof(label), "span %.2f", trench.span);
    draw_edge(trench.edge, magenta, label, trench.span);
  }
  if (input.robot_xy) {
    const auto r = px(*input.robot_xy);
    const int x = to_pixel(r.x()), y = to_pixel(r.y());
    canvas.fill(std::max(x - 4, 0), std::max(y - 4, 0), x + 5, y + 5, white);
  }
  // Legend: scale bar, colour ramp with its range, and the symbols.
  const int y0 = n * ppc + 10;
  canvas.fill(0, n * ppc, n * ppc, n * ppc + legend_h, {25, 25, 25});
  const int metre = int(std::lround(std::min(ppc / grid.resolution, 1e5)));
  canvas.fill(10, y0 + 5, 10 + metre, y0 + 10, white);
  canvas.text(10, y0 + 16, "1 m", white);
  for (int x = 0; x < 160; ++x) canvas.fill(80 + x, y0, 81 + x, y0 + 14, ramp(x / 159.0));
  std::snprintf(label, sizeof(label), "%.2f m", input.height_origin + lo);
  canvas.text(80, y0 + 18, label, white);
  std::snprintf(label, sizeof(label), "%.2f m", input.height_origin + hi);
  canvas.text(200, y0 + 18, label, white);
  canvas.text(270, y0, "box (LxWxH)", red);
  canvas.text(270, y0 + 18, "negative: edge, depth", cyan);
  canvas.text(270, y0 + 36, "trench: edge, span", magenta);
  canvas.text(10, y0 + 36, "grey: unknown", {160, 160, 160});
  return canvas.png();
}

void render_png(const std::filesystem::path& path, const RenderInput& input, int pixels_per_cell) {
  io::write_file_bytes(path, encode_png(input, pixels_per_cell));
}

RenderInput map_from_cloud(const io::Cloud& map, double resolution, const std::string& name) {
  if (map.size() == 0) throw Error("render: '" + name + "' has no cells");
  if (!(resolution > 0) || !std::isfinite(resolution)) throw Error("render: --resolution must be positive");
  if (map.channels() < 3) throw Error("render: '" + name + "' needs x y z");
  const std::array<double, 7>& view = map.viewpoint;
  if (view[3] != 1 || view[4] != 0 || view[5] != 0 || view[6] != 0)
    throw Error("render: '" + name + "': its VIEWPOINT rotates the points; a relief map is aligned with the world");
  const std::size_t ch = map.channels();
  // World xy of cell i's value k (0: x, 1: y), in double: the float is relative to the viewpoint.
  const auto world = [&](std::size_t i, int k) { return view[k] + double(map.data[i * ch + k]); };
  // In double, and checked, before any cell index becomes an int (floor(NaN) as int is undefined).
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (std::size_t i = 0; i < map.size(); ++i) {
    const float* p = &map.data[i * ch];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error("render: '" + name + "': cell " + std::to_string(i) + " has a non-finite x, y or height");
    for (int k = 0; k < 2; ++k) {
      // The mapper takes a robot up to 1e9 cells out, and its map reaches half a side beyond
      // that; 2e9 keeps every index, and lo + span, within int.
      const double g = std::floor(world(i, k) / resolution);
      if (std::abs(g) > 2e9)
        throw Error("render: '" + name + "': cell " + std::to_string(i) +
                    " lies beyond the 2e9 cells a side that --resolution " + std::to_string(resolution) +
                    " m addresses");
      lo[k] = std::min(lo[k], g);
      hi[k] = std::max(hi[k], g);
    }
  }
  const double span = std::max(hi[0] - lo[0], hi[1] - lo[1]) + 1;
  if (span > kMaxRenderPixels)
    throw Error("render: '" + name + "' spans " + std::to_string(std::int64_t(span)) + " cells at --resolution " +
                std::to_string(resolution) + " m, more than the " + std::to_string(kMaxRenderPixels) +
                " a picture holds; give a coarser --resolution");
  RenderInput input;
  const int size = int(span);
  input.grid = {size, resolution, Eigen::Vector2i(int(lo[0]), int(lo[1]))};
  input.height.assign(std::size_t(size) * size, NAN);
  input.height_origin = view[2];
  for (std::size_t i = 0; i < map.size(); ++i) {
    const int ix = int(std::floor(world(i, 0) / resolution) - lo[0]);
    const int iy = int(std::floor(world(i, 1) / resolution) - lo[1]);
    input.height[input.grid.index(ix, iy)] = map.data[i * ch + 2];
  }
  return input;
}

namespace {
// A number of the detections JSON; JSON has no NaN, but 1e400 parses as Inf.
double finite(const nlohmann::json& j, const std::string& name) {
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Error("'" + name + "': a number is not finite");
  return v;
}
Eigen::Vector2d read_xy(const nlohmann::json& j, const std::string& name) {
  return {finite(j.at(0), name), finite(j.at(1), name)};
}

HoleEdge read_edge(const nlohmann::json& j, const std::string& name) {
  HoleEdge e;
  e.center = read_xy(j.at("edge_center"), name);
  e.ends = {read_xy(j.at("edge").at(0), name), read_xy(j.at("edge").at(1), name)};
  e.normal_yaw = finite(j.at("normal_yaw"), name);
  e.width = finite(j.at("edge_width"), name);
  return e;
}

FrameResult read_obstacles(const nlohmann::json& list, const std::string& name) {
  FrameResult r;
  for (const auto& o : list) {
    const std::string type = o.at("type");
    if (type == "positive") {
      PositiveObstacle b;
      const auto& c = o.at("center");
      b.center = {finite(c.at(0), name), finite(c.at(1), name), finite(c.at(2), name)};
      b.length = finite(o.at("length"), name);
      b.width = finite(o.at("width"), name);
      b.height = finite(o.at("height"), name);
      b.yaw = finite(o.at("yaw"), name);
      for (int k = 0; k < 4; ++k) b.footprint[k] = read_xy(o.at("footprint").at(k), name);
      b.length_is_lower_bound = o.value("length_is_lower_bound", false);
      b.width_is_lower_bound = o.value("width_is_lower_bound", false);
      b.height_is_lower_bound = o.value("height_is_lower_bound", false);
      r.positives.push_back(b);
    } else if (type == "negative") {
      NegativeObstacle n;
      n.edge = read_edge(o, name);
      n.depth = finite(o.at("depth"), name);
      n.depth_is_lower_bound = o.value("depth_is_lower_bound", false);
      r.negatives.push_back(n);
    } else if (type == "trench") {
      Trench t;
      t.edge = read_edge(o, name);
      t.span = finite(o.at("span"), name);
      r.trenches.push_back(t);
    }
  }
  return r;
}
}  // namespace

FrameResult obstacles_from_json(const nlohmann::json& j, int frame, const std::string& name) {
  try {
    if (!j.contains("frames")) return read_obstacles(j.at("obstacles"), name);
    const auto& frames = j.at("frames");
    if (frames.empty()) throw Error("render: '" + name + "' has no frames");
    const long long count = static_cast<long long>(frames.size());
    const long long k = frame < 0 ? count - 1 : frame;
    if (k >= count) throw Error("render: --frame " + std::to_string(k) + " is past the last frame");
    return read_obstacles(frames.at(std::size_t(k)).at("obstacles"), name);
  } catch (const nlohmann::json::exception& e) {
    throw Error("'" + name + "': " + e.what());
  }
}

}  // namespace relief::cli
