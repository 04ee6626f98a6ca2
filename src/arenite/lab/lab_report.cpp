// lab/lab_report.cpp — summary JSON, markdown report, gnuplot figures, material.toml, and
// the staged, atomic writing of the whole output directory.
#include "arenite/lab/lab_report.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <stdexcept>

#include "arenite/io/atomic_file.hpp"
#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/report/gnuplot.hpp"

namespace arenite::lab {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json opt(const std::optional<double>& v, double scale = 1.0) {
  return v ? json(*v * scale) : json(nullptr);
}

/// Adds key (mean), key_sd, key_ci95_half, key_min, key_max.
void put_stats(json& j, const std::string& key, const SampleStats& s, double scale = 1.0) {
  j[key] = s.mean * scale;
  j[key + "_sd"] = s.sd * scale;
  j[key + "_ci95_half"] = s.ci95_half * scale;
  j[key + "_min"] = s.min * scale;
  j[key + "_max"] = s.max * scale;
}

void put_stats(json& j, const std::string& key, const std::optional<SampleStats>& s,
               double scale = 1.0) {
  if (s) {
    put_stats(j, key, *s, scale);
  } else {
    for (const char* suffix : {"", "_sd", "_ci95_half", "_min", "_max"}) j[key + suffix] = nullptr;
  }
}

json fit_json(const LineFit& f, double slope_scale, double intercept_scale) {
  return json{{"slope", f.slope * slope_scale},
              {"slope_se", f.slope_se * slope_scale},
              {"slope_ci95_half", f.slope_ci95_half * slope_scale},
              {"intercept", f.intercept * intercept_scale},
              {"intercept_se", f.intercept_se * intercept_scale},
              {"r_squared", f.r_squared},
              {"points", f.n},
              {"dof", f.dof},
              {"with_intercept", f.with_intercept}};
}

std::string pm(double value, double sd, int decimals) {
  return fmt::format("{:.{}f} ± {:.{}f}", value, decimals, sd, decimals);
}

std::string stats_cell(const SampleStats& s, double scale, int decimals) {
  if (s.n > 1) return pm(s.mean * scale, s.sd * scale, decimals);
  return fmt::format("{:.{}f}", s.mean * scale, decimals);
}

std::string or_dash(const std::optional<double>& v, double scale, int decimals) {
  return v ? fmt::format("{:.{}f}", *v * scale, decimals) : std::string("—");
}

std::string grain_area_name(GrainArea a) {
  return a == GrainArea::SphereSurface ? "sphere surface A = πd² (Mavko et al. 2009)"
                                       : "cross-section A = πd²/4";
}

std::string safe_name(const std::string& id) {
  std::string s;
  for (char c : id) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-') ? c : '_';
  return s.empty() ? "test" : s;
}

}  // namespace

// ---------------------------------------------------------------------------------------
json lab_summary_json(const LabResults& r) {
  json j;
  j["arenite_version"] = ARENITE_VERSION;
  j["lab_file"] = r.input.lab_file.string();
  j["name"] = r.input.name;

  if (r.petrophysics) {
    const auto& p = *r.petrophysics;
    json s;
    s["method"] = "saturation and calliper technique (ISRM)";
    s["n_samples"] = p.samples.size();
    s["water_density_kg_m3"] = p.water_density_kg_m3;
    put_stats(s, "porosity", p.porosity);
    put_stats(s, "dry_density_kg_m3", p.dry_density_kg_m3);
    put_stats(s, "saturated_density_kg_m3", p.saturated_density_kg_m3);
    put_stats(s, "grain_density_kg_m3", p.grain_density_kg_m3);
    put_stats(s, "buoyancy_porosity", p.buoyancy_porosity);
    json samples = json::array();
    for (const auto& x : p.samples) {
      samples.push_back({{"id", x.id},
                         {"bulk_volume_cm3", x.bulk_volume_m3 * 1e6},
                         {"pore_volume_cm3", x.pore_volume_m3 * 1e6},
                         {"porosity", x.porosity},
                         {"dry_density_kg_m3", x.dry_density_kg_m3},
                         {"saturated_density_kg_m3", x.saturated_density_kg_m3},
                         {"grain_density_kg_m3", x.grain_density_kg_m3},
                         {"buoyancy_bulk_volume_cm3", opt(x.buoyancy_bulk_volume_m3, 1e6)},
                         {"buoyancy_porosity", opt(x.buoyancy_porosity)},
                         {"buoyancy_grain_density_kg_m3", opt(x.buoyancy_grain_density_kg_m3)}});
    }
    s["samples"] = samples;
    j["petrophysics"] = s;
  }

  if (r.ultrasound) {
    const auto& u = *r.ultrasound;
    json s;
    s["method"] = "ISRM suggested method: Vp = L/tp, Vs = L/ts";
    s["n_samples"] = u.samples.size();
    s["density_source"] = r.ultrasound_density_source;
    const bool micro = u.micromechanical_stiffness_ratio.has_value();
    // The ultrasound stiffness ratio is the micromechanical one (K = Sn/St of the contacts);
    // (Vp/Vs)² is reported beside it.
    s["stiffness_ratio"] = micro ? json(u.micromechanical_stiffness_ratio->mean) : json(nullptr);
    s["stiffness_ratio_method"] =
        "micromechanical inversion K = (1+nu)/(1-4nu) (uniform-strain random sphere pack, "
        "Mavko et al. 2009); valid only for nu < 0.25";
    put_stats(s, "micromechanical_stiffness_ratio", u.micromechanical_stiffness_ratio);
    s["micromechanical_n_samples"] = micro ? u.micromechanical_stiffness_ratio->n : 0;
    s["not_invertible"] = u.not_invertible;
    put_stats(s, "velocity_ratio_stiffness", u.velocity_ratio_stiffness);
    put_stats(s, "p_velocity_m_s", u.p_velocity_m_s);
    put_stats(s, "s_velocity_m_s", u.s_velocity_m_s);
    put_stats(s, "dynamic_youngs_modulus_gpa", u.dynamic_youngs_modulus_pa, 1e-9);
    put_stats(s, "dynamic_poisson_ratio", u.dynamic_poisson_ratio);
    put_stats(s, "normal_contact_stiffness_mn_per_m", u.normal_contact_stiffness_n_per_m, 1e-6);
    put_stats(s, "shear_contact_stiffness_mn_per_m", u.shear_contact_stiffness_n_per_m, 1e-6);
    if (r.pack) {
      s["pack"] = {{"coordination_number", r.pack->coordination_number},
                   {"porosity", r.pack->porosity},
                   {"grain_radius_um", r.pack->grain_radius_m * 1e6},
                   {"sources", r.pack_sources}};
    }
    json samples = json::array();
    for (std::size_t i = 0; i < u.samples.size(); ++i) {
      const auto& x = u.samples[i];
      const auto& in = r.input.ultrasound[i];
      samples.push_back(
          {{"id", x.id},
           {"length_mm", in.from_transit_times ? json(in.length_m * 1e3) : json(nullptr)},
           {"p_transit_time_us",
            in.from_transit_times ? json(in.p_transit_time_s * 1e6) : json(nullptr)},
           {"s_transit_time_us",
            in.from_transit_times ? json(in.s_transit_time_s * 1e6) : json(nullptr)},
           {"p_velocity_m_s", x.p_velocity_m_s},
           {"s_velocity_m_s", x.s_velocity_m_s},
           {"bulk_density_kg_m3", x.bulk_density_kg_m3},
           {"dynamic_youngs_modulus_gpa", x.dynamic_youngs_modulus_pa * 1e-9},
           {"dynamic_poisson_ratio", x.dynamic_poisson_ratio},
           {"dynamic_shear_modulus_gpa", x.dynamic_shear_modulus_pa * 1e-9},
           {"dynamic_bulk_modulus_gpa", x.dynamic_bulk_modulus_pa * 1e-9},
           {"velocity_ratio_stiffness", x.velocity_ratio_stiffness},
           {"micromechanical_stiffness_ratio", opt(x.micromechanical_stiffness_ratio)},
           {"normal_contact_stiffness_mn_per_m", opt(x.normal_contact_stiffness_n_per_m, 1e-6)},
           {"shear_contact_stiffness_mn_per_m", opt(x.shear_contact_stiffness_n_per_m, 1e-6)}});
    }
    s["samples"] = samples;
    j["ultrasound"] = s;
  }

  if (r.photo_stress) {
    const auto& p = *r.photo_stress;
    json s;
    s["csv"] = r.input.photo_stress->csv.string();
    s["load_steps_used"] = p.load_fraction.size();
    s["load_steps_in_file"] = r.input.photo_stress->rows_in_file;
    s["fit_load_fraction_max"] = r.input.photo_stress->fit_load_fraction_max;
    s["k1_mn_per_m"] = p.k1_fit.slope * 1e-6;
    s["k1_se_mn_per_m"] = p.k1_fit.slope_se * 1e-6;
    s["k1_ci95_mn_per_m"] = {(p.k1_fit.slope - p.k1_fit.slope_ci95_half) * 1e-6,
                             (p.k1_fit.slope + p.k1_fit.slope_ci95_half) * 1e-6};
    s["k1_r_squared"] = p.k1_fit.r_squared;
    s["k2_mn_per_m"] = p.k2_fit.slope * 1e-6;
    s["k2_se_mn_per_m"] = p.k2_fit.slope_se * 1e-6;
    s["k2_ci95_mn_per_m"] = {(p.k2_fit.slope - p.k2_fit.slope_ci95_half) * 1e-6,
                             (p.k2_fit.slope + p.k2_fit.slope_ci95_half) * 1e-6};
    s["k2_r_squared"] = p.k2_fit.r_squared;
    s["k_coating_relative_uncertainty"] = p.coating_relative_uncertainty;
    s["k0"] = p.k0.value;
    s["k0_standard_uncertainty"] = p.k0.standard_uncertainty;
    s["k0_ci95"] = {p.k0.ci95_low, p.k0.ci95_high};
    s["k0_effective_dof"] = opt(p.k0.effective_dof);
    s["k1_fit_n_m"] = fit_json(p.k1_fit, 1.0, 1.0);
    s["k2_fit_n_m"] = fit_json(p.k2_fit, 1.0, 1.0);
    s["grain_area_um2"] = p.grain_area_m2 * 1e12;
    s["grain_area_definition"] = grain_area_name(p.parameters.grain_area);
    s["coating_thickness_um"] = p.parameters.coating_thickness_m * 1e6;
    s["coating_thickness_sd_um"] = p.parameters.coating_thickness_sd_m * 1e6;
    s["strain_optic_coefficient"] = p.parameters.strain_optic_coefficient;
    json params;
    for (const auto& [k, v] : r.photo_stress_parameters) {
      params[k] = {{"value", v.value}, {"source", v.source}};
    }
    s["parameters_si"] = params;
    if (r.k_agreement) {
      const auto& a = *r.k_agreement;
      s["agreement_with_ultrasound"] = {
          {"ultrasound_stiffness_ratio", r.ultrasound->micromechanical_stiffness_ratio->mean},
          {"difference", a.difference},
          {"combined_expanded_uncertainty", a.combined_expanded_uncertainty},
          {"normalized_error", a.normalized_error},
          {"conclusive", a.conclusive},
          {"agree", a.agree},
          {"rule",
           "E_n = |K0 - K|/sqrt(U_K0^2 + U_K^2) <= 1, U = 95 % half-widths; inconclusive "
           "when a half-width exceeds its estimate"}};
    } else {
      s["agreement_with_ultrasound"] = nullptr;
    }
    json steps = json::array();
    for (std::size_t i = 0; i < p.load_fraction.size(); ++i) {
      steps.push_back({{"row", r.input.photo_stress->source_rows[i]},
                       {"load_fraction", p.load_fraction[i]},
                       {"strain_difference_perp", p.strain_difference_perp[i]},
                       {"strain_difference_par", p.strain_difference_par[i]},
                       {"deviator_stress_perp_mpa", p.deviator_stress_perp_pa[i] * 1e-6},
                       {"deviator_stress_par_mpa", p.deviator_stress_par_pa[i] * 1e-6},
                       {"force_perp_mn", p.force_perp_n[i] * 1e3},
                       {"force_par_mn", p.force_par_n[i] * 1e3},
                       {"displacement_perp_um", p.displacement_perp_m[i] * 1e6},
                       {"displacement_par_um", p.displacement_par_m[i] * 1e6}});
    }
    s["steps"] = steps;
    j["psa"] = s;
  }

  if (!r.compression_tests.empty()) {
    json tests = json::array();
    for (std::size_t i = 0; i < r.compression_tests.size(); ++i) {
      const auto& t = r.compression_tests[i];
      const auto& in = r.input.compression_tests[i];
      json x{{"id", in.id},
             {"csv", in.csv.string()},
             {"points", t.volumetric_strain.size()},
             {"confining_pressure_mpa", t.confining_pressure_pa * 1e-6},
             {"peak_axial_stress_mpa", t.peak_axial_stress_pa * 1e-6},
             {"peak_deviator_stress_mpa", t.peak_deviator_stress_pa * 1e-6},
             {"axial_strain_at_peak", t.axial_strain_at_peak},
             {"lateral_strain_at_peak", t.lateral_strain_at_peak},
             {"tangent_level", in.options.tangent_level},
             {"level_stress_mpa", t.level_stress_pa * 1e-6},
             {"tangent_youngs_modulus_gpa", t.tangent_youngs_modulus_pa * 1e-9},
             {"tangent_fit_r_squared", t.tangent_fit.r_squared},
             {"tangent_fit_points", t.fit_indices.size()},
             {"secant_youngs_modulus_gpa", t.secant_youngs_modulus_pa * 1e-9},
             {"poisson_ratio", t.poisson_ratio},
             {"max_volumetric_strain", t.max_volumetric_strain},
             {"volumetric_reversal_stress_mpa", opt(t.volumetric_reversal_stress_pa, 1e-6)},
             {"volumetric_reversal_axial_strain", opt(t.volumetric_reversal_axial_strain)},
             {"volumetric_reversal_fraction_of_peak",
              t.volumetric_reversal_stress_pa
                  ? json(*t.volumetric_reversal_stress_pa / t.peak_axial_stress_pa)
                  : json(nullptr)},
             {"post_peak_drop_fraction", opt(t.post_peak_drop_fraction)}};
      if (t.confining_pressure_pa == 0.0) x["ucs_mpa"] = t.peak_axial_stress_pa * 1e-6;
      tests.push_back(x);
    }
    j["compression_tests"] = tests;
    if (r.ucs_pa) {
      json u;
      put_stats(u, "ucs_mpa", *r.ucs_pa, 1e-6);
      put_stats(u, "youngs_modulus_gpa", *r.static_youngs_modulus_pa, 1e-9);
      put_stats(u, "poisson_ratio", *r.static_poisson_ratio);
      u["n_tests"] = r.ucs_pa->n;
      j["ucs"] = u;
    }
  }

  if (r.mohr_coulomb) {
    const auto& m = *r.mohr_coulomb;
    json pts = json::array();
    for (const auto& p : r.mohr_coulomb_points) {
      pts.push_back({{"id", p.id},
                     {"confining_pressure_mpa", p.confining_pressure_pa * 1e-6},
                     {"peak_axial_stress_mpa", p.peak_axial_stress_pa * 1e-6},
                     {"from", p.source}});
    }
    j["mohr_coulomb"] = {
        {"points", pts},
        {"n", m.n},
        {"valid", m.valid},
        {"note", m.note},
        {"uniaxial_strength_mpa", m.uniaxial_strength_pa * 1e-6},
        {"uniaxial_strength_se_mpa", opt(m.uniaxial_strength_se_pa, 1e-6)},
        {"slope_q", m.slope},
        {"slope_q_se", opt(m.slope_se)},
        {"r_squared", m.r_squared},
        {"friction_angle_deg", m.valid ? json(m.friction_angle_deg) : json(nullptr)},
        {"friction_angle_se_deg", opt(m.friction_angle_se_deg)},
        {"friction_coefficient", m.valid ? json(m.friction_coefficient) : json(nullptr)},
        {"friction_coefficient_se", opt(m.friction_coefficient_se)},
        {"cohesion_mpa", m.valid ? json(m.cohesion_pa * 1e-6) : json(nullptr)},
        {"cohesion_se_mpa", opt(m.cohesion_se_pa, 1e-6)}};
  }

  const auto& c = r.stiffness_ratio;
  j["material"] = {{"file", "material.toml"},
                   {"stiffness_ratio", c.value},
                   {"stiffness_ratio_sd", c.sd ? json(*c.sd) : json(nullptr)},
                   {"stiffness_ratio_source", to_string(c.source)},
                   {"stiffness_ratio_source_requested", to_string(r.input.stiffness_ratio_source)},
                   {"stiffness_ratio_description", c.description},
                   {"provenance", r.material_provenance}};
  j["notes"] = r.notes;
  return j;
}

// ---------------------------------------------------------------------------------------
std::string lab_material_toml(const LabResults& r) {
  std::string out;
  out += "# material.toml written by `arenite lab` (Arenite " ARENITE_VERSION ")\n";
  out += fmt::format("# from the lab data in {}\n", r.input.lab_file.filename().string());
  out += fmt::format("# stiffness ratio K: {} ({})\n", r.stiffness_ratio.description,
                     to_string(r.stiffness_ratio.source));
  out +=
      "# Each value's comment says where it comes from: measured (mean ± SD, method, number\n"
      "# of samples), derived, or the default (Table 1 of Antony et al. / Arenite).\n";
  out += model::material_to_toml(r.material, [&](const std::string& key) {
    const auto it = r.material_provenance.find(key);
    return it == r.material_provenance.end() ? std::string() : it->second;
  });
  return out;
}

std::string psa_steps_csv(const LabResults& r) {
  if (!r.photo_stress) return {};
  const auto& p = *r.photo_stress;
  std::vector<double> rows;
  for (int row : r.input.photo_stress->source_rows) rows.push_back(row);
  auto scaled = [](const std::vector<double>& v, double s) {
    std::vector<double> o;
    for (double x : v) o.push_back(x * s);
    return o;
  };
  return io::format_csv(
      {"csv_row", "load_fraction", "strain_difference_perp", "strain_difference_par",
       "deviator_stress_perp_mpa", "deviator_stress_par_mpa", "force_perp_mn", "force_par_mn",
       "displacement_perp_um", "displacement_par_um"},
      {rows, p.load_fraction, p.strain_difference_perp, p.strain_difference_par,
       scaled(p.deviator_stress_perp_pa, 1e-6), scaled(p.deviator_stress_par_pa, 1e-6),
       scaled(p.force_perp_n, 1e3), scaled(p.force_par_n, 1e3), scaled(p.displacement_perp_m, 1e6),
       scaled(p.displacement_par_m, 1e6)});
}

// ---------------------------------------------------------------------------------------
std::vector<PlotFile> render_lab_plots(const LabResults& r, const fs::path& dir) {
  using report::DataBlock;
  using report::gnuplot_quote;
  std::vector<PlotFile> plots;
  auto render = [&](const std::string& file, const std::string& title,
                    const std::vector<DataBlock>& data, const std::string& body) {
    PlotFile pf{file, title, std::nullopt};
    try {
      report::render_png(dir / file, data, body);
    } catch (const std::exception& e) {
      pf.error = e.what();
    }
    plots.push_back(pf);
  };

  if (r.photo_stress) {
    const auto& p = *r.photo_stress;
    std::vector<double> dperp, dpar, qperp, qpar;
    const auto& steps = r.input.photo_stress->steps;
    for (std::size_t i = 0; i < p.load_fraction.size(); ++i) {
      dperp.push_back(steps.retardation_perp_m[i] * 1e9);
      dpar.push_back(steps.retardation_par_m[i] * 1e9);
      qperp.push_back(p.deviator_stress_perp_pa[i] * 1e-6);
      qpar.push_back(p.deviator_stress_par_pa[i] * 1e-6);
    }
    render("psa_load_response.png", "Retardation and deviator stress vs load (cf. Fig. 5a)",
           {{"steps", {p.load_fraction, dperp, dpar, qperp, qpar}}},
           "set title 'Photo-stress: retardation and deviator stress vs load'\n"
           "set xlabel 'load fraction P/P_u'\n"
           "set ylabel 'retardation (nm)'\n"
           "set y2label 'deviator stress {/Symbol s}_1-{/Symbol s}_2 (MPa)'\n"
           "set ytics nomirror\nset y2tics\nset key top left\nset grid\n"
           "set xrange [0:*]\nset yrange [0:*]\nset y2range [0:*]\n"
           "plot $steps using 1:2 with linespoints pt 7 lc rgb '#c0392b' title 'retardation ⊥', "
           "$steps using 1:3 with linespoints pt 5 lc rgb '#2471a3' title 'retardation ∥', "
           "$steps using 1:4 axes x1y2 with linespoints pt 6 dt 2 lc rgb '#c0392b' "
           "title 'deviator stress ⊥', "
           "$steps using 1:5 axes x1y2 with linespoints pt 4 dt 2 lc rgb '#2471a3' "
           "title 'deviator stress ∥'\n");
    auto fit_plot = [&](const char* file, const char* label, const char* point,
                        const std::vector<double>& u, const std::vector<double>& f,
                        const LineFit& fit, const char* colour) {
      std::vector<double> u_nm, f_mn;
      for (double x : u) u_nm.push_back(x * 1e9);
      for (double x : f) f_mn.push_back(x * 1e3);
      // F[mN] = a[N]·1e3 + k[N/m]·1e-6 · u[nm]
      const std::string body = fmt::format(
          "set title '{label}: grain force vs displacement at the {point} point'\n"
          "set xlabel 'grain displacement (nm)'\nset ylabel 'grain force F (mN)'\n"
          "set key top left\nset grid\nset xrange [0:*]\nset yrange [0:*]\n"
          "f(x) = {a:.10g} + {b:.10g}*x\n"
          "plot $fd using 1:2 with points pt 7 ps 1.3 lc rgb '{colour}' title 'PSA + image "
          "analysis', f(x) with lines lw 2 lc rgb '#222222' title "
          "'{label} = {k:.3f} ± {ci:.3f} MN/m (95 %), R^2 = {r2:.4f}'\n",
          fmt::arg("label", label), fmt::arg("point", point), fmt::arg("a", fit.intercept * 1e3),
          fmt::arg("b", fit.slope * 1e-6), fmt::arg("colour", colour),
          fmt::arg("k", fit.slope * 1e-6), fmt::arg("ci", fit.slope_ci95_half * 1e-6),
          fmt::arg("r2", fit.r_squared));
      render(file, std::string(label) + " fit (cf. Fig. 5" + (label[2] == '1' ? "b" : "c") + ")",
             {{"fd", {u_nm, f_mn}}}, body);
    };
    fit_plot("psa_k1_fit.png", "k_1", "⊥", p.displacement_perp_m, p.force_perp_n, p.k1_fit,
             "#c0392b");
    fit_plot("psa_k2_fit.png", "k_2", "∥", p.displacement_par_m, p.force_par_n, p.k2_fit,
             "#2471a3");
  }

  for (std::size_t i = 0; i < r.compression_tests.size(); ++i) {
    const auto& t = r.compression_tests[i];
    const auto& in = r.input.compression_tests[i];
    std::vector<double> ea, el, ev, s;
    for (std::size_t k = 0; k < in.axial_strain.size(); ++k) {
      ea.push_back(in.axial_strain[k] * 1e3);
      el.push_back(in.lateral_strain[k] * 1e3);
      ev.push_back(t.volumetric_strain[k] * 1e3);
      s.push_back(in.axial_stress_pa[k] * 1e-6);
    }
    // Tangent line drawn from 20 % to 80 % of the peak: ε = (σ − a)/E.
    const double s3 = t.confining_pressure_pa;
    std::vector<double> tx, ty;
    for (double frac : {0.2, 0.8}) {
      const double sigma = s3 + frac * t.peak_deviator_stress_pa;
      tx.push_back((sigma - t.tangent_fit.intercept) / t.tangent_fit.slope * 1e3);
      ty.push_back(sigma * 1e-6);
    }
    std::string extra;
    if (t.volumetric_reversal_stress_pa) {
      extra = fmt::format(
          "set arrow from graph 0, first {0:.6g} to graph 1, first {0:.6g} nohead dt 3 lc rgb "
          "'#7d3c98'\nset label 'onset of dilation {0:.1f} MPa' at graph 0.02, first {1:.6g} "
          "tc rgb '#7d3c98'\n",
          *t.volumetric_reversal_stress_pa * 1e-6, *t.volumetric_reversal_stress_pa * 1e-6 + 2.0);
    }
    const std::string body = fmt::format(
        "set title {title}\n"
        "set xlabel 'strain (10^{{-3}}, compression positive)'\nset ylabel 'axial stress (MPa)'\n"
        "set key bottom right\nset grid\nset yrange [0:*]\n{extra}"
        "plot $c using 2:1 with lines lw 2 lc rgb '#c0392b' title 'axial {{/Symbol e}}_a', "
        "$c using 3:1 with lines lw 2 lc rgb '#2471a3' title 'lateral {{/Symbol e}}_l', "
        "$c using 4:1 with lines lw 2 lc rgb '#7d3c98' title 'volumetric {{/Symbol e}}_v = "
        "{{/Symbol e}}_a + 2{{/Symbol e}}_l', "
        "$t using 1:2 with lines dt 2 lw 2 lc rgb '#222222' title 'tangent E = {e:.2f} GPa "
        "(ISRM, 50 %)'\n",
        fmt::arg("title", fmt::format("\"{}\"", gnuplot_quote(fmt::format(
                                                    "{}: σ_3 = {:.1f} MPa, peak {:.1f} MPa", in.id,
                                                    s3 * 1e-6, t.peak_axial_stress_pa * 1e-6)))),
        fmt::arg("extra", extra), fmt::arg("e", t.tangent_youngs_modulus_pa * 1e-9));
    render("compression_" + safe_name(in.id) + ".png",
           fmt::format("Stress–strain curve {} (cf. Fig. 9)", in.id),
           {{"c", {s, ea, el, ev}}, {"t", {tx, ty}}}, body);
  }

  if (r.mohr_coulomb && r.mohr_coulomb->valid) {
    const auto& m = *r.mohr_coulomb;
    std::vector<DataBlock> blocks;
    std::string plot = "plot ";
    double smax = 0.0;
    double rmax = 0.0;
    for (std::size_t i = 0; i < r.mohr_coulomb_points.size(); ++i) {
      const auto& p = r.mohr_coulomb_points[i];
      const double c = 0.5 * (p.peak_axial_stress_pa + p.confining_pressure_pa) * 1e-6;
      const double rad = 0.5 * (p.peak_axial_stress_pa - p.confining_pressure_pa) * 1e-6;
      smax = std::max(smax, p.peak_axial_stress_pa * 1e-6);
      rmax = std::max(rmax, rad);
      std::vector<double> x, y;
      for (int k = 0; k <= 180; k += 2) {
        const double th = k * std::numbers::pi / 180.0;
        x.push_back(c + rad * std::cos(th));
        y.push_back(rad * std::sin(th));
      }
      const std::string name = fmt::format("m{}", i);
      blocks.push_back({name, {x, y}});
      plot += fmt::format(
          "${} using 1:2 with lines lw 1.5 title \"{}\", ", name,
          gnuplot_quote(fmt::format("{} (σ_3 = {:.0f} MPa)", p.id.empty() ? "test" : p.id,
                                    p.confining_pressure_pa * 1e-6)));
    }
    plot += fmt::format(
        "{:.10g} + {:.10g}*x with lines lw 2 dt 2 lc rgb '#222222' title \"{}\"\n",
        m.cohesion_pa * 1e-6, m.friction_coefficient,
        gnuplot_quote(fmt::format("τ = {:.1f} MPa + σ tan {:.1f}°, R^2 = {:.4f}",
                                  m.cohesion_pa * 1e-6, m.friction_angle_deg, m.r_squared)));
    const std::string body = fmt::format(
        "set title 'Mohr-Coulomb envelope from peak stresses'\n"
        "set xlabel 'normal stress {{/Symbol s}} (MPa)'\nset ylabel 'shear stress {{/Symbol t}} "
        "(MPa)'\nset size ratio -1\nset key top left\nset grid\n"
        "set xrange [0:{:.6g}]\nset yrange [0:{:.6g}]\n{}",
        smax * 1.05, rmax * 1.6, plot);
    render("mohr_coulomb.png", "Mohr circles at peak and the fitted envelope", blocks, body);
  }
  return plots;
}

// ---------------------------------------------------------------------------------------
std::string lab_report_markdown(const LabResults& r, const std::vector<PlotFile>& plots) {
  std::string md;
  auto add = [&](const std::string& s) { md += s; };
  auto image = [&](const std::string& prefix) {
    for (const auto& p : plots) {
      if (p.file.rfind(prefix, 0) != 0) continue;
      if (p.error) {
        add(fmt::format("*Plot {} ({}) not rendered: {}*\n\n", p.file, p.title, *p.error));
      } else {
        add(fmt::format("![{}]({})\n\n", p.title, p.file));
      }
    }
  };
  add(fmt::format("# Lab-data reduction: {}\n\n", r.input.name));
  add(
      fmt::format("Lab data: `{}`. Reduced by Arenite {} (`arenite lab`); equations and "
                  "assumptions in `docs/lab.md`. Machine-readable results: `lab-summary.json`; "
                  "the material for `arenite run`: `material.toml`.\n\n",
                  r.input.lab_file.string(), ARENITE_VERSION));

  // Summary
  add("## Summary\n\n| quantity | value | method |\n|---|---|---|\n");
  if (r.petrophysics) {
    const auto& p = *r.petrophysics;
    add(fmt::format("| porosity | {} | saturation and calliper, n = {} |\n",
                    stats_cell(p.porosity, 100.0, 2) + " %", p.porosity.n));
    add(fmt::format("| dry bulk density | {} kg/m³ | saturation and calliper |\n",
                    stats_cell(p.dry_density_kg_m3, 1.0, 0)));
    add(fmt::format("| grain density | {} kg/m³ | saturation and calliper |\n",
                    stats_cell(p.grain_density_kg_m3, 1.0, 0)));
  }
  if (r.ultrasound) {
    const auto& u = *r.ultrasound;
    if (u.micromechanical_stiffness_ratio) {
      add(
          fmt::format("| stiffness ratio K (ultrasound, micromechanical) | {} | K = (1+ν)/(1−4ν), "
                      "n = {} |\n",
                      stats_cell(*u.micromechanical_stiffness_ratio, 1.0, 2),
                      u.micromechanical_stiffness_ratio->n));
    } else {
      add("| stiffness ratio K (ultrasound, micromechanical) | not invertible (ν ≥ 0.25) | — |\n");
    }
    add(fmt::format("| wave-modulus ratio (Vp/Vs)² | {} | ultrasound, n = {} |\n",
                    stats_cell(u.velocity_ratio_stiffness, 1.0, 2), u.velocity_ratio_stiffness.n));
    add(fmt::format("| dynamic Young's modulus | {} GPa | ultrasound |\n",
                    stats_cell(u.dynamic_youngs_modulus_pa, 1e-9, 2)));
    add(fmt::format("| dynamic Poisson's ratio | {} | ultrasound |\n",
                    stats_cell(u.dynamic_poisson_ratio, 1.0, 3)));
  }
  if (r.photo_stress) {
    const auto& p = *r.photo_stress;
    add(fmt::format("| k1 (⊥) | {:.3f} MN/m (95 % CI {:.3f}–{:.3f}), R² = {:.4f} | PSA, n = {} |\n",
                    p.k1_fit.slope * 1e-6, (p.k1_fit.slope - p.k1_fit.slope_ci95_half) * 1e-6,
                    (p.k1_fit.slope + p.k1_fit.slope_ci95_half) * 1e-6, p.k1_fit.r_squared,
                    p.k1_fit.n));
    add(fmt::format("| k2 (∥) | {:.3f} MN/m (95 % CI {:.3f}–{:.3f}), R² = {:.4f} | PSA, n = {} |\n",
                    p.k2_fit.slope * 1e-6, (p.k2_fit.slope - p.k2_fit.slope_ci95_half) * 1e-6,
                    (p.k2_fit.slope + p.k2_fit.slope_ci95_half) * 1e-6, p.k2_fit.r_squared,
                    p.k2_fit.n));
    add(
        fmt::format("| optical anisotropy K0 = k1/k2 | {:.3f} ± {:.3f} (95 % CI {:.3f}–{:.3f}) | "
                    "PSA |\n",
                    p.k0.value, p.k0.standard_uncertainty, p.k0.ci95_low, p.k0.ci95_high));
  }
  if (r.ucs_pa) {
    add(fmt::format("| UCS | {} MPa | ISRM, n = {} |\n", stats_cell(*r.ucs_pa, 1e-6, 1),
                    r.ucs_pa->n));
    add(fmt::format("| static Young's modulus (tangent, 50 %) | {} GPa | ISRM |\n",
                    stats_cell(*r.static_youngs_modulus_pa, 1e-9, 2)));
    add(fmt::format("| static Poisson's ratio | {} | ISRM |\n",
                    stats_cell(*r.static_poisson_ratio, 1.0, 3)));
  }
  if (r.mohr_coulomb && r.mohr_coulomb->valid) {
    const auto& m = *r.mohr_coulomb;
    add(fmt::format("| friction angle φ | {}° | Mohr–Coulomb, n = {} |\n",
                    m.friction_angle_se_deg ? pm(m.friction_angle_deg, *m.friction_angle_se_deg, 1)
                                            : fmt::format("{:.1f}", m.friction_angle_deg),
                    m.n));
    add(fmt::format("| cohesion c | {} MPa | Mohr–Coulomb |\n",
                    m.cohesion_se_pa ? pm(m.cohesion_pa * 1e-6, *m.cohesion_se_pa * 1e-6, 1)
                                     : fmt::format("{:.1f}", m.cohesion_pa * 1e-6)));
  }
  add(fmt::format("\n**The material takes K = {:.3f}** from: {}.\n\n", r.stiffness_ratio.value,
                  r.stiffness_ratio.description));
  if (r.k_agreement) {
    const auto& a = *r.k_agreement;
    add(fmt::format(
        "**PSA K0 vs ultrasound K:** difference {:+.3f}, combined 95 % uncertainty {:.3f}, "
        "normalised error E_n = {:.2f} → {}.\n\n",
        a.difference, a.combined_expanded_uncertainty, a.normalized_error,
        !a.conclusive ? "**INCONCLUSIVE**: an interval is wider than its estimate (it includes "
                        "zero), so agreement means nothing; more load steps narrow it"
        : a.agree     ? "they agree within their uncertainties (E_n ≤ 1)"
                      : "they do NOT agree within their uncertainties (E_n > 1)"));
  }
  if (!r.notes.empty()) {
    add("### Notes\n\n");
    for (const auto& n : r.notes) add("- " + n + "\n");
    add("\n");
  }

  // Material
  add("## Material for the simulations (`material.toml`)\n\n| key | value | provenance |\n"
      "|---|---|---|\n");
  {
    const model::Material& m = r.material;
    const std::vector<std::pair<std::string, std::string>> rows = {
        {"stiffness_ratio", fmt::format("{:.4g}", m.stiffness_ratio)},
        {"porosity", fmt::format("{:.4g}", m.porosity)},
        {"grain_density_kg_m3", fmt::format("{:.1f}", m.grain_density_kg_m3)},
        {"bulk_density_kg_m3", fmt::format("{:.1f}", m.bulk_density_kg_m3)},
        {"youngs_modulus_gpa", fmt::format("{:.4g}", m.youngs_modulus_pa * 1e-9)},
        {"poisson_ratio", fmt::format("{:.4g}", m.poisson_ratio)},
        {"contact_modulus_gpa", fmt::format("{:.4g}", m.contact_modulus_pa * 1e-9)},
        {"bond_modulus_gpa", fmt::format("{:.4g}", m.bond_modulus_pa * 1e-9)},
        {"friction_coefficient", fmt::format("{:.4g}", m.friction_coefficient)},
        {"coordination_number", fmt::format("{:.4g}", m.coordination_number)},
        {"grain_diameter_min_um", fmt::format("{:.4g}", m.grain_diameter_min_m * 1e6)},
        {"grain_diameter_max_um", fmt::format("{:.4g}", m.grain_diameter_max_m * 1e6)},
        {"radius_ratio", fmt::format("{:.4g}", m.radius_ratio)},
    };
    for (const auto& [k, v] : rows) {
      const auto it = r.material_provenance.find(k);
      add(fmt::format("| `{}` | {} | {} |\n", k, v,
                      it == r.material_provenance.end() ? "" : it->second));
    }
    add("\nThe other keys (bond strengths, damping, bond radius) keep their defaults; "
        "`material.toml` lists all of them with their provenance.\n\n");
  }

  if (r.petrophysics) {
    const auto& p = *r.petrophysics;
    add(
        fmt::format("## Petrophysics (saturation and calliper technique)\n\nWater density "
                    "{:.1f} kg/m³. Pore volume = (M_sat − M_dry)/ρ_w, bulk volume from the "
                    "calliper (πd²L/4); with a submerged mass also the buoyancy volume "
                    "(M_sat − M_sub)/ρ_w.\n\n",
                    p.water_density_kg_m3));
    add("| sample | bulk volume (cm³) | porosity (%) | dry density (kg/m³) | saturated density "
        "(kg/m³) | grain density (kg/m³) | buoyancy porosity (%) "
        "|\n|---|---|---|---|---|---|---|\n");
    for (const auto& x : p.samples) {
      add(fmt::format("| {} | {:.3f} | {:.2f} | {:.1f} | {:.1f} | {:.1f} | {} |\n", x.id,
                      x.bulk_volume_m3 * 1e6, x.porosity * 100, x.dry_density_kg_m3,
                      x.saturated_density_kg_m3, x.grain_density_kg_m3,
                      or_dash(x.buoyancy_porosity, 100.0, 2)));
    }
    add(fmt::format("| **mean ± SD** | | {} | {} | {} | {} | {} |\n\n",
                    stats_cell(p.porosity, 100, 2), stats_cell(p.dry_density_kg_m3, 1, 1),
                    stats_cell(p.saturated_density_kg_m3, 1, 1),
                    stats_cell(p.grain_density_kg_m3, 1, 1),
                    p.buoyancy_porosity ? stats_cell(*p.buoyancy_porosity, 100, 2) : "—"));
  }

  if (r.ultrasound) {
    const auto& u = *r.ultrasound;
    add("## Ultrasound (ISRM suggested method)\n\n");
    add(
        fmt::format("Density: {}. E = ρVs²(3Vp² − 4Vs²)/(Vp² − Vs²), ν = (Vp² − 2Vs²)/(2(Vp² − "
                    "Vs²)). Two stiffness ratios: the wave-modulus ratio (Vp/Vs)² and the "
                    "micromechanical K = Sn/St of a random sphere pack under uniform strain, "
                    "K = (1+ν)/(1−4ν) (defined only for ν < 0.25). Sn, St from K_bulk = "
                    "C(1−φ)Sn/(12πR), G = C(1−φ)(Sn + 1.5St)/(20πR)",
                    r.ultrasound_density_source));
    if (r.pack) {
      add(fmt::format(" with C = {:.3g} ({}), φ = {:.4f} ({}), R = {:.1f} µm ({})",
                      r.pack->coordination_number, r.pack_sources.at("coordination_number"),
                      r.pack->porosity, r.pack_sources.at("porosity"), r.pack->grain_radius_m * 1e6,
                      r.pack_sources.at("grain_radius")));
    }
    add(".\n\n| sample | Vp (m/s) | Vs (m/s) | ρ (kg/m³) | E_dyn (GPa) | ν_dyn | (Vp/Vs)² | K "
        "(micromech.) | Sn (MN/m) | St (MN/m) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& x : u.samples) {
      add(fmt::format(
          "| {} | {:.0f} | {:.0f} | {:.0f} | {:.2f} | {:.4f} | {:.3f} | {} | {} | {} |\n", x.id,
          x.p_velocity_m_s, x.s_velocity_m_s, x.bulk_density_kg_m3,
          x.dynamic_youngs_modulus_pa * 1e-9, x.dynamic_poisson_ratio, x.velocity_ratio_stiffness,
          x.micromechanical_stiffness_ratio
              ? fmt::format("{:.3f}", *x.micromechanical_stiffness_ratio)
              : std::string("not invertible (ν ≥ 0.25)"),
          or_dash(x.normal_contact_stiffness_n_per_m, 1e-6, 3),
          or_dash(x.shear_contact_stiffness_n_per_m, 1e-6, 3)));
    }
    add(fmt::format(
        "| **mean ± SD** | {} | {} | | {} | {} | {} | {} | {} | {} |\n\n",
        stats_cell(u.p_velocity_m_s, 1, 0), stats_cell(u.s_velocity_m_s, 1, 0),
        stats_cell(u.dynamic_youngs_modulus_pa, 1e-9, 2), stats_cell(u.dynamic_poisson_ratio, 1, 4),
        stats_cell(u.velocity_ratio_stiffness, 1, 3),
        u.micromechanical_stiffness_ratio ? stats_cell(*u.micromechanical_stiffness_ratio, 1, 3)
                                          : "—",
        u.normal_contact_stiffness_n_per_m
            ? stats_cell(*u.normal_contact_stiffness_n_per_m, 1e-6, 3)
            : "—",
        u.shear_contact_stiffness_n_per_m ? stats_cell(*u.shear_contact_stiffness_n_per_m, 1e-6, 3)
                                          : "—"));
  }

  if (r.photo_stress) {
    const auto& p = *r.photo_stress;
    const auto& q = p.parameters;
    add("## Photo-stress analysis (V-notch, reflection polariscope)\n\n");
    add(fmt::format(
        "ε1 − ε2 = δ/(2tf) with t = {:.0f} µm (± {:.0f} µm), f = {:.3g}; σ1 − σ2 = E(ε1 − ε2)/(1 + "
        "ν); dominant component at each point (σ⊥ ≈ σ1 − σ2 at the ⊥ point, σ∥ ≈ σ1 − σ2 at the "
        "∥ point); grain force F = σA/[C(1 − φ)] with A = {} = {:.1f} µm²; k = slope of F vs "
        "grain displacement ({}). Load steps used: {} of {} (P/Pu ≤ {:g}).\n\n",
        q.coating_thickness_m * 1e6, q.coating_thickness_sd_m * 1e6, q.strain_optic_coefficient,
        grain_area_name(q.grain_area), p.grain_area_m2 * 1e12,
        q.fit_intercept ? "least squares with intercept" : "least squares through the origin",
        p.load_fraction.size(), r.input.photo_stress->rows_in_file,
        r.input.photo_stress->fit_load_fraction_max));
    add("| parameter | value | source |\n|---|---|---|\n");
    for (const auto& [k, v] : r.photo_stress_parameters) {
      std::string value;
      if (k == "youngs_modulus_pa")
        value = fmt::format("E = {:.4g} GPa", v.value * 1e-9);
      else if (k == "grain_diameter_m")
        value = fmt::format("d = {:.4g} µm", v.value * 1e6);
      else if (k == "poisson_ratio")
        value = fmt::format("ν = {:.4g}", v.value);
      else if (k == "porosity")
        value = fmt::format("φ = {:.4g}", v.value);
      else
        value = fmt::format("C = {:.4g}", v.value);
      add(fmt::format("| {} | {} | {} |\n", k, value, v.source));
    }
    add("\n| row | P/Pu | δ⊥ (nm) | δ∥ (nm) | σ⊥ (MPa) | σ∥ (MPa) | F⊥ (mN) | F∥ (mN) | u⊥ (nm) "
        "| u∥ (nm) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    const auto& st = r.input.photo_stress->steps;
    for (std::size_t i = 0; i < p.load_fraction.size(); ++i) {
      add(fmt::format(
          "| {} | {:.3f} | {:.2f} | {:.2f} | {:.3f} | {:.3f} | {:.4f} | {:.4f} | "
          "{:.3f} | {:.3f} |\n",
          r.input.photo_stress->source_rows[i], p.load_fraction[i], st.retardation_perp_m[i] * 1e9,
          st.retardation_par_m[i] * 1e9, p.deviator_stress_perp_pa[i] * 1e-6,
          p.deviator_stress_par_pa[i] * 1e-6, p.force_perp_n[i] * 1e3, p.force_par_n[i] * 1e3,
          p.displacement_perp_m[i] * 1e9, p.displacement_par_m[i] * 1e9));
    }
    add("\n| fit | k (MN/m) | SE (MN/m) | 95 % CI (MN/m) | R² | points "
        "|\n|---|---|---|---|---|---|\n");
    for (const auto& [name, f] : {std::pair<const char*, const LineFit*>{"k1 (⊥)", &p.k1_fit},
                                  std::pair<const char*, const LineFit*>{"k2 (∥)", &p.k2_fit}}) {
      add(fmt::format("| {} | {:.4f} | {:.4f} | {:.4f}–{:.4f} | {:.4f} | {} |\n", name,
                      f->slope * 1e-6, f->slope_se * 1e-6, (f->slope - f->slope_ci95_half) * 1e-6,
                      (f->slope + f->slope_ci95_half) * 1e-6, f->r_squared, f->n));
    }
    add(fmt::format(
        "\nK0 = k1/k2 = **{:.3f}**, standard uncertainty {:.3f} (first-order propagation of the "
        "two slope errors), effective degrees of freedom {} (Welch–Satterthwaite), 95 % CI "
        "**{:.3f}–{:.3f}**. The coating-thickness uncertainty ({:.1f} %) scales k1 and k2 alike "
        "and cancels in K0.\n\n",
        p.k0.value, p.k0.standard_uncertainty,
        p.k0.effective_dof ? fmt::format("{:.1f}", *p.k0.effective_dof) : std::string("—"),
        p.k0.ci95_low, p.k0.ci95_high, p.coating_relative_uncertainty * 100));
    image("psa_");
  }

  if (!r.compression_tests.empty()) {
    add("## Compression tests (ISRM suggested method)\n\nCompression positive; tangent E = "
        "slope of a least-squares line through the pre-peak points within ±10 % (of the peak "
        "deviator) around 50 % of the peak; secant E from the first point to 50 % of the peak; "
        "ν = −Δε_l/Δε_a over the same points; ε_v = ε_a + 2ε_l, its maximum marks the onset of "
        "dilation.\n\n| test | σ3 (MPa) | peak σ1 (MPa) | ε_a at peak (10⁻³) | tangent E (GPa) "
        "| secant E (GPa) | ν | onset of dilation (MPa, % of peak) | post-peak drop (%) |\n"
        "|---|---|---|---|---|---|---|---|---|\n");
    for (std::size_t i = 0; i < r.compression_tests.size(); ++i) {
      const auto& t = r.compression_tests[i];
      add(fmt::format(
          "| {} | {:.1f} | {:.1f} | {:.3f} | {:.2f} | {:.2f} | {:.3f} | {} | {} |\n",
          r.input.compression_tests[i].id, t.confining_pressure_pa * 1e-6,
          t.peak_axial_stress_pa * 1e-6, t.axial_strain_at_peak * 1e3,
          t.tangent_youngs_modulus_pa * 1e-9, t.secant_youngs_modulus_pa * 1e-9, t.poisson_ratio,
          t.volumetric_reversal_stress_pa
              ? fmt::format("{:.1f} ({:.0f} %)", *t.volumetric_reversal_stress_pa * 1e-6,
                            100 * *t.volumetric_reversal_stress_pa / t.peak_axial_stress_pa)
              : std::string("none"),
          or_dash(t.post_peak_drop_fraction, 100, 1)));
    }
    add("\n");
    image("compression_");
  }

  if (r.mohr_coulomb) {
    const auto& m = *r.mohr_coulomb;
    add("## Mohr–Coulomb\n\nσ1 = σc + q σ3 (least squares); φ = asin((q − 1)/(q + 1)), "
        "c = σc(1 − sin φ)/(2 cos φ).\n\n| test | from | σ3 (MPa) | peak σ1 (MPa) |\n"
        "|---|---|---|---|\n");
    for (const auto& p : r.mohr_coulomb_points) {
      add(fmt::format("| {} | {} | {:.1f} | {:.1f} |\n", p.id, p.source,
                      p.confining_pressure_pa * 1e-6, p.peak_axial_stress_pa * 1e-6));
    }
    if (m.valid) {
      add(fmt::format(
          "\nσc = {:.1f} MPa, q = {:.3f}{}, R² = {:.4f}; friction angle φ = {:.1f}°{}, "
          "μ = tan φ = {:.3f}{}, cohesion c = {:.1f} MPa{}.\n\n",
          m.uniaxial_strength_pa * 1e-6, m.slope,
          m.slope_se ? fmt::format(" ± {:.3f}", *m.slope_se) : "", m.r_squared,
          m.friction_angle_deg,
          m.friction_angle_se_deg ? fmt::format(" ± {:.1f}°", *m.friction_angle_se_deg) : "",
          m.friction_coefficient,
          m.friction_coefficient_se ? fmt::format(" ± {:.3f}", *m.friction_coefficient_se) : "",
          m.cohesion_pa * 1e-6,
          m.cohesion_se_pa ? fmt::format(" ± {:.1f} MPa", *m.cohesion_se_pa * 1e-6) : ""));
      image("mohr_coulomb");
    } else {
      add("\nNo envelope: " + m.note + "\n\n");
    }
  }
  return md;
}

// ---------------------------------------------------------------------------------------
void write_lab_outputs(const LabResults& r, const fs::path& out_dir_in) {
  fs::path out_dir = fs::absolute(out_dir_in).lexically_normal();
  if (out_dir.filename().empty()) out_dir = out_dir.parent_path();
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
    throw InputError(fmt::format("--out {}: exists and is not a directory", out_dir.string()));
  }
  const fs::path parent = out_dir.parent_path();
  fs::create_directories(parent);
  const std::string stage_prefix = fmt::format(".{}.partial-", out_dir.filename().string());
  // A killed `arenite lab` leaves its staging folder behind: remove those whose process is
  // gone (a live one is another `arenite lab` writing the same --out; left alone).
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(stage_prefix, 0) != 0) continue;
    const std::string digits = name.substr(stage_prefix.size());
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const long pid = std::strtol(digits.c_str(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      stale.push_back(it->path());
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
  ec.clear();
  const fs::path stage = parent / (stage_prefix + std::to_string(::getpid()));
  fs::remove_all(stage, ec);
  fs::create_directory(stage);
  std::vector<std::string> files;
  try {
    auto write = [&](const std::string& name, const std::string& content) {
      io::write_file_atomic(stage / name, content);
      files.push_back(name);
    };
    write("lab-summary.json", lab_summary_json(r).dump(2) + "\n");
    write("material.toml", lab_material_toml(r));
    if (r.photo_stress) write("psa-steps.csv", psa_steps_csv(r));
    const std::vector<PlotFile> plots = render_lab_plots(r, stage);
    for (const auto& p : plots) {
      if (!p.error) files.push_back(p.file);
    }
    write("lab-report.md", lab_report_markdown(r, plots));
    if (!fs::exists(out_dir, ec)) {
      fs::rename(stage, out_dir);
      return;
    }
    for (const auto& f : files) fs::rename(stage / f, out_dir / f);
    fs::remove_all(stage, ec);
  } catch (...) {
    fs::remove_all(stage, ec);
    throw;
  }
}

}  // namespace arenite::lab
