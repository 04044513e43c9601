#include "cli/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#include <stb_easy_font.h>

#include "relief/error.hpp"

namespace relief::cli {

namespace {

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
  void save(const std::filesystem::path& path) const {
    if (!stbi_write_png(path.string().c_str(), w_, h_, 3, pixels_.data(), w_ * 3))
      throw Error("cannot write PNG '" + path.string() + "'");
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

void render_png(const std::filesystem::path& path, const RenderInput& input, int ppc) {
  const Grid& grid = input.grid;
  const int n = grid.size, legend_h = 70;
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
    std::snprintf(label, sizeof(label), "%.2fx%.2fx%.2f", box.length, box.width, box.height);
    const auto c = px(box.center.head<2>());
    canvas.text(int(c.x()) + 8, int(c.y()) - 8, label, red);
  }
  const auto draw_edge = [&](const HoleEdge& e, Rgb colour, const std::string& text, double span) {
    const auto a = px(e.ends[0]), b = px(e.ends[1]);
    canvas.line(a.x(), a.y(), b.x(), b.y(), colour, 4);
    const Eigen::Vector2d normal(std::cos(e.normal_yaw), std::sin(e.normal_yaw));
    const auto c0 = px(e.center), c1 = px(e.center + normal * std::max(span, 0.4));
    canvas.line(c0.x(), c0.y(), c1.x(), c1.y(), colour, 2);
    canvas.text(int(c1.x()) + 6, int(c1.y()), text, colour);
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
    canvas.fill(int(r.x()) - 4, int(r.y()) - 4, int(r.x()) + 5, int(r.y()) + 5, white);
  }
  // Legend: scale bar, colour ramp with its range, and the symbols.
  const int y0 = n * ppc + 10;
  canvas.fill(0, n * ppc, n * ppc, n * ppc + legend_h, {25, 25, 25});
  const int metre = int(std::lround(ppc / grid.resolution));
  canvas.fill(10, y0 + 5, 10 + metre, y0 + 10, white);
  canvas.text(10, y0 + 16, "1 m", white);
  for (int x = 0; x < 160; ++x) canvas.fill(80 + x, y0, 81 + x, y0 + 14, ramp(x / 159.0));
  std::snprintf(label, sizeof(label), "%.2f m", lo);
  canvas.text(80, y0 + 18, label, white);
  std::snprintf(label, sizeof(label), "%.2f m", hi);
  canvas.text(200, y0 + 18, label, white);
  canvas.text(270, y0, "box (LxWxH)", red);
  canvas.text(270, y0 + 18, "negative: edge, depth", cyan);
  canvas.text(270, y0 + 36, "trench: edge, span", magenta);
  canvas.text(10, y0 + 36, "grey: unknown", {160, 160, 160});
  canvas.save(path);
}

}  // namespace relief::cli
