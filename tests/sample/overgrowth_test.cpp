// tests/sample/overgrowth_test.cpp — cement overgrowth: the lens volume against closed
// forms, and growth on a small jammed packing: porosity falls to the target, no new
// overlap between grains, members within their radius bounds, overlapping their core
// and inside the specimen; unreachable targets stop with reached = false.
#include "arenite/sample/overgrowth.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>

#include "arenite/sample/jamming.hpp"
#include "arenite/sample/size_distribution.hpp"

namespace arenite::sample {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Overgrowth, LensVolumeClosedForms) {
  EXPECT_DOUBLE_EQ(lens_volume(1.0, 1.0, 2.0), 0.0);                      // touching
  EXPECT_DOUBLE_EQ(lens_volume(1.0, 0.5, 0.3), 4.0 / 3.0 * kPi * 0.125);  // contained
  // equal spheres at d = r: V = π(4r + d)(2r − d)²/12 = 5πr³/12
  EXPECT_NEAR(lens_volume(1.0, 1.0, 1.0), 5.0 * kPi / 12.0, 1e-14);
  // continuity at both ends
  EXPECT_NEAR(lens_volume(1.0, 0.5, 0.5 + 1e-9), 4.0 / 3.0 * kPi * 0.125, 1e-8);
  EXPECT_NEAR(lens_volume(1.0, 0.5, 1.5 - 1e-9), 0.0, 1e-8);
}

TEST(Overgrowth, MemberAddedVolumeAgainstClosedForms) {
  const Vec3 o = Vec3::Zero();
  const double v1 = 4.0 / 3.0 * kPi;
  EXPECT_NEAR(member_added_volume(o, 1.0, {}, {}), v1, 1e-12);                     // alone
  EXPECT_NEAR(member_added_volume(o, 1.0, {Vec3(3, 0, 0)}, {1.0}), v1, 1e-12);     // apart
  EXPECT_NEAR(member_added_volume(o, 0.5, {Vec3(0.2, 0, 0)}, {1.0}), 0.0, 1e-12);  // inside
  // an equal sphere at d = r, along x and along y: V − 5π/12 (lens_volume)
  const double half_lens = v1 - 5.0 * kPi / 12.0;
  EXPECT_NEAR(member_added_volume(o, 1.0, {Vec3(1, 0, 0)}, {1.0}), half_lens, 0.01 * half_lens);
  EXPECT_NEAR(member_added_volume(o, 1.0, {Vec3(0, 1, 0)}, {1.0}), half_lens, 0.01 * half_lens);
  // two equal neighbours at d = r on opposite sides (their lenses do not meet): V − 2 lens
  EXPECT_NEAR(member_added_volume(o, 1.0, {Vec3(1, 0, 0), Vec3(-1, 0, 0)}, {1.0, 1.0}),
              v1 - 5.0 * kPi / 6.0, 0.01 * (v1 - 5.0 * kPi / 6.0));
  // the same neighbour twice: the lens counts once (pairwise subtraction would count it twice)
  EXPECT_NEAR(member_added_volume(o, 1.0, {Vec3(1, 0, 0), Vec3(1, 0, 0)}, {1.0, 1.0}), half_lens,
              0.01 * half_lens);
}

GrainSpheres jammed(const SpecimenGeometry& geom, std::size_t n, std::uint64_t seed) {
  SeededRandom rng(seed);
  std::vector<RigidShape> s(n);
  for (auto& sh : s) {
    const double r = rng.uniform(1.0, 1.66) * 1e-3;
    sh.offsets_m = {Vec3::Zero()};
    sh.radii_m = {r};
    sh.volume_m3 = 4.0 / 3.0 * kPi * r * r * r;
  }
  JammingOptions o;
  o.seed = seed;
  const JammedPacking p = jam_grains(geom, s, o);
  return GrainSpheres{p.centres, p.radii};
}

double smallest_core_radius(const GrainSpheres& w) {
  double r_min = 1e9;
  for (const auto& v : w.radii) r_min = std::min(r_min, v[0]);
  return r_min;
}

/// Growth down to the porosity target with members from 0.5 × the smallest core radius
/// r_min up to the grain's own core, centres within the core radius + 0.8 × their own.
OvergrowthOptions growth_options(double r_min, double target_porosity, int max_spheres_per_grain,
                                 std::uint64_t seed) {
  OvergrowthOptions o;
  o.target_porosity = target_porosity;
  o.min_member_radius_m = 0.5 * r_min;
  o.max_spheres_per_grain = max_spheres_per_grain;
  o.member_reach = 0.8;
  o.seed = seed;
  return o;
}

TEST(Overgrowth, FillsPoresToTheTargetWithoutNewOverlaps) {
  const CuboidSpecimen box(CuboidDimensions{0.018, 0.018, 0.018});
  GrainSpheres w = jammed(box, 500, 3);
  const double r_min = smallest_core_radius(w);
  const GrainSpheres before = w;
  const OvergrowthOptions o = growth_options(r_min, 0.33, 8, 5);
  const OvergrowthResult res = grow_overgrowth(box, w, o);
  EXPECT_GT(res.porosity_start, 0.38);
  EXPECT_TRUE(res.reached);
  EXPECT_LE(res.porosity, o.target_porosity + o.stop_above_target);
  EXPECT_GT(res.porosity, o.target_porosity - 0.01);
  EXPECT_GT(res.members_added, 0u);
  std::size_t added = 0;
  for (std::size_t g = 0; g < w.centres.size(); ++g) {
    ASSERT_EQ(w.centres[g][0], before.centres[g][0]);  // cores stay
    ASSERT_LE(w.centres[g].size(), 8u);
    added += w.centres[g].size() - 1;
    const double R0 = w.radii[g][0];
    for (std::size_t m = 1; m < w.centres[g].size(); ++m) {
      const double rm = w.radii[g][m];
      EXPECT_GE(rm, o.min_member_radius_m * (1 - 1e-12));
      EXPECT_LE(rm, R0 * (1 + 1e-12));
      EXPECT_LE((w.centres[g][m] - w.centres[g][0]).norm(), R0 + o.member_reach * rm + 1e-12);
      EXPECT_LE(box.signed_distance(w.centres[g][m]), -rm * (1 - 1e-9));
    }
  }
  EXPECT_EQ(added, res.members_added);
  // no sphere of one grain overlaps a sphere of another beyond what the cores did
  double worst = 0.0;
  for (std::size_t g = 0; g < w.centres.size(); ++g)
    for (std::size_t h = g + 1; h < w.centres.size(); ++h)
      for (std::size_t a = 0; a < w.centres[g].size(); ++a)
        for (std::size_t b = 0; b < w.centres[h].size(); ++b) {
          if (a == 0 && b == 0) continue;
          const double d = (w.centres[g][a] - w.centres[h][b]).norm();
          worst = std::max(worst, (w.radii[g][a] + w.radii[h][b] - d) / r_min);
        }
  EXPECT_LT(worst, 1e-9);
}

// Proportional growth: with each grain's volume before growth given, no grain grows beyond
// (1 + f) times it (f the reported common cap, plus the one-member overshoot the choice
// allows), so the equivalent-radius ratio of the grains stays near that of the cores.
TEST(Overgrowth, VolumeCapsKeepTheGrainRadiusRatio) {
  const CuboidSpecimen box(CuboidDimensions{0.018, 0.018, 0.018});
  GrainSpheres w = jammed(box, 500, 3);
  double r_min = 1e9, r_max = 0.0;
  std::vector<double> v0;
  for (const auto& v : w.radii) {
    r_min = std::min(r_min, v[0]), r_max = std::max(r_max, v[0]);
    v0.push_back(4.0 / 3.0 * kPi * v[0] * v[0] * v[0]);
  }
  OvergrowthOptions o = growth_options(r_min, 0.33, 8, 5);
  o.grain_volume_m3 = v0;
  const OvergrowthResult res = grow_overgrowth(box, w, o);
  EXPECT_TRUE(res.reached);
  EXPECT_GT(res.growth_cap_fraction, 0.05);
  // each grain's union volume, member by member (finer lines than the builder's)
  double f_max = 0.0, vmin = 1e300, vmax = 0.0;
  for (std::size_t g = 0; g < w.centres.size(); ++g) {
    double v = v0[g];
    for (std::size_t m = 1; m < w.centres[g].size(); ++m) {
      const std::vector<Vec3> c(w.centres[g].begin(), w.centres[g].begin() + m);
      const std::vector<double> r(w.radii[g].begin(), w.radii[g].begin() + m);
      v += member_added_volume(w.centres[g][m], w.radii[g][m], c, r, 48);
    }
    f_max = std::max(f_max, v / v0[g] - 1.0);
    vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  EXPECT_LE(f_max, 1.05 * (1.0 + res.growth_cap_fraction) - 1.0);
  const double ratio_before = r_max / r_min, ratio_after = std::cbrt(vmax / vmin);
  EXPECT_NEAR(ratio_after, ratio_before, 0.03 * ratio_before);
}

TEST(Overgrowth, UnreachableTargetStopsUnreached) {
  const CuboidSpecimen box(CuboidDimensions{0.012, 0.012, 0.012});
  GrainSpheres w = jammed(box, 150, 8);
  OvergrowthOptions o;
  o.target_porosity = 0.10;
  o.min_member_radius_m = 1e-3;  // the smallest core: members as big as the cores
  o.max_spheres_per_grain = 3;
  const OvergrowthResult res = grow_overgrowth(box, w, o);
  EXPECT_FALSE(res.reached);
  EXPECT_GT(res.porosity, 0.2);
  EXPECT_LT(res.porosity, res.porosity_start);
}

// The candidate search runs in parallel against the state at the start of a pass and the
// candidates are taken serially in the pass's order: the same bits with 1 and 2 threads;
// another seed grows other members.
TEST(Overgrowth, SameSeedSameBitsWithAnyThreadCountOtherSeedOther) {
  const CuboidSpecimen box(CuboidDimensions{0.012, 0.012, 0.012});
  const GrainSpheres start = jammed(box, 150, 4);
  const double r_min = smallest_core_radius(start);
  OvergrowthOptions o = growth_options(r_min, 0.30, 6, 9);
  o.clearance_m = 0.01 * r_min;
  const int threads = omp_get_max_threads();
  GrainSpheres a = start, b = start, c = start;
  omp_set_num_threads(1);
  const OvergrowthResult ra = grow_overgrowth(box, a, o);
  omp_set_num_threads(2);
  const OvergrowthResult rb = grow_overgrowth(box, b, o);
  omp_set_num_threads(threads);
  o.seed = 10;
  grow_overgrowth(box, c, o);
  EXPECT_GT(ra.members_added, 150u);
  EXPECT_EQ(ra.members_added, rb.members_added);
  EXPECT_EQ(ra.porosity, rb.porosity);
  bool other = false;
  for (std::size_t g = 0; g < a.centres.size(); ++g) {
    ASSERT_EQ(a.centres[g].size(), b.centres[g].size()) << g;
    for (std::size_t m = 0; m < a.centres[g].size(); ++m) {
      ASSERT_EQ(a.centres[g][m], b.centres[g][m]) << g << " " << m;
      ASSERT_EQ(a.radii[g][m], b.radii[g][m]) << g << " " << m;
    }
    other = other || a.centres[g].size() != c.centres[g].size() ||
            (a.centres[g].size() > 1 && a.centres[g][1] != c.centres[g][1]);
  }
  EXPECT_TRUE(other);
}

// More candidate directions and radii find larger additions: the same porosity is reached
// with fewer member spheres (the point of the 64 × 8 default).
TEST(Overgrowth, MoreCandidatesNeedFewerMembers) {
  const CuboidSpecimen box(CuboidDimensions{0.012, 0.012, 0.012});
  const GrainSpheres start = jammed(box, 150, 6);
  OvergrowthOptions o = growth_options(smallest_core_radius(start), 0.30, 12, 3);
  GrainSpheres few = start, many = start;
  o.directions = 16;
  o.candidate_radii = 3;
  const OvergrowthResult rf = grow_overgrowth(box, few, o);
  o.directions = 64;
  o.candidate_radii = 8;
  const OvergrowthResult rm = grow_overgrowth(box, many, o);
  ASSERT_TRUE(rf.reached);
  ASSERT_TRUE(rm.reached);
  EXPECT_LT(static_cast<double>(rm.members_added), 0.9 * static_cast<double>(rf.members_added));
}

}  // namespace
}  // namespace arenite::sample
