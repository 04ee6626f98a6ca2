// sample/lattice_pack.cpp — see lattice_pack.hpp.
#include "arenite/sample/lattice_pack.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace arenite::sample {

namespace {
std::uint64_t splitmix64(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

double uniform01(std::uint64_t& state) {
  return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
}

double standard_normal(std::uint64_t& state) {
  double u1 = uniform01(state);
  while (u1 <= 0.0) u1 = uniform01(state);
  const double u2 = uniform01(state);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

Specimen lattice_pack_specimen(const model::Material& mat, const LatticePackOptions& opt,
                               LatticePackInfo* info_out) {
  if (opt.grains < 2) throw std::invalid_argument("lattice pack: need at least 2 grains");
  if (!(opt.radius_min_m > 0.0))
    throw std::invalid_argument("lattice pack: radius_min_m must be > 0");
  if (!(opt.radius_ratio >= 1.0))
    throw std::invalid_argument("lattice pack: radius_ratio must be >= 1");
  if (!(opt.spacing_factor >= 1.0))
    throw std::invalid_argument("lattice pack: spacing_factor must be >= 1");
  if (!(opt.coordination_number > 0.0 && opt.coordination_number <= 12.0)) {
    throw std::invalid_argument("lattice pack: coordination_number must be in (0, 12]");
  }
  std::uint64_t rng = opt.seed * 0x2545F4914F6CDD1DULL + 1;
  // nearest-neighbour distance = r_min + r_max: a large and a small sphere just touch
  const double d = (1.0 + opt.radius_ratio) * opt.radius_min_m * opt.spacing_factor;
  const double a = d * std::sqrt(2.0);  // cubic cell edge
  // a near-cubic block of cells holding at least N sites (4 per cell)
  const auto cells =
      static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(opt.grains) / 4.0)));
  const std::size_t nx = cells, ny = cells;
  const std::size_t nz = (opt.grains + 4 * nx * ny - 1) / (4 * nx * ny);
  static const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> centres;
  std::vector<double> radii;
  for (std::size_t k = 0; k < nz && centres.size() < opt.grains; ++k)
    for (std::size_t j = 0; j < ny && centres.size() < opt.grains; ++j)
      for (std::size_t i = 0; i < nx && centres.size() < opt.grains; ++i)
        for (const auto& b : basis) {
          if (centres.size() == opt.grains) break;
          const double r = opt.radius_min_m * (1.0 + (opt.radius_ratio - 1.0) * uniform01(rng));
          const Vec3 x((static_cast<double>(i) + b[0]) * a + 0.5 * d,
                       (static_cast<double>(j) + b[1]) * a + 0.5 * d,
                       (static_cast<double>(k) + b[2]) * a + 0.5 * d);
          centres.push_back(x);
          radii.push_back(r);
        }
  // nearest-neighbour pairs (distance d), found by a sweep along x
  struct Pair {
    double gap;
    std::uint32_t a, b;
  };
  std::vector<Pair> pairs;
  const double reach2 = (1.01 * d) * (1.01 * d);
  const double cell = 1.01 * d;
  std::vector<std::size_t> order(centres.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    return centres[p].x() < centres[q].x() || (centres[p].x() == centres[q].x() && p < q);
  });
  for (std::size_t u = 0; u < order.size(); ++u) {
    for (std::size_t v = u + 1; v < order.size(); ++v) {
      const std::size_t p = order[u], q = order[v];
      if (centres[q].x() - centres[p].x() > cell) break;
      if ((centres[q] - centres[p]).squaredNorm() < reach2) {
        pairs.push_back({0.0, static_cast<std::uint32_t>(std::min(p, q)),
                         static_cast<std::uint32_t>(std::max(p, q))});
      }
    }
  }
  // shrink, in site order, every sphere that would overlap a neighbour: no overlaps, many
  // touching or nearly touching pairs, every radius still in [r_min, ratio·r_min]
  std::vector<std::vector<std::uint32_t>> neighbours(centres.size());
  for (const auto& p : pairs) {
    neighbours[p.a].push_back(p.b);
    neighbours[p.b].push_back(p.a);
  }
  for (std::size_t g = 0; g < centres.size(); ++g) {
    for (auto j : neighbours[g])
      radii[g] = std::min(radii[g], (centres[j] - centres[g]).norm() - radii[j]);
  }
  for (auto& p : pairs) p.gap = (centres[p.b] - centres[p.a]).norm() - radii[p.a] - radii[p.b];
  Specimen spec;
  spec.material = mat;
  spec.stats.seed = opt.seed;
  LatticePackInfo info;
  info.lo = Vec3::Constant(1e300);
  info.hi = Vec3::Constant(-1e300);
  for (std::size_t g = 0; g < centres.size(); ++g) {
    // one sphere per grain: grain g is sphere g, the index the bonds name
    spec.grains.push_back(engine::sphere_grain(centres[g], radii[g], mat.grain_density_kg_m3));
    info.lo = info.lo.cwiseMin(centres[g] - Vec3::Constant(radii[g]));
    info.hi = info.hi.cwiseMax(centres[g] + Vec3::Constant(radii[g]));
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.gap < y.gap || (x.gap == y.gap && (x.a < y.a || (x.a == y.a && x.b < y.b)));
  });
  const auto wanted = static_cast<std::size_t>(
      std::llround(opt.coordination_number * static_cast<double>(centres.size()) / 2.0));
  const std::size_t nb = std::min(wanted, pairs.size());
  for (std::size_t k = 0; k < nb; ++k) {
    SpecimenBond b;
    b.sphere_a = pairs[k].a;
    b.sphere_b = pairs[k].b;
    b.normal_strength_deviate = standard_normal(rng);  // normal first, then shear: the
    b.shear_strength_deviate = standard_normal(rng);   // sequence of every earlier version
    spec.bonds.push_back(b);
  }
  info.bonds = nb;
  info.coordination_number = 2.0 * static_cast<double>(nb) / static_cast<double>(centres.size());
  spec.stats.grains = spec.stats.spheres = centres.size();
  spec.stats.bonds = nb;
  spec.stats.coordination_number = info.coordination_number;
  if (info_out) *info_out = info;
  return spec;
}

}  // namespace arenite::sample
