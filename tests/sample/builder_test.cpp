// tests/sample/builder_test.cpp — the specimen builder on small cylinders: the targets are
// reached (porosity and coordination re-measured independently here, overlaps checked
// by brute force), the same seed gives the same specimen and another seed another one,
// unreachable targets are refused with the reachable range (also through the binary:
// exit code 2, nothing written), and the [sample] schema reads its keys.
#include "arenite/sample/builder.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "arenite/io/errors.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {
namespace {

/// The overgrowth builder on a small cylinder (the overlap default: cementation_test.cpp).
SampleOptions small(std::size_t grains, std::uint64_t seed) {
  SampleOptions o;
  o.cementation = Cementation::Overgrowth;
  const double s = std::cbrt(static_cast<double>(grains) / 20000.0);
  o.geometry = std::make_shared<CylinderSpecimen>(CylinderDimensions{0.038 * s, 0.090 * s});
  o.grains = grains;
  o.seed = seed;
  o.threads = 1;
  // a small cylinder (≈ 8 grains across) has loose wall layers: its jammed packing is at
  // porosity ≈ 0.35, and 8 spheres per grain bring it to ≈ 0.26
  o.target_porosity = 0.28;
  o.porosity_tolerance = 0.01;
  o.target_coordination_number = 8.0;
  o.coordination_tolerance = 0.1;
  o.max_gap_fraction = 0.2;
  o.max_spheres_per_grain = 8;
  return o;
}

void sphere_arrays(const Specimen& sp, std::vector<Eigen::Vector3d>& c, std::vector<double>& r,
                   std::vector<std::size_t>& grain_of) {
  for (std::size_t g = 0; g < sp.grains.size(); ++g) {
    const auto& gr = sp.grains[g];
    const Mat3 R = gr.orientation.toRotationMatrix();
    for (const auto& s : gr.spheres) {
      c.push_back(gr.position + R * s.offset);
      r.push_back(s.radius);
      grain_of.push_back(g);
    }
  }
}

TEST(Builder, ReachesReachableTargetsAndMeasurementsAgree) {
  const model::Material mat;
  const SampleOptions o = small(800, 3);
  const Specimen sp = build_specimen(o, mat);
  EXPECT_EQ(sp.stats.grains, sp.grains.size());
  EXPECT_EQ(sp.stats.bonds, sp.bonds.size());
  EXPECT_NEAR(sp.stats.porosity, o.target_porosity, o.porosity_tolerance);
  EXPECT_NEAR(sp.stats.coordination_number, o.target_coordination_number, o.coordination_tolerance);
  // coordination = 2 bonds / grains, by hand
  EXPECT_DOUBLE_EQ(sp.stats.coordination_number, 2.0 * static_cast<double>(sp.bonds.size()) /
                                                     static_cast<double>(sp.grains.size()));
  // independent re-measurement of the porosity with a finer line grid
  std::vector<Eigen::Vector3d> c;
  std::vector<double> r;
  std::vector<std::size_t> gof;
  sphere_arrays(sp, c, r, gof);
  EXPECT_EQ(c.size(), sp.stats.spheres);
  PorosityOptions po;
  po.lines_per_mean_radius = 12;
  const auto m = measure_porosity(*sp.geometry, c, r, po);
  EXPECT_NEAR(m.porosity, sp.stats.porosity,
              5 * (m.standard_error + sp.stats.porosity_uncertainty) + 1e-3);
  // every bond joins two grains, once per grain pair, within the reported gap tolerance
  std::set<std::pair<std::size_t, std::size_t>> seen;
  double rmax = 0, rmin = 1e9;
  for (double x : r) rmax = std::max(rmax, x), rmin = std::min(rmin, x);
  for (const auto& b : sp.bonds) {
    ASSERT_LT(b.sphere_a, c.size());
    ASSERT_LT(b.sphere_b, c.size());
    EXPECT_NE(gof[b.sphere_a], gof[b.sphere_b]);
    EXPECT_TRUE(seen.insert(std::minmax(gof[b.sphere_a], gof[b.sphere_b])).second);
    const double gap = (c[b.sphere_a] - c[b.sphere_b]).norm() - r[b.sphere_a] - r[b.sphere_b];
    EXPECT_LE(gap, o.max_gap_fraction * rmax);
  }
  EXPECT_NEAR(sp.stats.sphere_radius_ratio, rmax / rmin, 1e-12);
  // the packed grains' equivalent radii span radius_ratio, so their spheres span it times
  // the doublet/triplet member radii (0.83995 / 0.76623); overgrowth members go down to
  // min_member_radius_fraction of the smallest packed sphere
  const double member_spread = 0.83995 / 0.76623;
  EXPECT_NEAR(sp.stats.packed_sphere_radius_ratio, o.radius_ratio * member_spread, 0.02);
  EXPECT_LE(sp.stats.sphere_radius_ratio,
            sp.stats.packed_sphere_radius_ratio / o.min_member_radius_fraction + 1e-9);
  // the grain radius ratio (equivalent-volume radii of the unions, from the masses)
  double vlo = 1e300, vhi = 0.0;
  for (const auto& g : sp.grains) {
    const double v = g.mass / mat.grain_density_kg_m3;
    vlo = std::min(vlo, v), vhi = std::max(vhi, v);
  }
  EXPECT_NEAR(sp.stats.radius_ratio, std::cbrt(vhi / vlo), 1e-12);
  EXPECT_NEAR(sp.stats.radius_ratio, o.radius_ratio, 0.05);
  // no overlap between grains beyond the packing's zero-energy threshold (brute force)
  double worst = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      if (gof[i] == gof[j]) continue;
      worst = std::max(worst, (r[i] + r[j] - (c[i] - c[j]).norm()) / std::min(r[i], r[j]));
    }
  EXPECT_LT(worst, 2e-4);
  // every sphere inside the cylinder walls
  const auto* cyl = dynamic_cast<const CylinderSpecimen*>(sp.geometry.get());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_LE(std::hypot(c[i].x(), c[i].y()) + r[i], cyl->radius_m() + 2e-4 * r[i]);
    EXPECT_GE(c[i].z() - r[i], -2e-4 * r[i]);
    EXPECT_LE(c[i].z() + r[i], cyl->dimensions().height_m + 2e-4 * r[i]);
  }
  // deviates are standard normal-ish
  double mean = 0;
  for (const auto& b : sp.bonds) mean += b.normal_strength_deviate;
  mean /= static_cast<double>(sp.bonds.size());
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(static_cast<double>(sp.bonds.size())));
  EXPECT_GT(sp.stats.upscaling_factor, 1.0);
}

// The default material and the builder's default targets (porosity 0.22, coordination 9,
// grain radius ratio 1.66 from Table 1) on a small cylinder (1 000 grains, the size of
// `reproduce --quick`), by overgrowth: all three reached, the grain ratio within the
// documented ±0.05. Without the proportional overgrowth and the equivalent-radius sizing
// the ratio was 1.82 before growth (doublet vs triplet member radii) and ≈ 1.88 after it.
TEST(Builder, DefaultMaterialReachesTheGrainRadiusRatio) {
  const model::Material mat;
  SampleOptions o;
  o.cementation = Cementation::Overgrowth;
  o.coordination_tolerance = 0.25;
  const double s = std::cbrt(1000.0 / 20000.0);
  o.geometry = std::make_shared<CylinderSpecimen>(CylinderDimensions{0.038 * s, 0.090 * s});
  o.grains = 1000;
  o.threads = 1;
  o.radius_ratio = mat.radius_ratio;
  ASSERT_DOUBLE_EQ(o.radius_ratio, 1.66);
  const Specimen sp = build_specimen(o, mat);
  EXPECT_NEAR(sp.stats.porosity, 0.22, 0.01);
  EXPECT_NEAR(sp.stats.coordination_number, 9.0, 0.5);
  std::vector<double> v;
  for (const auto& g : sp.grains) v.push_back(g.mass / mat.grain_density_kg_m3);
  EXPECT_NEAR(grain_radius_ratio(v), sp.stats.radius_ratio, 1e-12);
  EXPECT_NEAR(sp.stats.radius_ratio, 1.66, 0.05);
  // the spheres alone span far more: the ratio the paper gives is not theirs
  EXPECT_GT(sp.stats.sphere_radius_ratio, 3.0);
  EXPECT_NE(sp.summary_json().at("radius_ratio_quantity").get<std::string>().find("equivalent"),
            std::string::npos);
}

TEST(Builder, SpecimenIsAtRestInTheEngine) {
  // the packing is force-free up to overlaps of ~1e-5 of a radius: released in the engine
  // (no walls, gravity off, bonds intact) no grain moves by more than 1e-4 of its size in
  // 300 steps (measured: 1.7e-5)
  const model::Material mat;
  SampleOptions o = small(300, 17);
  o.target_porosity = 0.30;
  o.porosity_tolerance = 0.02;
  const Specimen sp = build_specimen(o, mat);
  engine::EngineOptions eo;
  eo.threads = 1;
  engine::Simulation sim = sp.make_simulation(mat, eo);
  // grains may be re-sorted in memory: compare by their stable ids
  std::vector<Vec3> x0(sp.grains.size());
  for (std::size_t k = 0; k < sim.grain_ids().size(); ++k)
    x0[sim.grain_ids()[k]] = sim.grain_positions()[k];
  sim.run(300);
  double worst = 0.0;
  for (std::size_t k = 0; k < sim.grain_ids().size(); ++k) {
    worst = std::max(worst, (sim.grain_positions()[k] - x0[sim.grain_ids()[k]]).norm());
  }
  EXPECT_LT(worst, 1e-4 * sp.stats.mean_grain_radius_m);
}

TEST(Builder, SameSeedSameSpecimenOtherSeedOther) {
  const model::Material mat;
  SampleOptions o = small(300, 11);
  o.target_porosity = 0.30;
  o.porosity_tolerance = 0.02;
  const Specimen a = build_specimen(o, mat);
  const Specimen b = build_specimen(o, mat);
  o.seed = 12;
  const Specimen c = build_specimen(o, mat);
  ASSERT_EQ(a.grains.size(), b.grains.size());
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    ASSERT_EQ(a.grains[i].position, b.grains[i].position) << i;
    ASSERT_EQ(a.grains[i].mass, b.grains[i].mass) << i;
  }
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  for (std::size_t i = 0; i < a.bonds.size(); ++i) {
    EXPECT_EQ(a.bonds[i].sphere_a, b.bonds[i].sphere_a);
    EXPECT_EQ(a.bonds[i].normal_strength_deviate, b.bonds[i].normal_strength_deviate);
  }
  EXPECT_EQ(a.stats.porosity, b.stats.porosity);
  EXPECT_NE(a.grains[0].position, c.grains[0].position);
  EXPECT_NE(a.stats.porosity, c.stats.porosity);
}

// The whole build (jamming, overgrowth, mass properties, bonds) gives the same bits on one
// and on two threads (the load rule is switched off so that two threads really run).
TEST(Builder, SameSpecimenOnOneAndTwoThreads) {
  const model::Material mat;
  SampleOptions o = small(120, 13);
  o.target_porosity = 0.30;
  o.porosity_tolerance = 0.02;
  o.threads = 1;
  const Specimen a = build_specimen(o, mat);
  o.threads = 2;
  const Specimen b = build_specimen(o, mat);
  ASSERT_EQ(a.grains.size(), b.grains.size());
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    ASSERT_EQ(a.grains[i].position, b.grains[i].position) << i;
    ASSERT_EQ(a.grains[i].mass, b.grains[i].mass) << i;
    ASSERT_EQ(a.grains[i].principal_inertia, b.grains[i].principal_inertia) << i;
    ASSERT_EQ(a.grains[i].spheres.size(), b.grains[i].spheres.size()) << i;
    for (std::size_t m = 0; m < a.grains[i].spheres.size(); ++m)
      ASSERT_EQ(a.grains[i].spheres[m].offset, b.grains[i].spheres[m].offset) << i;
  }
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  for (std::size_t i = 0; i < a.bonds.size(); ++i) {
    EXPECT_EQ(a.bonds[i].sphere_a, b.bonds[i].sphere_a);
    EXPECT_EQ(a.bonds[i].sphere_b, b.bonds[i].sphere_b);
  }
  EXPECT_EQ(a.stats.porosity, b.stats.porosity);
}

void expect_refusal(const SampleOptions& o, const std::string& fragment) {
  try {
    build_specimen(o, model::Material{});
    FAIL() << "built a specimen for an unreachable target";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("reachable"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("sample."), 0u) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

TEST(Builder, UnreachableTargetsAreRefusedWithTheReachableRange) {
  SampleOptions o = small(300, 5);
  o.auto_clump_mix = false;
  o.clump_mix = {{"sphere", 1.0}};
  o.target_porosity = 0.05;  // single spheres: refused before packing
  expect_refusal(o, "0.300 to 0.500");
  o = small(300, 5);
  o.target_coordination_number = 14.0;  // refused before packing
  expect_refusal(o, "coordination");
  o = small(300, 5);
  o.target_porosity = 0.22;  // members as large as the packed spheres: growth stops near 0.3
  o.min_member_radius_fraction = 1.0;
  o.max_spheres_per_grain = 4;
  expect_refusal(o, "min_member_radius_fraction");
  o = small(300, 5);
  o.target_porosity = 0.30;
  o.porosity_tolerance = 0.02;
  o.target_coordination_number = 12.0;  // more than the gap tolerance allows
  o.max_gap_fraction = 0.01;
  expect_refusal(o, "max_gap_fraction");
}

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `arenite sample` on the example with overrides: exit code 2, the message on stderr
/// naming the key and the reachable range, and no output directory.
void expect_cli_refusal(const std::string& overrides, const std::vector<std::string>& needles) {
  ASSERT_TRUE(fs::is_regular_file(ARENITE_BINARY))
      << "build the `arenite` target first: " << ARENITE_BINARY;
  const fs::path dir =
      fs::temp_directory_path() / ("arenite-sample-refusal-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "out", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + ARENITE_BINARY + "' sample '" + ARENITE_TEST_DATA_DIR +
                          "/../examples/sample.toml' --out '" + out.string() + "' --threads 1 " +
                          overrides + " >/dev/null 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string msg = slurp(err);
  for (const auto& n : needles)
    EXPECT_NE(msg.find(n), std::string::npos) << n << " not in: " << msg;
  EXPECT_FALSE(fs::exists(out)) << "the refused command wrote " << out;
  fs::remove_all(dir);
}

TEST(SampleCli, UnreachableTargetsExitTwoAndWriteNothing) {
  expect_cli_refusal(
      "--set sample.cementation=overgrowth --set sample.clump_mix=table --set "
      "sample.clump_mix.sphere=1 --set sample.target_porosity=0.05",
      {"sample.target_porosity = 0.050", "reachable", "0.300 to 0.500"});
  expect_cli_refusal("--set sample.target_porosity=0.05",
                     {"sample.target_porosity = 0.050", "overlap", "0.100 to 0.500"});
  expect_cli_refusal("--set sample.target_coordination_number=14",
                     {"sample.target_coordination_number = 14.00", "reachable: 3 to 13"});
}

TEST(SampleConfig, KeysScriptsRelyOnAndMaterialDefaults) {
  io::Schema schema;
  schema.sections.push_back(model::material_schema());
  schema.add(sample_config_schema());
  const auto cfg = io::Config::parse("[sample]\ngrains = 1234\nseed = 9\n", "t.toml", schema,
                                     {"sample.target_coordination_number=8.5"});
  model::Material m;
  m.porosity = 0.3;
  const SampleOptions o = sample_options_from_config(cfg, m);
  EXPECT_EQ(o.grains, 1234u);
  EXPECT_EQ(o.seed, 9u);
  EXPECT_DOUBLE_EQ(o.target_porosity, 0.3);  // from the material
  EXPECT_DOUBLE_EQ(o.target_coordination_number, 8.5);
  EXPECT_DOUBLE_EQ(o.radius_ratio, 1.66);
  EXPECT_EQ(o.geometry->kind(), "cylinder");
  EXPECT_NEAR(o.geometry->volume_m3(), M_PI * 0.019 * 0.019 * 0.09, 1e-12);
  EXPECT_THROW(io::Config::parse("[sample]\ntarget_porosity = 1.5\n", "t.toml", schema),
               InputError);
  const auto v = io::Config::parse("[sample]\ngeometry = \"vnotch\"\n", "t.toml", schema);
  EXPECT_EQ(sample_options_from_config(v, m).geometry->kind(), "vnotch");
}

}  // namespace
}  // namespace arenite::sample
