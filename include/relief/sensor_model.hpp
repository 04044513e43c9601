#pragma once
// Noise model of a spinning lidar: Σ_S of the paper's eq. 4, in the sensor frame.
#include <string>
#include <vector>

namespace relief {

struct SensorModel {
  std::string name = "generic";
  double range_sigma = 0.02;        // m, 1-σ range noise along the beam
  double beam_divergence = 0.003;   // rad, 1-σ angular spread across the beam
  double min_range = 0.3;           // m; closer returns are skipped (self hits)
  double max_range = 100.0;         // m; farther returns are skipped
  // rad, the largest angle between two adjacent rings (beams) of the sensor: unknown cells between
  // two returns of one surface that span no more than this, seen from the sensor, are the gap
  // between two rings, which clustering bridges (docs/algorithms.md, "Clustering"). 0: never.
  // The default is a dense sensor's (an OS1-64: 64 beams over 33.2 deg).
  double vertical_resolution = 0.0092;
  // rad, elevation of the highest beam above the horizontal (negative: below it). An obstacle
  // whose top reaches that beam may go on above it: its height is a lower bound
  // (PositiveObstacle::height_is_lower_bound). The default is an OS1-64's (+16.6 deg).
  double top_elevation = 0.2897;

  // Presets for common sensors (datasheet figures): "vlp16", "hdl32", "hdl64", "os1-64", "os1-128".
  // Throws relief::Error listing the known names for an unknown one.
  static SensorModel preset(const std::string& name);
  static std::vector<std::string> preset_names();
};

}  // namespace relief
