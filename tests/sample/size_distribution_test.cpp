// tests/sample/size_distribution_test.cpp — reproducible random numbers (pinned to the
// standard's mt19937_64 sequence), radius sampling for both distributions, their moment
// factors, and the mean radius that makes N grains fill a volume at a target porosity.
#include "arenite/sample/size_distribution.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace arenite::sample {
namespace {

constexpr double kPi = std::numbers::pi;

double solid_volume(const std::vector<double>& radii) {
  double v = 0.0;
  for (double r : radii) v += 4.0 / 3.0 * kPi * r * r * r;
  return v;
}

TEST(SeededRandom, FollowsTheStandardMersenneTwisterSequence) {
  // The C++ standard fixes the 10000th output of a default-seeded mt19937_64.
  SeededRandom rng(5489u);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = rng.next_u64();
  EXPECT_EQ(x, 9981545732273789042ULL);
  // uniform() is the top 53 bits of the next output.
  SeededRandom a(42), b(42);
  const std::uint64_t bits = a.next_u64();
  EXPECT_EQ(b.uniform(), static_cast<double>(bits >> 11) / 9007199254740992.0);
}

TEST(SeededRandom, UniformAndNormalHaveTheRightMoments) {
  SeededRandom rng(7);
  const int n = 200000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0;
  double umin = 1, umax = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    su += u;
    su2 += u * u;
    const double z = rng.normal(120e6, 10e6);
    sn += z;
    sn2 += z * z;
  }
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  EXPECT_NEAR(su / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(su2 / n - std::pow(su / n, 2), 1.0 / 12, 0.002);
  const double mean = sn / n, sd = std::sqrt(sn2 / n - mean * mean);
  EXPECT_NEAR(mean, 120e6, 4 * 10e6 / std::sqrt(n));
  EXPECT_NEAR(sd, 10e6, 0.01 * 10e6);
}

TEST(SampleRadii, UniformInRadiusWithTheRatio) {
  const SizeDistribution dist;  // uniform, 1.66
  const double mean = 0.001;
  const auto radii = sample_radii(50000, mean, dist, 1);
  const double r_min = dist.min_radius_for_mean(mean);
  EXPECT_NEAR(r_min, 2 * mean / 2.66, 1e-18);
  const auto [lo, hi] = std::minmax_element(radii.begin(), radii.end());
  EXPECT_GE(*lo, r_min);
  EXPECT_LE(*hi, 1.66 * r_min);
  EXPECT_NEAR(*hi / *lo, 1.66, 0.001);
  const double sample_mean = std::accumulate(radii.begin(), radii.end(), 0.0) / radii.size();
  const double sd = 0.66 * r_min / std::sqrt(12.0);
  EXPECT_NEAR(sample_mean, mean, 4 * sd / std::sqrt(radii.size()));
  // Uniform: each quarter of [r_min, r_max] holds a quarter of the grains.
  const auto first_quarter = std::count_if(radii.begin(), radii.end(),
                                           [&](double r) { return r < r_min * (1 + 0.66 / 4); });
  EXPECT_NEAR(first_quarter / 50000.0, 0.25, 0.01);
}

TEST(SampleRadii, LogUniformHasHalfTheGrainsBelowTheGeometricMidpoint) {
  const SizeDistribution dist{RadiusDistribution::log_uniform, 2.0};
  const double mean = 0.001;
  const auto radii = sample_radii(50000, mean, dist, 3);
  const double r_min = dist.min_radius_for_mean(mean);
  EXPECT_NEAR(r_min * (2.0 - 1.0) / std::log(2.0), mean, 1e-15);
  const double mid = r_min * std::sqrt(2.0);
  const auto below = std::count_if(radii.begin(), radii.end(), [&](double r) { return r < mid; });
  EXPECT_NEAR(below / 50000.0, 0.5, 0.01);
  const double sample_mean = std::accumulate(radii.begin(), radii.end(), 0.0) / radii.size();
  EXPECT_NEAR(sample_mean, mean, 0.003 * mean);
}

TEST(SampleRadii, SameSeedSameRadiiOtherSeedOtherRadii) {
  const SizeDistribution dist;
  const auto a = sample_radii(1000, 0.001, dist, 2024);
  const auto b = sample_radii(1000, 0.001, dist, 2024);
  const auto c = sample_radii(1000, 0.001, dist, 2025);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // Pinned to the algorithm: r = r_min (1 + u (R − 1)), u = top 53 bits of mt19937_64.
  std::mt19937_64 engine(2024);
  const double u = static_cast<double>(engine() >> 11) / 9007199254740992.0;
  const double r_min = 2 * 0.001 / 2.66;
  EXPECT_EQ(a[0], r_min * (1.0 + u * 0.66));
}

TEST(SizeDistribution, ThirdMomentFactorMatchesTheSamples) {
  for (const SizeDistribution dist : {SizeDistribution{RadiusDistribution::uniform, 1.66},
                                      SizeDistribution{RadiusDistribution::uniform, 3.0},
                                      SizeDistribution{RadiusDistribution::log_uniform, 1.66},
                                      SizeDistribution{RadiusDistribution::log_uniform, 5.0}}) {
    SCOPED_TRACE(to_string(dist.kind) + " " + std::to_string(dist.radius_ratio));
    const auto radii = sample_radii(400000, 1.0, dist, 9);
    double m1 = 0, m3 = 0;
    for (double r : radii) {
      m1 += r;
      m3 += r * r * r;
    }
    m1 /= radii.size();
    m3 /= radii.size();
    EXPECT_NEAR(m3 / (m1 * m1 * m1), dist.third_moment_factor(), 0.005);
  }
  EXPECT_DOUBLE_EQ((SizeDistribution{RadiusDistribution::uniform, 1.0}).third_moment_factor(), 1.0);
  EXPECT_DOUBLE_EQ((SizeDistribution{RadiusDistribution::log_uniform, 1.0}).third_moment_factor(),
                   1.0);
  // Uniform closed form by hand for R = 2: E[r³]/E[r]³ = 2(1+4)/9.
  EXPECT_NEAR((SizeDistribution{RadiusDistribution::uniform, 2.0}).third_moment_factor(),
              10.0 / 9.0, 1e-15);
}

TEST(GrainScale, MeanRadiusForTargetPorosityRoundTrips) {
  const double volume = kPi * 0.019 * 0.019 * 0.090;  // the paper's cylinder
  const std::size_t n = 20000;
  const GrainScale g = grain_scale_for_target(n, volume, 0.22);
  EXPECT_NEAR(g.solid_volume_m3, 0.78 * volume, 1e-18);
  // N grains of the expected E[r³] fill exactly (1 − φ) V.
  const SizeDistribution dist;
  EXPECT_NEAR(n * 4.0 / 3.0 * kPi * dist.third_moment_factor() * std::pow(g.mean_radius_m, 3),
              g.solid_volume_m3, 1e-12 * g.solid_volume_m3);
  EXPECT_NEAR(g.max_radius_m / g.min_radius_m, 1.66, 1e-12);
  EXPECT_NEAR(0.5 * (g.min_radius_m + g.max_radius_m), g.mean_radius_m, 1e-15);
  // A finite sample fills it to within its scatter; rescaling makes it exact.
  auto radii = sample_radii(n, g.mean_radius_m, dist, 77);
  const double porosity = 1.0 - solid_volume(radii) / volume;
  EXPECT_NEAR(porosity, 0.22, 0.01);
  const double factor = rescale_to_solid_volume(radii, g.solid_volume_m3);
  EXPECT_NEAR(factor, 1.0, 0.02);
  EXPECT_NEAR(1.0 - solid_volume(radii) / volume, 0.22, 1e-12);
  // Upscaling relative to the real 60–100 µm grains (mean radius 40 µm).
  EXPECT_NEAR(g.real_mean_radius_m, 40e-6, 1e-18);
  EXPECT_NEAR(g.upscaling_factor, g.mean_radius_m / 40e-6, 1e-9);
  EXPECT_GT(g.upscaling_factor, 10.0);
  EXPECT_GT(g.real_grain_count, 1e8);
  EXPECT_NE(g.note.find("times larger than the real 60-100 um grains"), std::string::npos)
      << g.note;
  EXPECT_NE(g.note.find("20000 grains"), std::string::npos) << g.note;
  // More grains, smaller grains: r ∝ N^(−1/3).
  const GrainScale g8 = grain_scale_for_target(8 * n, volume, 0.22);
  EXPECT_NEAR(g8.mean_radius_m, 0.5 * g.mean_radius_m, 1e-15);
}

TEST(GrainScale, RejectsImpossibleTargets) {
  EXPECT_THROW(grain_scale_for_target(0, 1e-4, 0.22), std::invalid_argument);
  EXPECT_THROW(grain_scale_for_target(100, 0.0, 0.22), std::invalid_argument);
  EXPECT_THROW(grain_scale_for_target(100, 1e-4, 0.0), std::invalid_argument);
  EXPECT_THROW(grain_scale_for_target(100, 1e-4, 1.0), std::invalid_argument);
  EXPECT_THROW(grain_scale_for_target(100, 1e-4, 0.22, {RadiusDistribution::uniform, 0.5}),
               std::invalid_argument);
  EXPECT_THROW(grain_scale_for_target(100, 1e-4, 0.22, {}, 100e-6, 60e-6), std::invalid_argument);
  EXPECT_THROW(sample_radii(10, -1.0, {}, 1), std::invalid_argument);
  std::vector<double> bad{0.001, -0.001};
  EXPECT_THROW(rescale_to_solid_volume(bad, 1e-9), std::invalid_argument);
  try {
    grain_scale_for_target(100, 1e-4, 1.5);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(0, 1)"), std::string::npos) << e.what();
  }
}

TEST(RadiusDistribution, NamesRoundTrip) {
  for (const auto d : {RadiusDistribution::uniform, RadiusDistribution::log_uniform}) {
    EXPECT_EQ(radius_distribution_from_string(to_string(d)), d);
  }
  try {
    radius_distribution_from_string("gaussian");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("log_uniform"), std::string::npos);
  }
}

}  // namespace
}  // namespace arenite::sample
