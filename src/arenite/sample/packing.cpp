// sample/packing.cpp — see packing.hpp; procedure in docs/specimen.md, equations in
// docs/physics.md ("Specimen packing").
#include "arenite/sample/packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "arenite/model/clump_shape.hpp"
#include "arenite/sample/jamming.hpp"
#include "arenite/sample/size_distribution.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

PackingResult pack_grains(const SpecimenGeometry& geometry, const PackingOptions& o) {
  if (o.grains < 2) throw std::invalid_argument("pack_grains: need at least 2 grains");
  if (!(o.radius_ratio >= 1.0 && o.radius_ratio <= 10.0)) {
    throw std::invalid_argument("pack_grains: radius ratio must be in [1, 10]");
  }
  if (o.clump_mix.empty()) throw std::invalid_argument("pack_grains: empty clump mix");
  double fsum = 0.0;
  for (const auto& e : o.clump_mix) {
    if (!(e.fraction >= 0.0)) throw std::invalid_argument("pack_grains: negative clump fraction");
    model::clump_template(e.name);  // throws for an unknown name
    fsum += e.fraction;
  }
  if (std::fabs(fsum - 1.0) > 1e-6) {
    throw std::invalid_argument(fmt::format("pack_grains: clump fractions sum to {}, not 1", fsum));
  }
  SeededRandom rng(o.seed * 0x9E3779B97F4A7C15ULL + 0x5A3D);

  // grain shapes: counts by largest remainder, then shuffled
  std::vector<const model::ClumpTemplate*> plan;
  {
    std::vector<std::size_t> count(o.clump_mix.size());
    std::vector<std::pair<double, std::size_t>> rem;
    std::size_t assigned = 0;
    for (std::size_t k = 0; k < o.clump_mix.size(); ++k) {
      const double exact = o.clump_mix[k].fraction * static_cast<double>(o.grains);
      count[k] = static_cast<std::size_t>(std::floor(exact));
      assigned += count[k];
      rem.push_back({-(exact - std::floor(exact)), k});
    }
    std::sort(rem.begin(), rem.end());
    for (std::size_t k = 0; assigned < o.grains; ++k, ++assigned)
      ++count[rem[k % rem.size()].second];
    for (std::size_t k = 0; k < count.size(); ++k) {
      for (std::size_t i = 0; i < count[k]; ++i)
        plan.push_back(&model::clump_template(o.clump_mix[k].name));
    }
    for (std::size_t i = plan.size(); i > 1; --i) std::swap(plan[i - 1], plan[rng.next_u64() % i]);
  }
  // grain equivalent-volume radius uniform in [1, ratio] (the library templates have
  // equivalent radius 1, so the scale is the equivalent radius; the jamming fixes the
  // length scale). Sizing the member spheres instead (s = u / member radius) made the
  // grain ratio 1.66 x 0.840/0.766 = 1.82 for doublets (member 0.840) and triplets (0.766).
  std::vector<RigidShape> shapes(plan.size());
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const auto& t = *plan[i];
    const double s = rng.uniform(1.0, o.radius_ratio) / t.equivalent_radius;
    for (const auto& m : t.spheres) {
      shapes[i].offsets_m.push_back(m.centre * s);
      shapes[i].radii_m.push_back(m.radius * s);
    }
    shapes[i].volume_m3 = t.volume * s * s * s;
  }
  // put the sphere scale near its final value (lengths of order the specimen / N^(1/3))
  const double unit = std::cbrt(geometry.volume_m3() / static_cast<double>(plan.size())) / 4.0;
  for (auto& sh : shapes) {
    for (auto& c : sh.offsets_m) c *= unit;
    for (auto& r : sh.radii_m) r *= unit;
    sh.volume_m3 *= unit * unit * unit;
  }

  JammingOptions jo;
  jo.seed = o.seed;
  jo.progress = o.progress;
  const JammedPacking jp = jam_grains(geometry, shapes, jo);

  PackingResult res;  // in jam_grains' (spatial) order
  res.grains.centres = jp.centres;
  res.grains.radii = jp.radii;
  const double s3 = jp.scale * jp.scale * jp.scale;
  for (const std::size_t i : jp.input_index) {
    res.template_of_grain.push_back(plan[i]->name);
    res.grain_volume_m3.push_back(shapes[i].volume_m3 * s3);
  }
  res.mean_overlap_fraction = jp.mean_overlap_fraction;
  res.max_overlap_fraction = jp.max_overlap_fraction;
  res.nominal_solid_fraction = jp.nominal_solid_fraction;
  res.jammed_solid_fraction = jp.jammed_solid_fraction;
  res.fire_iterations = jp.fire_iterations;
  res.stages = jp.stages;
  std::vector<Eigen::Vector3d> c;
  std::vector<double> r;
  for (std::size_t g = 0; g < jp.centres.size(); ++g) {
    c.insert(c.end(), jp.centres[g].begin(), jp.centres[g].end());
    r.insert(r.end(), jp.radii[g].begin(), jp.radii[g].end());
  }
  const PorosityMeasurement m = measure_porosity(geometry, c, r);
  res.porosity = m.porosity;
  res.porosity_uncertainty = m.standard_error;
  return res;
}

}  // namespace arenite::sample
