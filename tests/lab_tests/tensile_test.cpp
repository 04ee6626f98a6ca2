// tests/lab_tests/tensile_test.cpp — the Brazilian disc and direct tension tests
// (lab_tests/tensile.hpp): the elastic disc solution at hand-checked points, a small disc
// and a small cylinder run by the generic driver (σt = 2P/(πDt) and F/A from the curve's
// own load), a Brazilian run resumed from a mid-run checkpoint bitwise, the same with the
// ISRM curved jaws, and test.platen_shape's validation.
#include "arenite/lab_tests/tensile.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "arenite/io/checkpoint.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "support/cli_scratch.hpp"

namespace fs = std::filesystem;
namespace al = arenite::lab_tests;

namespace {

constexpr double kPi = 3.14159265358979323846;

fs::path scratch() {
  return arenite::testing_support::process_scratch_dir("arenite_tensile_tests_");
}
std::string text(const fs::path& p) {
  return arenite::testing_support::read_text(p);
}

// Timoshenko & Goodier §41 at hand-checked points: the centre (2P/(πDt), −6P/(πDt)), the
// end of the horizontal diameter (σxx = 0 on the free rim), and the horizontal diameter's
// closed forms σxx = (2P/(πDt))((D² − 4x²)/(D² + 4x²))², σzz = −(2P/(πDt))(4D⁴/(D² + 4x²)² − 1).
TEST(DiametralDisc, ElasticSolutionAtHandCheckedPoints) {
  const double p = 1000.0, d = 0.038, t = 0.019, unit = p / (kPi * d * t);
  const auto c = al::diametral_disc_stress(p, d, t, 0.0, 0.0);
  EXPECT_NEAR(c.xx / (2 * unit), 1.0, 1e-12);
  EXPECT_NEAR(c.zz / (-6 * unit), 1.0, 1e-12);
  EXPECT_NEAR(c.xz, 0.0, 1e-9 * unit);
  const auto rim = al::diametral_disc_stress(p, d, t, 0.5 * d, 0.0);
  EXPECT_NEAR(rim.xx, 0.0, 1e-9 * unit);  // the free rim carries no normal stress
  for (double x : {0.1 * d, 0.25 * d, 0.4 * d}) {
    const auto s = al::diametral_disc_stress(p, d, t, x, 0.0);
    const double q = (d * d - 4 * x * x) / (d * d + 4 * x * x);
    EXPECT_NEAR(s.xx / (2 * unit * q * q), 1.0, 1e-12) << x;
    EXPECT_NEAR(s.zz / (-2 * unit * (4 * d * d * d * d / std::pow(d * d + 4 * x * x, 2) - 1)), 1.0,
                1e-12)
        << x;
  }
  // along the loaded diameter σxx is the uniform tension 2P/(πDt)
  for (double z : {-0.3 * d, 0.2 * d})
    EXPECT_NEAR(al::diametral_disc_stress(p, d, t, 0.0, z).xx / (2 * unit), 1.0, 1e-12) << z;
}

const char* kBrazilian = R"([sample]
geometry = "brazilian"
packing = "lattice"
grains = 400
[test]
type = "brazilian"
[output]
vtk = false
plots = false
progress = "off"
checkpoint_every_steps = 4000
checkpoints_kept = 50
)";

const char* kDirectTension = R"([sample]
packing = "lattice"
grains = 300
diameter_mm = 20.0
height_mm = 40.0
[test]
type = "direct_tension"
grip_layer_diameters = 1.5
[output]
vtk = false
plots = false
progress = "off"
checkpoints = false
)";

std::vector<std::vector<double>> read_curve(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::size_t at = 0;
    while (at <= line.size()) {
      const auto comma = line.find(',', at);
      r.push_back(std::stod(line.substr(at, comma - at)));
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    rows.push_back(r);
  }
  return rows;
}

TEST(BrazilianRun, StrengthIsTwoPOverPiDtOfThePeakAndResumesBitwise) {
  const fs::path cfg = scratch() / "brazilian.toml";
  std::ofstream(cfg) << kBrazilian;
  const auto in = al::parse_run_config(cfg, {});
  EXPECT_EQ(in.lab_test->describe().rfind("brazilian disc test (38 x 19 mm", 0), 0u);
  al::RunOptions ro;
  ro.out_dir = scratch() / "straight";
  const auto summary = al::run_lab_test(in, ro);
  const auto& r = summary["results"];
  EXPECT_EQ(summary["test"]["type"], "brazilian");
  ASSERT_TRUE(r["peak_reached"].get<bool>()) << r.dump(2);
  const double p = r["peak_load_n"].get<double>();
  EXPECT_NEAR(r["tensile_strength_mpa"].get<double>(), 2 * p / (kPi * 0.038 * 0.019) * 1e-6, 1e-9);
  EXPECT_GT(r["tensile_strength_mpa"].get<double>(), 1.0);
  EXPECT_TRUE(r.contains("centre_stress_check"));
  EXPECT_TRUE(r.contains("central_diametral_crack"));
  // the curve's load and stress columns are the summary's peak
  const auto rows = read_curve(ro.out_dir / "curve.csv");
  double peak = 0.0;
  for (const auto& row : rows) peak = std::max(peak, row[4]);
  EXPECT_DOUBLE_EQ(peak, p);
  EXPECT_EQ(text(ro.out_dir / "curve.csv").rfind("time_s,step,displacement_m,loading_strain,", 0),
            0u);

  // resume from the second checkpoint: the same outputs
  const auto ckpts = arenite::io::list_checkpoints(ro.out_dir);  // by increasing step
  ASSERT_GE(ckpts.size(), 3u);
  const fs::path cut = scratch() / "resumed";
  fs::create_directories(cut / "checkpoints");
  fs::copy_file(ckpts[1], cut / "checkpoints" / ckpts[1].filename());
  const auto resumed = al::resume_lab_test(cut, 1);
  auto a = summary, b = resumed;
  a.erase("performance");
  b.erase("performance");
  EXPECT_EQ(a, b);
  EXPECT_EQ(text(ro.out_dir / "curve.csv"), text(cut / "curve.csv"));
  EXPECT_EQ(text(ro.out_dir / "cracks.csv"), text(cut / "cracks.csv"));
}

TEST(DirectTensionRun, StrengthIsThePeakPullOverTheSection) {
  const fs::path cfg = scratch() / "direct_tension.toml";
  std::ofstream(cfg) << kDirectTension;
  const auto in = al::parse_run_config(cfg, {});
  al::RunOptions ro;
  ro.out_dir = scratch() / "dt";
  const auto summary = al::run_lab_test(in, ro);
  const auto& r = summary["results"];
  ASSERT_TRUE(r["peak_reached"].get<bool>()) << r.dump(2);
  const double f = r["peak_load_n"].get<double>();
  EXPECT_NEAR(r["tensile_strength_mpa"].get<double>(), f / (kPi * 0.01 * 0.01) * 1e-6, 1e-9);
  EXPECT_GT(r["tensile_strength_mpa"].get<double>(), 1.0);
  EXPECT_GT(r["gripped_grains"]["bottom"].get<int>(), 0);
  EXPECT_GT(r["gripped_grains"]["top"].get<int>(), 0);
  EXPECT_GT(r["cracks_total"].get<int>(), 0);
}

TEST(BrazilianRun, CurvedJawsLoadAlongTheDiameterAndResumeBitwise) {
  // the ISRM curved jaws (radius 1.5 R): the load is the jaws' force along the loaded
  // diameter, σt = 2P/(πDt) of its peak; a run resumed from a mid-run checkpoint (the jaws'
  // radii and contacts in the engine state) gives the same outputs
  const fs::path cfg = scratch() / "jaws.toml";
  std::ofstream(cfg) << kBrazilian;
  const auto in = al::parse_run_config(cfg, {"test.platen_shape=\"curved_jaws\""});
  EXPECT_NE(in.lab_test->describe().find("curved jaws"), std::string::npos);
  al::RunOptions ro;
  ro.out_dir = scratch() / "jaws";
  const auto summary = al::run_lab_test(in, ro);
  const auto& r = summary["results"];
  EXPECT_EQ(summary["test"]["platens"], "curved_jaws");
  EXPECT_NEAR(summary["test"]["jaw_radius_m"].get<double>(), 1.5 * 0.019, 1e-12);
  ASSERT_TRUE(r["peak_reached"].get<bool>()) << r.dump(2);
  const double p = r["peak_load_n"].get<double>();
  EXPECT_GT(p, 0.0);
  EXPECT_NEAR(r["tensile_strength_mpa"].get<double>(), 2 * p / (kPi * 0.038 * 0.019) * 1e-6, 1e-9);
  const auto ckpts = arenite::io::list_checkpoints(ro.out_dir);  // by increasing step
  ASSERT_GE(ckpts.size(), 2u);
  const fs::path cut = scratch() / "jaws_resumed";
  fs::create_directories(cut / "checkpoints");
  fs::copy_file(ckpts[1], cut / "checkpoints" / ckpts[1].filename());
  const auto resumed = al::resume_lab_test(cut, 1);
  auto a = summary, b = resumed;
  a.erase("performance");
  b.erase("performance");
  EXPECT_EQ(a, b);
  EXPECT_EQ(text(ro.out_dir / "curve.csv"), text(cut / "curve.csv"));
}

TEST(TensileConfig, ConfinementAndTheSkeletonAreRefused) {
  const fs::path cfg = scratch() / "dt_bad.toml";
  std::ofstream(cfg) << kDirectTension;
  EXPECT_THROW(al::parse_run_config(cfg, {"test.confining_pressure_mpa=5"}), arenite::InputError);
  EXPECT_THROW(al::parse_run_config(cfg, {"test.skeleton=true"}), arenite::InputError);
}

TEST(TensileConfig, ThePlatenShapeIsTheBrazilianTestsAndNamesItsValues) {
  const fs::path dt = scratch() / "dt_jaws.toml";
  std::ofstream(dt) << kDirectTension;
  EXPECT_THROW(al::parse_run_config(dt, {"test.platen_shape=\"curved_jaws\""}),
               arenite::InputError);
  const fs::path good = scratch() / "bz_round.toml";
  std::string t = kBrazilian;
  t.replace(t.find("type = \"brazilian\"\n"), 19,
            "type = \"brazilian\"\nplaten_shape = \"round\"\n");
  std::ofstream(good) << t;
  try {
    al::parse_run_config(good, {});
    FAIL() << "platen_shape = \"round\" was accepted";
  } catch (const arenite::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bz_round.toml:7:"), std::string::npos) << m;
    EXPECT_NE(m.find("test.platen_shape"), std::string::npos) << m;
    EXPECT_NE(m.find("curved_jaws"), std::string::npos) << m;
  }
}

}  // namespace
