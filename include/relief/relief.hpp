#pragma once
// The umbrella header: everything a user of relief needs.
#include "relief/config.hpp"
#include "relief/elevation_map.hpp"
#include "relief/error.hpp"
#include "relief/mapper.hpp"
#include "relief/obstacles.hpp"
#include "relief/pipeline.hpp"
#include "relief/point_cloud.hpp"
#include "relief/pose.hpp"
#include "relief/sensor_model.hpp"
