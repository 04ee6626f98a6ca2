// sample/cementation.cpp — see cementation.hpp; procedure in docs/specimen.md.
#include "arenite/sample/cementation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "arenite/io/errors.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

namespace {

struct Flat {
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
};

Flat flatten(const GrainSpheres& g) {
  Flat f;
  for (std::size_t i = 0; i < g.centres.size(); ++i) {
    f.centres.insert(f.centres.end(), g.centres[i].begin(), g.centres[i].end());
    f.radii.insert(f.radii.end(), g.radii[i].begin(), g.radii[i].end());
  }
  return f;
}

}  // namespace

InflationResult inflate_to_porosity(const SpecimenGeometry& geometry, GrainSpheres& grains,
                                    const InflationOptions& o) {
  if (!(o.target_porosity > 0.0 && o.target_porosity < 1.0) || !(o.tolerance > 0.0) ||
      !(o.max_inflation > 1.0) || o.max_iterations < 1) {
    throw std::invalid_argument("inflate_to_porosity: impossible options");
  }
  const Flat packed = flatten(grains);
  if (packed.radii.empty()) throw std::invalid_argument("inflate_to_porosity: no spheres");
  // one line grid for every trial (spacing from the packed radii): the measured solid
  // length along each line can only grow with s, so φ(s) falls monotonically
  double mean_r = 0.0;
  for (double r : packed.radii) mean_r += r;
  mean_r /= static_cast<double>(packed.radii.size());
  PorosityOptions po;
  po.line_spacing_m = mean_r / o.lines_per_mean_radius;
  std::vector<double> radii(packed.radii.size());
  int measured = 0;
  auto porosity_at = [&](double s) {
    for (std::size_t i = 0; i < radii.size(); ++i) radii[i] = s * packed.radii[i];
    ++measured;
    return measure_porosity(geometry, packed.centres, radii, po);
  };
  InflationResult res;
  const PorosityMeasurement at_one = porosity_at(1.0);
  res.packed_porosity = at_one.porosity;
  PorosityMeasurement best = at_one;
  double s = 1.0;
  if (at_one.porosity - o.target_porosity > o.tolerance) {
    const PorosityMeasurement at_max = porosity_at(o.max_inflation);
    if (at_max.porosity > o.target_porosity + o.tolerance) {
      throw InputError(fmt::format(
          "sample.target_porosity = {:.3f} cannot be reached by cemented-contact overlap: the "
          "jammed grains have porosity {:.3f} and inflating every sphere by up to {:.2f} x its "
          "radius gives {:.3f}; reachable: {:.3f} to {:.3f}",
          o.target_porosity, at_one.porosity, o.max_inflation, at_max.porosity, at_max.porosity,
          at_one.porosity));
    }
    double lo = 1.0, hi = o.max_inflation;  // φ(lo) > target ≥ φ(hi)
    best = at_max;
    s = hi;
    while (measured < o.max_iterations) {
      const double mid = 0.5 * (lo + hi);
      const PorosityMeasurement m = porosity_at(mid);
      if (std::fabs(m.porosity - o.target_porosity) <
          std::fabs(best.porosity - o.target_porosity)) {
        best = m;
        s = mid;
      }
      if (std::fabs(m.porosity - o.target_porosity) <= o.tolerance) break;
      (m.porosity > o.target_porosity ? lo : hi) = mid;
    }
  }
  for (auto& v : grains.radii)
    for (double& r : v) r *= s;
  res.inflation_factor = s;
  res.porosity = best.porosity;
  res.porosity_uncertainty = best.standard_error;
  res.iterations = measured;
  return res;
}

double lens_neck_radius(double ra, double rb, double d) {
  if (!(ra > 0.0 && rb > 0.0 && d >= 0.0)) {
    throw std::invalid_argument("lens_neck_radius: radii must be > 0 and the distance >= 0");
  }
  if (d >= ra + rb) return 0.0;
  if (d <= std::fabs(ra - rb)) return std::min(ra, rb);
  const double x = (d * d + ra * ra - rb * rb) / (2.0 * d);  // radical plane from a's centre
  return std::sqrt(std::max(0.0, ra * ra - x * x));
}

}  // namespace arenite::sample
