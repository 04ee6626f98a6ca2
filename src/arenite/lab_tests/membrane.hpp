// lab_tests/membrane.hpp — the flexible membrane of a triaxial cell: the confining pressure
// σ3 acts on the outer grains through the area of the lateral surface they expose.
//
// Promise: apply_membrane() replaces the external forces of `sim` by the membrane load.
// The lateral surface between the platens is divided into cells of about `cell_size_m`
// (n_θ × n_z, n_z = round(gap/cell), n_θ = round(2πR/cell), R the current outermost
// radial extent). In each cell the grain whose sphere reaches furthest out from the axis
// carries the membrane there: it gets the radial inward force σ3·e·Δθ·Δz, e its radial
// extent (centre radius + sphere radius) — the cell's area on the deformed membrane.
// Cells with no grain (gaps between surface grains) pass their area to the loaded cells
// of the same row, so each row carries σ3 × its full circumference × Δz and the total
// radial load is σ3 × the lateral area of the deformed specimen. The grid follows the
// specimen as it deforms (call again every few steps); the forces act at the grain
// centres (no torque). All state is in MembraneState (plain values, checkpointable).
#pragma once

#include <cstdint>

#include "arenite/engine/simulation.hpp"

namespace arenite::lab_tests {

struct MembraneState {
  double pressure_pa = 0.0;
  double cell_size_m = 0.0;
  double axis_x = 0.0, axis_y = 0.0;
  // outputs of the last update
  std::uint64_t updates = 0;
  std::size_t loaded_grains = 0;
  double total_radial_force_n = 0.0;
  double lateral_area_m2 = 0.0;  ///< Σ e·Δθ·Δz over the rows (deformed membrane)
  double outer_radius_m = 0.0;   ///< largest radial extent
};

/// z_bottom_m, z_top_m: the platen positions (the membrane spans the gap between them).
void apply_membrane(engine::Simulation& sim, MembraneState& state, double z_bottom_m,
                    double z_top_m);

}  // namespace arenite::lab_tests
