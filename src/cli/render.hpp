#pragma once
// `relief render`: a PNG of an elevation map with the obstacles drawn and labelled.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "map/grid.hpp"
#include "relief/io/cloud_io.hpp"
#include "relief/pipeline.hpp"

namespace relief::cli {

struct RenderInput {
  Grid grid;
  std::vector<float> height;  // unwrapped, NaN unknown, measured from world z = height_origin
  double height_origin = 0;   // m; the legend shows world heights
  FrameResult obstacles;
  std::optional<Eigen::Vector2d> robot_xy;
};

// The largest picture side in pixels, and so the largest map side in cells (at one pixel a cell):
// 8192² RGB pixels are 192 MiB. Larger maps are refused before anything is allocated.
inline constexpr int kMaxRenderPixels = 8192;

// The cells of a `relief detect --map` PCD (x y z variance, relative to the translation of its
// VIEWPOINT; files without one are in world coordinates) on a grid of `resolution` m. Throws
// relief::Error naming `name` for a VIEWPOINT that rotates, for a non-finite coordinate or height,
// for coordinates beyond the int range at this resolution, and for a span over kMaxRenderPixels
// cells.
RenderInput map_from_cloud(const io::Cloud& map, double resolution, const std::string& name);
// The obstacles of frame `frame` (-1: the last) of a `relief detect` JSON, or those of a
// truth.json's "obstacles". Throws relief::Error naming `name` for a missing or non-finite value.
FrameResult obstacles_from_json(const nlohmann::json& detections, int frame, const std::string& name);

// Hillshaded colour map of height (unknown cells dark grey) with boxes, hole edges and trench
// spans, a 1 m scale bar and a legend, as PNG bytes. Up to `pixels_per_cell` pixels a cell, fewer
// where the picture would pass kMaxRenderPixels. Shapes are clipped to the picture, so a far
// coordinate costs no more than a near one.
std::string encode_png(const RenderInput& input, int pixels_per_cell = 4);
// encode_png written to `path`; throws relief::Error naming the file when it cannot be written.
void render_png(const std::filesystem::path& path, const RenderInput& input, int pixels_per_cell = 4);

}  // namespace relief::cli
