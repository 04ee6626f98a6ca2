// measure/localisation.cpp — see localisation.hpp.
#include "arenite/measure/localisation.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace arenite::measure {
namespace {

constexpr double kPi = 3.14159265358979323846;

using CellKey = std::array<std::int64_t, 3>;

CellKey cell_of(const Vec3& p, const Vec3& lo, double size) {
  return {static_cast<std::int64_t>(std::floor((p.x() - lo.x()) / size)),
          static_cast<std::int64_t>(std::floor((p.y() - lo.y()) / size)),
          static_cast<std::int64_t>(std::floor((p.z() - lo.z()) / size))};
}

/// Neighbours within `radius` of every point (ascending index, the point itself excluded),
/// from a cell list sorted by cell: no cell array, so a grain flung far away costs nothing.
std::vector<std::vector<std::uint32_t>> neighbour_lists(const std::vector<Vec3>& p,
                                                        const std::vector<char>& usable,
                                                        double radius) {
  const std::size_t n = p.size();
  std::vector<std::vector<std::uint32_t>> out(n);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i)
    if (usable[i]) lo = lo.cwiseMin(p[i]);
  std::vector<std::pair<CellKey, std::uint32_t>> cells;
  cells.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (usable[i]) cells.push_back({cell_of(p[i], lo, radius), static_cast<std::uint32_t>(i)});
  std::sort(cells.begin(), cells.end());
  const double r2 = radius * radius;
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    const CellKey c = cell_of(p[i], lo, radius);
    auto& list = out[i];
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const CellKey k{c[0] + dx, c[1] + dy, c[2] + dz};
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(k, 0u));
          for (; it != cells.end() && it->first == k; ++it) {
            const std::uint32_t j = it->second;
            if (j != i && (p[j] - p[i]).squaredNorm() <= r2) list.push_back(j);
          }
        }
    std::sort(list.begin(), list.end());
  }
  return out;
}

double median_of(std::vector<double> v) {
  const std::size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double upper = v[h];
  if (n % 2) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

Band make_band(const FailurePlane& plane) {
  Band b;
  b.plane = plane;
  b.valid = plane.valid;
  if (!plane.valid) return b;
  b.dip_deg = plane.angle_to_horizontal_deg;
  double az = std::atan2(plane.normal.y(), plane.normal.x()) * 180.0 / kPi;
  if (az < 0) az += 360.0;
  b.dip_direction_deg = az;
  b.thickness_m = std::sqrt(12.0) * plane.rms_distance_m;
  b.grains = plane.inliers;
  return b;
}

std::size_t within(const std::vector<Vec3>& p, const Vec3& c, const Vec3& n, double w) {
  std::size_t k = 0;
  for (const auto& q : p) k += std::fabs((q - c).dot(n)) <= w;
  return k;
}

/// The band among the localised grains `loc` (of a population `pop` that holds them):
/// RANSAC over planes through three of them, scoring the excess of localised grains within
/// w over the slab's share of the population (a count alone prefers the slab through the
/// axis, which holds the most of anything); the localised grains in the best slab are then
/// refined by fit_failure_plane. Shares and enrichment are of all `nl` localised and all
/// `npop` measured grains.
Band find_band(const std::vector<Vec3>& loc, const std::vector<Vec3>& pop, double w, int iterations,
               const PlaneFitOptions& po, std::size_t nl, std::size_t npop) {
  Band b;
  const std::size_t n = loc.size();
  if (n < std::max<std::size_t>(po.min_points, 3) || pop.empty()) {
    b.plane = fit_failure_plane(loc, po);  // invalid, with its note
    return b;
  }
  std::uint64_t rng = po.seed ^ 0x10ca1u;
  double best = -std::numeric_limits<double>::infinity();
  Vec3 best_n = Vec3::UnitZ(), best_c = loc[0];
  const double per_pop = static_cast<double>(n) / static_cast<double>(pop.size());
  for (int it = 0; it < iterations; ++it) {
    std::size_t i = 0;
    Vec3 nn;
    if (!ransac_candidate_plane(loc, rng, i, nn)) continue;
    // the score is at most the localised count: skip counting the population when that
    // cannot beat the best (the same choice, at a fraction of the cost)
    const double count = static_cast<double>(within(loc, loc[i], nn, w));
    if (!(count > best)) continue;
    const double score = count - per_pop * static_cast<double>(within(pop, loc[i], nn, w));
    if (score > best) {
      best = score;
      best_n = nn;
      best_c = loc[i];
    }
  }
  std::vector<Vec3> slab;
  for (const auto& p : loc)
    if (std::fabs((p - best_c).dot(best_n)) <= w) slab.push_back(p);
  FailurePlane plane = fit_failure_plane(slab, po);
  if (!plane.valid) {
    b.plane = plane;
    return b;
  }
  // the band's grains: every localised grain within w of the refined plane
  double ss = 0.0;
  std::size_t in = 0;
  for (const auto& p : loc) {
    const double d = std::fabs((p - plane.point).dot(plane.normal));
    if (d <= w) {
      ++in;
      ss += d * d;
    }
  }
  plane.points = n;
  plane.inliers = in;
  plane.rms_distance_m = in ? std::sqrt(ss / static_cast<double>(in)) : 0.0;
  b = make_band(plane);
  b.share = static_cast<double>(in) / static_cast<double>(nl);
  b.specimen_share =
      static_cast<double>(within(pop, plane.point, plane.normal, w)) / static_cast<double>(npop);
  b.enrichment = b.specimen_share > 0 ? b.share / b.specimen_share : 0.0;
  return b;
}

}  // namespace

NonAffineField non_affine_d2min(const std::vector<Vec3>& ref, const std::vector<Vec3>& cur,
                                const NonAffineOptions& o) {
  if (!(o.neighbour_radius_m > 0.0) || !std::isfinite(o.neighbour_radius_m))
    throw std::invalid_argument("non_affine_d2min: neighbour_radius_m must be > 0");
  if (ref.size() != cur.size())
    throw std::invalid_argument(fmt::format(
        "non_affine_d2min: {} reference and {} current positions", ref.size(), cur.size()));
  if (ref.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("non_affine_d2min: too many grains");
  const std::size_t n = ref.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  NonAffineField f;
  f.d2min_m2.assign(n, nan);
  f.d2min_per_neighbour_m2.assign(n, nan);
  f.neighbours.assign(n, 0);
  std::vector<char> usable(n);
  for (std::size_t i = 0; i < n; ++i) usable[i] = all_finite(ref[i]) && all_finite(cur[i]);
  const auto nb = neighbour_lists(ref, usable, o.neighbour_radius_m);
  const std::size_t need = std::max<std::size_t>(o.min_neighbours, 3);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& list = nb[i];
    f.neighbours[i] = static_cast<std::uint32_t>(list.size());
    if (list.size() < need) continue;
    Mat3 X = Mat3::Zero(), Y = Mat3::Zero();
    for (const std::uint32_t j : list) {
      const Vec3 D = ref[j] - ref[i], d = cur[j] - cur[i];
      X += d * D.transpose();
      Y += D * D.transpose();
    }
    // J = X Y⁻¹ needs Y well conditioned: neighbours spread in three dimensions
    Eigen::SelfAdjointEigenSolver<Mat3> es(Y, Eigen::EigenvaluesOnly);
    const Vec3 ev = es.eigenvalues();
    if (!(ev(0) > 1e-8 * ev(2))) continue;
    const Mat3 J = X * Y.inverse();
    double s = 0.0;
    for (const std::uint32_t j : list)
      s += ((cur[j] - cur[i]) - J * (ref[j] - ref[i])).squaredNorm();
    f.d2min_m2[i] = s;
    f.d2min_per_neighbour_m2[i] = s / static_cast<double>(list.size());
    ++f.measured;
  }
  return f;
}

Localisation localise(const std::vector<Vec3>& ref, const std::vector<Vec3>& cur,
                      const LocalisationOptions& o) {
  Localisation L;
  L.field = non_affine_d2min(ref, cur, o.non_affine);
  const std::size_t need = std::max<std::size_t>(o.min_localised, 3);
  if (L.field.measured < need) {
    L.note = fmt::format(
        "D2min measured on {} of {} grains (the others have fewer than {} neighbours within "
        "{:.3g} mm), fewer than the {} needed",
        L.field.measured, ref.size(), o.non_affine.min_neighbours,
        o.non_affine.neighbour_radius_m * 1e3, need);
    return L;
  }
  // the outlier rule on ln D²min: positive, right-skewed over decades (docs/physics.md §15.2)
  const double floor_m2 = std::pow(1e-6 * o.non_affine.neighbour_radius_m, 2);
  std::vector<double> v;
  v.reserve(L.field.measured);
  for (const double x : L.field.d2min_per_neighbour_m2)
    if (std::isfinite(x)) v.push_back(std::log(std::max(x, 1e-12 * floor_m2)));
  const double median_ln = median_of(v);
  for (double& x : v) x = std::fabs(x - median_ln);
  L.mad_ln = median_of(v);
  L.median_m2 = std::exp(median_ln);
  L.threshold_m2 = std::max(std::exp(median_ln + o.mad_factor * 1.4826 * L.mad_ln), floor_m2);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double x = L.field.d2min_per_neighbour_m2[i];
    if (std::isfinite(x) && x > L.threshold_m2) {
      L.localised.push_back(i);
      pts.push_back(cur[i]);
    }
  }
  const std::size_t nl = L.localised.size();
  if (nl < need) {
    L.note = fmt::format(
        "{} grains localise (D2min per neighbour above {:.3g} m^2 = max(exp(median + {:g} x "
        "1.4826 MAD of ln D2min), floor)), fewer than the {} needed for a band: no localisation",
        nl, L.threshold_m2, o.mad_factor, need);
    L.mode_reason = "nothing localises";
    return L;
  }
  // the band: RANSAC for the slab of most excess localised grains, refined by the crack
  // plane's fit through the localised grains in it; then the same on the rest
  const double w =
      o.band_inlier_distance_m > 0 ? o.band_inlier_distance_m : o.non_affine.neighbour_radius_m;
  std::vector<Vec3> pop;
  pop.reserve(L.field.measured);
  for (std::size_t i = 0; i < cur.size(); ++i)
    if (std::isfinite(L.field.d2min_per_neighbour_m2[i])) pop.push_back(cur[i]);
  PlaneFitOptions po;
  po.inlier_distance_m = w;
  po.min_points = need;
  po.seed = o.seed;
  L.band = find_band(pts, pop, w, o.ransac_iterations, po, nl, L.field.measured);
  if (L.band.valid) {
    std::vector<Vec3> rest, pop_rest;
    auto off = [&](const Vec3& p) {
      return std::fabs((p - L.band.plane.point).dot(L.band.plane.normal)) > w;
    };
    for (const auto& p : pts)
      if (off(p)) rest.push_back(p);
    for (const auto& p : pop)
      if (off(p)) pop_rest.push_back(p);
    po.seed = o.seed + 1;
    if (rest.size() >= need)
      L.second_band = find_band(rest, pop_rest, w, o.ransac_iterations, po, nl, L.field.measured);
  }
  L.valid = L.band.valid;
  if (!L.valid) {
    L.note = L.band.plane.note;
    return L;
  }

  // the verdict (localisation.hpp, docs/physics.md §15)
  const bool first = L.band.enrichment >= o.min_enrichment;
  const double share1 = first ? L.band.share : 0.0;
  const bool second = L.second_band.valid && L.second_band.share >= o.second_band_share &&
                      L.second_band.grains >= need && L.second_band.enrichment >= o.min_enrichment;
  const double share2 = second ? L.second_band.share : 0.0;
  auto inclined = [&](const Band& b) {
    return b.dip_deg >= o.shear_min_dip_deg && b.dip_deg < o.split_dip_deg;
  };
  const bool opposite =
      second &&
      std::cos((L.band.dip_direction_deg - L.second_band.dip_direction_deg) * kPi / 180.0) <= -0.5;
  std::string shares = fmt::format(
      "the band holds {:.0f} % of the {} localised grains and {:.0f} % of all (enrichment "
      "{:.2f})",
      100 * L.band.share, nl, 100 * L.band.specimen_share, L.band.enrichment);
  if (L.second_band.valid)
    shares += fmt::format(", the second band {:.0f} % and {:.0f} % (enrichment {:.2f})",
                          100 * L.second_band.share, 100 * L.second_band.specimen_share,
                          L.second_band.enrichment);
  if (!first || (L.second_band.valid && !second))
    shares += fmt::format(
        "; a band counts from {:.0f} % of the localised grains (second: {:.0f} %) and "
        "enrichment {:g}",
        100 * o.band_share, 100 * o.second_band_share, o.min_enrichment);

  if (first && second && inclined(L.band) && inclined(L.second_band) && opposite &&
      share1 + share2 >= o.band_share) {
    L.failure_mode = "conjugate shear";
    L.mode_reason =
        fmt::format("two inclined bands ({:.1f} and {:.1f} deg) dipping in opposite directions; {}",
                    L.band.dip_deg, L.second_band.dip_deg, shares);
  } else if (first && L.band.dip_deg >= o.split_dip_deg &&
             (share1 >= o.band_share || (second && L.second_band.dip_deg >= o.split_dip_deg &&
                                         share1 + share2 >= o.band_share))) {
    L.failure_mode = "axial splitting";
    L.mode_reason = fmt::format("band at {:.1f} deg, at least {:g} deg; {}", L.band.dip_deg,
                                o.split_dip_deg, shares);
  } else if (inclined(L.band) && share1 >= o.band_share) {
    L.failure_mode = "single shear";
    L.mode_reason = fmt::format("one inclined band at {:.1f} deg; {}", L.band.dip_deg, shares);
  } else if (L.band.dip_deg < o.shear_min_dip_deg && share1 >= o.band_share) {
    L.failure_mode = "end zone";
    L.mode_reason = fmt::format("band at {:.1f} deg, below {:g} deg (a crushed end zone); {}",
                                L.band.dip_deg, o.shear_min_dip_deg, shares);
  } else {
    L.failure_mode = "diffuse";
    L.mode_reason =
        fmt::format("no band holds {:.0f} % of the localised grains at enrichment {:g} or more; {}",
                    100 * o.band_share, o.min_enrichment, shares);
  }
  L.banded = L.failure_mode != "diffuse";
  L.note = fmt::format(
      "{} of {} grains localised (D2min per neighbour above {:.3g} m^2); band {:.1f} deg, "
      "{} grains, {:.3g} mm thick",
      nl, ref.size(), L.threshold_m2, L.band.dip_deg, L.band.grains, L.band.thickness_m * 1e3);
  return L;
}

}  // namespace arenite::measure
