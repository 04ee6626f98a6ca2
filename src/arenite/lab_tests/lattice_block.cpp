// lab_tests/lattice_block.cpp — see lattice_block.hpp.
#include "arenite/lab_tests/lattice_block.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "arenite/sample/lattice_pack.hpp"

namespace arenite::lab_tests {

sample::Specimen make_lattice_specimen(std::shared_ptr<const sample::SpecimenGeometry> geometry,
                                       const LatticeSpecimenOptions& o,
                                       const model::Material& material) {
  if (!geometry) throw std::invalid_argument("lattice specimen: no geometry");
  if (o.grains < 50) throw std::invalid_argument("lattice specimen: need at least 50 grains");
  if (!(o.radius_ratio >= 1.0)) throw std::invalid_argument("lattice specimen: radius_ratio >= 1");
  if (!(o.coordination_number > 0 && o.coordination_number <= 12)) {
    throw std::invalid_argument("lattice specimen: coordination_number in (0, 12]");
  }
  constexpr double kPi = 3.14159265358979323846;
  const double volume = geometry->volume_m3();
  const sample::AxisAlignedBox box = geometry->bounding_box();
  // FCC sites kept at least d/2 inside; the spacing is refined (up to six passes) towards
  // the requested count (the d/2 margin removes a surface layer); the pass closest to it is
  // kept, with its own spacing.
  struct Sites {
    double d = 0.0;
    std::map<std::tuple<int, int, int>, std::uint32_t> site;
    std::vector<std::tuple<int, int, int>> ijk;
    std::vector<Vec3> centre;
    std::vector<double> room;  ///< distance of each site to the boundary
  };
  auto make_sites = [&](double dd) {
    Sites t;
    t.d = dd;
    const double hh = dd / std::sqrt(2.0);
    const int i0 = static_cast<int>(std::floor(box.lo.x() / hh)) - 1,
              i1 = static_cast<int>(std::ceil(box.hi.x() / hh)) + 1;
    const int j0 = static_cast<int>(std::floor(box.lo.y() / hh)) - 1,
              j1 = static_cast<int>(std::ceil(box.hi.y() / hh)) + 1;
    const int k0 = static_cast<int>(std::floor((box.lo.z() - 0.5 * dd) / hh)) - 1;
    const int k1 = static_cast<int>(std::ceil((box.hi.z() - 0.5 * dd) / hh)) + 1;
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          if (((i + j + k) % 2 + 2) % 2 != 0) continue;
          const Vec3 p(i * hh, j * hh, 0.5 * dd + k * hh);
          const double sd = geometry->signed_distance(Eigen::Vector3d(p.x(), p.y(), p.z()));
          if (sd > -0.5 * dd + 1e-12) continue;
          t.site[{i, j, k}] = static_cast<std::uint32_t>(t.centre.size());
          t.ijk.emplace_back(i, j, k);
          t.centre.push_back(p);
          t.room.push_back(-sd);
        }
    return t;
  };
  const double target = static_cast<double>(o.grains);
  // bisection on log d once the target is bracketed (the count falls as d grows)
  double dtry = std::cbrt(std::sqrt(2.0) * volume / target);
  Sites best = make_sites(dtry);
  double lo_d = 0.0, hi_d = 0.0;  // counts above / below the target
  double last = static_cast<double>(best.centre.size());
  for (int pass = 1; pass < 16; ++pass) {
    if (std::fabs(last / target - 1.0) <= 0.02) break;
    if (last > target)
      lo_d = dtry;
    else
      hi_d = dtry;
    dtry = lo_d > 0 && hi_d > 0 ? std::sqrt(lo_d * hi_d)
                                : dtry * std::cbrt(std::clamp(last / target, 0.05, 20.0));
    Sites t = make_sites(dtry);
    last = static_cast<double>(t.centre.size());
    if (std::fabs(last - target) < std::fabs(static_cast<double>(best.centre.size()) - target))
      best = std::move(t);
  }
  const double d = best.d;
  auto& site = best.site;
  auto& ijk = best.ijk;
  auto& centre = best.centre;
  auto& room = best.room;
  std::vector<double> radius;
  double r_min = 0.0, r_max = 0.0;
  r_min = d / (1.0 + o.radius_ratio);
  r_max = o.radius_ratio * r_min;
  std::uint64_t rng = o.seed * 0x9E3779B97F4A7C15ULL + 0x7654321ULL;
  for (std::size_t k = 0; k < centre.size(); ++k) {
    const double r = r_min + (r_max - r_min) * sample::uniform01(rng);
    radius.push_back(std::min(r, room[k]));  // inside the boundary
  }
  if (centre.size() < 2)
    throw std::invalid_argument("lattice specimen: the geometry holds fewer than 2 lattice sites");
  static const int off[6][3] = {{1, 1, 0},  {1, -1, 0}, {1, 0, 1},
                                {1, 0, -1}, {0, 1, 1},  {0, 1, -1}};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t a = 0; a < centre.size(); ++a) {
    const auto [i, j, k] = ijk[a];
    for (const auto& f : off) {
      const auto it = site.find({i + f[0], j + f[1], k + f[2]});
      if (it != site.end()) pairs.emplace_back(static_cast<std::uint32_t>(a), it->second);
    }
  }
  for (const auto& [a, b] : pairs) {  // shrink the larger of an overlapping pair
    if (radius[a] + radius[b] > d) {
      auto& big = radius[a] >= radius[b] ? radius[a] : radius[b];
      big = d - std::min(radius[a], radius[b]);
    }
  }
  std::vector<std::pair<double, std::size_t>> gaps;
  for (std::size_t p = 0; p < pairs.size(); ++p)
    gaps.emplace_back(d - radius[pairs[p].first] - radius[pairs[p].second], p);
  std::stable_sort(gaps.begin(), gaps.end());
  const std::size_t n = centre.size();
  const auto want = std::min(
      gaps.size(),
      static_cast<std::size_t>(std::llround(0.5 * o.coordination_number * static_cast<double>(n))));

  sample::Specimen s;
  s.geometry = std::move(geometry);
  s.material = material;
  double solid = 0.0, rsum = 0.0, rlo = 1e300, rhi = 0.0;
  for (std::size_t g = 0; g < n; ++g) {
    s.grains.push_back(engine::sphere_grain(centre[g], radius[g], material.grain_density_kg_m3));
    solid += 4.0 / 3.0 * kPi * std::pow(radius[g], 3);
    rsum += radius[g];
    rlo = std::min(rlo, radius[g]);
    rhi = std::max(rhi, radius[g]);
  }
  std::vector<std::size_t> chosen;
  for (std::size_t b = 0; b < want; ++b) chosen.push_back(gaps[b].second);
  std::sort(chosen.begin(), chosen.end());
  for (const std::size_t p : chosen) {
    sample::SpecimenBond bond;
    bond.sphere_a = pairs[p].first;
    bond.sphere_b = pairs[p].second;
    bond.normal_strength_deviate = sample::standard_normal(rng);
    bond.shear_strength_deviate = sample::standard_normal(rng);
    s.bonds.push_back(bond);
  }
  s.stats.grains = n;
  s.stats.spheres = n;
  s.stats.bonds = s.bonds.size();
  s.stats.porosity = 1.0 - solid / volume;
  s.stats.coordination_number = 2.0 * static_cast<double>(s.bonds.size()) / static_cast<double>(n);
  s.stats.radius_ratio = rhi / rlo;
  s.stats.mean_grain_radius_m = rsum / static_cast<double>(n);
  s.stats.seed = o.seed;
  s.stats.notes.push_back(
      "lattice " + s.geometry->kind() +
      " (FCC sites, nearest neighbours bonded): a development specimen, not the builder's packing");
  return s;
}

}  // namespace arenite::lab_tests
