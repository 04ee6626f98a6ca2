// measure/failure_plane.hpp — the macroscopic failure plane fitted to micro-crack positions.
//
// Promise: fit_failure_plane finds the plane that the most cracks lie close to, robustly:
// RANSAC (Fischler & Bolles 1981) over planes through three cracks (deterministic sample
// sequence from `seed`), scoring the number of cracks within `inlier_distance_m`, then
// refined by iteratively reweighted least squares (Tukey biweight on the point–plane
// distance; each iteration is a weighted PCA: the normal is the eigenvector of the smallest
// eigenvalue of the weighted covariance). The angle to the horizontal is the dip of the
// plane: acos(|n_z|) in degrees (0° = horizontal, 90° = vertical, the lab's "failure angle"
// measured from the specimen's cross-section). Fewer than `min_points` positions → no fit
// (`valid` false, `note` says why). Same input and seed → same bits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "arenite/math/vec.hpp"

namespace arenite::measure {

struct PlaneFitOptions {
  double inlier_distance_m = 0.0;  ///< required > 0
  int ransac_iterations = 2000;
  int irls_iterations = 20;
  std::size_t min_points = 10;
  std::uint64_t seed = 7;
};

struct FailurePlane {
  bool valid = false;
  std::string note;
  Vec3 point = Vec3::Zero();    ///< a point on the plane (weighted centroid)
  Vec3 normal = Vec3::UnitZ();  ///< unit, n_z ≥ 0
  double angle_to_horizontal_deg = 0.0;
  std::size_t points = 0;       ///< cracks offered
  std::size_t inliers = 0;      ///< within inlier_distance_m of the final plane
  double rms_distance_m = 0.0;  ///< over the inliers
};

FailurePlane fit_failure_plane(const std::vector<Vec3>& positions, const PlaneFitOptions& options);

/// One RANSAC candidate (the sample sequence of fit_failure_plane): three indices into
/// `points` drawn from the splitmix64 sequence `rng` (which advances by three draws either
/// way); false when two coincide or the three points are collinear, else `anchor` is the
/// first index and `normal` the unit normal of the plane through the three.
bool ransac_candidate_plane(const std::vector<Vec3>& points, std::uint64_t& rng,
                            std::size_t& anchor, Vec3& normal);

/// Dip of a plane with unit normal n: acos(|n_z|) in degrees.
double plane_angle_to_horizontal_deg(const Vec3& normal);

}  // namespace arenite::measure
