// lab_tests/lattice_cylinder.cpp — see lattice_cylinder.hpp.
#include "arenite/lab_tests/lattice_cylinder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "arenite/sample/lattice_pack.hpp"

namespace arenite::lab_tests {

sample::Specimen make_lattice_cylinder(const LatticeCylinderOptions& o,
                                       const model::Material& material) {
  if (o.grains < 50) throw std::invalid_argument("lattice cylinder: need at least 50 grains");
  if (!(o.diameter_m > 0 && o.height_m > 0))
    throw std::invalid_argument("lattice cylinder: dimensions must be > 0");
  if (!(o.radius_ratio >= 1.0)) throw std::invalid_argument("lattice cylinder: radius_ratio >= 1");
  if (!(o.coordination_number > 0 && o.coordination_number <= 12)) {
    throw std::invalid_argument("lattice cylinder: coordination_number in (0, 12]");
  }
  const double R = 0.5 * o.diameter_m, H = o.height_m;
  const double volume = 3.14159265358979323846 * R * R * H;
  const double d = std::cbrt(std::sqrt(2.0) * volume / static_cast<double>(o.grains));
  const double r_min = d / (1.0 + o.radius_ratio), r_max = o.radius_ratio * r_min;
  const double h = d / std::sqrt(2.0);  // half the cubic cell edge: sites at h·(i,j,k), i+j+k even
  std::uint64_t rng = o.seed * 0x9E3779B97F4A7C15ULL + 0x1234567ULL;
  std::map<std::tuple<int, int, int>, std::uint32_t> site;
  std::vector<std::tuple<int, int, int>> ijk;
  std::vector<Vec3> centre;
  std::vector<double> radius;
  const int ni = static_cast<int>(std::ceil(R / h)) + 1,
            nk = static_cast<int>(std::ceil(H / h)) + 1;
  for (int k = 0; k <= nk; ++k)
    for (int j = -ni; j <= ni; ++j)
      for (int i = -ni; i <= ni; ++i) {
        if (((i + j + k) % 2 + 2) % 2 != 0) continue;
        const Vec3 p(i * h, j * h, k * h + 0.5 * d);
        // keep sites whose largest possible sphere fits inside
        if (std::hypot(p.x(), p.y()) + 0.5 * d > R + 1e-12 || p.z() + 0.5 * d > H + 1e-12) continue;
        site[{i, j, k}] = static_cast<std::uint32_t>(centre.size());
        ijk.emplace_back(i, j, k);
        centre.push_back(p);
        radius.push_back(r_min + (r_max - r_min) * sample::uniform01(rng));
      }
  // nearest-neighbour pairs (12 offsets, each pair once)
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
  s.geometry = std::make_shared<sample::CylinderSpecimen>(
      sample::CylinderDimensions{o.diameter_m, o.height_m});
  s.material = material;
  double solid = 0.0, rsum = 0.0, rlo = 1e300, rhi = 0.0;
  for (std::size_t g = 0; g < n; ++g) {
    s.grains.push_back(engine::sphere_grain(centre[g], radius[g], material.grain_density_kg_m3));
    solid += 4.0 / 3.0 * 3.14159265358979323846 * std::pow(radius[g], 3);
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
      "lattice cylinder (FCC sites, nearest neighbours bonded): a development specimen, not the "
      "builder's packing");
  return s;
}

}  // namespace arenite::lab_tests
