// tests/engine/engine_test_util.hpp — small hand-made setups for the engine's physics tests.
#pragma once

#include "arenite/engine/simulation.hpp"

namespace arenite::test {

/// A material without damping or friction (pure elastic), Table 1 otherwise.
inline model::Material elastic_material() {
  model::Material m;
  m.local_damping = 0.0;
  m.contact_damping_ratio = 0.0;
  m.friction_coefficient = 0.0;
  return m;
}

/// An n×n×n simple cubic lattice of touching spheres of radius r (spacing 2r·(1−gap)),
/// every nearest-neighbour pair bonded with the given strengths.
inline void add_bonded_lattice(engine::Simulation& sim, int n, double r, double strength_pa,
                               double spacing_factor = 1.0) {
  const double h = 2.0 * r * spacing_factor;
  const double rho = sim.material().grain_density_kg_m3;
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(n * n * n));
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const auto g = sim.add_grain(engine::sphere_grain(Vec3(x * h, y * h, z * h), r, rho));
        idx[static_cast<std::size_t>((z * n + y) * n + x)] = sim.grain_first_sphere(g);
      }
  auto at = [&](int x, int y, int z) { return idx[static_cast<std::size_t>((z * n + y) * n + x)]; };
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        if (x + 1 < n) sim.add_bond(at(x, y, z), at(x + 1, y, z), strength_pa, strength_pa);
        if (y + 1 < n) sim.add_bond(at(x, y, z), at(x, y + 1, z), strength_pa, strength_pa);
        if (z + 1 < n) sim.add_bond(at(x, y, z), at(x, y, z + 1), strength_pa, strength_pa);
      }
}

}  // namespace arenite::test
