#pragma once
// The field scenes of preset_spec (field_presets.cpp): roads with cars, streets, movers.
#include "relief/sim/scene.hpp"
#include "sim/random.hpp"

namespace relief::sim {

void build_cars_preset(SceneSpec& spec, SceneRng& rng);
void build_street_preset(SceneSpec& spec, SceneRng& rng);
void build_moving_preset(SceneSpec& spec, SceneRng& rng);

}  // namespace relief::sim
