// measure/localisation.hpp — the failure plane from strain localisation: per-grain
// non-affine displacement D²min, the band of grains where it is large, the band's plane, and
// the failure mode those grains show.
//
// Promise:
//   non_affine_d2min: for every grain i with at least `min_neighbours` other grains whose
//     reference centres lie within `neighbour_radius_m` of its own, Falk & Langer's
//     (1998, Phys. Rev. E 57, 7192, §II) non-affine squared displacement
//       D²min_i = min_J Σ_j |d_ij − J D_ij|²,   D_ij = R_j − R_i (reference), d_ij = r_j − r_i
//     (current), minimised by J = X Y⁻¹ with X = Σ d Dᵀ, Y = Σ D Dᵀ; the neighbours are
//     taken in the reference configuration. D²min is the residual sum itself (evaluated term
//     by term, so an affine deformation gives zero to rounding); d2min_per_neighbour is
//     D²min_i / N_i. A grain with too few neighbours, or neighbours (nearly) on one plane
//     (Y singular), gets NaN and counts as unmeasured.
//   localise: the localised grains are those whose D²min per neighbour exceeds the robust
//     threshold exp(median + k·1.4826·MAD) of ln(D²min per neighbour) over the measured
//     grains (k = `mad_factor`, 3 by default: the outlier rule of Rousseeuw & Croux 1993,
//     Leys et al. 2013, on the logarithm of a positive quantity skewed over decades) and an
//     absolute floor (1e-6 of the neighbour radius, squared: rounding of an affine field stays
//     below it). The band: RANSAC (deterministic, `ransac_iterations` planes through three
//     localised grains) for the slab |distance| ≤ `band_inlier_distance_m` holding the most
//     localised grains in excess of the slab's share of all measured grains, then
//     fit_failure_plane (RANSAC + IRLS, failure_plane.hpp) through the localised grains in
//     that slab: dip acos(|n_z|) (0° horizontal, 90° vertical, as the crack plane), the
//     localised grains within the inlier distance of it, and its thickness √12 × their RMS
//     distance (the width of a uniform slab with that RMS). A second band is found the same
//     way among the localised grains (and the population) off the first band. A band holds
//     its grains only if they gather there: its enrichment, the share of the localised grains
//     it holds over the share of all measured grains in the same slab, is at least
//     `min_enrichment` (a slab through the axis of a small specimen holds half of any cloud).
//     The failure mode (docs/physics.md §15), "holds" meaning holds and is enriched:
//       "none"            fewer than `min_localised` localised grains (valid false);
//       "conjugate shear" both bands inclined (shear_min_dip ≤ dip < split_dip), dipping in
//                         opposite directions (dip directions ≥ 120° apart), the second
//                         holding ≥ `second_band_share` of the localised grains and both
//                         together ≥ `band_share`;
//       "axial splitting" the first band dips ≥ split_dip and holds ≥ band_share (alone, or
//                         with a second band also ≥ split_dip);
//       "single shear"    the first band inclined and holding ≥ band_share;
//       "end zone"        the first band dips < shear_min_dip and holds ≥ band_share (a
//                         crushed zone at a platen, not a failure of the specimen's body);
//       "diffuse"         grains localise but no band holds band_share of them (`banded`
//                         false: the first plane is then only the best slab of a cloud).
//   Same input → same bits (sequential loops in index order, deterministic RANSAC).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "arenite/math/vec.hpp"
#include "arenite/measure/failure_plane.hpp"

namespace arenite::measure {

/// The neighbourhood radius the run outputs use, in mean grain diameters (docs/physics.md
/// §15.1): the first neighbour shell and part of the second.
constexpr double kNeighbourRadiusGrainDiameters = 1.5;

struct NonAffineOptions {
  double neighbour_radius_m = 0.0;  ///< required > 0
  std::size_t min_neighbours = 4;   ///< at least 3 non-coplanar neighbours fix J
};

struct NonAffineField {
  std::vector<double> d2min_m2;                ///< Falk–Langer D²min, NaN when unmeasured
  std::vector<double> d2min_per_neighbour_m2;  ///< D²min / N, NaN when unmeasured
  std::vector<std::uint32_t> neighbours;       ///< N per grain (reference configuration)
  std::size_t measured = 0;                    ///< grains with a finite D²min
};

/// reference[i] and current[i] are the centres of the same grain i.
NonAffineField non_affine_d2min(const std::vector<Vec3>& reference,
                                const std::vector<Vec3>& current, const NonAffineOptions& options);

struct LocalisationOptions {
  NonAffineOptions non_affine;
  double mad_factor = 3.0;
  double band_inlier_distance_m = 0.0;  ///< 0 → the neighbour radius
  std::size_t min_localised = 10;
  double split_dip_deg = 75.0;      ///< a band at least this steep is axial splitting
  double shear_min_dip_deg = 30.0;  ///< below this a band is an end zone, not a shear band
  double band_share = 0.5;          ///< "holds most localised grains"
  double min_enrichment = 1.5;      ///< a band's share of localised over its share of all grains
  double second_band_share = 0.2;   ///< a second band counts from this share on
  int ransac_iterations = 2000;
  std::uint64_t seed = 7;
};

struct Band {
  bool valid = false;
  FailurePlane plane;  ///< points = grains offered, inliers = grains in the band
  double dip_deg = 0.0;
  double dip_direction_deg = 0.0;  ///< azimuth of the horizontal part of the normal, [0, 360)
  double thickness_m = 0.0;        ///< √12 × RMS distance of the band's grains
  std::size_t grains = 0;          ///< localised grains within the inlier distance
  double share = 0.0;              ///< grains / localised grains
  double specimen_share = 0.0;     ///< measured grains within the inlier distance / measured
  double enrichment = 0.0;         ///< share / specimen_share (1 for a band of random grains)
};

struct Localisation {
  bool valid = false;  ///< enough grains localise for a band and a verdict
  std::string note;
  NonAffineField field;
  double median_m2 = 0.0;              ///< of D²min per neighbour
  double mad_ln = 0.0;                 ///< median absolute deviation of ln(D²min per neighbour)
  double threshold_m2 = 0.0;           ///< exp(median ln + k 1.4826 mad_ln), at least the floor
  std::vector<std::size_t> localised;  ///< grain indices, ascending
  Band band, second_band;
  bool banded = false;  ///< the first band holds its grains: a mode other than diffuse / none
  std::string failure_mode = "none";
  std::string mode_reason;
};

Localisation localise(const std::vector<Vec3>& reference, const std::vector<Vec3>& current,
                      const LocalisationOptions& options);

}  // namespace arenite::measure
