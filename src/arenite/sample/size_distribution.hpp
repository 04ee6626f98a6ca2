// sample/size_distribution.hpp — grain radii: the distribution (radius ratio 1.66 of the
// paper, uniform in radius as PFC does it, or log-uniform), reproducible sampling, and the
// upscaling that makes a target grain count fill a specimen at a target porosity.
//
// Promise: the same seed gives the same radii on every platform and standard library —
// the bits come from std::mt19937_64 (whose sequence the C++ standard fixes) and every
// conversion to doubles, uniform or normal, is done here, not by <random>'s
// distributions. Radii are in metres; "mean radius" is the number mean E[r]; a grain of
// equivalent radius r has solid volume 4/3·π·r³ whatever its clump shape.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace arenite::sample {

/// A reproducible stream of random numbers (also meant for per-bond strength draws).
class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t next_u64() { return engine_(); }
  /// Uniform on [0, 1) with 53 random bits: (x >> 11) · 2⁻⁵³.
  double uniform();
  /// Uniform on [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal by Marsaglia's polar method (uses only sqrt and log).
  double standard_normal();
  double normal(double mean, double sd) { return mean + sd * standard_normal(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

enum class RadiusDistribution {
  uniform,      ///< r uniform on [r_min, r_max] (PFC's convention)
  log_uniform,  ///< ln r uniform on [ln r_min, ln r_max] (equal numbers per size ratio)
};

/// "uniform" / "log_uniform".
std::string to_string(RadiusDistribution d);
/// Throws std::invalid_argument listing the accepted names.
RadiusDistribution radius_distribution_from_string(const std::string& name);

struct SizeDistribution {
  RadiusDistribution kind = RadiusDistribution::uniform;
  double radius_ratio = 1.66;  ///< r_max / r_min, ≥ 1 (Table 1: 1.66)

  /// Throws std::invalid_argument unless radius_ratio is finite and in [1, 100].
  void validate() const;
  /// r_min for a given number-mean radius (r_max = radius_ratio · r_min).
  double min_radius_for_mean(double mean_radius_m) const;
  /// E[r³] / E[r]³ of the distribution's shape (1 for equal spheres); uniform:
  /// 2(1+R²)/(1+R)²; log-uniform: (R³−1)·ln²R / (3(R−1)³).
  double third_moment_factor() const;
};

/// `count` radii with number mean `mean_radius_m` (in expectation), drawn from `dist`.
std::vector<double> sample_radii(std::size_t count, double mean_radius_m,
                                 const SizeDistribution& dist, std::uint64_t seed);

/// Multiplies all radii by one factor so that Σ 4/3·π·r³ = solid_volume_m3 exactly
/// (a finite sample's volume scatters around its expectation). Returns the factor.
double rescale_to_solid_volume(std::vector<double>& radii, double solid_volume_m3);

struct GrainScale {
  double mean_radius_m = 0.0;  ///< number mean E[r] of the simulated grains
  double min_radius_m = 0.0;
  double max_radius_m = 0.0;
  double solid_volume_m3 = 0.0;     ///< (1 − φ)·V
  double real_mean_radius_m = 0.0;  ///< of the real grains
  double upscaling_factor = 0.0;    ///< mean_radius_m / real_mean_radius_m
  double real_grain_count = 0.0;    ///< grains the real specimen holds at that porosity
  std::string note;                 ///< one sentence saying all of the above
};

/// The mean radius at which `grain_count` grains of distribution `dist` have solid volume
/// (1 − target_porosity)·specimen_volume_m3:
///   N · 4/3·π · E[r³] = (1 − φ)·V,  E[r³] = third_moment_factor · E[r]³.
/// The real grains (diameters real_diameter_min_m … real_diameter_max_m, uniform in
/// diameter; the paper's 60–100 µm) give the upscaling factor reported in `note`.
/// Throws std::invalid_argument for grain_count 0, V ≤ 0, φ outside (0, 1) or a bad range.
GrainScale grain_scale_for_target(std::size_t grain_count, double specimen_volume_m3,
                                  double target_porosity, const SizeDistribution& dist = {},
                                  double real_diameter_min_m = 60e-6,
                                  double real_diameter_max_m = 100e-6);

}  // namespace arenite::sample
