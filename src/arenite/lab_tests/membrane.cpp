// lab_tests/membrane.cpp — see membrane.hpp.
#include "arenite/lab_tests/membrane.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace arenite::lab_tests {

void apply_membrane(engine::Simulation& sim, MembraneState& st, double zb, double zt) {
  constexpr double kPi = 3.14159265358979323846;
  if (!(st.cell_size_m > 0.0)) throw std::invalid_argument("membrane: cell size must be > 0");
  if (!(zt > zb)) throw std::invalid_argument("membrane: top platen must be above the bottom one");
  auto& fext = sim.external_forces();
  std::fill(fext.begin(), fext.end(), Vec3::Zero());
  const auto& sp = sim.sphere_positions();
  const auto& sr = sim.sphere_radii();
  const auto& sg = sim.sphere_grains();
  double r_out = 0.0;
  for (std::size_t s = 0; s < sp.size(); ++s) {
    r_out = std::max(r_out, std::hypot(sp[s].x() - st.axis_x, sp[s].y() - st.axis_y) + sr[s]);
  }
  const double gap = zt - zb;
  const int nz = std::max(1, static_cast<int>(std::lround(gap / st.cell_size_m)));
  const int nt = std::max(6, static_cast<int>(std::lround(2 * kPi * r_out / st.cell_size_m)));
  const double dz = gap / nz, dth = 2 * kPi / nt;
  struct Cell {
    double extent = -1.0;
    double theta = 0.0;
    std::uint32_t grain = 0;
  };
  std::vector<Cell> cells(static_cast<std::size_t>(nz) * static_cast<std::size_t>(nt));
  for (std::size_t s = 0; s < sp.size(); ++s) {
    const double dx = sp[s].x() - st.axis_x, dy = sp[s].y() - st.axis_y;
    const double e = std::hypot(dx, dy) + sr[s];
    const double th = std::atan2(dy, dx) + kPi;  // [0, 2π]
    const int row = std::clamp(static_cast<int>(std::floor((sp[s].z() - zb) / dz)), 0, nz - 1);
    const int col = std::clamp(static_cast<int>(std::floor(th / dth)), 0, nt - 1);
    auto& c = cells[static_cast<std::size_t>(row) * static_cast<std::size_t>(nt) +
                    static_cast<std::size_t>(col)];
    if (e > c.extent) {
      c.extent = e;
      c.theta = th - kPi;
      c.grain = sg[s];
    }
  }
  double total = 0.0, area = 0.0;
  std::vector<std::uint8_t> loaded(sim.grain_count(), 0);
  for (int row = 0; row < nz; ++row) {
    int filled = 0;
    for (int col = 0; col < nt; ++col)
      filled += cells[static_cast<std::size_t>(row * nt + col)].extent > 0;
    if (filled == 0) continue;
    const double share = static_cast<double>(nt) / filled;
    for (int col = 0; col < nt; ++col) {
      const auto& c = cells[static_cast<std::size_t>(row * nt + col)];
      if (c.extent <= 0) continue;
      const double a = c.extent * dth * dz * share;
      const double f = st.pressure_pa * a;
      fext[c.grain] += Vec3(-std::cos(c.theta) * f, -std::sin(c.theta) * f, 0.0);
      loaded[c.grain] = 1;
      total += f;
      area += a;
    }
  }
  st.updates += 1;
  st.loaded_grains = static_cast<std::size_t>(std::count(loaded.begin(), loaded.end(), 1));
  st.total_radial_force_n = total;
  st.lateral_area_m2 = area;
  st.outer_radius_m = r_out;
}

}  // namespace arenite::lab_tests
