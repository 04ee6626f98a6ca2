// lab/lab_reduction.cpp — all reductions on one LabInput, the stiffness-ratio choice, the
// K/K0 agreement test and the provenance-annotated material.
#include "arenite/lab/lab_reduction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "arenite/io/errors.hpp"

namespace arenite::lab {
namespace {

/// "2.50 ± 0.18": the value with as many decimals as the SD's second significant digit.
std::string format_pm(double value, double sd) {
  if (!(sd > 0.0) || !std::isfinite(sd)) return fmt::format("{:.6g}", value);
  const int decimals = std::clamp(1 - static_cast<int>(std::floor(std::log10(sd))), 0, 12);
  return fmt::format("{:.{}f} ± {:.{}f}", value, decimals, sd, decimals);
}

std::string measured(const SampleStats& s, double scale, const std::string& method) {
  if (s.n > 1) {
    return fmt::format("measured: {} ({}, n={})", format_pm(s.mean * scale, s.sd * scale), method,
                       s.n);
  }
  return fmt::format("measured: {:.6g} ({}, n=1)", s.mean * scale, method);
}

[[noreturn]] void rethrow_as_input(const std::string& where, const std::invalid_argument& e) {
  throw InputError(fmt::format("{}: {}", where, e.what()));
}

std::string default_provenance(const std::string& key) {
  static const std::set<std::string> table1 = {"stiffness_ratio",
                                               "friction_coefficient",
                                               "contact_modulus_gpa",
                                               "bond_modulus_gpa",
                                               "bond_normal_strength_mean_mpa",
                                               "bond_normal_strength_sd_mpa",
                                               "bond_shear_strength_mean_mpa",
                                               "bond_shear_strength_sd_mpa",
                                               "porosity",
                                               "coordination_number",
                                               "radius_ratio",
                                               "youngs_modulus_gpa",
                                               "grain_density_kg_m3"};
  static const std::set<std::string> paper_text = {"grain_diameter_min_um", "grain_diameter_max_um",
                                                   "poisson_ratio", "bulk_density_kg_m3"};
  if (table1.count(key)) return "default (Table 1)";
  if (paper_text.count(key)) return "default (paper §3)";
  if (key == "name") return "from LAB.toml [lab] name";
  return "default (Arenite, docs/physics.md)";
}

}  // namespace

LabResults reduce_lab(const LabInput& in) {
  LabResults r;
  r.input = in;
  const model::Material table1;
  auto& prov = r.material_provenance;
  r.material = table1;
  r.material.name = in.name;

  // ---- petrophysics -------------------------------------------------------------------
  if (!in.petrophysics.empty()) {
    try {
      r.petrophysics = reduce_petrophysics(in.petrophysics, in.water_density_kg_m3);
    } catch (const std::invalid_argument& e) {
      rethrow_as_input(in.lab_file.string() + ": [[petrophysics.sample]]", e);
    }
    const auto& p = *r.petrophysics;
    r.material.porosity = p.porosity.mean;
    prov["porosity"] = measured(p.porosity, 1.0, "saturation and calliper");
    r.material.grain_density_kg_m3 = p.grain_density_kg_m3.mean;
    prov["grain_density_kg_m3"] = measured(p.grain_density_kg_m3, 1.0, "saturation and calliper");
    r.material.bulk_density_kg_m3 = p.dry_density_kg_m3.mean;
    prov["bulk_density_kg_m3"] =
        measured(p.dry_density_kg_m3, 1.0, "dry bulk density, saturation and calliper");
    if (p.grain_density_kg_m3.mean > 2800.0 || p.grain_density_kg_m3.mean < 2500.0) {
      r.notes.push_back(fmt::format(
          "grain density {:.0f} kg/m^3 lies outside 2500-2800 kg/m^3 (quartz 2650): check the "
          "masses and dimensions",
          p.grain_density_kg_m3.mean));
    }
  }

  // ---- grain structure ----------------------------------------------------------------
  if (in.coordination_number) {
    r.material.coordination_number = *in.coordination_number;
    prov["coordination_number"] = "measured: given in LAB.toml [grain]";
  }
  if (in.grain_diameter_min_m) {
    r.material.grain_diameter_min_m = *in.grain_diameter_min_m;
    r.material.grain_diameter_max_m = *in.grain_diameter_max_m;
    prov["grain_diameter_min_um"] = "measured: given in LAB.toml [grain]";
    prov["grain_diameter_max_um"] = "measured: given in LAB.toml [grain]";
    r.material.radius_ratio = *in.grain_diameter_max_m / *in.grain_diameter_min_m;
    prov["radius_ratio"] = "derived: grain_diameter_max_um / grain_diameter_min_um";
  }
  const double mean_diameter_m =
      0.5 * (r.material.grain_diameter_min_m + r.material.grain_diameter_max_m);
  const std::string diameter_source = in.grain_diameter_min_m
                                          ? "measured: mean of [grain] diameters"
                                          : "default (paper §3: mean of 60-100 um)";
  const std::string porosity_source =
      r.petrophysics ? "measured: petrophysics mean" : "default (Table 1)";
  const std::string c_source = in.coordination_number ? "measured: [grain]" : "default (Table 1)";

  // ---- compression tests (ISRM) -------------------------------------------------------
  std::vector<double> ucs_e, ucs_nu, ucs;
  for (const auto& c : in.compression_tests) {
    try {
      r.compression_tests.push_back(
          reduce_compression_curve(c.axial_stress_pa, c.axial_strain, c.lateral_strain, c.options));
    } catch (const std::invalid_argument& e) {
      rethrow_as_input(c.csv.string(), e);
    }
    const IsrmResult& t = r.compression_tests.back();
    if (t.poisson_ratio < 0.0) {
      r.notes.push_back(fmt::format(
          "compression_test '{}': Poisson's ratio {:.3f} < 0; lateral strain must be negative "
          "when the specimen expands (compression positive)",
          c.id, t.poisson_ratio));
    }
    if (c.options.confining_pressure_pa == 0.0) {
      ucs_e.push_back(t.tangent_youngs_modulus_pa);
      ucs_nu.push_back(t.poisson_ratio);
      ucs.push_back(t.peak_axial_stress_pa);
    }
    r.mohr_coulomb_points.push_back(
        {c.id, c.options.confining_pressure_pa, t.peak_axial_stress_pa, "compression_test"});
  }
  if (!ucs_e.empty()) {
    r.static_youngs_modulus_pa = sample_stats(ucs_e);
    r.static_poisson_ratio = sample_stats(ucs_nu);
    r.ucs_pa = sample_stats(ucs);
    const std::string method = "ISRM tangent at 50 % of UCS";
    r.material.youngs_modulus_pa = r.static_youngs_modulus_pa->mean;
    prov["youngs_modulus_gpa"] = measured(*r.static_youngs_modulus_pa, 1e-9, method);
    if (r.static_poisson_ratio->mean > -1.0 && r.static_poisson_ratio->mean < 0.5) {
      r.material.poisson_ratio = r.static_poisson_ratio->mean;
      prov["poisson_ratio"] =
          measured(*r.static_poisson_ratio, 1.0, "ISRM, -d(lateral)/d(axial) at 50 % of UCS");
    } else {
      r.notes.push_back(
          "the UCS Poisson's ratio is outside (-1, 0.5); the material keeps the "
          "default");
    }
    if (in.moduli_from_compression_test) {
      r.material.contact_modulus_pa = r.material.youngs_modulus_pa;
      r.material.bond_modulus_pa = r.material.youngs_modulus_pa;
      const std::string d = fmt::format(
          "derived: = measured static E {:.4g} GPa (paper: grain E = bulk E; calibrate if the "
          "simulated E differs)",
          r.material.youngs_modulus_pa / 1e9);
      prov["contact_modulus_gpa"] = d;
      prov["bond_modulus_gpa"] = d;
    }
  }
  for (const auto& p : in.triaxial_peaks) {
    r.mohr_coulomb_points.push_back(
        {p.id, p.confining_pressure_pa, p.peak_axial_stress_pa, "triaxial_peak"});
  }
  if (!r.mohr_coulomb_points.empty()) {
    std::set<double> distinct;
    std::vector<double> s3, s1;
    for (const auto& p : r.mohr_coulomb_points) {
      distinct.insert(p.confining_pressure_pa);
      s3.push_back(p.confining_pressure_pa);
      s1.push_back(p.peak_axial_stress_pa);
    }
    if (distinct.size() >= 2) {
      r.mohr_coulomb = fit_mohr_coulomb(s3, s1);
      if (!r.mohr_coulomb->valid) {
        r.notes.push_back("Mohr-Coulomb: " + r.mohr_coulomb->note);
      } else if (in.friction_from_mohr_coulomb) {
        r.material.friction_coefficient = r.mohr_coulomb->friction_coefficient;
        prov["friction_coefficient"] =
            r.mohr_coulomb->friction_coefficient_se
                ? fmt::format(
                      "measured: {} (tan phi, Mohr-Coulomb fit, n={}; paper: grain mu = "
                      "bulk tan phi)",
                      format_pm(r.mohr_coulomb->friction_coefficient,
                                *r.mohr_coulomb->friction_coefficient_se),
                      r.mohr_coulomb->n)
                : fmt::format(
                      "measured: {:.4g} (tan phi, Mohr-Coulomb through 2 tests; paper: "
                      "grain mu = bulk tan phi)",
                      r.mohr_coulomb->friction_coefficient);
      }
    } else {
      r.notes.push_back(
          "Mohr-Coulomb needs peaks at 2 or more different confining pressures; "
          "not fitted");
    }
  }

  // ---- ultrasound ---------------------------------------------------------------------
  if (!in.ultrasound.empty()) {
    std::vector<UltrasoundMeasurement> ms;
    bool used_petro_density = false;
    for (const auto& u : in.ultrasound) {
      UltrasoundMeasurement m = u.measurement;
      if (!u.density_given) {
        if (!r.petrophysics) {
          throw InputError(
              fmt::format("{}: [[ultrasound.sample]] '{}': no bulk_density_kg_m3 and no "
                          "[[petrophysics.sample]] to take the density from",
                          u.origin, m.id));
        }
        m.bulk_density_kg_m3 = r.petrophysics->dry_density_kg_m3.mean;
        used_petro_density = true;
      }
      ms.push_back(m);
    }
    r.ultrasound_density_source =
        used_petro_density
            ? fmt::format(
                  "petrophysics mean dry bulk density {:.1f} kg/m^3 (samples without "
                  "bulk_density_kg_m3)",
                  r.petrophysics->dry_density_kg_m3.mean)
            : "given per sample";
    r.pack =
        PackStructure{r.material.coordination_number, r.material.porosity, 0.5 * mean_diameter_m};
    r.pack_sources = {{"coordination_number", c_source},
                      {"porosity", porosity_source},
                      {"grain_radius", diameter_source}};
    try {
      r.ultrasound = reduce_ultrasound(ms, r.pack);
    } catch (const std::invalid_argument& e) {
      rethrow_as_input(in.lab_file.string() + ": [[ultrasound.sample]]", e);
    }
    if (!r.ultrasound->not_invertible.empty()) {
      std::string ids;
      for (const auto& id : r.ultrasound->not_invertible) ids += (ids.empty() ? "" : ", ") + id;
      r.notes.push_back(fmt::format(
          "ultrasound: dynamic Poisson's ratio >= 0.25 for {}: the micromechanical stiffness "
          "ratio K = (1+nu)/(1-4nu) cannot be inverted there (a random sphere pack cannot have "
          "nu >= 0.25); those samples are left out of the micromechanical K",
          ids));
    }
  }

  // ---- photo-stress -------------------------------------------------------------------
  if (in.photo_stress) {
    const auto& p = *in.photo_stress;
    PhotoStressParameters q = p.parameters;
    auto& src = r.photo_stress_parameters;
    const std::string given = "given in [photo_stress]";
    if (!p.youngs_modulus_given) {
      q.youngs_modulus_pa = r.material.youngs_modulus_pa;
    }
    src["youngs_modulus_pa"] = {q.youngs_modulus_pa, p.youngs_modulus_given ? given
                                                     : r.static_youngs_modulus_pa
                                                         ? "measured: UCS tangent E"
                                                         : "default (Table 1)"};
    if (!p.poisson_ratio_given) q.poisson_ratio = r.material.poisson_ratio;
    src["poisson_ratio"] = {q.poisson_ratio, p.poisson_ratio_given    ? given
                                             : r.static_poisson_ratio ? "measured: UCS"
                                                                      : "default (paper §3)"};
    if (!p.porosity_given) q.porosity = r.material.porosity;
    src["porosity"] = {q.porosity, p.porosity_given ? given : porosity_source};
    if (!p.coordination_number_given) q.coordination_number = r.material.coordination_number;
    src["coordination_number"] = {q.coordination_number,
                                  p.coordination_number_given ? given : c_source};
    if (!p.grain_diameter_given) q.grain_diameter_m = mean_diameter_m;
    src["grain_diameter_m"] = {q.grain_diameter_m,
                               p.grain_diameter_given ? given : diameter_source};
    try {
      r.photo_stress = reduce_photo_stress(p.steps, q);
    } catch (const std::invalid_argument& e) {
      rethrow_as_input(p.csv.string(), e);
    }
    for (const auto* fit : {&r.photo_stress->k1_fit, &r.photo_stress->k2_fit}) {
      if (fit->r_squared < 0.95) {
        r.notes.push_back(fmt::format(
            "photo-stress: R^2 = {:.3f} < 0.95 for {} (the paper's fits had R^2 > 0.95)",
            fit->r_squared, fit == &r.photo_stress->k1_fit ? "k1" : "k2"));
      }
    }
    if (r.ultrasound && r.ultrasound->micromechanical_stiffness_ratio &&
        r.ultrasound->micromechanical_stiffness_ratio->n > 1) {
      const auto& k = *r.ultrasound->micromechanical_stiffness_ratio;
      const auto& k0 = r.photo_stress->k0;
      r.k_agreement =
          agreement_test(k0.value, 0.5 * (k0.ci95_high - k0.ci95_low), k.mean, k.ci95_half);
      if (!r.k_agreement->conclusive)
        r.notes.push_back(fmt::format(
            "photo-stress K0 = {:.3f} has the 95 % interval [{:.3g}, {:.3g}] (from {} load "
            "steps), wider than the value: its comparison with the ultrasound K is "
            "inconclusive, not an agreement",
            k0.value, k0.ci95_low, k0.ci95_high, r.photo_stress->load_fraction.size()));
    }
  }

  // ---- stiffness ratio for the material -----------------------------------------------
  auto& choice = r.stiffness_ratio;
  const bool have_micro = r.ultrasound && r.ultrasound->micromechanical_stiffness_ratio;
  StiffnessRatioSource source = in.stiffness_ratio_source;
  if (source == StiffnessRatioSource::Auto) {
    source = have_micro       ? StiffnessRatioSource::UltrasoundMicromechanical
             : r.photo_stress ? StiffnessRatioSource::Psa
                              : StiffnessRatioSource::Default;
  }
  const std::string where = in.lab_file.string() + ": lab.stiffness_ratio_source = " +
                            to_string(in.stiffness_ratio_source);
  choice.source = source;
  switch (source) {
    case StiffnessRatioSource::UltrasoundMicromechanical: {
      if (!r.ultrasound) throw InputError(where + ": there is no [[ultrasound.sample]]");
      if (!have_micro) {
        throw InputError(where +
                         ": no ultrasound sample has a dynamic Poisson's ratio below "
                         "0.25, so K cannot be inverted; choose another source");
      }
      const auto& s = *r.ultrasound->micromechanical_stiffness_ratio;
      choice.value = s.mean;
      choice.sd = s.sd;
      choice.n = s.n;
      choice.description = "ultrasound, micromechanical inversion K = (1+nu)/(1-4nu)";
      prov["stiffness_ratio"] = measured(s, 1.0, "ultrasound, micromechanical K=(1+nu)/(1-4nu)");
      break;
    }
    case StiffnessRatioSource::UltrasoundVelocityRatio: {
      if (!r.ultrasound) throw InputError(where + ": there is no [[ultrasound.sample]]");
      const auto& s = r.ultrasound->velocity_ratio_stiffness;
      choice.value = s.mean;
      choice.sd = s.sd;
      choice.n = s.n;
      choice.description = "ultrasound, wave-modulus ratio K = (Vp/Vs)^2";
      prov["stiffness_ratio"] = measured(s, 1.0, "ultrasound, (Vp/Vs)^2");
      break;
    }
    case StiffnessRatioSource::Psa: {
      if (!r.photo_stress) throw InputError(where + ": there is no [photo_stress]");
      const auto& k0 = r.photo_stress->k0;
      choice.value = k0.value;
      choice.sd = k0.standard_uncertainty;
      choice.description = "photo-stress, K0 = k1/k2";
      prov["stiffness_ratio"] = fmt::format(
          "measured: {} (photo-stress K0 = k1/k2, standard uncertainty; 95 % CI {:.3f}-{:.3f})",
          format_pm(k0.value, k0.standard_uncertainty), k0.ci95_low, k0.ci95_high);
      break;
    }
    case StiffnessRatioSource::Default:
    case StiffnessRatioSource::Auto:
      choice.value = table1.stiffness_ratio;
      choice.description = "default (Table 1)";
      break;
  }
  r.material.stiffness_ratio = choice.value;

  for (const auto& key : model::material_schema().keys) {
    if (!prov.count(key.name)) prov[key.name] = default_provenance(key.name);
  }
  try {
    r.material.validate();
  } catch (const std::invalid_argument& e) {
    // name the measurement the value came from: "impossible material" alone sent the user
    // looking through every input
    std::string from;
    for (const auto& [key, source] : prov)
      if (std::string_view(e.what()).find(key + " = ") != std::string_view::npos)
        from = fmt::format(" — {} comes from: {}; check that input (units, signs, column order)",
                           key, source);
    throw InputError(fmt::format("{}: the measured values give an impossible material: {}{}",
                                 in.lab_file.string(), e.what(), from));
  }
  return r;
}

}  // namespace arenite::lab
