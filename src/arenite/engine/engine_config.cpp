// engine/engine_config.cpp — [engine] keys, their ranges and defaults (EngineOptions).
#include "arenite/engine/engine_config.hpp"

namespace arenite::engine {

io::SectionSpec engine_schema() {
  const EngineOptions d;
  io::SectionSpec s;
  s.name = "engine";
  s.description = "numerical settings of the DEM engine";
  auto num = [&](const char* name, double def, double lo, bool lo_ex, double hi, bool hi_ex,
                 const char* desc, io::ValueType type = io::ValueType::Float) {
    s.keys.push_back(type == io::ValueType::Integer
                         ? io::integer_key(name, static_cast<std::int64_t>(def), lo, hi, desc)
                         : io::float_key(name, def, lo, lo_ex, hi, hi_ex, desc));
  };
  num("timestep_safety", d.timestep_safety, 0.01, false, 1.0, false,
      "time step = safety x min sqrt(m/k) over the grains");
  num("skin_fraction", d.skin_fraction, 0.0, true, 2.0, false,
      "Verlet skin as a fraction of the smallest sphere radius");
  num("resort_every_rebuilds", d.resort_every_rebuilds, 0, false, 1e6, false,
      "spatial re-sort of the arrays every N neighbour rebuilds (0 = never)",
      io::ValueType::Integer);
  num("density_scaling", d.density_scaling, 1.0, false, 1e12, false,
      "inertial mass scaling factor (1 = none; reported in the summary)");
  num("max_overlap_fraction", d.max_overlap_fraction, 0.0, true, 1.0, false,
      "overlap / smaller radius that stops the run as unstable");
  num("check_every_steps", d.check_every_steps, 1, false, 1e9, false,
      "instability checks every N steps", io::ValueType::Integer);
  s.keys.push_back(
      io::bool_key("track_energy", d.track_energy,
                   "keep the energy budget (boundary work, dissipation, stored energy)"));
  return s;
}

EngineOptions engine_options_from_config(const io::ConfigSection& c) {
  EngineOptions o;
  o.timestep_safety = c.get_float("timestep_safety");
  o.skin_fraction = c.get_float("skin_fraction");
  o.resort_every_rebuilds = static_cast<int>(c.get_int("resort_every_rebuilds"));
  o.density_scaling = c.get_float("density_scaling");
  o.max_overlap_fraction = c.get_float("max_overlap_fraction");
  o.check_every_steps = static_cast<int>(c.get_int("check_every_steps"));
  o.track_energy = c.get_bool("track_energy");
  return o;
}

}  // namespace arenite::engine
