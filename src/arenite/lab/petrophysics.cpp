// lab/petrophysics.cpp — saturation and calliper technique (and buoyancy cross-check).
#include "arenite/lab/petrophysics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace arenite::lab {

PetrophysicsSampleResult reduce_petrophysics_sample(const PetrophysicsSample& s, double rho_w) {
  auto positive = [&](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(fmt::format("sample {}: {} must be > 0 (got {})", s.id, what, v));
    }
  };
  positive(s.diameter_m, "diameter");
  positive(s.length_m, "length");
  positive(s.dry_mass_kg, "dry mass");
  positive(s.saturated_mass_kg, "saturated mass");
  positive(rho_w, "water density");
  if (s.saturated_mass_kg < s.dry_mass_kg) {
    throw std::invalid_argument(
        fmt::format("sample {}: saturated mass {} g is less than the dry mass {} g", s.id,
                    s.saturated_mass_kg * 1e3, s.dry_mass_kg * 1e3));
  }
  PetrophysicsSampleResult r;
  r.id = s.id;
  r.bulk_volume_m3 = std::numbers::pi * s.diameter_m * s.diameter_m * s.length_m / 4.0;
  r.pore_volume_m3 = (s.saturated_mass_kg - s.dry_mass_kg) / rho_w;
  if (!(r.pore_volume_m3 < r.bulk_volume_m3)) {
    throw std::invalid_argument(fmt::format(
        "sample {}: the water taken up ({:.4g} cm^3) is not less than the calliper volume "
        "({:.4g} cm^3)",
        s.id, r.pore_volume_m3 * 1e6, r.bulk_volume_m3 * 1e6));
  }
  r.porosity = r.pore_volume_m3 / r.bulk_volume_m3;
  r.dry_density_kg_m3 = s.dry_mass_kg / r.bulk_volume_m3;
  r.saturated_density_kg_m3 = s.saturated_mass_kg / r.bulk_volume_m3;
  r.grain_density_kg_m3 = s.dry_mass_kg / (r.bulk_volume_m3 - r.pore_volume_m3);
  if (s.submerged_mass_kg) {
    const double m_sub = *s.submerged_mass_kg;
    if (!(m_sub > 0.0) || !(m_sub < s.dry_mass_kg)) {
      throw std::invalid_argument(
          fmt::format("sample {}: submerged mass {} g must be > 0 and less than the dry mass {} g",
                      s.id, m_sub * 1e3, s.dry_mass_kg * 1e3));
    }
    r.buoyancy_bulk_volume_m3 = (s.saturated_mass_kg - m_sub) / rho_w;
    r.buoyancy_porosity = r.pore_volume_m3 / *r.buoyancy_bulk_volume_m3;
    r.buoyancy_grain_density_kg_m3 = s.dry_mass_kg * rho_w / (s.dry_mass_kg - m_sub);
  }
  return r;
}

PetrophysicsSummary reduce_petrophysics(const std::vector<PetrophysicsSample>& samples,
                                        double rho_w) {
  if (samples.empty()) throw std::invalid_argument("reduce_petrophysics: no samples");
  PetrophysicsSummary s;
  s.water_density_kg_m3 = rho_w;
  std::vector<double> n, rd, rsat, rs, nb;
  for (const auto& sample : samples) {
    s.samples.push_back(reduce_petrophysics_sample(sample, rho_w));
    const auto& r = s.samples.back();
    n.push_back(r.porosity);
    rd.push_back(r.dry_density_kg_m3);
    rsat.push_back(r.saturated_density_kg_m3);
    rs.push_back(r.grain_density_kg_m3);
    if (r.buoyancy_porosity) nb.push_back(*r.buoyancy_porosity);
  }
  s.porosity = sample_stats(n);
  s.dry_density_kg_m3 = sample_stats(rd);
  s.saturated_density_kg_m3 = sample_stats(rsat);
  s.grain_density_kg_m3 = sample_stats(rs);
  if (!nb.empty()) s.buoyancy_porosity = sample_stats(nb);
  return s;
}

}  // namespace arenite::lab
