// engine/engine_config.hpp — the [engine] section of a run configuration.
#pragma once

#include "arenite/engine/simulation.hpp"
#include "arenite/io/config.hpp"

namespace arenite::engine {

/// Keys: timestep_safety, skin_fraction, resort_every_rebuilds, density_scaling,
/// max_overlap_fraction, check_every_steps, track_energy.
io::SectionSpec engine_schema();
EngineOptions engine_options_from_config(const io::ConfigSection& section);

}  // namespace arenite::engine
