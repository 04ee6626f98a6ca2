// measure/fields.cpp — see fields.hpp.
#include "arenite/measure/fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace arenite::measure {

std::vector<Mat3> grain_stresses(const engine::Simulation& sim, double porosity) {
  if (!(porosity >= 0.0 && porosity < 1.0))
    throw std::invalid_argument("grain_stresses: porosity in [0, 1)");
  const std::size_t n = sim.grain_count();
  std::vector<Mat3> s(n, Mat3::Zero());
  const auto& pos = sim.grain_positions();
  constexpr auto kWall = std::numeric_limits<std::uint32_t>::max();
  sim.for_each_interaction_force(
      [&](std::uint32_t a, std::uint32_t b, const Vec3& x, const Vec3& f) {
        s[a] += (x - pos[a]) * f.transpose();
        if (b != kWall) s[b] += (x - pos[b]) * (-f).transpose();
      });
  const double rho = sim.material().grain_density_kg_m3;
  for (std::size_t g = 0; g < n; ++g) {
    const double v = sim.grain_masses()[g] / rho / (1.0 - porosity);
    s[g] = (-0.5 / v) *
           (s[g] + s[g].transpose()).eval();  // eval(): no aliasing of s[g] with its transpose
  }
  return s;
}

std::vector<Vec3> positions_by_id(const engine::Simulation& sim) {
  std::vector<Vec3> out(sim.grain_count());
  for (std::size_t g = 0; g < sim.grain_count(); ++g)
    out[sim.grain_ids()[g]] = sim.grain_positions()[g];
  return out;
}

SectionSnapshot capture_section(const engine::Simulation& sim, const std::vector<Vec3>& ref,
                                double y0, double half_thickness) {
  if (ref.size() != sim.grain_count())
    throw std::invalid_argument("capture_section: reference size mismatch");
  SectionSnapshot s;
  s.time_s = sim.time();
  const auto& pos = sim.grain_positions();
  const auto& vel = sim.grain_velocities();
  // stable order: by id
  std::vector<std::size_t> order(sim.grain_count());
  for (std::size_t g = 0; g < order.size(); ++g) order[sim.grain_ids()[g]] = g;
  for (std::size_t id = 0; id < order.size(); ++id) {
    const std::size_t g = order[id];
    if (std::fabs(pos[g].y() - y0) > half_thickness) continue;
    const Vec3 u = pos[g] - ref[id];
    s.x_m.push_back(pos[g].x());
    s.z_m.push_back(pos[g].z());
    s.vx_m_s.push_back(vel[g].x());
    s.vz_m_s.push_back(vel[g].z());
    s.speed_m_s.push_back(vel[g].norm());
    s.ux_m.push_back(u.x());
    s.uz_m.push_back(u.z());
    s.displacement_m.push_back(u.norm());
  }
  return s;
}

double SectionSnapshot::max_speed_m_s() const {
  return speed_m_s.empty() ? 0.0 : *std::max_element(speed_m_s.begin(), speed_m_s.end());
}
double SectionSnapshot::max_displacement_m() const {
  return displacement_m.empty() ? 0.0
                                : *std::max_element(displacement_m.begin(), displacement_m.end());
}

}  // namespace arenite::measure
