// lab/isrm.cpp — ISRM reduction of compression curves (shared by lab and simulation).
#include "arenite/lab/isrm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace arenite::lab {

IsrmResult reduce_compression_curve(const std::vector<double>& sigma,
                                    const std::vector<double>& eps_a,
                                    const std::vector<double>& eps_l, const IsrmOptions& options) {
  const std::size_t n = sigma.size();
  if (eps_a.size() != n || eps_l.size() != n) {
    throw std::invalid_argument(fmt::format(
        "compression curve: {} stresses, {} axial strains, {} lateral strains (must be equal)", n,
        eps_a.size(), eps_l.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(sigma[i]) || !std::isfinite(eps_a[i]) || !std::isfinite(eps_l[i])) {
      throw std::invalid_argument(fmt::format("compression curve: point {} is not finite", i + 1));
    }
  }
  if (!(options.tangent_level > 0.0 && options.tangent_level < 1.0) ||
      !(options.tangent_window > 0.0 && options.tangent_window < 0.5)) {
    throw std::invalid_argument("compression curve: needs 0 < level < 1 and 0 < window < 0.5");
  }
  if (n < 3) {
    throw std::invalid_argument(
        fmt::format("compression curve: {} points, at least 3 are needed", n));
  }
  IsrmResult r;
  const double s3 = options.confining_pressure_pa;
  r.confining_pressure_pa = s3;
  r.peak_index =
      static_cast<std::size_t>(std::max_element(sigma.begin(), sigma.end()) - sigma.begin());
  r.peak_axial_stress_pa = sigma[r.peak_index];
  r.peak_deviator_stress_pa = r.peak_axial_stress_pa - s3;
  r.axial_strain_at_peak = eps_a[r.peak_index];
  r.lateral_strain_at_peak = eps_l[r.peak_index];
  if (!(r.peak_deviator_stress_pa > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "compression curve: peak axial stress {:.6g} MPa is not above the confining pressure "
        "{:.6g} MPa",
        r.peak_axial_stress_pa / 1e6, s3 / 1e6));
  }
  if (r.peak_index + 1 < 3) {
    throw std::invalid_argument(fmt::format(
        "compression curve: the peak is at point {}; at least 3 points up to the peak are "
        "needed",
        r.peak_index + 1));
  }
  const double dpeak = r.peak_deviator_stress_pa;
  r.level_stress_pa = s3 + options.tangent_level * dpeak;

  // Fit window: pre-peak points with deviator within (level ± window)·peak.
  const double lo = s3 + (options.tangent_level - options.tangent_window) * dpeak;
  const double hi = s3 + (options.tangent_level + options.tangent_window) * dpeak;
  for (std::size_t i = 0; i <= r.peak_index; ++i) {
    if (sigma[i] >= lo && sigma[i] <= hi) r.fit_indices.push_back(i);
  }
  if (r.fit_indices.size() < 3) {
    std::vector<std::size_t> order(r.peak_index + 1);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return std::fabs(sigma[a] - r.level_stress_pa) < std::fabs(sigma[b] - r.level_stress_pa);
    });
    r.fit_indices.assign(order.begin(), order.begin() + 3);
    std::sort(r.fit_indices.begin(), r.fit_indices.end());
  }
  std::vector<double> fx, fs, fl;
  for (std::size_t i : r.fit_indices) {
    fx.push_back(eps_a[i]);
    fs.push_back(sigma[i]);
    fl.push_back(eps_l[i]);
  }
  if (std::all_of(fx.begin(), fx.end(), [&](double v) { return v == fx.front(); })) {
    throw std::invalid_argument(
        "compression curve: the axial strain does not change around the level stress");
  }
  r.tangent_fit = fit_line(fx, fs, true);
  r.tangent_youngs_modulus_pa = r.tangent_fit.slope;
  r.poisson_fit = fit_line(fx, fl, true);
  r.poisson_ratio = -r.poisson_fit.slope;

  // Secant: first pre-peak crossing of the level stress.
  std::size_t k = 0;
  while (k <= r.peak_index && sigma[k] < r.level_stress_pa) ++k;
  if (k == 0) {
    r.axial_strain_at_level = eps_a[0];
  } else {
    const double t = (r.level_stress_pa - sigma[k - 1]) / (sigma[k] - sigma[k - 1]);
    r.axial_strain_at_level = eps_a[k - 1] + t * (eps_a[k] - eps_a[k - 1]);
  }
  const double de = r.axial_strain_at_level - eps_a[0];
  if (!(std::fabs(de) > 0.0)) {
    throw std::invalid_argument(
        "compression curve: the first point already reaches the level stress; no secant "
        "modulus (does the curve start at the beginning of loading?)");
  }
  r.secant_youngs_modulus_pa = (r.level_stress_pa - sigma[0]) / de;

  // Volumetric strain and its reversal.
  r.volumetric_strain.resize(n);
  for (std::size_t i = 0; i < n; ++i) r.volumetric_strain[i] = eps_a[i] + 2.0 * eps_l[i];
  const auto vmax = std::max_element(r.volumetric_strain.begin(), r.volumetric_strain.end());
  r.max_volumetric_strain = *vmax;
  const auto iv = static_cast<std::size_t>(vmax - r.volumetric_strain.begin());
  if (iv + 1 < n) {
    r.volumetric_reversal_index = iv;
    r.volumetric_reversal_stress_pa = sigma[iv];
    r.volumetric_reversal_axial_strain = eps_a[iv];
  }
  if (r.peak_index + 1 < n) {
    const double lowest =
        *std::min_element(sigma.begin() + static_cast<long>(r.peak_index) + 1, sigma.end());
    r.post_peak_drop_fraction = (r.peak_axial_stress_pa - lowest) / dpeak;
  }
  return r;
}

}  // namespace arenite::lab
