#pragma once
// The `relief detect` JSON contract (docs/json.md): frames with timings, counters and obstacles in
// the world frame.
#include <string>

#include <nlohmann/json.hpp>

#include "relief/obstacles.hpp"
#include "relief/pipeline.hpp"

namespace relief::cli {

nlohmann::json to_json(const PositiveObstacle& box);
nlohmann::json to_json(const NegativeObstacle& hole);
nlohmann::json to_json(const Trench& trench);
nlohmann::json obstacles_json(const FrameResult& result);
nlohmann::json frame_json(int index, const std::string& source, const FrameResult& result);
// The document as text, indented, with a newline. Never throws: NaN and Inf are written as
// null (JSON has neither) and invalid UTF-8 in a string (a file name) as U+FFFD.
std::string json_text(const nlohmann::json& document);

}  // namespace relief::cli
