#pragma once
// `relief render`: a PNG of an elevation map with the obstacles drawn and labelled.
#include <filesystem>
#include <optional>
#include <vector>

#include "map/grid.hpp"
#include "relief/pipeline.hpp"

namespace relief::cli {

struct RenderInput {
  Grid grid;
  std::vector<float> height;  // unwrapped, NaN unknown
  FrameResult obstacles;
  std::optional<Eigen::Vector2d> robot_xy;
};

// Hillshaded colour map of height (unknown cells dark grey) with boxes, hole edges and trench
// spans, a 1 m scale bar and a legend. Throws relief::Error when the file cannot be written.
void render_png(const std::filesystem::path& path, const RenderInput& input, int pixels_per_cell = 4);

}  // namespace relief::cli
