// lab/ultrasound.cpp — velocities, dynamic E and ν, stiffness ratio K (both routes).
#include "arenite/lab/ultrasound.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace arenite::lab {

double wave_velocity(double length_m, double transit_time_s) {
  if (!(length_m > 0.0) || !std::isfinite(length_m)) {
    throw std::invalid_argument(fmt::format("sample length must be > 0 (got {} m)", length_m));
  }
  if (!(transit_time_s > 0.0) || !std::isfinite(transit_time_s)) {
    throw std::invalid_argument(fmt::format("transit time must be > 0 (got {} s)", transit_time_s));
  }
  return length_m / transit_time_s;
}

namespace {
void check_velocities(double vp, double vs) {
  if (!(vp > 0.0) || !(vs > 0.0) || !std::isfinite(vp) || !std::isfinite(vs)) {
    throw std::invalid_argument(
        fmt::format("wave velocities must be > 0 (got Vp = {} m/s, Vs = {} m/s)", vp, vs));
  }
  const double r2 = (vp * vp) / (vs * vs);
  if (!(r2 > 4.0 / 3.0)) {
    throw std::invalid_argument(fmt::format(
        "(Vp/Vs)^2 = {:.4g} <= 4/3 (Vp = {} m/s, Vs = {} m/s) means a negative bulk modulus; "
        "P and S transit times swapped?",
        r2, vp, vs));
  }
}
}  // namespace

double dynamic_poisson_ratio(double vp, double vs) {
  check_velocities(vp, vs);
  const double p2 = vp * vp;
  const double s2 = vs * vs;
  return (p2 - 2.0 * s2) / (2.0 * (p2 - s2));
}

double dynamic_youngs_modulus(double vp, double vs, double density) {
  check_velocities(vp, vs);
  if (!(density > 0.0)) {
    throw std::invalid_argument(fmt::format("density must be > 0 (got {} kg/m^3)", density));
  }
  const double p2 = vp * vp;
  const double s2 = vs * vs;
  return density * s2 * (3.0 * p2 - 4.0 * s2) / (p2 - s2);
}

std::optional<double> micromechanical_stiffness_ratio(double nu) {
  if (!(nu > -1.0) || !(nu < 0.25)) return std::nullopt;
  return (1.0 + nu) / (1.0 - 4.0 * nu);
}

double pack_poisson_ratio(double k) {
  if (!(k > 0.0)) throw std::invalid_argument("stiffness ratio must be > 0");
  return (k - 1.0) / (4.0 * k + 1.0);
}

UltrasoundSampleResult reduce_ultrasound_sample(const UltrasoundMeasurement& m,
                                                const std::optional<PackStructure>& pack) {
  UltrasoundSampleResult r;
  r.id = m.id;
  r.p_velocity_m_s = m.p_velocity_m_s;
  r.s_velocity_m_s = m.s_velocity_m_s;
  r.bulk_density_kg_m3 = m.bulk_density_kg_m3;
  r.dynamic_poisson_ratio = dynamic_poisson_ratio(m.p_velocity_m_s, m.s_velocity_m_s);
  r.dynamic_youngs_modulus_pa =
      dynamic_youngs_modulus(m.p_velocity_m_s, m.s_velocity_m_s, m.bulk_density_kg_m3);
  const double rho = m.bulk_density_kg_m3;
  const double p2 = m.p_velocity_m_s * m.p_velocity_m_s;
  const double s2 = m.s_velocity_m_s * m.s_velocity_m_s;
  r.dynamic_shear_modulus_pa = rho * s2;
  r.p_wave_modulus_pa = rho * p2;
  r.dynamic_bulk_modulus_pa = rho * (p2 - 4.0 / 3.0 * s2);
  r.velocity_ratio_stiffness = p2 / s2;
  r.micromechanical_stiffness_ratio = micromechanical_stiffness_ratio(r.dynamic_poisson_ratio);
  if (pack) {
    if (!(pack->coordination_number > 0.0) || !(pack->porosity >= 0.0) || !(pack->porosity < 1.0) ||
        !(pack->grain_radius_m > 0.0)) {
      throw std::invalid_argument("pack structure needs C > 0, 0 <= porosity < 1, R > 0");
    }
    const double c1 = pack->coordination_number * (1.0 - pack->porosity);
    const double pi_r = std::numbers::pi * pack->grain_radius_m;
    // K_bulk = C(1−φ)Sn/(12πR);  G = C(1−φ)(Sn + 1.5 St)/(20πR)
    const double sn = 12.0 * pi_r * r.dynamic_bulk_modulus_pa / c1;
    const double st = (20.0 * pi_r * r.dynamic_shear_modulus_pa / c1 - sn) / 1.5;
    r.normal_contact_stiffness_n_per_m = sn;
    if (st > 0.0 && r.micromechanical_stiffness_ratio) r.shear_contact_stiffness_n_per_m = st;
  }
  return r;
}

UltrasoundSummary reduce_ultrasound(const std::vector<UltrasoundMeasurement>& samples,
                                    const std::optional<PackStructure>& pack) {
  if (samples.empty()) throw std::invalid_argument("reduce_ultrasound: no samples");
  UltrasoundSummary s;
  std::vector<double> vp, vs, e, nu, kv, km, sn, st;
  for (const auto& m : samples) {
    s.samples.push_back(reduce_ultrasound_sample(m, pack));
    const auto& r = s.samples.back();
    vp.push_back(r.p_velocity_m_s);
    vs.push_back(r.s_velocity_m_s);
    e.push_back(r.dynamic_youngs_modulus_pa);
    nu.push_back(r.dynamic_poisson_ratio);
    kv.push_back(r.velocity_ratio_stiffness);
    if (r.micromechanical_stiffness_ratio) {
      km.push_back(*r.micromechanical_stiffness_ratio);
    } else {
      s.not_invertible.push_back(r.id);
    }
    if (r.normal_contact_stiffness_n_per_m) sn.push_back(*r.normal_contact_stiffness_n_per_m);
    if (r.shear_contact_stiffness_n_per_m) st.push_back(*r.shear_contact_stiffness_n_per_m);
  }
  s.p_velocity_m_s = sample_stats(vp);
  s.s_velocity_m_s = sample_stats(vs);
  s.dynamic_youngs_modulus_pa = sample_stats(e);
  s.dynamic_poisson_ratio = sample_stats(nu);
  s.velocity_ratio_stiffness = sample_stats(kv);
  if (!km.empty()) s.micromechanical_stiffness_ratio = sample_stats(km);
  if (!sn.empty()) s.normal_contact_stiffness_n_per_m = sample_stats(sn);
  if (!st.empty()) s.shear_contact_stiffness_n_per_m = sample_stats(st);
  return s;
}

}  // namespace arenite::lab
