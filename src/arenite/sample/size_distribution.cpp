// sample/size_distribution.cpp — radius sampling and upscaling (see the header's promise;
// formulas in docs/specimen.md §Grain sizes).
#include "arenite/sample/size_distribution.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace arenite::sample {
namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

}  // namespace

double SeededRandom::uniform() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double SeededRandom::standard_normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0.0, v = 0.0, s = 0.0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

std::string to_string(RadiusDistribution d) {
  switch (d) {
    case RadiusDistribution::uniform:
      return "uniform";
    case RadiusDistribution::log_uniform:
      return "log_uniform";
  }
  return "unknown";
}

RadiusDistribution radius_distribution_from_string(const std::string& name) {
  if (name == "uniform") return RadiusDistribution::uniform;
  if (name == "log_uniform") return RadiusDistribution::log_uniform;
  throw std::invalid_argument("unknown radius distribution \"" + name +
                              "\"; accepted: uniform, log_uniform");
}

void SizeDistribution::validate() const {
  if (!std::isfinite(radius_ratio) || radius_ratio < 1.0 || radius_ratio > 100.0) {
    std::ostringstream os;
    os << "SizeDistribution: radius_ratio = " << radius_ratio
       << " is outside the allowed range [1, 100] (r_max / r_min)";
    throw std::invalid_argument(os.str());
  }
}

double SizeDistribution::min_radius_for_mean(double mean_radius_m) const {
  validate();
  const double R = radius_ratio;
  switch (kind) {
    case RadiusDistribution::uniform:
      return 2.0 * mean_radius_m / (1.0 + R);
    case RadiusDistribution::log_uniform:
      // E[r] = r_min (R − 1) / ln R.
      return R - 1.0 < 1e-12 ? mean_radius_m : mean_radius_m * std::log(R) / (R - 1.0);
  }
  return mean_radius_m;
}

double SizeDistribution::third_moment_factor() const {
  validate();
  const double R = radius_ratio;
  switch (kind) {
    case RadiusDistribution::uniform:
      return 2.0 * (1.0 + R * R) / ((1.0 + R) * (1.0 + R));
    case RadiusDistribution::log_uniform: {
      if (R - 1.0 < 1e-9) return 1.0;  // the limit; 1 + (R−1)²/4 + … otherwise
      const double l = std::log(R);
      return (R * R * R - 1.0) * l * l / (3.0 * std::pow(R - 1.0, 3));
    }
  }
  return 1.0;
}

std::vector<double> sample_radii(std::size_t count, double mean_radius_m,
                                 const SizeDistribution& dist, std::uint64_t seed) {
  if (!std::isfinite(mean_radius_m) || mean_radius_m <= 0.0) {
    throw std::invalid_argument("sample_radii: mean_radius_m must be finite and > 0");
  }
  const double r_min = dist.min_radius_for_mean(mean_radius_m);
  const double R = dist.radius_ratio;
  SeededRandom rng(seed);
  std::vector<double> radii(count);
  for (auto& r : radii) {
    const double u = rng.uniform();
    switch (dist.kind) {
      case RadiusDistribution::uniform:
        r = r_min * (1.0 + u * (R - 1.0));
        break;
      case RadiusDistribution::log_uniform:
        r = r_min * std::exp(u * std::log(R));
        break;
    }
  }
  return radii;
}

double rescale_to_solid_volume(std::vector<double>& radii, double solid_volume_m3) {
  if (!std::isfinite(solid_volume_m3) || solid_volume_m3 <= 0.0) {
    throw std::invalid_argument("rescale_to_solid_volume: solid_volume_m3 must be finite and > 0");
  }
  double v = 0.0;
  for (double r : radii) {
    if (!std::isfinite(r) || r <= 0.0) {
      throw std::invalid_argument("rescale_to_solid_volume: radii must be finite and > 0");
    }
    v += sphere_volume(r);
  }
  if (v == 0.0) throw std::invalid_argument("rescale_to_solid_volume: no radii");
  const double s = std::cbrt(solid_volume_m3 / v);
  for (double& r : radii) r *= s;
  return s;
}

GrainScale grain_scale_for_target(std::size_t grain_count, double specimen_volume_m3,
                                  double target_porosity, const SizeDistribution& dist,
                                  double real_diameter_min_m, double real_diameter_max_m) {
  if (grain_count == 0) {
    throw std::invalid_argument("grain_scale_for_target: grain_count must be >= 1");
  }
  if (!std::isfinite(specimen_volume_m3) || specimen_volume_m3 <= 0.0) {
    throw std::invalid_argument(
        "grain_scale_for_target: specimen_volume_m3 must be finite and > 0");
  }
  if (!std::isfinite(target_porosity) || target_porosity <= 0.0 || target_porosity >= 1.0) {
    std::ostringstream os;
    os << "grain_scale_for_target: target_porosity = " << target_porosity
       << " is outside the allowed range (0, 1)";
    throw std::invalid_argument(os.str());
  }
  if (!std::isfinite(real_diameter_min_m) || !std::isfinite(real_diameter_max_m) ||
      real_diameter_min_m <= 0.0 || real_diameter_max_m < real_diameter_min_m) {
    throw std::invalid_argument(
        "grain_scale_for_target: the real grain diameters need 0 < min <= max (metres)");
  }
  dist.validate();
  GrainScale g;
  g.solid_volume_m3 = (1.0 - target_porosity) * specimen_volume_m3;
  const double mean_r3 = g.solid_volume_m3 / (static_cast<double>(grain_count) * 4.0 / 3.0 * kPi);
  g.mean_radius_m = std::cbrt(mean_r3 / dist.third_moment_factor());
  g.min_radius_m = dist.min_radius_for_mean(g.mean_radius_m);
  g.max_radius_m = dist.radius_ratio * g.min_radius_m;
  // Real grains: uniform in diameter over the measured range.
  const SizeDistribution real{RadiusDistribution::uniform,
                              real_diameter_max_m / real_diameter_min_m};
  g.real_mean_radius_m = 0.25 * (real_diameter_min_m + real_diameter_max_m);
  const double real_r3 = real.third_moment_factor() * std::pow(g.real_mean_radius_m, 3);
  g.real_grain_count = g.solid_volume_m3 / (4.0 / 3.0 * kPi * real_r3);
  g.upscaling_factor = g.mean_radius_m / g.real_mean_radius_m;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "upscaled: %zu grains of mean radius %.3g mm (%.3g-%.3g mm, %s, ratio %.3g) fill "
                "%.4g cm3 at porosity %.3g; they are %.3g times larger than the real %.3g-%.3g um "
                "grains (mean radius %.3g um), of which the specimen would hold %.3g",
                grain_count, g.mean_radius_m * 1e3, g.min_radius_m * 1e3, g.max_radius_m * 1e3,
                to_string(dist.kind).c_str(), dist.radius_ratio, specimen_volume_m3 * 1e6,
                target_porosity, g.upscaling_factor, real_diameter_min_m * 1e6,
                real_diameter_max_m * 1e6, g.real_mean_radius_m * 1e6, g.real_grain_count);
  g.note = buf;
  return g;
}

}  // namespace arenite::sample
