// calibrate/calibration.cpp — see calibration.hpp. Method: docs/calibration.md; equations:
// docs/physics.md, "Calibration".
#include "arenite/calibrate/calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "arenite/calibrate/simulation_runner.hpp"
#include "arenite/io/atomic_file.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "arenite/lab_tests/ucs_triaxial.hpp"
#include "arenite/report/gnuplot.hpp"

namespace arenite::calibrate {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ParameterInfo {
  ParameterKind kind;
  const char* name;
  bool scale;  ///< a factor on material fields (else an absolute material value)
  double min_default, max_default, hard_max;
  const char* description;
};

const ParameterInfo kParameters[] = {
    {ParameterKind::ModulusScale, "modulus_scale", true, 0.1, 10.0, 1e4,
     "factor on contact_modulus_gpa and bond_modulus_gpa together"},
    {ParameterKind::StrengthScale, "strength_scale", true, 0.1, 10.0, 1e4,
     "factor on the bond normal and shear strength means and SDs together"},
    {ParameterKind::BondRadiusMultiplier, "bond_radius_multiplier", false, 0.3, 2.0, 2.0,
     "bond radius multiplier lambda-bar (absolute value)"},
    {ParameterKind::StiffnessRatio, "stiffness_ratio", false, 1.0, 5.0, 100.0,
     "contact and bond stiffness ratio K = kn/ks (absolute value; free it only if K was not "
     "measured)"},
};

const ParameterInfo& info(ParameterKind k) {
  for (const auto& p : kParameters)
    if (p.kind == k) return p;
  throw std::logic_error("unknown parameter kind");
}

struct UcsTargetInfo {
  const char* name;
  const char* result_key;
  const char* unit;
  const char* description;
};
const UcsTargetInfo kUcsTargets[] = {
    {"ucs_mpa", "peak_axial_stress_mpa", "MPa",
     "uniaxial compressive strength (UCS peak axial stress)"},
    {"youngs_modulus_gpa", "youngs_modulus_gpa", "GPa",
     "Young's modulus (tangent at 50 % of the UCS peak)"},
    {"poisson_ratio", "poisson_ratio", "", "Poisson's ratio (UCS test, same points as E)"},
};

/// The tensile strength targets: one test each (tensile.hpp), results.tensile_strength_mpa.
struct TensileTargetInfo {
  const char* name;
  const char* test;        ///< test.type and the test's name
  const char* config_key;  ///< [calibration] key of its base run config
  const char* description;
};
const TensileTargetInfo kTensileTargets[] = {
    {"brazilian_tensile_strength_mpa", "brazilian", "brazilian_run_config",
     "Brazilian tensile strength 2P/(pi D t) at the peak load (test.type = \"brazilian\")"},
    {"direct_tension_strength_mpa", "direct_tension", "direct_tension_run_config",
     "direct tensile strength: peak pull over the section (test.type = \"direct_tension\")"},
};

double material_value(const model::Material& m, ParameterKind k) {
  switch (k) {
    case ParameterKind::BondRadiusMultiplier:
      return m.bond_radius_multiplier;
    case ParameterKind::StiffnessRatio:
      return m.stiffness_ratio;
    default:
      return 1.0;
  }
}

std::string toml_string(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + '"';
}

std::string toml_value(const json& v) {
  if (v.is_string()) return toml_string(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return fmt::format("{}", v.get<std::int64_t>());
  if (v.is_number()) {
    std::string s = fmt::format("{:.15g}", v.get<double>());
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  if (v.is_array()) {
    std::vector<std::string> parts;
    for (const auto& e : v) parts.push_back(toml_value(e));
    return fmt::format("[{}]", fmt::join(parts, ", "));
  }
  throw std::invalid_argument("toml_value: unsupported JSON value " + v.dump());
}

/// "material.key=value" for every key of the material (all of them: the run then uses
/// exactly this material whatever its config's [material] says).
std::vector<std::string> material_overrides(const model::Material& m) {
  std::vector<std::string> out;
  std::istringstream in(model::material_to_toml(m));
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (line.empty() || line[0] == '[' || eq == std::string::npos) continue;
    out.push_back("material." + line.substr(0, eq) + "=" + line.substr(eq + 3));
  }
  return out;
}

std::vector<std::string> run_overrides(const model::Material& m, const LabTestCase& t,
                                       double max_axial_strain) {
  auto o = material_overrides(m);
  o.push_back(fmt::format("sample.grains={}", t.grains));
  o.push_back(fmt::format("test.type=\"{}\"", t.type));
  o.insert(o.end(), t.extra_overrides.begin(), t.extra_overrides.end());
  o.push_back(
      fmt::format("test.confining_pressure_mpa={}", toml_value(json(t.confining_pressure_mpa))));
  if (max_axial_strain > 0)
    o.push_back(fmt::format("test.max_axial_strain={}", toml_value(json(max_axial_strain))));
  o.push_back("output.vtk=false");
  o.push_back("output.plots=false");
  o.push_back("output.progress=\"off\"");
  return o;
}

fs::path resolve(const fs::path& base, const std::string& p) {
  const fs::path q(p);
  return q.is_relative() ? base / q : q;
}

}  // namespace

io::Schema calibration_schema() {
  io::Schema s;
  {
    io::SectionSpec c;
    c.name = "calibration";
    c.required = true;
    c.description = "what to calibrate: fixed inputs, base run configs, resolution, budget";
    c.keys = {
        io::string_key("material", std::nullopt, {},
                       "material file with the fixed (measured) inputs, relative to this file",
                       true),
        io::string_key(
            "run_config", std::nullopt, {},
            "base `arenite run` config (UCS targets; also triaxial unless triaxial_run_config)",
            true),
        io::string_key("triaxial_run_config", "", {},
                       "base `arenite run` config for the triaxial targets (default: run_config)"),
        io::string_key("brazilian_run_config", "", {},
                       "base `arenite run` config for the Brazilian target (default: run_config's "
                       "specimen as a disc of its diameter D, thickness D/2, at its grain size)"),
        io::string_key("direct_tension_run_config", "", {},
                       "base `arenite run` config for the direct tension target (default: "
                       "run_config)"),
        io::integer_key("grains", 300, 50, 1e8,
                        "specimen resolution: sample.grains of every simulation (the Brazilian "
                        "disc: see brazilian_grains)"),
        io::integer_key("brazilian_grains", 0, 0, 1e8,
                        "sample.grains of the Brazilian runs; 0: grains times the disc's volume "
                        "over run_config's cylinder's (the same grain size), at least 50"),
        io::integer_key("max_simulations", 12, 1, 10000, "budget: `arenite run` processes at most"),
        io::integer_key("jobs", 2, 1, 64, "simulations run at once (each one thread)"),
        io::bool_key(
            "verify", true,
            "re-run run-<test>.toml with the written material.toml at the end (outside the "
            "budget)"),
    };
    s.sections.push_back(c);
  }
  {
    const SearchOptions d;
    io::SectionSpec c;
    c.name = "search";
    c.description = "search settings";
    c.keys = {
        io::string_key(
            "jacobian", "prior", {"prior", "probe"},
            "prior: E ∝ modulus scale, strengths ∝ strength scale, probe the rest; probe: probe "
            "every column"),
        io::float_key("probe_log_step", d.probe_log_step, 0.01, false, 1.0, false,
                      "finite-difference step in ln(parameter)"),
        io::float_key("max_log_step", d.max_log_step, 0.05, false, 5.0, false,
                      "trust region: largest step in ln(parameter)"),
        io::bool_key("sensitivity_probes", d.sensitivity_probes,
                     "once converged, probe each parameter around the optimum (inside the budget)"),
        io::string_key("fallback", "nelder_mead", {"nelder_mead", "bobyqa", "none"},
                       "derivative-free optimiser (NLopt) when the secant step stalls"),
        io::float_key(
            "conflict_tolerances", d.conflict_tolerances, 1.0, false, 1000.0, false,
            "stop early as conflicting when the measured linear model misses a target by this "
            "many tolerances"),
    };
    s.sections.push_back(c);
  }
  for (const auto& p : kParameters) {
    io::SectionSpec c;
    c.name = std::string("parameters.") + p.name;
    c.description = std::string("free parameter: ") + p.description;
    c.keys = {
        io::float_key("initial", p.scale ? std::optional<double>(1.0) : std::nullopt, 0.0, true,
                      p.hard_max, false,
                      p.scale ? "starting value (factor on the material file's values)"
                              : "starting value (default: the material file's)"),
        io::float_key("min", p.min_default, 0.0, true, p.hard_max, false, "lower bound"),
        io::float_key("max", p.max_default, 0.0, true, p.hard_max, false, "upper bound"),
    };
    s.sections.push_back(c);
  }
  for (const auto& t : kUcsTargets) {
    io::SectionSpec c;
    c.name = std::string("targets.") + t.name;
    c.description = std::string("target: ") + t.description;
    c.keys = {
        io::float_key("value", std::nullopt, 0.0, true,
                      std::string(t.name) == "poisson_ratio" ? 0.5 : 1e6,
                      std::string(t.name) == "poisson_ratio", "target value (lab result)", true),
        io::float_key("tolerance", 0.05, 0.0, true, 1.0, true,
                      "relative tolerance |sim/target - 1|"),
    };
    s.sections.push_back(c);
  }
  {
    io::SectionSpec c;
    c.name = "targets.triaxial";
    c.repeated = true;
    c.description = "target: peak deviator stress of a triaxial test at a confining pressure";
    c.keys = {
        io::float_key("confining_pressure_mpa", std::nullopt, 0.0, true, 1000.0, false,
                      "sigma3, MPa", true),
        io::float_key("peak_deviator_stress_mpa", std::nullopt, 0.0, true, 1e6, false,
                      "target peak q = sigma1 - sigma3, MPa", true),
        io::float_key("tolerance", 0.05, 0.0, true, 1.0, true, "relative tolerance"),
    };
    s.sections.push_back(c);
  }
  for (const auto& t : kTensileTargets) {
    io::SectionSpec c;
    c.name = std::string("targets.") + t.name;
    c.description = std::string("target: ") + t.description;
    c.keys = {io::float_key("value", std::nullopt, 0.0, true, 1e6, false,
                            "target tensile strength (lab result), MPa", true),
              io::float_key("tolerance", 0.05, 0.0, true, 1.0, true,
                            "relative tolerance |sim/target - 1|")};
    s.sections.push_back(c);
  }
  return s;
}

model::Material material_at(const CalibrationInputs& in, const std::vector<double>& params) {
  model::Material m = in.material;
  for (std::size_t j = 0; j < in.parameters.size(); ++j) {
    const double v = params.at(j);
    switch (in.parameters[j].kind) {
      case ParameterKind::ModulusScale:
        m.contact_modulus_pa = in.material.contact_modulus_pa * v;
        m.bond_modulus_pa = in.material.bond_modulus_pa * v;
        break;
      case ParameterKind::StrengthScale:
        m.bond_normal_strength_mean_pa = in.material.bond_normal_strength_mean_pa * v;
        m.bond_normal_strength_sd_pa = in.material.bond_normal_strength_sd_pa * v;
        m.bond_shear_strength_mean_pa = in.material.bond_shear_strength_mean_pa * v;
        m.bond_shear_strength_sd_pa = in.material.bond_shear_strength_sd_pa * v;
        break;
      case ParameterKind::BondRadiusMultiplier:
        m.bond_radius_multiplier = v;
        break;
      case ParameterKind::StiffnessRatio:
        m.stiffness_ratio = v;
        break;
    }
  }
  return m;
}

PriorJacobian prior_jacobian(const CalibrationInputs& in) {
  PriorJacobian p;
  const auto nt = static_cast<Eigen::Index>(in.targets.size());
  const auto np = static_cast<Eigen::Index>(in.parameters.size());
  p.values = Eigen::MatrixXd::Zero(nt, np);
  p.known.assign(in.parameters.size(), false);
  for (Eigen::Index j = 0; j < np; ++j) {
    const auto kind = in.parameters[static_cast<std::size_t>(j)].kind;
    if (in.probe_all) continue;
    if (kind == ParameterKind::ModulusScale) {
      p.known[static_cast<std::size_t>(j)] = true;
      for (Eigen::Index i = 0; i < nt; ++i)
        if (in.targets[static_cast<std::size_t>(i)].spec.name == "youngs_modulus_gpa")
          p.values(i, j) = 1.0;
    } else if (kind == ParameterKind::StrengthScale) {
      p.known[static_cast<std::size_t>(j)] = true;
      for (Eigen::Index i = 0; i < nt; ++i) {
        const auto& key = in.targets[static_cast<std::size_t>(i)].result_key;
        if (key == "peak_axial_stress_mpa" || key == "peak_deviator_stress_mpa" ||
            key == "tensile_strength_mpa")
          p.values(i, j) = 1.0;
      }
    }
  }
  // all stiffnesses ∝ modulus scale and all strengths ∝ strength scale: scaling both by
  // lambda scales every stress by lambda and leaves every strain unchanged (docs/physics.md,
  // "Calibration"), so UCS, E and the tensile strengths are homogeneous of degree 1, nu of
  // degree 0; a triaxial peak at a fixed sigma3 is not homogeneous
  Eigen::Index jm = -1, js = -1;
  for (Eigen::Index j = 0; j < np; ++j) {
    if (in.parameters[static_cast<std::size_t>(j)].kind == ParameterKind::ModulusScale) jm = j;
    if (in.parameters[static_cast<std::size_t>(j)].kind == ParameterKind::StrengthScale) js = j;
  }
  if (jm >= 0 && js >= 0 && !in.probe_all) {
    p.homogeneity_direction = Eigen::VectorXd::Zero(np);
    p.homogeneity_direction(jm) = p.homogeneity_direction(js) = 1.0;
    for (const auto& t : in.targets) {
      const bool ucs_test = in.tests[t.test].confining_pressure_mpa == 0;
      p.homogeneity_degree.push_back(!ucs_test ? NAN : t.result_key == "poisson_ratio" ? 0.0 : 1.0);
    }
  }
  return p;
}

CalibrationInputs read_calibration(const fs::path& file,
                                   const std::vector<std::string>& overrides) {
  const io::Config cfg = io::Config::load(file, calibration_schema(), overrides);
  CalibrationInputs in;
  in.file = file;
  const fs::path base = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const auto& c = cfg.section("calibration");

  // fixed inputs
  in.material_file = resolve(base, c.get_string("material"));
  if (!fs::is_regular_file(in.material_file)) {
    throw InputError(fmt::format("{}: calibration.material: '{}' is not a file",
                                 c.origin("material"), in.material_file.string()));
  }
  {
    io::Schema ms;
    ms.sections.push_back(model::material_schema());
    const io::Config mc = io::Config::load(in.material_file, ms);
    if (!mc.has_section("material"))
      throw InputError(fmt::format("{}: no [material] section", in.material_file.string()));
    in.material = model::material_from_config(mc.section("material"));
  }
  in.grains = c.get_int("grains");
  in.brazilian_grains = c.get_int("brazilian_grains");
  in.max_simulations = static_cast<int>(c.get_int("max_simulations"));
  in.jobs = static_cast<int>(c.get_int("jobs"));
  in.verify = c.get_bool("verify");

  // search settings
  if (cfg.has_section("search")) {
    const auto& s = cfg.section("search");
    in.probe_all = s.get_string("jacobian") == "probe";
    in.search.probe_log_step = s.get_float("probe_log_step");
    in.search.max_log_step = s.get_float("max_log_step");
    in.search.sensitivity_probes = s.get_bool("sensitivity_probes");
    const auto& f = s.get_string("fallback");
    in.search.fallback = f == "bobyqa" ? Fallback::Bobyqa
                         : f == "none" ? Fallback::None
                                       : Fallback::NelderMead;
    in.search.conflict_tolerances = s.get_float("conflict_tolerances");
  }

  // free parameters
  for (const auto& p : kParameters) {
    const std::string sec = std::string("parameters.") + p.name;
    if (!cfg.has_section(sec)) continue;
    const auto& ps = cfg.section(sec);
    FreeParameter fp{p.kind, {}};
    fp.spec.name = p.name;
    fp.spec.initial =
        ps.has("initial") ? ps.get_float("initial") : material_value(in.material, p.kind);
    fp.spec.lower = ps.get_float("min");
    fp.spec.upper = ps.get_float("max");
    if (!(fp.spec.lower < fp.spec.upper)) {
      throw InputError(fmt::format("{}: {}.min = {} must be below {}.max = {}", ps.origin("min"),
                                   sec, fp.spec.lower, sec, fp.spec.upper));
    }
    if (fp.spec.initial < fp.spec.lower || fp.spec.initial > fp.spec.upper) {
      throw InputError(
          fmt::format("{}: {}.initial = {} is outside its bounds (allowed: {} <= value <= {})",
                      ps.given("initial") ? ps.origin("initial") : in.material_file.string(), sec,
                      fp.spec.initial, fp.spec.lower, fp.spec.upper));
    }
    in.parameters.push_back(fp);
  }
  if (in.parameters.empty()) {
    throw InputError(
        fmt::format("{}: no free parameter: add at least one of [parameters.modulus_scale], "
                    "[parameters.strength_scale], [parameters.bond_radius_multiplier], "
                    "[parameters.stiffness_ratio]",
                    file.string()));
  }

  // targets and the lab tests they need
  const fs::path run_config = resolve(base, c.get_string("run_config"));
  const fs::path tx_config = c.get_string("triaxial_run_config").empty()
                                 ? run_config
                                 : resolve(base, c.get_string("triaxial_run_config"));
  bool ucs = false;
  for (const auto& t : kUcsTargets) {
    const std::string sec = std::string("targets.") + t.name;
    if (!cfg.has_section(sec)) continue;
    if (!ucs) {
      LabTestCase u;
      u.name = u.type = "ucs";
      u.base_config = run_config;
      u.config_key = "run_config";
      u.grains = in.grains;
      in.tests.push_back(u);
    }
    ucs = true;
    const auto& ts = cfg.section(sec);
    CalibrationTarget ct;
    ct.spec = {t.name, ts.get_float("value"), ts.get_float("tolerance")};
    ct.test = 0;
    ct.result_key = t.result_key;
    ct.unit = t.unit;
    ct.description = t.description;
    in.targets.push_back(ct);
  }
  std::set<double> pressures;
  for (const auto& ts : cfg.sections("targets.triaxial")) {
    const double s3 = ts.get_float("confining_pressure_mpa");
    if (!pressures.insert(s3).second) {
      throw InputError(fmt::format("{}: targets.triaxial.confining_pressure_mpa = {} appears twice",
                                   ts.origin("confining_pressure_mpa"), s3));
    }
    LabTestCase tx;
    tx.name = fmt::format("triaxial_{:g}mpa", s3);
    tx.type = "triaxial";
    tx.base_config = tx_config;
    tx.config_key =
        c.get_string("triaxial_run_config").empty() ? "run_config" : "triaxial_run_config";
    tx.confining_pressure_mpa = s3;
    tx.grains = in.grains;
    in.tests.push_back(tx);
    CalibrationTarget ct;
    ct.spec = {fmt::format("triaxial_{:g}mpa_peak_deviator_stress_mpa", s3),
               ts.get_float("peak_deviator_stress_mpa"), ts.get_float("tolerance")};
    ct.test = in.tests.size() - 1;
    ct.result_key = "peak_deviator_stress_mpa";
    ct.unit = "MPa";
    ct.description = fmt::format("peak deviator stress at sigma3 = {:g} MPa", s3);
    in.targets.push_back(ct);
  }
  for (const auto& t : kTensileTargets) {
    const std::string sec = std::string("targets.") + t.name;
    if (!cfg.has_section(sec)) continue;
    const auto& ts = cfg.section(sec);
    LabTestCase lt;
    lt.name = lt.type = t.test;
    lt.grains = in.grains;
    const bool own = !c.get_string(t.config_key).empty();
    lt.base_config = own ? resolve(base, c.get_string(t.config_key)) : run_config;
    lt.config_key = own ? t.config_key : "run_config";
    in.tests.push_back(lt);
    CalibrationTarget ct;
    ct.spec = {t.name, ts.get_float("value"), ts.get_float("tolerance")};
    ct.test = in.tests.size() - 1;
    ct.result_key = "tensile_strength_mpa";
    ct.unit = "MPa";
    ct.description = t.description;
    in.targets.push_back(ct);
  }
  if (in.targets.empty()) {
    throw InputError(
        fmt::format("{}: no target: add [targets.ucs_mpa], [targets.youngs_modulus_gpa], "
                    "[targets.poisson_ratio], [[targets.triaxial]], "
                    "[targets.brazilian_tensile_strength_mpa] or "
                    "[targets.direct_tension_strength_mpa]",
                    file.string()));
  }

  // every parameter bound must give a possible material
  std::vector<double> x0;
  for (const auto& p : in.parameters) x0.push_back(p.spec.initial);
  for (std::size_t j = 0; j < in.parameters.size(); ++j) {
    for (const double v : {in.parameters[j].spec.lower, in.parameters[j].spec.upper}) {
      auto x = x0;
      x[j] = v;
      try {
        material_at(in, x).validate();
      } catch (const std::invalid_argument& e) {
        const std::string sec = std::string("parameters.") + in.parameters[j].spec.name;
        const auto& ps = cfg.section(sec);
        const char* key = v == in.parameters[j].spec.lower ? "min" : "max";
        throw InputError(fmt::format("{}: {}.{} = {} makes the material impossible ({})",
                                     ps.given(key) ? ps.origin(key) : file.string(), sec, key, v,
                                     e.what()));
      }
    }
  }

  // the base run configs, through `arenite run`'s own parser, at the starting point
  for (auto& t : in.tests) {
    if (!fs::is_regular_file(t.base_config)) {
      throw InputError(fmt::format("{}: calibration.{}: '{}' is not a file", c.origin(t.config_key),
                                   t.config_key, t.base_config.string()));
    }
    if (t.type == "brazilian") {
      // the disc: brazilian_run_config, run_config when it is a Brazilian run config itself,
      // else run_config's specimen as a disc of the cylinder's diameter D and thickness D/2
      // (ISRM: t ≈ R); without brazilian_grains, at the cylinder's grain size
      const auto mat = material_overrides(material_at(in, x0));
      const auto cyl = lab_tests::parse_run_config(run_config, mat);
      const bool from_cylinder = t.config_key == "run_config" && cyl.test_type != "brazilian";
      const double d = cyl.sample_diameter_m;
      if (from_cylinder) {
        if (!cyl.specimen_dir.empty())
          throw InputError(fmt::format(
              "{}: [targets.brazilian_tensile_strength_mpa] needs a disc, but run_config '{}' "
              "loads the saved specimen '{}' (test.specimen_dir): set "
              "calibration.brazilian_run_config to a Brazilian run config "
              "(examples/brazilian.toml)",
              cfg.section("targets.brazilian_tensile_strength_mpa").origin("value"),
              run_config.string(), cyl.specimen_dir));
        t.extra_overrides = {
            "sample.geometry=\"brazilian\"",
            fmt::format("sample.thickness_mm={}", toml_value(json(0.5 * d * 1e3)))};
      }
      if (in.brazilian_grains > 0) {
        t.grains = in.brazilian_grains;
      } else if (cyl.test_type != "brazilian") {
        auto o = mat;
        o.push_back("test.type=\"brazilian\"");
        o.insert(o.end(), t.extra_overrides.begin(), t.extra_overrides.end());
        const auto disc = lab_tests::parse_run_config(t.base_config, o);
        const auto& sj = disc.config_json["sample"];
        const double thickness = (sj.contains("thickness_mm") && sj["thickness_mm"].is_number()
                                      ? sj["thickness_mm"].get<double>()
                                      : 19.0) *
                                 1e-3;
        const double share = disc.sample_diameter_m * disc.sample_diameter_m * thickness /
                             (d * d * cyl.sample_height_m);
        t.grains = std::max<std::int64_t>(50, std::llround(static_cast<double>(in.grains) * share));
      }
    }
    const auto ri =
        lab_tests::parse_run_config(t.base_config, run_overrides(material_at(in, x0), t, 0.0));
    if (t.tensile()) {
      const auto& tj = ri.config_json["test"];
      t.base_max_axial_strain = tj.value("max_axial_strain", 0.03);
    } else {
      t.base_max_axial_strain = lab_tests::compression_options(ri).max_axial_strain;
    }
  }

  // budget
  const auto prior = prior_jacobian(in);
  const auto unknown = static_cast<int>(std::count(prior.known.begin(), prior.known.end(), false));
  const int per_eval = static_cast<int>(in.tests.size());
  if ((1 + unknown) * per_eval > in.max_simulations) {
    throw InputError(fmt::format(
        "{}: calibration.max_simulations = {} cannot cover the first batch: the start and {} "
        "probe(s), {} simulation(s) each = {} (allowed: >= {})",
        c.origin("max_simulations"), in.max_simulations, unknown, per_eval,
        (1 + unknown) * per_eval, (1 + unknown) * per_eval));
  }
  in.search.max_evaluations = in.max_simulations / per_eval;
  return in;
}

namespace {

struct SimRecord {
  int sim = 0;  ///< 1-based
  int evaluation = 0;
  std::string role, test;
  std::vector<double> params;
  double max_axial_strain = 0;
  SimulationOutcome outcome;
  std::string status;  ///< "ok", "failed: ...", "peak not reached: re-run as sim N"
  fs::path run_dir;
  bool superseded = false;
};

double result_number(const json& summary, const std::string& key) {
  if (!summary.is_object() || !summary.contains("results")) return NAN;
  const auto& r = summary["results"];
  if (!r.contains(key) || !r[key].is_number()) return NAN;
  return r[key].get<double>();
}

bool peak_not_reached(const json& summary) {
  if (!summary.is_object() || !summary.contains("results")) return false;
  const auto& r = summary["results"];
  const std::string reason = r.value("stop_reason", "");
  if (r.contains("peak_reached") && r["peak_reached"].is_boolean())  // the tensile tests
    return reason.find("max_axial_strain") != std::string::npos && !r["peak_reached"].get<bool>();
  const double at_peak = result_number(summary, "axial_strain_at_peak");
  const double final_strain = result_number(summary, "final_axial_strain");
  return reason.find("max_axial_strain") != std::string::npos && std::isfinite(at_peak) &&
         std::isfinite(final_strain) && at_peak >= 0.9 * final_strain;
}

std::string fmt_value(double v) {
  return std::isfinite(v) ? fmt::format("{:.4g}", v) : "n/a";
}
std::string fmt_pct(double v) {
  return std::isfinite(v) ? fmt::format("{:+.2f} %", 100 * v) : "n/a";
}

class Calibration {
 public:
  Calibration(const CalibrationInputs& in, fs::path out, fs::path exe)
      : in_(in), out_(std::move(out)), exe_(std::move(exe)) {}

  int run();

 private:
  const CalibrationInputs& in_;
  fs::path out_, exe_;
  std::vector<SimRecord> sims_;
  std::vector<Evaluation> evals_;
  int eval_counter_ = 0;
  struct PeakRef {
    double strain = 0, modulus = 1, strength = 1;
  };
  std::map<std::size_t, PeakRef> peak_ref_;
  SearchResult result_;
  json verification_ = json::array();
  std::string status_ = "running";

  double factor(const std::vector<double>& p, ParameterKind k) const {
    for (std::size_t j = 0; j < in_.parameters.size(); ++j)
      if (in_.parameters[j].kind == k) return p[j];
    return 1.0;
  }
  double max_strain_for(std::size_t test, const std::vector<double>& p) const {
    const auto& t = in_.tests[test];
    const double m = factor(p, ParameterKind::ModulusScale),
                 s = factor(p, ParameterKind::StrengthScale);
    double guess = t.base_max_axial_strain * std::max(1.0, s / m);
    if (auto it = peak_ref_.find(test); it != peak_ref_.end()) {
      const double pred = it->second.strain * (s / it->second.strength) / (m / it->second.modulus);
      guess = std::max(t.base_max_axial_strain, 3 * pred);
    }
    return std::min(0.5, guess);
  }
  std::string params_text(const std::vector<double>& p) const {
    std::vector<std::string> parts;
    for (std::size_t j = 0; j < p.size(); ++j)
      parts.push_back(fmt::format("{}={:.4g}", in_.parameters[j].spec.name, p[j]));
    return fmt::format("{}", fmt::join(parts, " "));
  }

  std::vector<TargetValues> evaluate(const std::vector<std::vector<double>>& pts,
                                     const std::vector<std::string>& roles);
  SimulationJob job_for(int sim, std::size_t test, const std::vector<double>& p,
                        double max_strain) const;
  void write_progress_json();
  json to_json() const;
  void write_outputs(int exit_code);
  void write_csv() const;
  void write_plot(json& notes) const;
  void write_report(const json& j) const;
  std::string run_config_text(const LabTestCase& t) const;
  void verify();
};

SimulationJob Calibration::job_for(int sim, std::size_t test, const std::vector<double>& p,
                                   double max_strain) const {
  const auto& t = in_.tests[test];
  SimulationJob j;
  const std::string tag = fmt::format("sim_{:03d}_{}", sim, t.name);
  j.label = tag;
  j.config = fs::absolute(t.base_config);
  j.overrides = run_overrides(material_at(in_, p), t, max_strain);
  j.out_dir = out_ / "runs" / tag;
  j.log_file = out_ / "runs" / (tag + ".log");
  return j;
}

std::vector<TargetValues> Calibration::evaluate(const std::vector<std::vector<double>>& pts,
                                                const std::vector<std::string>& roles) {
  const std::size_t nt = in_.tests.size();
  const int needed = static_cast<int>(pts.size() * nt);
  if (static_cast<int>(sims_.size()) + needed > in_.max_simulations)
    throw BudgetExhausted("simulation budget spent");
  std::vector<SimulationJob> jobs;
  std::vector<std::size_t> rec;  // sims_ index per job
  for (std::size_t k = 0; k < pts.size(); ++k) {
    for (std::size_t t = 0; t < nt; ++t) {
      SimRecord r;
      r.sim = static_cast<int>(sims_.size()) + 1;
      r.evaluation = eval_counter_ + static_cast<int>(k);
      r.role = roles[k];
      r.test = in_.tests[t].name;
      r.params = pts[k];
      r.max_axial_strain = max_strain_for(t, pts[k]);
      jobs.push_back(job_for(r.sim, t, pts[k], r.max_axial_strain));
      r.run_dir = jobs.back().out_dir;
      rec.push_back(sims_.size());
      sims_.push_back(r);
    }
  }
  auto report = [&](const SimRecord& r) {
    const auto& s = r.outcome.summary;
    std::fprintf(stderr, "calibrate: sim %d/%d (evaluation %d, %s, %s) %s -> %s [%.1f s]\n", r.sim,
                 in_.max_simulations, r.evaluation + 1, r.role.c_str(), r.test.c_str(),
                 params_text(r.params).c_str(),
                 r.status != "ok" ? r.status.c_str()
                 : std::isfinite(result_number(s, "tensile_strength_mpa"))
                     ? fmt::format("tensile strength {} MPa, peak load {} N",
                                   fmt_value(result_number(s, "tensile_strength_mpa")),
                                   fmt_value(result_number(s, "peak_load_n")))
                           .c_str()
                     : fmt::format("peak axial {} MPa, peak q {} MPa, E {} GPa, nu {}",
                                   fmt_value(result_number(s, "peak_axial_stress_mpa")),
                                   fmt_value(result_number(s, "peak_deviator_stress_mpa")),
                                   fmt_value(result_number(s, "youngs_modulus_gpa")),
                                   fmt_value(result_number(s, "poisson_ratio")))
                           .c_str(),
                 r.outcome.wall_s);
  };
  auto finish_job = [&](std::size_t i, const SimulationOutcome& o) {
    SimRecord& r = sims_[rec[i]];
    r.outcome = o;
    r.status = o.error.empty() ? "ok" : "failed: " + o.error;
    if (r.status == "ok" && peak_not_reached(o.summary)) r.status = "peak not reached";
    report(r);
  };
  run_simulations(exe_, jobs, in_.jobs, finish_job);

  // runs that hit max_axial_strain before the peak: re-run with a larger strain limit
  for (std::size_t i = 0; i < rec.size(); ++i) {
    std::size_t cur = rec[i];
    while (sims_[cur].status == "peak not reached") {
      const double next_strain = std::min(0.5, 3 * sims_[cur].max_axial_strain);
      if (next_strain <= sims_[cur].max_axial_strain ||
          static_cast<int>(sims_.size()) + 1 > in_.max_simulations) {
        sims_[cur].status = "peak not reached (no re-run: strain limit or budget)";
        break;
      }
      SimRecord r = sims_[cur];
      r.sim = static_cast<int>(sims_.size()) + 1;
      r.role += " (re-run)";
      r.max_axial_strain = next_strain;
      const std::size_t t = i % nt;
      const SimulationJob j = job_for(r.sim, t, r.params, next_strain);
      r.run_dir = j.out_dir;
      sims_[cur].superseded = true;
      sims_[cur].status = fmt::format("peak not reached: re-run as sim {}", r.sim);
      sims_.push_back(r);
      cur = sims_.size() - 1;
      rec[i] = cur;
      run_simulations(exe_, {j}, 1, [&](std::size_t, const SimulationOutcome& o) {
        SimRecord& rr = sims_[cur];
        rr.outcome = o;
        rr.status = o.error.empty() ? "ok" : "failed: " + o.error;
        if (rr.status == "ok" && peak_not_reached(o.summary)) rr.status = "peak not reached";
        report(rr);
      });
    }
  }

  std::vector<TargetValues> values(pts.size(), TargetValues(in_.targets.size(), NAN));
  for (std::size_t k = 0; k < pts.size(); ++k) {
    for (std::size_t i = 0; i < in_.targets.size(); ++i) {
      const auto& tg = in_.targets[i];
      const SimRecord& r = sims_[rec[k * nt + tg.test]];
      if (r.status == "ok") values[k][i] = result_number(r.outcome.summary, tg.result_key);
    }
    for (std::size_t t = 0; t < nt; ++t) {
      const SimRecord& r = sims_[rec[k * nt + t]];
      const double eps = result_number(
          r.outcome.summary, in_.tests[t].tensile() ? "strain_at_peak" : "axial_strain_at_peak");
      if (r.status == "ok" && std::isfinite(eps) && eps > 0)
        peak_ref_[t] = {eps, factor(r.params, ParameterKind::ModulusScale),
                        factor(r.params, ParameterKind::StrengthScale)};
    }
  }
  eval_counter_ += static_cast<int>(pts.size());
  return values;
}

json Calibration::to_json() const {
  json j;
  j["tool"] = "arenite calibrate";
  j["version"] = ARENITE_VERSION;
  j["calibration_file"] = fs::absolute(in_.file).string();
  j["material_file"] = fs::absolute(in_.material_file).string();
  j["status"] = status_;
  j["grains"] = in_.grains;
  j["max_simulations"] = in_.max_simulations;
  j["jobs"] = in_.jobs;
  j["simulations"] = sims_.size();
  json params = json::array();
  for (std::size_t p = 0; p < in_.parameters.size(); ++p) {
    const auto& fp = in_.parameters[p];
    json e{{"name", fp.spec.name},
           {"description", info(fp.kind).description},
           {"initial", fp.spec.initial},
           {"min", fp.spec.lower},
           {"max", fp.spec.upper}};
    if (result_.best >= 0)
      e["best"] = result_.evaluations[static_cast<std::size_t>(result_.best)].params[p];
    params.push_back(e);
  }
  j["parameters"] = params;
  json targets = json::array();
  for (const auto& t : in_.targets)
    targets.push_back({{"name", t.spec.name},
                       {"value", t.spec.value},
                       {"unit", t.unit},
                       {"tolerance", t.spec.tolerance},
                       {"test", in_.tests[t.test].name},
                       {"summary_key", "results." + t.result_key},
                       {"description", t.description}});
  j["targets"] = targets;
  json tests = json::array();
  for (const auto& t : in_.tests)
    tests.push_back({{"name", t.name},
                     {"base_config", fs::absolute(t.base_config).string()},
                     {"confining_pressure_mpa", t.confining_pressure_mpa}});
  j["tests"] = tests;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(); };
  json iters = json::array();
  for (const auto& r : sims_) {
    json e;
    e["simulation"] = r.sim;
    e["evaluation"] = r.evaluation + 1;
    e["role"] = r.role;
    e["test"] = r.test;
    json p;
    for (std::size_t k = 0; k < r.params.size(); ++k) p[in_.parameters[k].spec.name] = r.params[k];
    e["parameters"] = p;
    e["max_axial_strain"] = r.max_axial_strain;
    json res;
    for (const char* key : {"peak_axial_stress_mpa", "peak_deviator_stress_mpa",
                            "youngs_modulus_gpa", "poisson_ratio", "axial_strain_at_peak",
                            "final_axial_strain", "tensile_strength_mpa", "strain_at_peak"})
      res[key] = num(result_number(r.outcome.summary, key));
    if (r.outcome.summary.is_object() && r.outcome.summary.contains("results"))
      res["stop_reason"] = r.outcome.summary["results"].value("stop_reason", "");
    e["results"] = res;
    json errs = json::object();
    for (const auto& t : in_.targets) {
      if (in_.tests[t.test].name != r.test) continue;
      const double v = r.status == "ok" ? result_number(r.outcome.summary, t.result_key) : NAN;
      errs[t.spec.name] = num(v / t.spec.value - 1);
    }
    e["relative_errors"] = errs;
    e["status"] = r.status;
    e["superseded"] = r.superseded;
    e["exit_code"] = r.outcome.exit_code;
    e["wall_s"] = r.outcome.wall_s;
    e["run_dir"] = fs::relative(r.run_dir, out_).string();
    iters.push_back(e);
  }
  j["iterations"] = iters;
  json evs = json::array();
  for (const auto& ev : (result_.evaluations.empty() ? evals_ : result_.evaluations)) {
    json e{{"evaluation", ev.index + 1},
           {"role", ev.role},
           {"ok", ev.ok},
           {"within_tolerance", ev.within_tolerance}};
    json p, v, re;
    for (std::size_t k = 0; k < ev.params.size(); ++k)
      p[in_.parameters[k].spec.name] = ev.params[k];
    for (std::size_t k = 0; k < ev.values.size(); ++k) {
      v[in_.targets[k].spec.name] = num(ev.values[k]);
      re[in_.targets[k].spec.name] = num(ev.relative_errors[k]);
    }
    e["parameters"] = p;
    e["values"] = v;
    e["relative_errors"] = re;
    e["cost"] = num(ev.cost);
    evs.push_back(e);
  }
  j["evaluations"] = evs;
  if (result_.best >= 0) {
    const auto& b = result_.evaluations[static_cast<std::size_t>(result_.best)];
    j["best_evaluation"] = b.index + 1;
    json fe, fv;
    for (std::size_t k = 0; k < in_.targets.size(); ++k) {
      fe[in_.targets[k].spec.name] = num(b.relative_errors[k]);
      fv[in_.targets[k].spec.name] = num(b.values[k]);
    }
    j["final_errors"] = fe;
    j["final_values"] = fv;
    j["evaluations_to_converge"] = result_.converged_at > 0 ? json(result_.converged_at) : json();
    int sims_to_converge = 0;
    for (const auto& r : sims_)
      if (result_.converged_at > 0 && r.evaluation < result_.converged_at)
        sims_to_converge = std::max(sims_to_converge, r.sim);
    j["simulations_to_converge"] = result_.converged_at > 0 ? json(sims_to_converge) : json();
    json sens;
    sens["source"] = result_.sensitivity_source;
    sens["definition"] = "d ln(target) / d ln(parameter) around the best point";
    json rows = json::array();
    for (Eigen::Index i = 0; i < result_.sensitivity.rows(); ++i) {
      json row;
      row["target"] = in_.targets[static_cast<std::size_t>(i)].spec.name;
      for (Eigen::Index k = 0; k < result_.sensitivity.cols(); ++k)
        row[in_.parameters[static_cast<std::size_t>(k)].spec.name] = result_.sensitivity(i, k);
      rows.push_back(row);
    }
    sens["matrix"] = rows;
    j["sensitivity"] = sens;
    const auto& a = result_.analysis;
    json la;
    la["rank"] = a.rank;
    la["feasible"] = a.feasible();
    json pr, un, uc;
    for (std::size_t k = 0; k < in_.targets.size() && k < a.unmet.size(); ++k) {
      pr[in_.targets[k].spec.name] = a.predicted_relative_errors[k];
      un[in_.targets[k].spec.name] = a.unmet[k];
      uc[in_.targets[k].spec.name] = a.uncontrolled[k];
    }
    la["predicted_best_relative_errors"] = pr;
    la["unmet"] = un;
    la["uncontrolled"] = uc;
    json ab;
    for (std::size_t k = 0; k < in_.parameters.size() && k < a.at_bound.size(); ++k)
      ab[in_.parameters[k].spec.name] = a.at_bound[k];
    la["parameter_at_bound"] = ab;
    la["description"] = a.describe(
        [&] {
          std::vector<ParameterSpec> ps;
          for (const auto& p : in_.parameters) ps.push_back(p.spec);
          return ps;
        }(),
        [&] {
          std::vector<TargetSpec> ts;
          for (const auto& t : in_.targets) ts.push_back(t.spec);
          return ts;
        }());
    j["linear_analysis"] = la;
    std::vector<std::string> conflicting;
    for (std::size_t k = 0; k < a.unmet.size(); ++k)
      if (a.unmet[k]) conflicting.push_back(in_.targets[k].spec.name);
    j["conflicting_targets"] = status_ == "conflicting targets" ? json(conflicting) : json::array();
    j["used_fallback"] = result_.used_fallback;
  }
  j["message"] = result_.message;
  j["verification"] = verification_;
  return j;
}

void Calibration::write_progress_json() {
  io::write_file_atomic(out_ / "calibration.json", to_json().dump(2) + "\n");
}

void Calibration::write_csv() const {
  std::vector<std::string> header{"simulation", "evaluation", "role", "test"};
  for (const auto& p : in_.parameters) header.push_back(p.spec.name);
  for (const char* k : {"max_axial_strain", "peak_axial_stress_mpa", "peak_deviator_stress_mpa",
                        "youngs_modulus_gpa", "poisson_ratio", "axial_strain_at_peak",
                        "tensile_strength_mpa", "strain_at_peak"})
    header.push_back(k);
  for (const auto& t : in_.targets) header.push_back(t.spec.name + "_relative_error");
  for (const char* k : {"exit_code", "wall_s", "status", "run_dir"}) header.push_back(k);
  std::string out = fmt::format("{}\n", fmt::join(header, ","));
  auto csvnum = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string();
  };
  auto quote = [](const std::string& s) {
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  for (const auto& r : sims_) {
    std::vector<std::string> row{std::to_string(r.sim), std::to_string(r.evaluation + 1),
                                 quote(r.role), r.test};
    for (double p : r.params) row.push_back(csvnum(p));
    row.push_back(csvnum(r.max_axial_strain));
    for (const char* k :
         {"peak_axial_stress_mpa", "peak_deviator_stress_mpa", "youngs_modulus_gpa",
          "poisson_ratio", "axial_strain_at_peak", "tensile_strength_mpa", "strain_at_peak"})
      row.push_back(csvnum(result_number(r.outcome.summary, k)));
    for (const auto& t : in_.targets) {
      const bool mine = in_.tests[t.test].name == r.test && r.status == "ok";
      row.push_back(mine ? csvnum(result_number(r.outcome.summary, t.result_key) / t.spec.value - 1)
                         : "");
    }
    row.push_back(std::to_string(r.outcome.exit_code));
    row.push_back(csvnum(r.outcome.wall_s));
    row.push_back(quote(r.status));
    row.push_back(quote(fs::relative(r.run_dir, out_).string()));
    out += fmt::format("{}\n", fmt::join(row, ","));
  }
  io::write_file_atomic(out_ / "iterations.csv", out);
}

void Calibration::write_plot(json& notes) const {
  if (!report::gnuplot_available()) {
    notes.push_back("plots/convergence.png not written: gnuplot (pngcairo) is not available");
    return;
  }
  std::vector<report::DataBlock> blocks;
  std::vector<std::string> plots;
  for (std::size_t i = 0; i < in_.targets.size(); ++i) {
    // the search path as lines, the sensitivity probes around the optimum as open points
    std::vector<double> x, y, px, py;
    for (const auto& e : result_.evaluations) {
      if (!std::isfinite(e.relative_errors[i])) continue;
      const double err = std::max(1e-4, 100 * std::abs(e.relative_errors[i]));
      (e.role == "sensitivity" ? px : x).push_back(e.index + 1);
      (e.role == "sensitivity" ? py : y).push_back(err);
    }
    const std::string name = report::gnuplot_quote(in_.targets[i].spec.name);
    if (!x.empty()) {
      blocks.push_back({fmt::format("t{}", i), {x, y}});
      plots.push_back(fmt::format("$t{} using 1:2 with linespoints lw 2 pt 7 lc {} title \"{}\"", i,
                                  i + 1, name));
    }
    if (!px.empty()) {
      blocks.push_back({fmt::format("p{}", i), {px, py}});
      plots.push_back(fmt::format(
          "$p{} using 1:2 with points pt 6 ps 1.5 lc {} title \"{} (sensitivity probes)\"", i,
          i + 1, name));
    }
    plots.push_back(fmt::format("{} with lines dt 2 lc {} title \"{} tolerance\"",
                                100 * in_.targets[i].spec.tolerance, i + 1, name));
  }
  if (blocks.empty()) {
    notes.push_back("plots/convergence.png not written: no evaluation gave a result");
    return;
  }
  const std::string body = fmt::format(
      "set title \"arenite calibrate: {} ({} evaluations)\" noenhanced\n"
      "set xlabel \"evaluation\"\nset ylabel \"|relative error| (%)\"\nset logscale y\nset grid\n"
      "set key outside right noenhanced\nset xrange [0.5:{}]\nset xtics 1\nplot {}\n",
      status_, result_.evaluations.size(), result_.evaluations.size() + 0.5,
      fmt::join(plots, ", "));
  try {
    fs::create_directories(out_ / "plots");
    report::render_png(out_ / "plots" / "convergence.png", blocks, body, "1000,600");
  } catch (const std::exception& e) {
    notes.push_back(std::string("plots/convergence.png not written: ") + e.what());
  }
}

std::string Calibration::run_config_text(const LabTestCase& t) const {
  const auto& best = result_.evaluations[static_cast<std::size_t>(result_.best)];
  // the effective base config with this calibration's settings, through `arenite run`'s parser
  auto overrides = run_overrides(material_at(in_, best.params), t,
                                 max_strain_for(&t - in_.tests.data(), best.params));
  const auto ri = lab_tests::parse_run_config(t.base_config, overrides);
  std::string out = fmt::format(
      "# {} — written by `arenite calibrate {}`: the base config {} with the calibration's "
      "settings,\n"
      "# reading the calibrated material.toml beside it.   arenite run {} --out "
      "DIR\n\n[material]\nfile = "
      "\"material.toml\"\n",
      "run-" + t.name + ".toml", in_.file.string(), t.base_config.string(),
      (out_ / ("run-" + t.name + ".toml")).string());
  const fs::path base_dir =
      t.base_config.has_parent_path() ? t.base_config.parent_path() : fs::path(".");
  for (const auto& [section, keys] : ri.config_json.items()) {
    if (section == "material" || !keys.is_object()) continue;
    out += fmt::format("\n[{}]\n", section);
    for (const auto& [k, v] : keys.items()) {
      json value = v;
      if (section == "test" && (k == "specimen_dir" || k == "lab_curve") && v.is_string() &&
          !v.get<std::string>().empty())
        value = fs::absolute(resolve(base_dir, v.get<std::string>())).string();
      out += fmt::format("{} = {}\n", k, toml_value(value));
    }
  }
  return out;
}

void Calibration::verify() {
  std::vector<SimulationJob> jobs;
  for (const auto& t : in_.tests) {
    SimulationJob j;
    j.label = "verify_" + t.name;
    j.config = out_ / ("run-" + t.name + ".toml");
    j.out_dir = out_ / "verify" / t.name;
    j.log_file = out_ / "verify" / (t.name + ".log");
    jobs.push_back(j);
  }
  const auto& best = result_.evaluations[static_cast<std::size_t>(result_.best)];
  const auto outcomes =
      run_simulations(exe_, jobs, in_.jobs, [&](std::size_t i, const SimulationOutcome& o) {
        std::fprintf(stderr, "calibrate: verification %s: %s [%.1f s]\n", in_.tests[i].name.c_str(),
                     o.error.empty() ? "done" : o.error.c_str(), o.wall_s);
      });
  for (std::size_t i = 0; i < in_.targets.size(); ++i) {
    const auto& t = in_.targets[i];
    const auto& o = outcomes[t.test];
    const double v = o.error.empty() ? result_number(o.summary, t.result_key) : NAN;
    const double rel = v / t.spec.value - 1;
    verification_.push_back(
        {{"target", t.spec.name},
         {"command", fmt::format("arenite run {} --out {}", jobs[t.test].config.string(),
                                 jobs[t.test].out_dir.string())},
         {"value", std::isfinite(v) ? json(v) : json()},
         {"relative_error", std::isfinite(rel) ? json(rel) : json()},
         {"within_tolerance", std::isfinite(rel) && std::abs(rel) <= t.spec.tolerance},
         {"best_simulation_value", std::isfinite(best.values[i]) ? json(best.values[i]) : json()},
         {"exit_code", o.exit_code}});
  }
}

void Calibration::write_report(const json& j) const {
  std::string md = "# Calibration report (`arenite calibrate`)\n\n";
  md += fmt::format(
      "- calibration file: `{}`\n- fixed inputs: `{}`\n- resolution: sample.grains = {}\n",
      in_.file.string(), in_.material_file.string(), in_.grains);
  md += fmt::format("- **status: {}** — {}\n", status_, result_.message);
  md += fmt::format("- simulations: {} of at most {} (jobs at once: {}); evaluations: {}",
                    sims_.size(), in_.max_simulations, in_.jobs, result_.evaluations.size());
  if (j.contains("simulations_to_converge") && !j["simulations_to_converge"].is_null())
    md += fmt::format("; targets first met after {} simulation(s)",
                      j["simulations_to_converge"].get<int>());
  md += result_.used_fallback ? "; the derivative-free fallback (NLopt) was used\n" : "\n";
  if (j.contains("linear_analysis") && !result_.analysis.feasible())
    md += fmt::format("\n**Targets that cannot be met:** {}\n",
                      j["linear_analysis"]["description"].get<std::string>());
  if (result_.best < 0) {
    io::write_file_atomic(out_ / "report.md", md);
    return;
  }
  const auto& b = result_.evaluations[static_cast<std::size_t>(result_.best)];
  md += "\n## Free parameters\n\n| parameter | initial | bounds | best |\n|---|---|---|---|\n";
  for (std::size_t p = 0; p < in_.parameters.size(); ++p) {
    const auto& s = in_.parameters[p].spec;
    md += fmt::format("| {} ({}) | {:.4g} | [{:.4g}, {:.4g}] | **{:.5g}** |\n", s.name,
                      info(in_.parameters[p].kind).description, s.initial, s.lower, s.upper,
                      b.params[p]);
  }
  md += fmt::format("\n## Targets at the best point (evaluation {})\n\n", b.index + 1);
  md +=
      "| target | lab value | simulated | relative error | tolerance | met | re-run of "
      "material.toml |\n|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < in_.targets.size(); ++i) {
    const auto& t = in_.targets[i];
    std::string ver = "not run";
    for (const auto& v : verification_)
      if (v["target"] == t.spec.name)
        ver = v["value"].is_null() ? "failed"
                                   : fmt::format("{:.4g} ({})", v["value"].get<double>(),
                                                 fmt_pct(v["relative_error"].get<double>()));
    md += fmt::format(
        "| {} | {:.4g} {} | {} | {} | {:.1f} % | {} | {} |\n", t.spec.name, t.spec.value, t.unit,
        fmt_value(b.values[i]), fmt_pct(b.relative_errors[i]), 100 * t.spec.tolerance,
        std::isfinite(b.relative_errors[i]) && std::abs(b.relative_errors[i]) <= t.spec.tolerance
            ? "yes"
            : "**no**",
        ver);
  }
  md += fmt::format(
      "\n## Sensitivity d ln(target) / d ln(parameter) around the best point\n\n{}\n\n| target |",
      result_.sensitivity_source);
  for (const auto& p : in_.parameters) md += " " + p.spec.name + " |";
  md += "\n|---|";
  for (std::size_t p = 0; p < in_.parameters.size(); ++p) md += "---|";
  md += "\n";
  for (Eigen::Index i = 0; i < result_.sensitivity.rows(); ++i) {
    md += "| " + in_.targets[static_cast<std::size_t>(i)].spec.name + " |";
    for (Eigen::Index k = 0; k < result_.sensitivity.cols(); ++k)
      md += fmt::format(" {:+.3f} |", result_.sensitivity(i, k));
    md += "\n";
  }
  md += "\n## Every simulation\n\n| sim | evaluation | role | test |";
  for (const auto& p : in_.parameters) md += " " + p.spec.name + " |";
  md +=
      " peak axial (MPa) | peak q (MPa) | E (GPa) | nu | tensile strength (MPa) | status | wall "
      "(s) |\n|---|---|---|---|";
  for (std::size_t p = 0; p < in_.parameters.size(); ++p) md += "---|";
  md += "---|---|---|---|---|---|---|\n";
  for (const auto& r : sims_) {
    md += fmt::format("| {} | {} | {} | {} |", r.sim, r.evaluation + 1, r.role, r.test);
    for (double p : r.params) md += fmt::format(" {:.4g} |", p);
    const auto& s = r.outcome.summary;
    md += fmt::format(" {} | {} | {} | {} | {} | {} | {:.1f} |\n",
                      fmt_value(result_number(s, "peak_axial_stress_mpa")),
                      fmt_value(result_number(s, "peak_deviator_stress_mpa")),
                      fmt_value(result_number(s, "youngs_modulus_gpa")),
                      fmt_value(result_number(s, "poisson_ratio")),
                      fmt_value(result_number(s, "tensile_strength_mpa")), r.status,
                      r.outcome.wall_s);
  }
  md += "\n![convergence](plots/convergence.png)\n\n## Reproduce\n\n";
  for (const auto& t : in_.tests)
    md += fmt::format("    arenite run {} --out DIR/{}\n",
                      (out_ / ("run-" + t.name + ".toml")).string(), t.name);
  io::write_file_atomic(out_ / "report.md", md);
}

void Calibration::write_outputs(int exit_code) {
  json notes = json::array();
  if (result_.best >= 0 && result_.evaluations[static_cast<std::size_t>(result_.best)].ok) {
    const auto& b = result_.evaluations[static_cast<std::size_t>(result_.best)];
    const model::Material m = material_at(in_, b.params);
    std::string header = fmt::format(
        "# Calibrated by `arenite calibrate {}` ({}): fixed inputs from {};\n# free parameters at "
        "the best "
        "point (evaluation {}):",
        in_.file.string(), status_, in_.material_file.string(), b.index + 1);
    for (std::size_t p = 0; p < in_.parameters.size(); ++p)
      header += fmt::format(" {} = {:.6g}", in_.parameters[p].spec.name, b.params[p]);
    header += fmt::format(
        "\n# resolution sample.grains = {}: calibrated values hold for this resolution.\n",
        in_.grains);
    io::write_file_atomic(out_ / "material.toml", header + model::material_to_toml(m));
    for (const auto& t : in_.tests)
      io::write_file_atomic(out_ / ("run-" + t.name + ".toml"), run_config_text(t));
    if (in_.verify) verify();
  } else {
    notes.push_back("material.toml not written: no simulation gave a result");
  }
  write_csv();
  write_plot(notes);
  json j = to_json();
  j["exit_code"] = exit_code;
  j["notes"] = notes;
  io::write_file_atomic(out_ / "calibration.json", j.dump(2) + "\n");
  write_report(j);
}

int Calibration::run() {
  fs::create_directories(out_ / "runs");
  std::vector<ParameterSpec> params;
  for (const auto& p : in_.parameters) params.push_back(p.spec);
  std::vector<TargetSpec> targets;
  for (const auto& t : in_.targets) targets.push_back(t.spec);
  std::fprintf(stderr,
               "calibrate: %zu free parameter(s), %zu target(s), %zu test(s) per evaluation, at "
               "most %d simulations, %d at once\n",
               params.size(), targets.size(), in_.tests.size(), in_.max_simulations, in_.jobs);
  BatchModel model = [this](const std::vector<std::vector<double>>& pts,
                            const std::vector<std::string>& roles) { return evaluate(pts, roles); };
  SearchObserver observer = [this](const Evaluation& e) {
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < e.values.size(); ++i)
      parts.push_back(fmt::format("{} {} ({})", in_.targets[i].spec.name, fmt_value(e.values[i]),
                                  fmt_pct(e.relative_errors[i])));
    std::fprintf(stderr, "calibrate: evaluation %d (%s): %s%s\n", e.index + 1, e.role.c_str(),
                 fmt::format("{}", fmt::join(parts, ", ")).c_str(),
                 e.within_tolerance ? " — within tolerance" : "");
    evals_.push_back(e);
    write_progress_json();
  };
  result_ = search(params, targets, prior_jacobian(in_), model, in_.search, observer);
  status_ = status_name(result_.status);
  const int code = result_.status == Status::Converged            ? kExitOk
                   : result_.status == Status::ConflictingTargets ? kExitConflictingTargets
                                                                  : kExitNotConverged;
  write_outputs(code);
  return code;
}

}  // namespace

int run_calibration(const CalibrationInputs& in, const fs::path& out_dir, const fs::path& exe) {
  Calibration c(in, out_dir, exe);
  return c.run();
}

}  // namespace arenite::calibrate
