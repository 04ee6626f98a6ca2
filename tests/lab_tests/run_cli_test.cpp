// tests/lab_tests/run_cli_test.cpp — `arenite run` through the binary: a small UCS run
// writes summary.json with every promised field, curve.csv and cracks.csv, VTK files that
// a real VTK reader (Debian python3-vtk9) opens with the promised arrays, and plots; a bad
// config or override exits 2 and creates no output directory.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/cli_scratch.hpp"

namespace {
namespace fs = std::filesystem;

using arenite::testing_support::run_shell;

fs::path scratch() {
  return arenite::testing_support::process_scratch_dir("arenite_lab_tests_");
}

fs::path write_config(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

const char* kSmallUcs = R"([material]
stiffness_ratio = 2.5
[sample]
packing = "lattice"
grains = 300
diameter_mm = 12.0
height_mm = 24.0
[test]
type = "ucs"
[output]
vtk_every_axial_strain = 0.004
progress = "off"
)";

class RunCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = scratch() / "ucs_out";
    const auto cfg = write_config("small_ucs.toml", kSmallUcs);
    rc_ = run_shell(std::string(ARENITE_BINARY) + " run " + cfg.string() + " --out " +
                    out_.string() + " --threads 1 > " + (scratch() / "ucs.log").string() + " 2>&1");
  }
  static fs::path out_;
  static int rc_;
};
fs::path RunCli::out_;
int RunCli::rc_ = -1;

TEST_F(RunCli, SummaryHasEveryPromisedField) {
  ASSERT_EQ(rc_, 0);
  std::ifstream in(out_ / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* k :
       {"peak_axial_stress_mpa", "peak_deviator_stress_mpa", "confining_pressure_mpa",
        "youngs_modulus_gpa", "poisson_ratio", "axial_strain_at_peak", "failure_plane_angle_deg",
        "cracks_tensile", "cracks_shear", "failure_plane_localisation_angle_deg",
        "failure_plane_localisation", "failure_mode"}) {
    EXPECT_TRUE(j["results"].contains(k)) << k;
  }
  // the localisation measure ran on the specimen's grains and gave one of its verdicts
  const auto& loc = j["results"]["failure_plane_localisation"];
  EXPECT_GT(loc["grains_measured"].get<int>(), 0);
  EXPECT_THAT((std::vector<std::string>{"none", "diffuse", "end zone", "single shear",
                                        "conjugate shear", "axial splitting"}),
              ::testing::Contains(j["results"]["failure_mode"].get<std::string>()));
  for (const char* k : {"grains", "porosity", "coordination_number"})
    EXPECT_TRUE(j["specimen"].contains(k)) << k;
  for (const char* k : {"timestep_s", "steps", "inertial_number"})
    EXPECT_TRUE(j["numerics"].contains(k)) << k;
  for (const char* k : {"wall_s", "particle_steps_per_s", "threads"})
    EXPECT_TRUE(j["performance"].contains(k)) << k;
  EXPECT_GT(j["results"]["peak_axial_stress_mpa"].get<double>(), 10.0);
  EXPECT_TRUE(j["results"]["peak_reached"].get<bool>());  // stopped at 70 % of the peak
  EXPECT_GT(j["specimen"]["grains"].get<int>(), 100);
  EXPECT_LT(j["numerics"]["inertial_number"].get<double>(), 1e-3);
  EXPECT_EQ(j["performance"]["threads"].get<int>(), 1);
  EXPECT_TRUE(fs::exists(out_ / "curve.csv"));
  EXPECT_TRUE(fs::exists(out_ / "cracks.csv"));
  for (const char* p : {"stress_strain.png", "strains_vs_stress.png", "deviator.png",
                        "velocity_section.png", "displacement_section.png"}) {
    EXPECT_TRUE(fs::exists(out_ / "plots" / p)) << p;
  }
}

TEST_F(RunCli, VtkFilesOpenInARealVtkReader) {
  ASSERT_EQ(rc_, 0);
  if (!fs::exists("/usr/bin/python3") ||
      run_shell("/usr/bin/python3 -c 'import vtk' 2>/dev/null") != 0) {
    GTEST_SKIP() << "python3-vtk9 not installed";
  }
  const fs::path script = scratch() / "read_vtk.py";
  std::ofstream(script) << R"(import sys, os, vtk, xml.etree.ElementTree as ET
d = sys.argv[1]
for kind, arrays, celldata in [("grains", ["velocity_m_s", "displacement_m", "stress_pa", "radius_m", "d2min_m2"], False),
                               ("bonds", ["intact"], True), ("cracks", ["mode_shear"], False), ("walls", ["normal_force_n"], True)]:
    files = [e.get("file") for e in ET.parse(os.path.join(d, kind + ".pvd")).getroot().iter("DataSet")]
    assert len(files) >= 2, (kind, files)
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(d, files[-1]))
    r.Update()
    g = r.GetOutput()
    data = g.GetCellData() if celldata else g.GetPointData()
    for a in arrays:
        assert data.GetArray(a) is not None, (kind, a)
    if kind == "grains":
        assert g.GetNumberOfPoints() > 100
        assert data.GetArray("stress_pa").GetNumberOfComponents() == 9
    if kind == "bonds":
        rng = data.GetArray("intact").GetRange()
        assert rng[0] == 0 and rng[1] == 1, rng   # some broken, some intact at the end
    if kind == "cracks":
        assert g.GetNumberOfPoints() > 10
    print(kind, g.GetNumberOfPoints(), g.GetNumberOfCells())
print("ok")
)";
  EXPECT_EQ(run_shell("/usr/bin/python3 " + script.string() + " " + (out_ / "vtk").string() +
                      " > " + (scratch() / "vtk.log").string() + " 2>&1"),
            0);
}

// The default specimen: the builder's random clumped packing, built by `arenite run` itself.
// A small cylinder (400 grains, 12 x 24 mm) whose wall layer keeps it above 0.22: target
// 0.28 (the builder's documented range is 0.10-0.50), bonds up to 0.2 mean radii apart.
TEST(RunCliRandomPacking, BuildsTheSpecimenToItsTargetsAndRunsTheTest) {
  const auto cfg = write_config("random_ucs.toml", R"([material]
stiffness_ratio = 2.5
[sample]
packing = "random"
grains = 400
diameter_mm = 12.0
height_mm = 24.0
seed = 7
target_porosity = 0.28
target_coordination_number = 7.0
[test]
type = "ucs"
max_axial_strain = 0.002
[output]
vtk = false
plots = false
progress = "off"
)");
  const fs::path out = scratch() / "random_out";
  const fs::path log = scratch() / "random.log";
  ASSERT_EQ(run_shell(std::string(ARENITE_BINARY) + " run " + cfg.string() + " --out " +
                      out.string() + " --threads 1 > " + log.string() + " 2>&1"),
            0);
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  const auto& sp = j["specimen"];
  EXPECT_EQ(sp["grains"].get<int>(), 400);
  EXPECT_NEAR(sp["porosity"].get<double>(), 0.28, 0.005);  // the builder's default tolerance
  // emergent (cemented-contact overlap): within the builder's default tolerance 1.5 of the
  // target; a 12 mm cylinder has most grains at its walls, hence 7
  EXPECT_NEAR(sp["coordination_number"].get<double>(), 7.0, 1.5);
  EXPECT_EQ(sp["spheres"].get<int>(), 1000);  // 200 doublets and 200 triplets, inflated
  EXPECT_EQ(sp["source"].get<std::string>(), "built");
  // the loading ran on it: the stress rose, the stop rule was the strain limit
  EXPECT_GT(j["results"]["peak_axial_stress_mpa"].get<double>(), 10.0);
  EXPECT_EQ(j["results"]["stop_reason"].get<std::string>().find("axial strain"), 0u)
      << j["results"]["stop_reason"];
  // ... while still hardening: no peak, and the summary says its "peak" is a lower bound
  EXPECT_FALSE(j["results"]["peak_reached"].get<bool>());
  bool noted = false;
  for (const auto& n : j["notes"]) noted = noted || n.get<std::string>().find("no peak") == 0;
  EXPECT_TRUE(noted) << j["notes"];
  const std::string log_text = arenite::testing_support::read_text(log);
  EXPECT_NE(log_text.find("[sample] built: 400 grains"), std::string::npos) << log_text;
  // the builder's keys are refused with the lattice, and an unreachable target before any output
  const fs::path bad = scratch() / "random_bad";
  EXPECT_EQ(run_shell(std::string(ARENITE_BINARY) + " run " + cfg.string() + " --out " +
                      bad.string() + " --set sample.packing=lattice 2>/dev/null"),
            2);
  EXPECT_EQ(run_shell(std::string(ARENITE_BINARY) + " run " + cfg.string() + " --out " +
                      bad.string() + " --set sample.target_porosity=0.05 2>/dev/null"),
            2);
  EXPECT_FALSE(fs::exists(bad / "summary.json"));
}

TEST(RunCliErrors, BadConfigExitsTwoAndWritesNothing) {
  const auto cfg = write_config("bad.toml", "[test]\nkind = \"ucs\"\nstop_stres_fraction = 0.7\n");
  const fs::path out = scratch() / "bad_out";
  EXPECT_EQ(run_shell(std::string(ARENITE_BINARY) + " run " + cfg.string() + " --out " +
                      out.string() + " 2>/dev/null"),
            2);
  EXPECT_FALSE(fs::exists(out));
  const auto good = write_config("good.toml", kSmallUcs);
  EXPECT_EQ(run_shell(std::string(ARENITE_BINARY) + " run " + good.string() + " --out " +
                      out.string() + " --set material.stiffness_ratio=-1 2>/dev/null"),
            2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_shell(std::string(ARENITE_BINARY) + " run " + good.string() + " --out " +
                      out.string() + " --set test.confining_pressure_mpa=10 2>/dev/null"),
            2);  // UCS with confinement
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_shell(std::string(ARENITE_BINARY) + " run " + good.string() + " --out " +
                      out.string() + " --set sample.grains=10 2>/dev/null"),
            2);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
