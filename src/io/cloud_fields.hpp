#pragma once
// Channel bookkeeping shared by the PCD and PLY readers and all writers: relief::io::Cloud keeps
// x y z as its first three channels whatever order the file used.
#include <string>
#include <vector>

#include "relief/io/cloud_io.hpp"

namespace relief::io {

// Maps each of a file's channel names (in file order; "" for a channel to drop) to its index in
// the Cloud, and fills `fields` with x y z followed by the other names in file order. Throws
// relief::Error, starting with `where` ("file:line"), when x, y or z is missing or a name repeats.
std::vector<int> order_channels(const std::vector<std::string>& names,
                                std::vector<std::string>& fields, const std::string& where);

// Throws relief::Error starting with `where` when a file declares more than limits.max_points.
void check_point_count(std::size_t points, const ReadLimits& limits, const std::string& where);

// Throws relief::Error naming `path` unless the cloud can be written: x y z first, field names
// that are single non-empty tokens, and data.size() a multiple of the channel count.
void check_writable(const Cloud& cloud, const std::string& path);

}  // namespace relief::io
