// lab/lab_config.cpp — LAB.toml schema and reading (TOML through io::Config, CSVs through
// io::read_numeric_csv, then the row checks the CSV layer cannot know about).
#include "arenite/lab/lab_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/model/material.hpp"

namespace arenite::lab {
namespace {

namespace fs = std::filesystem;
using io::KeySpec;
using io::SectionSpec;
using io::ValueType;

KeySpec number(std::string name, std::string description, std::optional<double> min = {},
               bool min_exclusive = false, std::optional<double> max = {},
               bool max_exclusive = false, io::ConfigValue default_value = {},
               bool required = false) {
  KeySpec k = io::float_key(std::move(name), std::nullopt, min, min_exclusive, max, max_exclusive,
                            std::move(description), required);
  k.default_value = std::move(default_value);
  return k;
}

KeySpec required_number(std::string name, std::string description, double min, bool min_exclusive,
                        std::optional<double> max = {}, bool max_exclusive = false) {
  return number(std::move(name), std::move(description), min, min_exclusive, max, max_exclusive, {},
                true);
}

KeySpec text(std::string name, std::string description, io::ConfigValue default_value = {},
             bool required = false, std::vector<std::string> allowed = {}) {
  KeySpec k = io::string_key(std::move(name), std::nullopt, std::move(allowed),
                             std::move(description), required);
  k.default_value = std::move(default_value);
  return k;
}

KeySpec flag(std::string name, std::string description, bool default_value) {
  return io::bool_key(std::move(name), default_value, std::move(description));
}

const std::vector<std::string> kSources = {"auto", "ultrasound_micromechanical",
                                           "ultrasound_velocity_ratio", "psa", "default"};

StiffnessRatioSource parse_source(const std::string& s) {
  if (s == "ultrasound_micromechanical") return StiffnessRatioSource::UltrasoundMicromechanical;
  if (s == "ultrasound_velocity_ratio") return StiffnessRatioSource::UltrasoundVelocityRatio;
  if (s == "psa") return StiffnessRatioSource::Psa;
  if (s == "default") return StiffnessRatioSource::Default;
  return StiffnessRatioSource::Auto;
}

std::size_t column_index(const io::CsvTable& t, const std::string& name) {
  const auto it = std::find(t.header.begin(), t.header.end(), name);
  return static_cast<std::size_t>(it - t.header.begin()) + 1;
}

[[noreturn]] void cell_error(const io::CsvTable& t, std::size_t row, const std::string& column,
                             const std::string& what) {
  throw InputError(fmt::format("{}: row {}, column '{}' ({}): {}", t.file.string(),
                               t.source_rows.at(row), column, column_index(t, column), what));
}

/// Where a repeated-section entry is: the origin of its first given key.
std::string entry_origin(const io::ConfigSection& s, const fs::path& file,
                         std::initializer_list<const char*> keys) {
  for (const char* k : keys) {
    if (s.given(k)) return s.origin(k);
  }
  return file.string();
}

fs::path resolve(const fs::path& lab_file, const std::string& csv) {
  const fs::path p(csv);
  if (p.is_absolute()) return p;
  return lab_file.parent_path() / p;
}

}  // namespace

std::string to_string(StiffnessRatioSource s) {
  switch (s) {
    case StiffnessRatioSource::UltrasoundMicromechanical:
      return "ultrasound_micromechanical";
    case StiffnessRatioSource::UltrasoundVelocityRatio:
      return "ultrasound_velocity_ratio";
    case StiffnessRatioSource::Psa:
      return "psa";
    case StiffnessRatioSource::Default:
      return "default";
    case StiffnessRatioSource::Auto:
      break;
  }
  return "auto";
}

const std::vector<std::string>& psa_csv_columns() {
  static const std::vector<std::string> c = {"load_fraction", "retardation_perp_nm",
                                             "retardation_par_nm", "displacement_perp_um",
                                             "displacement_par_um"};
  return c;
}

const std::vector<std::string>& compression_csv_columns() {
  static const std::vector<std::string> c = {"axial_stress_mpa", "axial_strain", "lateral_strain"};
  return c;
}

io::Schema lab_schema() {
  io::Schema schema;
  const model::Material table1;

  SectionSpec lab;
  lab.name = "lab";
  lab.description = "what to call the material and how to build material.toml";
  lab.keys = {
      text("name", "material name written to material.toml", table1.name),
      text("stiffness_ratio_source",
           "which measurement gives the material's stiffness ratio K (auto: micromechanical "
           "ultrasound K, else PSA K0, else Table 1)",
           std::string("auto"), false, kSources),
      flag("friction_from_mohr_coulomb",
           "set the grain friction coefficient to tan(phi) of the Mohr-Coulomb fit (the "
           "paper's assumption)",
           true),
      flag("moduli_from_compression_test",
           "set the contact and bond moduli to the measured static Young's modulus (the "
           "paper's assumption: grain E = bulk E)",
           true),
  };
  schema.sections.push_back(lab);

  SectionSpec grain;
  grain.name = "grain";
  grain.description = "grain-scale structure (SEM / thin sections)";
  grain.keys = {
      number("coordination_number", "average coordination number C", 0.0, true, 14.0),
      number("grain_diameter_min_um", "smallest grain diameter, um", 0.0, true),
      number("grain_diameter_max_um", "largest grain diameter, um", 0.0, true),
  };
  schema.sections.push_back(grain);

  SectionSpec us;
  us.name = "ultrasound.sample";
  us.repeated = true;
  us.description = "one ultrasound (P and S wave) measurement per sample";
  us.keys = {
      text("id", "sample name", {}, true),
      number("length_mm", "sample length along the wave path, mm", 0.0, true),
      number("p_transit_time_us", "P-wave transit time, us", 0.0, true),
      number("s_transit_time_us", "S-wave transit time, us", 0.0, true),
      number("p_velocity_m_s", "P-wave velocity, m/s (instead of length and transit time)", 0.0,
             true),
      number("s_velocity_m_s", "S-wave velocity, m/s (instead of length and transit time)", 0.0,
             true),
      number("bulk_density_kg_m3",
             "sample bulk density, kg/m^3 (default: petrophysics mean dry density)", 0.0, true),
  };
  schema.sections.push_back(us);

  SectionSpec petro;
  petro.name = "petrophysics";
  petro.description = "saturation and calliper technique";
  petro.keys = {number("water_density_kg_m3", "density of the saturating water, kg/m^3", 900.0,
                       false, 1100.0, false, 998.2)};
  schema.sections.push_back(petro);

  SectionSpec ps;
  ps.name = "petrophysics.sample";
  ps.repeated = true;
  ps.description = "one cylindrical sample: calliper dimensions and masses";
  ps.keys = {
      text("id", "sample name", {}, true),
      required_number("diameter_mm", "calliper diameter, mm", 0.0, true),
      required_number("length_mm", "calliper length, mm", 0.0, true),
      required_number("dry_mass_g", "oven-dry mass, g", 0.0, true),
      required_number("saturated_mass_g", "saturated surface-dry mass, g", 0.0, true),
      number("submerged_mass_g", "saturated mass weighed submerged in water, g (optional)", 0.0,
             true),
  };
  schema.sections.push_back(ps);

  SectionSpec psa;
  psa.name = "photo_stress";
  psa.description = "reflective photo-stress analysis of the V-notch sample";
  psa.keys = {
      text("csv",
           "load-step CSV (relative to LAB.toml) with load_fraction, retardation_perp_nm, "
           "retardation_par_nm, displacement_perp_um, displacement_par_um",
           {}, true),
      number("coating_thickness_um", "birefringent coating thickness t, um", 0.0, true, {}, false,
             300.0),
      number("coating_thickness_sd_um", "uncertainty (SD) of the coating thickness, um", 0.0, false,
             {}, false, 0.0),
      number("strain_optic_coefficient", "strain-optic coefficient f of the coating", 0.0, true, {},
             false, 0.06),
      number("youngs_modulus_gpa", "rock Young's modulus E, GPa (default: UCS test, else Table 1)",
             0.0, true),
      number("poisson_ratio", "rock Poisson's ratio (default: UCS test, else 0.25)", -1.0, true,
             0.5, true),
      number("porosity", "porosity (default: petrophysics, else Table 1)", 0.0, false, 1.0, true),
      number("coordination_number", "coordination number C (default: [grain], else 9)", 0.0, true,
             14.0),
      number("grain_diameter_um", "grain diameter d for A, um (default: mean of [grain])", 0.0,
             true),
      text("grain_area",
           "area A in F = sigma A/[C(1-phi)]: sphere_surface = pi d^2 (Mavko), "
           "cross_section = pi d^2/4",
           std::string("sphere_surface"), false, {"sphere_surface", "cross_section"}),
      flag("fit_intercept", "fit force = a + k u (true) or force = k u (false)", true),
      number("fit_load_fraction_max", "use only load steps with P/Pu <= this for the fits", 0.0,
             true, {}, false, 1.0),
  };
  schema.sections.push_back(psa);

  SectionSpec ct;
  ct.name = "compression_test";
  ct.repeated = true;
  ct.description = "a UCS or triaxial stress-strain curve, reduced by the ISRM method";
  ct.keys = {
      text("id", "test name", {}, true),
      text("csv",
           "curve CSV (relative to LAB.toml) with axial_stress_mpa, axial_strain, "
           "lateral_strain (compression positive, strains as fractions)",
           {}, true),
      number("confining_pressure_mpa", "confining pressure sigma3, MPa (0: UCS)", 0.0, false, {},
             false, 0.0),
      number("tangent_level", "fraction of the peak at which the tangent E is taken", 0.0, true,
             1.0, true, 0.5),
      number("tangent_window", "half-width of the tangent fit window, fraction of the peak", 0.0,
             true, 0.5, true, 0.1),
  };
  schema.sections.push_back(ct);

  SectionSpec tp;
  tp.name = "triaxial_peak";
  tp.repeated = true;
  tp.description = "peak axial stress of a triaxial test (for Mohr-Coulomb)";
  tp.keys = {
      text("id", "test name", std::string("")),
      required_number("confining_pressure_mpa", "confining pressure sigma3, MPa", 0.0, false),
      required_number("peak_axial_stress_mpa", "peak axial stress sigma1, MPa", 0.0, true),
  };
  schema.sections.push_back(tp);
  return schema;
}

LabInput read_lab_input(const fs::path& lab_toml, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!fs::is_regular_file(lab_toml, ec)) {
    throw InputError(
        fmt::format("{}: lab-data file {}", lab_toml.string(),
                    fs::exists(lab_toml, ec) ? "is not a regular file" : "does not exist"));
  }
  const io::Config cfg = io::Config::load(lab_toml, lab_schema(), overrides);
  LabInput in;
  in.lab_file = lab_toml;
  in.effective_config_toml = cfg.to_toml();
  const std::string file = lab_toml.string();

  if (cfg.has_section("lab")) {
    const auto& s = cfg.section("lab");
    in.name = s.get_string("name");
    in.stiffness_ratio_source = parse_source(s.get_string("stiffness_ratio_source"));
    in.friction_from_mohr_coulomb = s.get_bool("friction_from_mohr_coulomb");
    in.moduli_from_compression_test = s.get_bool("moduli_from_compression_test");
  } else {
    in.name = model::Material{}.name;
  }

  if (cfg.has_section("grain")) {
    const auto& s = cfg.section("grain");
    if (s.given("coordination_number")) in.coordination_number = s.get_float("coordination_number");
    if (s.given("grain_diameter_min_um") != s.given("grain_diameter_max_um")) {
      throw InputError(fmt::format(
          "{}: [grain]: give both grain_diameter_min_um and grain_diameter_max_um, or neither",
          entry_origin(s, lab_toml, {"grain_diameter_min_um", "grain_diameter_max_um"})));
    }
    if (s.given("grain_diameter_min_um")) {
      in.grain_diameter_min_m = s.get_float("grain_diameter_min_um") * 1e-6;
      in.grain_diameter_max_m = s.get_float("grain_diameter_max_um") * 1e-6;
      if (*in.grain_diameter_max_m < *in.grain_diameter_min_m) {
        throw InputError(fmt::format(
            "{}: grain.grain_diameter_max_um ({} um) is smaller than grain_diameter_min_um ({} "
            "um)",
            s.origin("grain_diameter_max_um"), *in.grain_diameter_max_m * 1e6,
            *in.grain_diameter_min_m * 1e6));
      }
    }
  }

  std::size_t index = 0;
  for (const auto& s : cfg.sections("ultrasound.sample")) {
    ++index;
    UltrasoundInput u;
    u.origin = entry_origin(s, lab_toml, {"id", "length_mm", "p_transit_time_us"});
    u.measurement.id = s.get_string("id");
    const std::string where =
        fmt::format("{}: [[ultrasound.sample]] {} ('{}')", u.origin, index, u.measurement.id);
    const bool times = s.given("p_transit_time_us") || s.given("s_transit_time_us");
    const bool speeds = s.given("p_velocity_m_s") || s.given("s_velocity_m_s");
    if (times && speeds) {
      throw InputError(where +
                       ": give either transit times (with length_mm) or velocities, "
                       "not both");
    }
    if (times) {
      if (!s.given("p_transit_time_us") || !s.given("s_transit_time_us") || !s.given("length_mm")) {
        throw InputError(where +
                         ": transit times need length_mm, p_transit_time_us and "
                         "s_transit_time_us");
      }
      u.from_transit_times = true;
      u.length_m = s.get_float("length_mm") * 1e-3;
      u.p_transit_time_s = s.get_float("p_transit_time_us") * 1e-6;
      u.s_transit_time_s = s.get_float("s_transit_time_us") * 1e-6;
      u.measurement.p_velocity_m_s = wave_velocity(u.length_m, u.p_transit_time_s);
      u.measurement.s_velocity_m_s = wave_velocity(u.length_m, u.s_transit_time_s);
    } else if (speeds) {
      if (!s.given("p_velocity_m_s") || !s.given("s_velocity_m_s")) {
        throw InputError(where + ": give both p_velocity_m_s and s_velocity_m_s");
      }
      u.measurement.p_velocity_m_s = s.get_float("p_velocity_m_s");
      u.measurement.s_velocity_m_s = s.get_float("s_velocity_m_s");
    } else {
      throw InputError(where +
                       ": no wave data: give length_mm with p_transit_time_us and "
                       "s_transit_time_us, or p_velocity_m_s and s_velocity_m_s");
    }
    const double vp = u.measurement.p_velocity_m_s;
    const double vs = u.measurement.s_velocity_m_s;
    if (!(vp * vp > 4.0 / 3.0 * vs * vs)) {
      throw InputError(fmt::format(
          "{}: Vp = {:.1f} m/s is not above 1.155 Vs = {:.1f} m/s (negative bulk modulus); "
          "are the P and S transit times swapped?",
          where, vp, 1.1547 * vs));
    }
    if (s.given("bulk_density_kg_m3")) {
      u.density_given = true;
      u.measurement.bulk_density_kg_m3 = s.get_float("bulk_density_kg_m3");
    }
    in.ultrasound.push_back(u);
  }

  if (cfg.has_section("petrophysics")) {
    in.water_density_kg_m3 = cfg.section("petrophysics").get_float("water_density_kg_m3");
  }
  index = 0;
  for (const auto& s : cfg.sections("petrophysics.sample")) {
    ++index;
    PetrophysicsSample p;
    p.id = s.get_string("id");
    p.diameter_m = s.get_float("diameter_mm") * 1e-3;
    p.length_m = s.get_float("length_mm") * 1e-3;
    p.dry_mass_kg = s.get_float("dry_mass_g") * 1e-3;
    p.saturated_mass_kg = s.get_float("saturated_mass_g") * 1e-3;
    if (s.given("submerged_mass_g")) p.submerged_mass_kg = s.get_float("submerged_mass_g") * 1e-3;
    try {
      (void)reduce_petrophysics_sample(p, in.water_density_kg_m3);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{}: [[petrophysics.sample]] {}: {}",
                                   entry_origin(s, lab_toml, {"saturated_mass_g", "id"}), index,
                                   e.what()));
    }
    in.petrophysics.push_back(p);
  }

  if (cfg.has_section("photo_stress")) {
    const auto& s = cfg.section("photo_stress");
    PhotoStressInput p;
    p.csv = resolve(lab_toml, s.get_string("csv"));
    const io::CsvTable t = io::read_numeric_csv(p.csv, psa_csv_columns(), 3);
    p.rows_in_file = t.rows();
    p.fit_load_fraction_max = s.get_float("fit_load_fraction_max");
    const auto& lf = t.column("load_fraction");
    const auto& dperp = t.column("retardation_perp_nm");
    const auto& dpar = t.column("retardation_par_nm");
    const auto& uperp = t.column("displacement_perp_um");
    const auto& upar = t.column("displacement_par_um");
    for (std::size_t r = 0; r < t.rows(); ++r) {
      if (!(lf[r] >= 0.0 && lf[r] <= 1.0))
        cell_error(t, r, "load_fraction",
                   "load fraction P/Pu must be from 0 to 1 (the load over the failure load)");
      if (dperp[r] < 0.0) {
        cell_error(t, r, "retardation_perp_nm", "retardation is a magnitude and must be >= 0");
      }
      if (dpar[r] < 0.0) {
        cell_error(t, r, "retardation_par_nm", "retardation is a magnitude and must be >= 0");
      }
      if (lf[r] > p.fit_load_fraction_max) continue;
      p.steps.load_fraction.push_back(lf[r]);
      p.steps.retardation_perp_m.push_back(dperp[r] * 1e-9);
      p.steps.retardation_par_m.push_back(dpar[r] * 1e-9);
      p.steps.displacement_perp_m.push_back(uperp[r] * 1e-6);
      p.steps.displacement_par_m.push_back(upar[r] * 1e-6);
      p.source_rows.push_back(t.source_rows[r]);
    }
    if (p.steps.load_fraction.size() < 3) {
      throw InputError(fmt::format(
          "{}: {} load step(s) with load_fraction <= {} (photo_stress.fit_load_fraction_max at "
          "{}), at least 3 are needed to fit k1 and k2 with a confidence interval",
          p.csv.string(), p.steps.load_fraction.size(), p.fit_load_fraction_max,
          s.origin("fit_load_fraction_max")));
    }
    auto& q = p.parameters;
    q.coating_thickness_m = s.get_float("coating_thickness_um") * 1e-6;
    q.coating_thickness_sd_m = s.get_float("coating_thickness_sd_um") * 1e-6;
    q.strain_optic_coefficient = s.get_float("strain_optic_coefficient");
    q.grain_area = s.get_string("grain_area") == "cross_section" ? GrainArea::CrossSection
                                                                 : GrainArea::SphereSurface;
    q.fit_intercept = s.get_bool("fit_intercept");
    p.youngs_modulus_given = s.given("youngs_modulus_gpa");
    if (p.youngs_modulus_given) q.youngs_modulus_pa = s.get_float("youngs_modulus_gpa") * 1e9;
    p.poisson_ratio_given = s.given("poisson_ratio");
    if (p.poisson_ratio_given) q.poisson_ratio = s.get_float("poisson_ratio");
    p.porosity_given = s.given("porosity");
    if (p.porosity_given) q.porosity = s.get_float("porosity");
    p.coordination_number_given = s.given("coordination_number");
    if (p.coordination_number_given) q.coordination_number = s.get_float("coordination_number");
    p.grain_diameter_given = s.given("grain_diameter_um");
    if (p.grain_diameter_given) q.grain_diameter_m = s.get_float("grain_diameter_um") * 1e-6;
    in.photo_stress = std::move(p);
  }

  for (const auto& s : cfg.sections("compression_test")) {
    CompressionTestInput c;
    c.id = s.get_string("id");
    c.origin = entry_origin(s, lab_toml, {"id", "csv"});
    c.csv = resolve(lab_toml, s.get_string("csv"));
    c.options.confining_pressure_pa = s.get_float("confining_pressure_mpa") * 1e6;
    c.options.tangent_level = s.get_float("tangent_level");
    c.options.tangent_window = s.get_float("tangent_window");
    const io::CsvTable t = io::read_numeric_csv(c.csv, compression_csv_columns(), 3);
    for (double v : t.column("axial_stress_mpa")) c.axial_stress_pa.push_back(v * 1e6);
    c.axial_strain = t.column("axial_strain");
    c.lateral_strain = t.column("lateral_strain");
    for (std::size_t r = 0; r < t.rows(); ++r) {
      if (std::fabs(c.axial_strain[r]) >= 1.0) {
        cell_error(t, r, "axial_strain",
                   "strain must be a fraction (|strain| < 1), not percent or microstrain");
      }
      if (std::fabs(c.lateral_strain[r]) >= 1.0) {
        cell_error(t, r, "lateral_strain",
                   "strain must be a fraction (|strain| < 1), not percent or microstrain");
      }
    }
    // a lateral gauge that reads the same all along (a dead or unplugged gauge) gives a
    // Poisson's ratio of "-0.0" that looks like a measurement
    if (std::all_of(c.lateral_strain.begin(), c.lateral_strain.end(),
                    [&](double v) { return v == c.lateral_strain.front(); }))
      throw InputError(fmt::format(
          "{} (compression_test '{}' at {}): lateral_strain is {:g} in every row: a dead or "
          "unplugged lateral gauge? (Poisson's ratio and the volumetric strain need it)",
          c.csv.string(), c.id, c.origin, c.lateral_strain.front()));
    IsrmResult reduced;
    try {
      reduced =
          reduce_compression_curve(c.axial_stress_pa, c.axial_strain, c.lateral_strain, c.options);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{} (compression_test '{}' at {}): {}", c.csv.string(), c.id,
                                   c.origin, e.what()));
    }
    // A curve that stops before failure has its largest stress at (or next to) its end: its
    // "peak" is a lower bound, and the UCS, the tangent E at 50 % of it and the Mohr-Coulomb
    // friction from it are all wrong while looking like results. A peak needs the stress to
    // fall after it by kMinPostPeakDrop of the peak deviator stress.
    constexpr double kMinPostPeakDrop = 0.02;
    if (!reduced.post_peak_drop_fraction || *reduced.post_peak_drop_fraction < kMinPostPeakDrop) {
      throw InputError(fmt::format(
          "{} (compression_test '{}' at {}): the curve has no peak: its largest stress, {:.4g} "
          "MPa, is at data row {} of {} and the stress does not fall by {:g} % of it afterwards "
          "(the test stopped before failure?); its peak would be a lower bound of the "
          "strength, not a strength. Give the whole curve, through the peak",
          c.csv.string(), c.id, c.origin, reduced.peak_axial_stress_pa * 1e-6,
          reduced.peak_index + 1, c.axial_stress_pa.size(), 100 * kMinPostPeakDrop));
    }
    in.compression_tests.push_back(std::move(c));
  }

  for (const auto& s : cfg.sections("triaxial_peak")) {
    TriaxialPeakInput p;
    p.id = s.get_string("id");
    p.origin = entry_origin(s, lab_toml, {"confining_pressure_mpa", "peak_axial_stress_mpa"});
    p.confining_pressure_pa = s.get_float("confining_pressure_mpa") * 1e6;
    p.peak_axial_stress_pa = s.get_float("peak_axial_stress_mpa") * 1e6;
    if (!(p.peak_axial_stress_pa > p.confining_pressure_pa)) {
      throw InputError(fmt::format(
          "{}: triaxial_peak '{}': peak axial stress {} MPa is not above the confining pressure "
          "{} MPa",
          p.origin, p.id, p.peak_axial_stress_pa / 1e6, p.confining_pressure_pa / 1e6));
    }
    in.triaxial_peaks.push_back(p);
  }

  if (in.ultrasound.empty() && in.petrophysics.empty() && !in.photo_stress &&
      in.compression_tests.empty() && in.triaxial_peaks.empty()) {
    throw InputError(fmt::format(
        "{}: no measurements: give at least one of [[ultrasound.sample]], "
        "[[petrophysics.sample]], [photo_stress], [[compression_test]], [[triaxial_peak]]",
        file));
  }
  return in;
}

}  // namespace arenite::lab
