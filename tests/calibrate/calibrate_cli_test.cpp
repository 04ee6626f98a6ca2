// tests/calibrate/calibrate_cli_test.cpp — `arenite calibrate` through the binary: a bad
// CALIB.toml (unknown key, value out of range, a bad tensile target or run config, budget
// too small) exits 2 naming file:line and creates no output directory; tensile targets run
// the Brazilian and direct tension tests; a tiny calibration (156-grain lattice) converges through
// real `arenite run` processes, records every simulation, writes a material.toml that re-runs to
// the targets, and the CSV/JSON/report/plot outputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/cli_scratch.hpp"

namespace {
namespace fs = std::filesystem;

using arenite::testing_support::read_text;
using arenite::testing_support::run_shell;

fs::path scratch() {
  return arenite::testing_support::process_scratch_dir("arenite_calibrate_tests_");
}

const fs::path kExamples = fs::path(ARENITE_TEST_DATA_DIR) / ".." / "examples";

// the run config of the small lattice cylinder (12 x 24 mm); the calibration sets grains
const char* kSmallUcs = R"([material]
file = "MATERIAL"
[sample]
packing = "lattice"
grains = 300
diameter_mm = 12.0
height_mm = 24.0
[test]
type = "ucs"
)";

/// A CALIB.toml in its own folder, with the run config beside it; `extra` is appended.
fs::path write_calibration(const std::string& name, const std::string& extra,
                           const std::string& run_config = "small_ucs.toml") {
  const fs::path dir = scratch() / name;
  fs::create_directories(dir);
  std::string run = kSmallUcs;
  run.replace(run.find("MATERIAL"), 8,
              fs::absolute(kExamples / "materials" / "niger-delta-sandstone.toml").string());
  std::ofstream(dir / "small_ucs.toml") << run;
  std::ofstream(dir / "calib.toml")
      << "[calibration]\nmaterial = \""
      << fs::absolute(kExamples / "materials" / "niger-delta-sandstone.toml").string()
      << "\"\nrun_config = \"" << run_config << "\"\n"
      << extra;
  return dir / "calib.toml";
}

struct Outcome {
  int rc;
  std::string log;
};

Outcome calibrate(const fs::path& calib, const fs::path& out, const std::string& args = "") {
  const fs::path log = out.string() + ".log";
  const int rc = run_shell(std::string(ARENITE_BINARY) + " calibrate " + calib.string() +
                           " --out " + out.string() + " " + args + " > " + log.string() + " 2>&1");
  return {rc, read_text(log)};
}

const char* kTargets = R"(
[parameters.modulus_scale]
[parameters.strength_scale]
[targets.ucs_mpa]
value = 125.0
[targets.youngs_modulus_gpa]
value = 18.6
)";

TEST(CalibrateCli, UnknownKeyExitsTwoWithDidYouMeanAndWritesNothing) {
  const auto calib =
      write_calibration("bad_key", std::string(kTargets) +
                                       "[targets.poisson_ratio]\nvalue = 0.25\ntolerence = 0.1\n");
  const fs::path out = scratch() / "bad_key_out";
  const auto r = calibrate(calib, out);
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_NE(r.log.find("calib.toml:13:1: targets.poisson_ratio.tolerence"), std::string::npos)
      << r.log;
  EXPECT_NE(r.log.find("did you mean"), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CalibrateCli, OutOfRangeValuesExitTwoWithTheAllowedRange) {
  const auto calib = write_calibration("bad_range", std::string(kTargets) + "[targets.triaxial]\n");
  // tolerance 1.5 and grains 10 both out of range; [targets.triaxial] is not an array of tables
  const fs::path out = scratch() / "bad_range_out";
  const auto r =
      calibrate(calib, out, "--set targets.ucs_mpa.tolerance=1.5 --set calibration.grains=10");
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_NE(r.log.find("targets.ucs_mpa.tolerance"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("calibration.grains"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("[[targets.triaxial]]"), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CalibrateCli, BoundsThatMakeTheMaterialImpossibleAreRefused) {
  // the bond radius multiplier is at most 2 in [material]
  const auto calib = write_calibration(
      "bad_bound", std::string(kTargets) + "[parameters.bond_radius_multiplier]\nmax = 2.5\n");
  const fs::path out = scratch() / "bad_bound_out";
  const auto r = calibrate(calib, out);
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_NE(r.log.find("parameters.bond_radius_multiplier.max"), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CalibrateCli, BadTensileTargetsAndAMissingTensileRunConfigExitTwoNamingFileAndLine) {
  {
    // a negative tensile strength, a tolerance out of range: both named with file:line
    const auto calib = write_calibration(
        "bad_tensile", std::string(kTargets) +
                           "[targets.brazilian_tensile_strength_mpa]\nvalue = -8.0\n"
                           "[targets.direct_tension_strength_mpa]\nvalue = 9.0\ntolerance = 1.5\n");
    const fs::path out = scratch() / "bad_tensile_out";
    const auto r = calibrate(calib, out);
    EXPECT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(r.log.find("calib.toml:12:9: targets.brazilian_tensile_strength_mpa.value"),
              std::string::npos)
        << r.log;
    EXPECT_NE(r.log.find("calib.toml:15:13: targets.direct_tension_strength_mpa.tolerance"),
              std::string::npos)
        << r.log;
    EXPECT_FALSE(fs::exists(out));
  }
  {
    // the Brazilian target's own run config does not exist: named where it is given
    const auto calib = write_calibration(
        "missing_disc", "brazilian_run_config = \"no-such-disc.toml\"\n" + std::string(kTargets) +
                            "[targets.brazilian_tensile_strength_mpa]\nvalue = "
                            "8.0\n");
    const fs::path out = scratch() / "missing_disc_out";
    const auto r = calibrate(calib, out);
    EXPECT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(r.log.find("calib.toml:4:"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find("calibration.brazilian_run_config: '"), std::string::npos) << r.log;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(CalibrateCli, TensileTargetsRunTheBrazilianAndDirectTensionTests) {
  // the strength scale to 0.7 times the file's tensile strengths: the Brazilian disc of 211
  // grains (the builder's packing, a fixed rate of 20 /s, stopped at 80 % of the peak:
  // 58.8 MPa at the file's strengths) and direct tension on the 156-grain lattice cylinder
  // (83.1 MPa); both are proportional to the strength scale (prior), so the second
  // evaluation must land within the tolerance
  const fs::path dir = scratch() / "tensile";
  fs::create_directories(dir);
  std::ofstream(dir / "disc.toml")
      << "[material]\nfile = \""
      << fs::absolute(kExamples / "materials" / "niger-delta-sandstone.toml").string()
      << "\"\n[sample]\ngeometry = \"brazilian\"\npacking = \"random\"\ngrains = "
         "211\n[test]\ntype = \"brazilian\"\naxial_strain_rate_per_s = "
         "20.0\nstop_stress_fraction = 0.8\n";
  const auto calib = write_calibration("tensile",
                                       "grains = 300\nbrazilian_grains = 211\nbrazilian_run_config "
                                       "= \"" +
                                           fs::absolute(dir / "disc.toml").string() + R"("
max_simulations = 4
verify = false
[search]
sensitivity_probes = false
[parameters.strength_scale]
[targets.brazilian_tensile_strength_mpa]
value = 41.2
tolerance = 0.08
[targets.direct_tension_strength_mpa]
value = 58.2
tolerance = 0.08
)",
                                       fs::absolute(kExamples / "calibrate-ucs.toml").string());
  const fs::path out = scratch() / "tensile_out";
  const auto r = calibrate(calib, out);
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_NE(r.log.find("(evaluation 1, start, brazilian) strength_scale=1 -> tensile strength"),
            std::string::npos)
      << r.log;
  std::ifstream f(out / "calibration.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["simulations_to_converge"].get<int>(), 4);
  ASSERT_EQ(j["tests"].size(), 2u);
  EXPECT_EQ(j["tests"][0]["name"], "brazilian");
  EXPECT_EQ(j["tests"][1]["name"], "direct_tension");
  for (const auto& it : j["iterations"]) {
    const auto summary =
        nlohmann::json::parse(read_text(out / it["run_dir"].get<std::string>() / "summary.json"));
    EXPECT_EQ(summary["test"]["type"], it["test"]);
    EXPECT_TRUE(it["results"]["tensile_strength_mpa"].is_number()) << it.dump();
  }
  EXPECT_EQ(j["iterations"][0]["results"]["tensile_strength_mpa"].get<double>(),
            nlohmann::json::parse(read_text(out / "runs" / "sim_001_brazilian" /
                                            "summary.json"))["results"]["tensile_strength_mpa"]
                .get<double>());
  EXPECT_NEAR(j["parameters"][0]["best"].get<double>(), 0.7, 0.07);
  for (const char* t : {"brazilian_tensile_strength_mpa", "direct_tension_strength_mpa"})
    EXPECT_LE(std::abs(j["final_errors"][t].get<double>()), 0.08);
  // the disc's run config reproduces the best Brazilian run with the written material
  const std::string run = read_text(out / "run-brazilian.toml");
  EXPECT_NE(run.find("type = \"brazilian\""), std::string::npos) << run;
  EXPECT_NE(run.find("grains = 211"), std::string::npos) << run;
  EXPECT_NE(read_text(out / "run-direct_tension.toml").find("type = \"direct_tension\""),
            std::string::npos);
}

TEST(CalibrateCli, ABudgetBelowTheFirstBatchAndABadRunConfigAreRefused) {
  {
    const auto calib =
        write_calibration("budget", std::string(kTargets) + "[parameters.stiffness_ratio]\n");
    const fs::path out = scratch() / "budget_out";
    const auto r = calibrate(calib, out, "--set calibration.max_simulations=1");
    EXPECT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(r.log.find("cannot cover the first batch"), std::string::npos) << r.log;
    EXPECT_FALSE(fs::exists(out));
  }
  {
    // the base run config goes through `arenite run`'s own validation before anything runs
    const auto calib = write_calibration("bad_run", kTargets);
    std::ofstream(calib.parent_path() / "small_ucs.toml", std::ios::app)
        << "stop_stres_fraction = 0.5\n";
    const fs::path out = scratch() / "bad_run_out";
    const auto r = calibrate(calib, out);
    EXPECT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(r.log.find("small_ucs.toml:10:1: test.stop_stres_fraction"), std::string::npos)
        << r.log;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(CalibrateCli, ATinyCalibrationConvergesAndItsMaterialReproducesTheTargets) {
  // targets twice what the file's parameters give on the 156-grain 38 x 90 mm lattice cylinder of
  // examples/calibrate-ucs.toml (96.8 MPa, 4.27 GPa): scaling both moduli and strengths by 2 scales
  // every stress by 2, so the homogeneity-aware secant step must land within 4 % in the
  // second simulation
  const auto calib = write_calibration("tiny", R"(grains = 300
max_simulations = 4
[search]
sensitivity_probes = false
[parameters.modulus_scale]
[parameters.strength_scale]
[targets.ucs_mpa]
value = 193.6
tolerance = 0.04
[targets.youngs_modulus_gpa]
value = 8.53
tolerance = 0.04
)",
                                       fs::absolute(kExamples / "calibrate-ucs.toml").string());
  const fs::path out = scratch() / "tiny_out";
  const auto r = calibrate(calib, out);
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_NE(r.log.find("calibrate: sim 1/4 (evaluation 1, start, ucs)"), std::string::npos)
      << r.log;
  std::ifstream f(out / "calibration.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_LE(j["simulations_to_converge"].get<int>(), 2);
  EXPECT_EQ(j["iterations"].size(), j["simulations"].get<std::size_t>());
  for (const auto& it : j["iterations"]) {
    EXPECT_TRUE(fs::is_regular_file(out / it["run_dir"].get<std::string>() / "summary.json"));
    EXPECT_TRUE(it["parameters"].contains("modulus_scale"));
    EXPECT_TRUE(it["relative_errors"].contains("ucs_mpa"));
  }
  for (const char* t : {"ucs_mpa", "youngs_modulus_gpa"})
    EXPECT_LE(std::abs(j["final_errors"][t].get<double>()), 0.04);
  const double m = j["parameters"][0]["best"].get<double>(),
               s = j["parameters"][1]["best"].get<double>();
  EXPECT_NEAR(m, 2.0, 0.1);
  EXPECT_NEAR(s, 2.0, 0.1);
  // the written material re-runs (through run-ucs.toml) to the same targets
  ASSERT_EQ(j["verification"].size(), 2u);
  for (const auto& v : j["verification"])
    EXPECT_TRUE(v["within_tolerance"].get<bool>()) << v.dump();
  const std::string mat = read_text(out / "material.toml");
  EXPECT_NE(mat.find("contact_modulus_gpa = "), std::string::npos);
  EXPECT_NE(read_text(out / "run-ucs.toml").find("file = \"material.toml\""), std::string::npos);
  const std::string csv = read_text(out / "iterations.csv");
  EXPECT_EQ(csv.rfind("simulation,evaluation,role,test,modulus_scale,strength_scale", 0), 0u)
      << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'),
            static_cast<long>(j["simulations"].get<std::size_t>()) + 1);
  EXPECT_NE(read_text(out / "report.md").find("status: converged"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "plots" / "convergence.png") || !j["notes"].empty());
}

TEST(CalibrateCli, ARunThatStopsBeforeItsPeakIsReRunWithALargerStrainLimit) {
  // the base config stops at 0.5 % axial strain; the 156-grain cylinder peaks at 1.53 %:
  // the first run has no peak, is re-run at 1.5 % (still none: peak at the end), then 4.5 %
  const fs::path dir = scratch() / "rerun";
  fs::create_directories(dir);
  std::ofstream(dir / "ucs_short.toml")
      << "[material]\nfile = \""
      << fs::absolute(kExamples / "materials" / "niger-delta-sandstone.toml").string()
      << "\"\n[sample]\npacking = \"lattice\"\ngrains = 300\n[test]\ntype = "
         "\"ucs\"\nmax_axial_strain = 0.005\n";
  const auto calib = write_calibration("rerun", R"(grains = 300
max_simulations = 3
verify = false
[search]
sensitivity_probes = false
[parameters.strength_scale]
[targets.ucs_mpa]
value = 96.8
tolerance = 0.03
)",
                                       fs::absolute(dir / "ucs_short.toml").string());
  const fs::path out = scratch() / "rerun_out";
  const auto r = calibrate(calib, out);
  ASSERT_EQ(r.rc, 0) << r.log;
  std::ifstream f(out / "calibration.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["iterations"].size(), 3u);
  EXPECT_EQ(j["iterations"][0]["status"], "peak not reached: re-run as sim 2");
  EXPECT_TRUE(j["iterations"][0]["superseded"].get<bool>());
  EXPECT_NEAR(j["iterations"][1]["max_axial_strain"].get<double>(), 0.015, 1e-12);
  EXPECT_EQ(j["iterations"][2]["status"], "ok");
  EXPECT_NEAR(j["iterations"][2]["max_axial_strain"].get<double>(), 0.045, 1e-12);
  EXPECT_EQ(j["iterations"][2]["evaluation"], 1);
  EXPECT_LE(std::abs(j["final_errors"]["ucs_mpa"].get<double>()), 0.03);
}

TEST(CalibrateCli, FixedModuliAgainstAModulusTargetAreReportedAsConflicting) {
  // the moduli fixed at the file's values (only the strength scale is free): E stays near
  // 4.3 GPa on this cylinder, far from 18.6 GPa
  const auto calib = write_calibration("conflict", R"(grains = 300
max_simulations = 6
verify = false
[parameters.strength_scale]
[targets.ucs_mpa]
value = 125.0
[targets.youngs_modulus_gpa]
value = 18.6
)");
  const fs::path out = scratch() / "conflict_out";
  const auto r = calibrate(calib, out, "--set calibration.max_simulations=6");
  EXPECT_EQ(r.rc, 4) << r.log;
  EXPECT_NE(r.log.find("conflicting targets: youngs_modulus_gpa cannot be reached"),
            std::string::npos)
      << r.log;
  std::ifstream f(out / "calibration.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["status"], "conflicting targets");
  EXPECT_EQ(j["conflicting_targets"], nlohmann::json::array({"youngs_modulus_gpa"}));
  EXPECT_LE(j["simulations"].get<int>(), 3);
}

}  // namespace
