// sample/specimen_arrays.cpp — see specimen_arrays.hpp.
#include "arenite/sample/specimen_arrays.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "arenite/io/errors.hpp"
#include "arenite/model/clump_shape.hpp"
#include "arenite/sample/geometry.hpp"

namespace arenite::sample {
namespace {

[[noreturn]] void refuse(const std::string& what) {
  throw InputError("specimen from arrays: " + what);
}

void check_arrays(const SpecimenArrays& a) {
  const std::size_t n = a.positions.size();
  if (n == 0) refuse("positions is empty: a specimen needs at least one sphere");
  if (a.radii.size() != n)
    refuse(
        fmt::format("radii has {} values for {} spheres (rows of positions)", a.radii.size(), n));
  if (!a.grain_ids.empty() && a.grain_ids.size() != n)
    refuse(fmt::format("grain_ids has {} values for {} spheres", a.grain_ids.size(), n));
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(a.positions[i][c]))
        refuse(fmt::format("positions[{}, {}] is {}: every coordinate must be finite", i, c,
                           a.positions[i][c]));
    if (!std::isfinite(a.radii[i]) || a.radii[i] <= 0)
      refuse(fmt::format("radii[{}] is {}: every radius must be finite and > 0", i, a.radii[i]));
  }
}

}  // namespace

Specimen specimen_from_arrays(const SpecimenArrays& a, const model::Material& material) {
  check_arrays(a);
  const std::size_t n = a.positions.size();
  const auto gid = [&](std::size_t i) {
    return a.grain_ids.empty() ? static_cast<std::int64_t>(i) : a.grain_ids[i];
  };
  // grains in order of first appearance; their spheres in row order
  std::vector<std::int64_t> order;
  std::map<std::int64_t, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < n; ++i) {
    auto& list = members[gid(i)];
    if (list.empty()) order.push_back(gid(i));
    list.push_back(i);
  }
  std::set<std::pair<std::int64_t, std::int64_t>> seen;
  for (std::size_t k = 0; k < a.bonds.size(); ++k) {
    const auto [x, y] = a.bonds[k];
    for (const auto id : {x, y})
      if (!members.count(id))
        refuse(fmt::format(
            "bonds[{}] = ({}, {}): there is no grain {} (grain ids are those of grain_ids, or "
            "the row indices of positions without it)",
            k, x, y, id));
    if (x == y)
      refuse(fmt::format("bonds[{}] = ({}, {}): a grain cannot be bonded to itself", k, x, y));
    if (!seen.insert({std::min(x, y), std::max(x, y)}).second)
      refuse(fmt::format("bonds[{}] = ({}, {}): the same pair is bonded twice", k, x, y));
  }

  Specimen spec;
  spec.material = material;
  std::map<std::int64_t, std::uint32_t> first_sphere;  // grain id → its first global sphere
  std::vector<double> volumes;
  double total_volume = 0;
  std::uint32_t next_sphere = 0;
  for (const auto id : order) {
    std::vector<model::MemberSphere> ms;
    for (const auto i : members[id]) ms.push_back({a.positions[i], a.radii[i]});
    model::MassProperties mp;
    try {
      mp = model::union_mass_properties(ms);
    } catch (const std::invalid_argument& e) {
      refuse(fmt::format("grain {}: {}", id, e.what()));
    }
    engine::GrainSpec g;
    g.position = mp.centre_of_mass;
    const Mat3 axes = mp.principal_axes;  // columns: the body axes in the world frame
    g.orientation = Quat(axes).normalized();
    g.mass = material.grain_density_kg_m3 * mp.volume;
    g.principal_inertia = material.grain_density_kg_m3 * mp.principal_moments_per_density;
    for (const auto& s : ms)
      g.spheres.push_back({axes.transpose() * (s.centre - mp.centre_of_mass), s.radius});
    first_sphere[id] = next_sphere;
    next_sphere += static_cast<std::uint32_t>(ms.size());
    volumes.push_back(mp.volume);
    total_volume += mp.volume;
    spec.grains.push_back(std::move(g));
  }
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> z;
  for (const auto& [x, y] : a.bonds) {  // on the closest sphere pair of the two grains
    double best = std::numeric_limits<double>::infinity();
    SpecimenBond bond;
    const auto& mx = members[x];
    const auto& my = members[y];
    for (std::size_t i = 0; i < mx.size(); ++i)
      for (std::size_t j = 0; j < my.size(); ++j) {
        const double gap =
            (a.positions[my[j]] - a.positions[mx[i]]).norm() - a.radii[mx[i]] - a.radii[my[j]];
        if (gap < best) {
          best = gap;
          bond.sphere_a = first_sphere[x] + static_cast<std::uint32_t>(i);
          bond.sphere_b = first_sphere[y] + static_cast<std::uint32_t>(j);
        }
      }
    bond.normal_strength_deviate = z(rng);
    bond.shear_strength_deviate = z(rng);
    spec.bonds.push_back(bond);
  }
  // the bounding cylinder along z (the lab tests measure the specimen from its grains)
  Vec3 lo = Vec3::Constant(INFINITY), hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(a.positions[i] - Vec3::Constant(a.radii[i]));
    hi = hi.cwiseMax(a.positions[i] + Vec3::Constant(a.radii[i]));
  }
  const double cx = 0.5 * (lo.x() + hi.x()), cy = 0.5 * (lo.y() + hi.y());
  double radius = 0, rmin = INFINITY, rmax = 0, req = 0;
  for (std::size_t i = 0; i < n; ++i) {
    radius =
        std::max(radius, std::hypot(a.positions[i].x() - cx, a.positions[i].y() - cy) + a.radii[i]);
    rmin = std::min(rmin, a.radii[i]);
    rmax = std::max(rmax, a.radii[i]);
  }
  for (const double v : volumes) req += std::cbrt(3 * v / (4 * M_PI));
  CylinderDimensions dims;
  dims.diameter_m = 2 * radius;
  dims.height_m = hi.z() - lo.z();
  auto geometry = std::make_shared<CylinderSpecimen>(dims);
  auto& st = spec.stats;
  st.grains = spec.grains.size();
  st.spheres = n;
  st.bonds = spec.bonds.size();
  st.porosity = std::clamp(1.0 - total_volume / geometry->volume_m3(), 0.0, 1.0);
  st.coordination_number = 2.0 * static_cast<double>(st.bonds) / static_cast<double>(st.grains);
  st.radius_ratio = grain_radius_ratio(volumes);
  st.sphere_radius_ratio = rmax / rmin;
  st.mean_grain_radius_m = req / static_cast<double>(volumes.size());
  st.seed = a.seed;
  st.cementation.method = "arrays";
  st.cementation.reference_overlaps = a.reference_overlaps;
  st.notes.push_back(fmt::format(
      "from arrays: {} spheres in {} grains, {} bonds; porosity against the bounding cylinder "
      "({:.4g} x {:.4g} mm)",
      n, st.grains, st.bonds, 1e3 * dims.diameter_m, 1e3 * dims.height_m));
  spec.geometry = geometry;
  return spec;
}

}  // namespace arenite::sample
