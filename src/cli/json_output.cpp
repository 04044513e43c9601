#include "cli/json_output.hpp"

namespace relief::cli {

namespace {
nlohmann::json xy(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

void add_edge(nlohmann::json& j, const HoleEdge& edge) {
  j["edge_center"] = xy(edge.center);
  j["edge"] = {xy(edge.ends[0]), xy(edge.ends[1])};
  j["normal_yaw"] = edge.normal_yaw;
  j["edge_width"] = edge.width;
  j["base_height"] = edge.base_height;
}
}  // namespace

nlohmann::json to_json(const PositiveObstacle& box) {
  nlohmann::json j = {{"type", "positive"},
                      {"center", {box.center.x(), box.center.y(), box.center.z()}},
                      {"length", box.length},
                      {"width", box.width},
                      {"height", box.height},
                      {"yaw", box.yaw}};
  j["footprint"] = nlohmann::json::array();
  for (const auto& c : box.footprint) j["footprint"].push_back(xy(c));
  j["length_is_lower_bound"] = box.length_is_lower_bound;
  j["width_is_lower_bound"] = box.width_is_lower_bound;
  j["height_is_lower_bound"] = box.height_is_lower_bound;
  j["ground_height"] = box.ground_height;
  j["cells"] = box.cells;
  j["crossable"] = box.crossing.crossable;
  j["reason"] = box.crossing.reason;
  return j;
}

nlohmann::json to_json(const NegativeObstacle& hole) {
  nlohmann::json j = {{"type", "negative"}};
  add_edge(j, hole.edge);
  j["depth"] = hole.depth;
  j["depth_is_lower_bound"] = hole.depth_is_lower_bound;
  j["cells"] = hole.cells;
  j["crossable"] = hole.crossing.crossable;
  j["reason"] = hole.crossing.reason;
  return j;
}

nlohmann::json to_json(const Trench& trench) {
  nlohmann::json j = {{"type", "trench"}};
  add_edge(j, trench.edge);
  j["span"] = trench.span;
  j["depth"] = trench.depth ? nlohmann::json(*trench.depth) : nlohmann::json(nullptr);
  j["cells"] = trench.cells;
  j["crossable"] = trench.crossing.crossable;
  j["reason"] = trench.crossing.reason;
  return j;
}

nlohmann::json obstacles_json(const FrameResult& result) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& o : result.positives) list.push_back(to_json(o));
  for (const auto& o : result.negatives) list.push_back(to_json(o));
  for (const auto& o : result.trenches) list.push_back(to_json(o));
  return list;
}

nlohmann::json frame_json(int index, const std::string& source, const FrameResult& result) {
  nlohmann::json timing = nlohmann::json::object(), counters = nlohmann::json::object();
  result.timing_ms.for_each([&](const char* stage, double ms) { timing[stage] = ms; });
  result.counters.for_each([&](const char* name, std::int64_t value) { counters[name] = value; });
  return {{"index", index}, {"source", source}, {"timing_ms", timing}, {"counters", counters},
          {"warnings", result.warnings}, {"obstacles", obstacles_json(result)}};
}

std::string json_text(const nlohmann::json& document) {
  return document.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace relief::cli
