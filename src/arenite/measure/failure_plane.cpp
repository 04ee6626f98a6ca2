// measure/failure_plane.cpp — see failure_plane.hpp.
#include "arenite/measure/failure_plane.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arenite::measure {
namespace {

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Weighted PCA plane: centroid and the normal of least variance.
bool weighted_plane(const std::vector<Vec3>& p, const std::vector<double>& w, Vec3& c, Vec3& n) {
  double sw = 0.0;
  c.setZero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    sw += w[i];
    c += w[i] * p[i];
  }
  if (!(sw > 0.0)) return false;
  c /= sw;
  Mat3 cov = Mat3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 d = p[i] - c;
    cov += w[i] * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  n = es.eigenvectors().col(0).normalized();
  return true;
}

}  // namespace

bool ransac_candidate_plane(const std::vector<Vec3>& points, std::uint64_t& rng,
                            std::size_t& anchor, Vec3& normal) {
  const std::size_t n = points.size();
  const std::size_t i = splitmix(rng) % n, j = splitmix(rng) % n, k = splitmix(rng) % n;
  if (i == j || j == k || i == k) return false;
  Vec3 nn = (points[j] - points[i]).cross(points[k] - points[i]);
  const double len = nn.norm();
  if (!(len > 0.0)) return false;
  anchor = i;
  normal = nn / len;
  return true;
}

double plane_angle_to_horizontal_deg(const Vec3& normal) {
  const double nz = std::min(1.0, std::fabs(normal.normalized().z()));
  return std::acos(nz) * 180.0 / 3.14159265358979323846;
}

FailurePlane fit_failure_plane(const std::vector<Vec3>& positions, const PlaneFitOptions& o) {
  if (!(o.inlier_distance_m > 0.0))
    throw std::invalid_argument("fit_failure_plane: inlier_distance_m must be > 0");
  FailurePlane out;
  out.points = positions.size();
  if (positions.size() < std::max<std::size_t>(o.min_points, 3)) {
    out.note = fmt::format("{} crack positions, fewer than the {} needed for a plane fit",
                           positions.size(), std::max<std::size_t>(o.min_points, 3));
    return out;
  }
  const std::size_t n = positions.size();
  std::uint64_t rng = o.seed ^ 0xfa11u;
  std::size_t best_count = 0;
  Vec3 best_n = Vec3::UnitZ(), best_c = positions[0];
  for (int it = 0; it < o.ransac_iterations; ++it) {
    std::size_t i = 0;
    Vec3 nn;
    if (!ransac_candidate_plane(positions, rng, i, nn)) continue;
    std::size_t count = 0;
    for (const auto& p : positions)
      count += std::fabs((p - positions[i]).dot(nn)) <= o.inlier_distance_m;
    if (count > best_count) {
      best_count = count;
      best_n = nn;
      best_c = positions[i];
    }
  }
  // IRLS with the Tukey biweight, cut-off c = 2 × inlier distance
  const double cut = 2.0 * o.inlier_distance_m;
  std::vector<double> w(n);
  Vec3 c = best_c, nrm = best_n;
  for (int it = 0; it < o.irls_iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      const double u = (positions[i] - c).dot(nrm) / cut;
      w[i] = std::fabs(u) < 1.0 ? (1 - u * u) * (1 - u * u) : 0.0;
    }
    Vec3 c2, n2;
    if (!weighted_plane(positions, w, c2, n2)) break;
    const bool converged =
        (c2 - c).norm() < 1e-9 * cut && std::fabs(std::fabs(n2.dot(nrm)) - 1.0) < 1e-12;
    c = c2;
    nrm = n2;
    if (converged) break;
  }
  if (nrm.z() < 0) nrm = -nrm;
  out.valid = true;
  out.point = c;
  out.normal = nrm;
  out.angle_to_horizontal_deg = plane_angle_to_horizontal_deg(nrm);
  double ss = 0.0;
  for (const auto& p : positions) {
    const double d = std::fabs((p - c).dot(nrm));
    if (d <= o.inlier_distance_m) {
      ++out.inliers;
      ss += d * d;
    }
  }
  out.rms_distance_m = out.inliers ? std::sqrt(ss / static_cast<double>(out.inliers)) : 0.0;
  out.note = fmt::format("{} of {} cracks within {:.3g} mm of the plane", out.inliers, n,
                         o.inlier_distance_m * 1e3);
  return out;
}

}  // namespace arenite::measure
