// tests/lab_tests/vnotch_test.cpp — the V-notch test end to end on a tiny lattice block:
// bad V-notch keys are refused before any output; a run writes the load curve, the PSA
// load steps and lab.toml that the lab reduction (`arenite lab`'s code) reads back into the
// same K0 as the run's own reduction; the lattice block fills the V-notch geometry.
#include "arenite/lab_tests/vnotch.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab/lab_config.hpp"
#include "arenite/lab/lab_reduction.hpp"
#include "arenite/lab_tests/lattice_block.hpp"
#include "arenite/lab_tests/lattice_cylinder.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "support/cli_scratch.hpp"

namespace fs = std::filesystem;
namespace al = arenite::lab_tests;

namespace {

fs::path scratch() {
  return arenite::testing_support::process_scratch_dir("arenite_vnotch_tests_");
}

fs::path write_config(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

// A tiny block (about 250 grains, 30 x 30 x 8 mm) loaded fast: a smoke-scale run of the
// whole chain, not a validation (docs/vnotch.md has those numbers).
const char* kTiny = R"([material]
stiffness_ratio = 2.5
[sample]
packing = "lattice"
grains = 250
seed = 5
width_mm = 30.0
block_height_mm = 30.0
thickness_mm = 8.0
notch_depth_mm = 5.0
[test]
type = "vnotch"
wave_transits_to_peak = 40.0
map_load_fractions = [0.5]
psa_steps = 5
psa_max_load_fraction = 0.5
poi_search_radius_mm = 4.0
surface_layer_diameters = 1.5
records_to_peak = 100
[output]
plots = false
progress = "off"
)";

}  // namespace

TEST(VNotchConfig, BadKeysAreInputErrorsBeforeAnyOutput) {
  const std::string base = "[test]\ntype = \"vnotch\"\n";
  // a notch deeper than the block
  const auto deep =
      write_config("deep.toml", base + "[sample]\nblock_height_mm = 20.0\nnotch_depth_mm = 25.0\n");
  try {
    al::parse_run_config(deep, {});
    FAIL() << "a notch deeper than the block was accepted";
  } catch (const arenite::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("notch_depth_mm"), std::string::npos) << e.what();
  }
  // load fractions out of range and an empty list
  const auto frac = write_config("frac.toml", base + "map_load_fractions = [0.5, 1.5]\n");
  EXPECT_THROW(al::parse_run_config(frac, {}), arenite::InputError);
  const auto empty = write_config("empty.toml", base + "map_load_fractions = []\n");
  EXPECT_THROW(al::parse_run_config(empty, {}), arenite::InputError);
  const auto coat = write_config("coat.toml", base + "coating_thickness_um = -3.0\n");
  EXPECT_THROW(al::parse_run_config(coat, {}), arenite::InputError);
  for (const char* bad :
       {"test.psa_displacement=sideways", "test.poi_component=gamma90", "test.loading=sideways"}) {
    try {
      al::parse_run_config(write_config("reading.toml", base), {bad});
      FAIL() << bad << " was accepted";
    } catch (const arenite::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("allowed"), std::string::npos) << e.what();
    }
  }
  // a good one parses, with the V-notch inputs attached
  const auto ok = write_config("ok.toml", base + "psa_steps = 4\n");
  const auto in = al::parse_run_config(ok, {"sample.notch_angle_deg=60"});
  ASSERT_EQ(in.test_type, "vnotch");
  EXPECT_EQ(al::vnotch_inputs(in).test.psa_steps, 4);
  EXPECT_DOUBLE_EQ(al::vnotch_inputs(in).block.notch_angle_deg, 60.0);
}

TEST(LatticeBlock, FillsTheVNotchGeometry) {
  arenite::model::Material m;
  al::LatticeSpecimenOptions lo;
  lo.grains = 400;
  const auto block = std::make_shared<arenite::sample::VNotchBlock>();
  const auto s = al::make_lattice_specimen(block, lo, m);
  // only a few lattice planes fit the 20 mm thickness at this size, so the kept count jumps
  // by whole planes: the closest one is within a quarter of the request
  EXPECT_NEAR(static_cast<double>(s.grains.size()), 400.0, 0.25 * 400);
  for (const auto& g : s.grains) {
    const double r = g.spheres[0].radius;
    EXPECT_LE(block->signed_distance(g.position), -r + 1e-12);  // every sphere inside
  }
  EXPECT_LE(s.stats.coordination_number,
            9.0 + 1e-9);  // at most the target (surface grains lack neighbours)
  EXPECT_GT(s.stats.coordination_number, 7.5);
  EXPECT_DOUBLE_EQ(s.stats.coordination_number, 2.0 * static_cast<double>(s.bonds.size()) /
                                                    static_cast<double>(s.grains.size()));
  EXPECT_GT(s.stats.porosity, 0.0);
  EXPECT_LT(s.stats.porosity, 1.0);
  const auto again = al::make_lattice_specimen(block, lo, m);  // deterministic
  ASSERT_EQ(again.grains.size(), s.grains.size());
  EXPECT_EQ(again.grains[7].position, s.grains[7].position);
  EXPECT_EQ(again.bonds.size(), s.bonds.size());
}

TEST(VNotchRun, TinyBlockClosesTheLoopThroughTheLabReduction) {
  const auto cfg = write_config("tiny.toml", kTiny);
  const auto in = al::parse_run_config(cfg, {});
  al::RunOptions ro;
  ro.out_dir = scratch() / "run";
  const auto summary = al::run_lab_test(in, ro);
  const auto& r = summary["results"];
  EXPECT_GT(r["peak_load_n"].get<double>(), 0.0);
  EXPECT_GT(r["cracks_total"].get<std::size_t>(), 0u);
  EXPECT_EQ(summary["test"]["type"], "vnotch");
  for (const char* f :
       {"curve.csv", "cracks.csv", "summary.json", "psa/psa_load_steps.csv", "psa/lab.toml",
        "psa/grids/field_P050.csv", "psa/grids/field_failure.csv"}) {
    EXPECT_TRUE(fs::exists(ro.out_dir / f)) << f;
  }
  // the load curve rises to the peak and the stop rule ended the run
  const auto curve = arenite::io::read_numeric_csv(ro.out_dir / "curve.csv",
                                                   {"indenter_displacement_m", "load_n"}, 3);
  EXPECT_GT(curve.column("indenter_displacement_m").back(), 0.0);
  // the lab reduction reads the files the run wrote and gives the run's own K0
  const auto lab_in = arenite::lab::read_lab_input(ro.out_dir / "psa" / "lab.toml");
  ASSERT_TRUE(lab_in.photo_stress);
  const auto lab = arenite::lab::reduce_lab(lab_in);
  ASSERT_TRUE(lab.photo_stress);
  const double k0_run = r["psa"]["k0"]["k0"].get<double>();
  EXPECT_GT(k0_run, 0.0);
  EXPECT_NEAR(lab.photo_stress->k0.value, k0_run, 1e-9 * k0_run);
  // lab.toml carries the specimen's structure
  EXPECT_NEAR(lab_in.photo_stress->parameters.porosity,
              summary["specimen"]["porosity"].get<double>(), 1e-5);
  // the contact-level truth at the points recovers the built K (it is the definition)
  const auto& truth = r["psa"]["contact_truth"];
  EXPECT_NEAR(truth["perp_contact_stiffness_ratio"].get<double>(), 2.5, 0.05 * 2.5);
  EXPECT_NEAR(truth["par_contact_stiffness_ratio"].get<double>(), 2.5, 0.05 * 2.5);
  EXPECT_GT(truth["perp_contact_pairs"].get<std::size_t>(), 10u);
  // every reading is reduced; today's (gamma0, absolute) is the run's own K0
  const auto& readings = r["psa"]["k0_readings"];
  ASSERT_EQ(readings.size(), 6u);
  EXPECT_EQ(readings[0]["poi_component"], "gamma0");
  EXPECT_EQ(readings[0]["psa_displacement"], "absolute");
  EXPECT_DOUBLE_EQ(readings[0]["reduction"]["k0"].get<double>(), k0_run);
  EXPECT_TRUE(readings[1]["reduction"]["k0"].is_number());  // gamma0, relative
  EXPECT_TRUE(fs::exists(ro.out_dir / "psa" / "k0_readings.csv"));
}

TEST(VNotchRun, TheRelativeDisplacementReadingClosesTheLoopToo) {
  const auto cfg = write_config("tiny_relative.toml", kTiny);
  const auto in = al::parse_run_config(cfg, {"test.psa_displacement=relative"});
  al::RunOptions ro;
  ro.out_dir = scratch() / "run_relative";
  const auto summary = al::run_lab_test(in, ro);
  const auto& psa = summary["results"]["psa"];
  const double k0_run = psa["k0"]["k0"].get<double>();
  EXPECT_DOUBLE_EQ(psa["k0_readings"][1]["reduction"]["k0"].get<double>(), k0_run);
  const auto lab =
      arenite::lab::reduce_lab(arenite::lab::read_lab_input(ro.out_dir / "psa" / "lab.toml"));
  ASSERT_TRUE(lab.photo_stress);
  EXPECT_NEAR(lab.photo_stress->k0.value, k0_run, 1e-9 * k0_run);
}

TEST(VNotchRun, EdgeSupportsCarryTheLineLoad) {
  // the other reading of Fig. 1: the block held at the outer edges of its notched face
  const auto cfg = write_config("tiny_edge.toml", kTiny);
  const auto in = al::parse_run_config(cfg, {"test.loading=edge_supports"});
  al::RunOptions ro;
  ro.out_dir = scratch() / "run_edge";
  const auto summary = al::run_lab_test(in, ro);
  EXPECT_EQ(summary["test"]["loading_reading"], "edge_supports");
  const auto curve = arenite::io::read_numeric_csv(
      ro.out_dir / "curve.csv", {"indenter_load_n", "platen_reaction_n", "load_n"}, 3);
  // at the peak the supports carry what the indenter pushes (equilibrium within 10 %)
  const auto& load = curve.column("load_n");
  const std::size_t peak =
      static_cast<std::size_t>(std::max_element(load.begin(), load.end()) - load.begin());
  EXPECT_GT(load[peak], 0.0);
  EXPECT_NEAR(curve.column("platen_reaction_n")[peak] / curve.column("indenter_load_n")[peak], 1.0,
              0.1);
  const auto& truth = summary["results"]["psa"]["contact_truth"];
  EXPECT_NEAR(truth["perp_contact_stiffness_ratio"].get<double>(), 2.5, 0.05 * 2.5);
}

TEST(VNotchSpecimen, SavedVNotchSpecimenIsUsedAndOtherKindsRefused) {
  arenite::model::Material m;
  al::LatticeSpecimenOptions lo;
  lo.grains = 200;
  const auto vn =
      al::make_lattice_specimen(std::make_shared<arenite::sample::VNotchBlock>(), lo, m);
  arenite::sample::save_specimen(vn, scratch() / "saved_vnotch");
  const auto cyl =
      al::make_lattice_cylinder(al::LatticeCylinderOptions{200, 0.02, 0.04, 1.66, 9.0, 1}, m);
  arenite::sample::save_specimen(cyl, scratch() / "saved_cylinder");
  const auto cfg = write_config("saved.toml", "[test]\ntype = \"vnotch\"\n");
  auto in = al::parse_run_config(
      cfg, {"test.specimen_dir=\"" + (scratch() / "saved_vnotch").string() + "\""});
  ASSERT_EQ(in.test_type, "vnotch");
  const auto loaded = al::make_specimen(in);
  EXPECT_EQ(loaded.geometry->kind(), "vnotch");
  EXPECT_EQ(loaded.grains.size(), vn.grains.size());
  in.specimen_dir = (scratch() / "saved_cylinder").string();
  try {
    al::make_specimen(in);
    FAIL() << "a cylinder specimen was accepted for the V-notch test";
  } catch (const arenite::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vnotch specimen"), std::string::npos) << e.what();
  }
}
