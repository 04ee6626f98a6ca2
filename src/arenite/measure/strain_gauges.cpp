// measure/strain_gauges.cpp — see strain_gauges.hpp.
#include "arenite/measure/strain_gauges.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arenite::measure {

double axial_strain(double initial_gap_m, double gap_m) {
  if (!(initial_gap_m > 0.0)) throw std::invalid_argument("axial_strain: initial gap must be > 0");
  return (initial_gap_m - gap_m) / initial_gap_m;
}

double axial_stress_pa(double top_force_n, double bottom_force_n, double initial_area_m2) {
  if (!(initial_area_m2 > 0.0)) throw std::invalid_argument("axial_stress: area must be > 0");
  return 0.5 * (top_force_n + bottom_force_n) / initial_area_m2;
}

double inertial_number(double strain_rate_per_s, double grain_diameter_m, double density_kg_m3,
                       double pressure_pa) {
  if (!(pressure_pa > 0.0) || !(grain_diameter_m > 0.0) || !(density_kg_m3 > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "inertial_number: need p > 0, d > 0, rho > 0 (got p = {} Pa, d = {} m, rho = {} kg/m3)",
        pressure_pa, grain_diameter_m, density_kg_m3));
  }
  return std::fabs(strain_rate_per_s) * grain_diameter_m * std::sqrt(density_kg_m3 / pressure_pa);
}

double strain_rate_for_inertial_number(double target, double grain_diameter_m, double density_kg_m3,
                                       double pressure_pa) {
  return target / inertial_number(1.0, grain_diameter_m, density_kg_m3, pressure_pa);
}

double lateral_strain(const std::vector<double>& r0, const std::vector<double>& r,
                      double specimen_radius_m) {
  if (r0.size() != r.size() || r0.empty()) {
    throw std::invalid_argument(
        "lateral_strain: need equally many (> 0) initial and current radii");
  }
  if (!(specimen_radius_m > 0.0)) throw std::invalid_argument("lateral_strain: radius must be > 0");
  double sum = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) sum += r[i] - r0[i];
  return -sum / static_cast<double>(r.size()) / specimen_radius_m;
}

LateralGauge::LateralGauge(const engine::Simulation& sim, double ax, double ay,
                           double specimen_radius_m, double mid_height_z, double radial_band_m,
                           double half_height_m)
    : axis_x(ax), axis_y(ay), radius_(specimen_radius_m) {
  if (!(specimen_radius_m > 0.0) || !(radial_band_m > 0.0) || !(half_height_m > 0.0)) {
    throw std::invalid_argument("LateralGauge: radius, band and half height must be > 0");
  }
  const auto& pos = sim.grain_positions();
  const auto& ids = sim.grain_ids();
  // outermost grain-centre radius present defines the outer ring
  double r_max = 0.0;
  for (const auto& p : pos) r_max = std::max(r_max, std::hypot(p.x() - ax, p.y() - ay));
  for (std::size_t g = 0; g < pos.size(); ++g) {
    const double r = std::hypot(pos[g].x() - ax, pos[g].y() - ay);
    if (r >= r_max - radial_band_m && std::fabs(pos[g].z() - mid_height_z) <= half_height_m) {
      ids_.push_back(ids[g]);
    }
  }
  if (ids_.empty()) throw std::invalid_argument("LateralGauge: no grains in the gauge band");
  std::sort(ids_.begin(), ids_.end());
  r0_ = radii_now(sim);
}

std::vector<double> LateralGauge::radii_now(const engine::Simulation& sim) const {
  // grain ids → current index (ids are 0..N-1, stable)
  const auto& pos = sim.grain_positions();
  const auto& ids = sim.grain_ids();
  std::vector<std::uint32_t> index_of(pos.size());
  for (std::size_t g = 0; g < pos.size(); ++g) index_of[ids[g]] = static_cast<std::uint32_t>(g);
  std::vector<double> r(ids_.size());
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    const Vec3& p = pos[index_of[ids_[i]]];
    r[i] = std::hypot(p.x() - axis_x, p.y() - axis_y);
  }
  return r;
}

double LateralGauge::read(const engine::Simulation& sim) const {
  return lateral_strain(r0_, radii_now(sim), radius_);
}

void LateralGauge::rezero(const engine::Simulation& sim) {
  r0_ = radii_now(sim);
}

}  // namespace arenite::measure
