// model/clump_shape.cpp — mass properties of unions of overlapping spheres and the
// built-in clump library.
//
// Method (see docs/specimen.md §Clumps):
//  * one sphere, or a union that reduces to one after dropping contained members: exact;
//  * two spheres: exact — the union is (A ∩ {x ≤ x_p}) ∪ (B ∩ {x ≥ x_p}) with x_p the
//    radical plane, i.e. sphere A + sphere B − lens, each piece a spherical segment whose
//    volume and moments are polynomial integrals over circular slices;
//  * otherwise: adaptive octree over a cube enclosing the union. A cell wholly inside one
//    member contributes the exact moments of a box, a cell outside every member nothing,
//    and every other cell is refined to the leaf level L chosen from the tolerance. A leaf
//    is integrated exactly along x (the union's chord through the cell is a merged set of
//    intervals) and by an m×m Gauss–Legendre rule over its (y,z) face. Because all boundary
//    leaves sit on the same level-L grid and the coarser cells stacked with them along x
//    are constant in (y,z), the whole sum equals the Gauss rule applied to the full chord
//    function F(y,z) of the union, which is continuous (kinks only at the projected
//    intersection circles, square-root edges at the silhouettes); the error falls like h².
//    The leaf edge h is set from the tolerance (0.15·h²·Σr_s/r_max³ = tol: the one-sphere
//    calibration 0.15·(h/r)² against the closed forms, summed over the members' surfaces
//    relative to the largest member's volume) and the grid is shifted off the members'
//    symmetry points so that
//    leaf errors do not add up coherently. Cost: ≈0.1 s of one core for tol = 1e-5.
#include "arenite/model/clump_shape.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace arenite::model {
namespace {

constexpr double kPi = std::numbers::pi;

// Raw moments of a solid about the origin of the frame they are expressed in.
struct RawMoments {
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // ∫ p dV
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ p pᵀ dV
};

std::string describe(const MemberSphere& s, std::size_t index) {
  std::ostringstream os;
  os << "member sphere " << index << " (centre " << s.centre.x() << ", " << s.centre.y() << ", "
     << s.centre.z() << "; radius " << s.radius << ")";
  return os.str();
}

void validate_spheres(const std::vector<MemberSphere>& spheres, const char* who) {
  if (spheres.empty()) {
    throw std::invalid_argument(std::string(who) +
                                ": empty sphere list; a clump needs at least "
                                "one member sphere");
  }
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const auto& s = spheres[i];
    if (!std::isfinite(s.radius) || s.radius <= 0.0) {
      throw std::invalid_argument(std::string(who) + ": " + describe(s, i) +
                                  " has a radius that is not a finite positive number");
    }
    if (!s.centre.allFinite()) {
      throw std::invalid_argument(std::string(who) + ": " + describe(s, i) +
                                  " has a non-finite centre");
    }
  }
  // Connectivity: members i, j are linked when they overlap or touch. A tiny relative
  // slack absorbs round-off in centre distances computed from e.g. rotated coordinates.
  const std::size_t n = spheres.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = spheres[i].radius + spheres[j].radius;
      if ((spheres[i].centre - spheres[j].centre).norm() <= reach * (1.0 + 1e-12)) {
        parent[find(i)] = find(j);
      }
    }
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (find(i) != find(0)) {
      throw std::invalid_argument(std::string(who) + ": " + describe(spheres[i], i) +
                                  " is disjoint from member sphere 0's group; the spheres of a "
                                  "clump must overlap or touch to form one connected body");
    }
  }
}

// Members that are not contained in another member (ties between identical spheres keep
// the first). The union is unchanged.
std::vector<MemberSphere> drop_contained(const std::vector<MemberSphere>& spheres) {
  std::vector<MemberSphere> kept;
  for (std::size_t j = 0; j < spheres.size(); ++j) {
    bool contained = false;
    for (std::size_t i = 0; i < spheres.size() && !contained; ++i) {
      if (i == j) continue;
      const double d = (spheres[i].centre - spheres[j].centre).norm();
      const bool inside = d + spheres[j].radius <= spheres[i].radius;
      const bool identical = d == 0.0 && spheres[i].radius == spheres[j].radius;
      contained = inside && (!identical || i < j);
    }
    if (!contained) kept.push_back(spheres[j]);
  }
  return kept;
}

// Volume and moments of the slab s ∈ [p, q] of a sphere of radius r (s along the axis,
// measured from the centre): V = ∫dV, m1 = ∫s dV, m2 = ∫s² dV, t = ∫y² dV = ∫z² dV.
// Slices are discs of radius ρ² = r² − s², with ∫y² dA = πρ⁴/4.
struct SlabMoments {
  double volume = 0.0, m1 = 0.0, m2 = 0.0, t = 0.0;
};

SlabMoments sphere_slab(double r, double p, double q) {
  p = std::clamp(p, -r, r);
  q = std::clamp(q, -r, r);
  const double r2 = r * r;
  auto vol = [&](double s) { return r2 * s - s * s * s / 3.0; };
  auto first = [&](double s) { return r2 * s * s / 2.0 - s * s * s * s / 4.0; };
  auto second = [&](double s) { return r2 * s * s * s / 3.0 - std::pow(s, 5) / 5.0; };
  auto trans = [&](double s) {
    return r2 * r2 * s - 2.0 * r2 * s * s * s / 3.0 + std::pow(s, 5) / 5.0;
  };
  SlabMoments m;
  m.volume = kPi * (vol(q) - vol(p));
  m.m1 = kPi * (first(q) - first(p));
  m.m2 = kPi * (second(q) - second(p));
  m.t = kPi / 4.0 * (trans(q) - trans(p));
  return m;
}

// Raw moments (about the origin) of a solid of revolution about the x axis, given its
// slab moments about a local origin at x = c on that axis.
RawMoments axial_raw(const SlabMoments& m, double c) {
  RawMoments r;
  r.volume = m.volume;
  r.first = Eigen::Vector3d(m.m1 + c * m.volume, 0.0, 0.0);
  r.second.setZero();
  r.second(0, 0) = m.m2 + 2.0 * c * m.m1 + c * c * m.volume;
  r.second(1, 1) = m.t;
  r.second(2, 2) = m.t;
  return r;
}

void add(RawMoments& into, const RawMoments& m, double sign = 1.0) {
  into.volume += sign * m.volume;
  into.first += sign * m.first;
  into.second += sign * m.second;
}

// Finishes MassProperties from raw moments taken about `origin`.
MassProperties finish(const RawMoments& raw, const Eigen::Vector3d& origin) {
  MassProperties mp;
  mp.volume = raw.volume;
  const Eigen::Vector3d com_local = raw.first / raw.volume;
  mp.centre_of_mass = origin + com_local;
  // Second moment about the COM, then I = tr(S) 1 − S.
  Eigen::Matrix3d s = raw.second - raw.volume * com_local * com_local.transpose();
  s = 0.5 * (s + s.transpose());
  mp.inertia_per_density = s.trace() * Eigen::Matrix3d::Identity() - s;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia_per_density);
  if (eig.info() != Eigen::Success) {
    throw std::runtime_error("union_mass_properties: eigen decomposition of the inertia failed");
  }
  mp.principal_moments_per_density = eig.eigenvalues();  // ascending
  Eigen::Matrix3d axes = eig.eigenvectors();
  // Deterministic signs: the largest component of each axis positive; then right-handed.
  for (int k = 0; k < 3; ++k) {
    Eigen::Index imax = 0;
    axes.col(k).cwiseAbs().maxCoeff(&imax);
    if (axes(imax, k) < 0.0) axes.col(k) = -axes.col(k);
  }
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  mp.principal_axes = axes;
  return mp;
}

MassProperties single_sphere(const MemberSphere& s) {
  RawMoments raw = axial_raw(sphere_slab(s.radius, -s.radius, s.radius), 0.0);
  return finish(raw, s.centre);
}

// Two spheres, A at the origin and B at (d,0,0), overlapping (0 < d ≤ a+b and neither
// inside the other): raw moments about A's centre in the axis frame.
RawMoments two_sphere_axial_raw(double a, double b, double d) {
  const double xp = (d * d + a * a - b * b) / (2.0 * d);  // radical plane
  RawMoments raw;
  // Sphere A + sphere B − lens, the lens being A's cap beyond x_p plus B's cap before it.
  add(raw, axial_raw(sphere_slab(a, -a, a), 0.0));
  add(raw, axial_raw(sphere_slab(b, -b, b), d));
  add(raw, axial_raw(sphere_slab(a, xp, a), 0.0), -1.0);
  add(raw, axial_raw(sphere_slab(b, -b, xp - d), d), -1.0);
  return raw;
}

// ---- octree quadrature -------------------------------------------------------------

struct Ball {
  Eigen::Vector3d c;
  double r = 0.0, r2 = 0.0;
};

RawMoments box_moments(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = hi - lo;
  const Eigen::Vector3d c = 0.5 * (hi + lo);
  RawMoments m;
  m.volume = d.prod();
  m.first = m.volume * c;
  m.second = m.volume * c * c.transpose();
  for (int i = 0; i < 3; ++i) m.second(i, i) += m.volume * d[i] * d[i] / 12.0;
  return m;
}

class OctreeIntegrator {
 public:
  OctreeIntegrator(std::vector<Ball> balls, int leaf_level, int gauss_points)
      : balls_(std::move(balls)),
        leaf_level_(leaf_level),
        gauss_points_(gauss_points),
        candidates_(static_cast<std::size_t>(leaf_level) + 2) {
    set_gauss_rule();
  }

  RawMoments integrate(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    acc_ = RawMoments{};
    candidates_[0].resize(balls_.size());
    std::iota(candidates_[0].begin(), candidates_[0].end(), std::size_t{0});
    visit(lo, hi, 0);
    return acc_;
  }

 private:
  void set_gauss_rule() {
    // Gauss–Legendre nodes/weights on [-1, 1].
    switch (gauss_points_) {
      case 2:
        nodes_ = {-1.0 / std::sqrt(3.0), 1.0 / std::sqrt(3.0)};
        weights_ = {1.0, 1.0};
        break;
      case 3:
        nodes_ = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
        weights_ = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
        break;
      default: {
        const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
        const double b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
        const double wa = (18.0 + std::sqrt(30.0)) / 36.0;
        const double wb = (18.0 - std::sqrt(30.0)) / 36.0;
        nodes_ = {-b, -a, a, b};
        weights_ = {wb, wa, wa, wb};
        gauss_points_ = 4;
      }
    }
  }

  void visit(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int level) {
    const auto& parent = candidates_[static_cast<std::size_t>(level)];
    auto& mine = candidates_[static_cast<std::size_t>(level) + 1];
    mine.clear();
    for (std::size_t idx : parent) {
      const Ball& b = balls_[idx];
      double dmin2 = 0.0, dmax2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        const double lo_k = lo[k] - b.c[k], hi_k = hi[k] - b.c[k];
        const double near = lo_k > 0.0 ? lo_k : (hi_k < 0.0 ? hi_k : 0.0);
        const double far = std::max(std::abs(lo_k), std::abs(hi_k));
        dmin2 += near * near;
        dmax2 += far * far;
      }
      if (dmax2 <= b.r2) {  // wholly inside this member
        add(acc_, box_moments(lo, hi));
        return;
      }
      if (dmin2 < b.r2) mine.push_back(idx);
    }
    if (mine.empty()) return;
    if (level == leaf_level_) {
      leaf(lo, hi, mine);
      return;
    }
    const Eigen::Vector3d mid = 0.5 * (lo + hi);
    for (int octant = 0; octant < 8; ++octant) {
      Eigen::Vector3d clo, chi;
      for (int k = 0; k < 3; ++k) {
        const bool upper = (octant >> k) & 1;
        clo[k] = upper ? mid[k] : lo[k];
        chi[k] = upper ? hi[k] : mid[k];
      }
      visit(clo, chi, level + 1);
    }
  }

  // Exact along x, Gauss over (y, z).
  void leaf(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
            const std::vector<std::size_t>& members) {
    const double hy = 0.5 * (hi.y() - lo.y()), hz = 0.5 * (hi.z() - lo.z());
    const double cy = 0.5 * (hi.y() + lo.y()), cz = 0.5 * (hi.z() + lo.z());
    const double x0 = lo.x(), x1 = hi.x();
    double v = 0, sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
    for (int j = 0; j < gauss_points_; ++j) {
      const double y = cy + hy * nodes_[static_cast<std::size_t>(j)];
      for (int k = 0; k < gauss_points_; ++k) {
        const double z = cz + hz * nodes_[static_cast<std::size_t>(k)];
        const double w =
            hy * hz * weights_[static_cast<std::size_t>(j)] * weights_[static_cast<std::size_t>(k)];
        intervals_.clear();
        for (std::size_t idx : members) {
          const Ball& b = balls_[idx];
          const double rho2 = (y - b.c.y()) * (y - b.c.y()) + (z - b.c.z()) * (z - b.c.z());
          if (rho2 >= b.r2) continue;
          const double half = std::sqrt(b.r2 - rho2);
          const double a = std::max(b.c.x() - half, x0), e = std::min(b.c.x() + half, x1);
          if (e > a) intervals_.emplace_back(a, e);
        }
        if (intervals_.empty()) continue;
        if (intervals_.size() > 1) std::sort(intervals_.begin(), intervals_.end());
        double l0 = 0.0, l1 = 0.0, l2 = 0.0;
        double cur_a = intervals_[0].first, cur_b = intervals_[0].second;
        auto flush = [&]() {
          l0 += cur_b - cur_a;
          l1 += 0.5 * (cur_b * cur_b - cur_a * cur_a);
          l2 += (cur_b * cur_b * cur_b - cur_a * cur_a * cur_a) / 3.0;
        };
        for (std::size_t i = 1; i < intervals_.size(); ++i) {
          if (intervals_[i].first <= cur_b) {
            cur_b = std::max(cur_b, intervals_[i].second);
          } else {
            flush();
            cur_a = intervals_[i].first;
            cur_b = intervals_[i].second;
          }
        }
        flush();
        const double w0 = w * l0, w1 = w * l1;
        v += w0;
        sx += w1;
        sy += y * w0;
        sz += z * w0;
        sxx += w * l2;
        syy += y * y * w0;
        szz += z * z * w0;
        sxy += y * w1;
        sxz += z * w1;
        syz += y * z * w0;
      }
    }
    acc_.volume += v;
    acc_.first += Eigen::Vector3d(sx, sy, sz);
    Eigen::Matrix3d m;
    m << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
    acc_.second += m;
  }

  std::vector<Ball> balls_;
  int leaf_level_;
  int gauss_points_;
  std::vector<std::vector<std::size_t>> candidates_;
  std::vector<std::pair<double, double>> intervals_;
  std::array<double, 4> nodes_{}, weights_{};
  RawMoments acc_;
};

}  // namespace

namespace {

struct OctreePlan {
  int level = 0;           // leaf level
  double cube_side = 0.0;  // root cube edge; leaf edge = cube_side / 2^level
  Eigen::Vector3d centre;  // of the members' bounding box
};

OctreePlan plan_octree(const std::vector<MemberSphere>& spheres, double relative_tolerance) {
  if (!std::isfinite(relative_tolerance) || relative_tolerance <= 0.0 || relative_tolerance > 0.1) {
    throw std::invalid_argument("union_mass_properties: relative_tolerance must be in (0, 0.1]");
  }
  Eigen::Vector3d lo = spheres[0].centre, hi = spheres[0].centre;
  double r_max = spheres[0].radius, r_sum = 0.0;
  for (const auto& s : spheres) {
    lo = lo.cwiseMin(s.centre - Eigen::Vector3d::Constant(s.radius));
    hi = hi.cwiseMax(s.centre + Eigen::Vector3d::Constant(s.radius));
    r_max = std::max(r_max, s.radius);
    r_sum += s.radius;
  }
  const double side = (hi - lo).maxCoeff();
  // Calibrated against the closed forms (tests/model/clump_shape_test.cpp): with 3×3 Gauss
  // points per leaf face the relative error of volume, centre of mass and inertia of one
  // sphere of radius r, or of a pair, was at most 0.11·(h/r)² (typically
  // 0.02–0.06·(h/r)²), h being the leaf edge. The error comes from the leaves on a
  // member's surface, so member s contributes at most 0.15·(h/r_s)²·V_s = 0.15·h²·(4/3)π·r_s
  // (absolute); relative to the union's volume, at least that of its largest member
  // (4/3)π·r_max³, the bound is 0.15·h²·Σr_s / r_max³, and h is chosen so that it is tol.
  // For one sphere this is 0.15·(h/r)² = tol; a small member adds error only in
  // proportion to its size (a bound based on the smallest radius alone would refine the
  // whole union to the small member's scale).
  const double h_target = std::sqrt(relative_tolerance * r_max * r_max * r_max / (0.15 * r_sum));
  OctreePlan plan;
  plan.centre = 0.5 * (lo + hi);
  plan.level = static_cast<int>(std::ceil(std::log2(side / h_target + 1.0)));
  if (plan.level > 11) {  // memory/time guard: coarser than asked (tiny member spheres)
    plan.level = 11;
    plan.cube_side = side;
  } else if (plan.level < 3) {
    plan.level = 3;
    plan.cube_side = side;
  } else {
    // The root cube is h_target·2^level wide (≥ the bounding box), so the leaves have
    // the edge the tolerance asks for rather than up to half of it.
    plan.cube_side = h_target * std::ldexp(1.0, plan.level);
    // Off-lattice placement: a member centred on a grid node makes the leaf errors add up
    // coherently (all octants alike); shifting the grid by an irrational fraction of a
    // leaf (the cube still covers the box) keeps them incoherent.
    plan.centre +=
        h_target * Eigen::Vector3d(0.3183098861837907, 0.2718281828459045, 0.1414213562373095);
  }
  return plan;
}

}  // namespace

int octree_leaf_level(const std::vector<MemberSphere>& spheres, double relative_tolerance) {
  if (spheres.empty()) throw std::invalid_argument("octree_leaf_level: empty sphere list");
  return plan_octree(spheres, relative_tolerance).level;
}

MassProperties union_mass_properties_octree(const std::vector<MemberSphere>& spheres,
                                            double relative_tolerance) {
  validate_spheres(spheres, "union_mass_properties_octree");
  const OctreePlan plan = plan_octree(spheres, relative_tolerance);
  // Work relative to the box centre to keep the second moments well conditioned.
  const Eigen::Vector3d origin = plan.centre;
  const double half_side = 0.5 * plan.cube_side;
  const int level = plan.level;
  std::vector<Ball> balls;
  balls.reserve(spheres.size());
  for (const auto& s : spheres) balls.push_back({s.centre - origin, s.radius, s.radius * s.radius});
  OctreeIntegrator integrator(std::move(balls), level, 3);
  const RawMoments raw = integrator.integrate(Eigen::Vector3d::Constant(-half_side),
                                              Eigen::Vector3d::Constant(half_side));
  return finish(raw, origin);
}

MassProperties union_mass_properties(const std::vector<MemberSphere>& spheres,
                                     double relative_tolerance) {
  validate_spheres(spheres, "union_mass_properties");
  if (!std::isfinite(relative_tolerance) || relative_tolerance <= 0.0 || relative_tolerance > 0.1) {
    throw std::invalid_argument("union_mass_properties: relative_tolerance must be in (0, 0.1]");
  }
  const std::vector<MemberSphere> kept = drop_contained(spheres);
  if (kept.size() == 1) return single_sphere(kept[0]);
  if (kept.size() == 2) {
    const Eigen::Vector3d axis = kept[1].centre - kept[0].centre;
    const double d = axis.norm();
    const Eigen::Vector3d e = axis / d;
    const RawMoments ax = two_sphere_axial_raw(kept[0].radius, kept[1].radius, d);
    // Rotate the axial-frame second moment (diag(sxx, t, t)) onto e, about centre 0.
    RawMoments raw;
    raw.volume = ax.volume;
    raw.first = ax.first.x() * e;
    raw.second = ax.second(1, 1) * Eigen::Matrix3d::Identity() +
                 (ax.second(0, 0) - ax.second(1, 1)) * e * e.transpose();
    return finish(raw, kept[0].centre);
  }
  return union_mass_properties_octree(kept, relative_tolerance);
}

MassProperties two_sphere_union_exact(double radius_a, double radius_b, double distance) {
  if (!std::isfinite(radius_a) || !std::isfinite(radius_b) || radius_a <= 0.0 || radius_b <= 0.0) {
    throw std::invalid_argument("two_sphere_union_exact: radii must be finite and positive");
  }
  if (!std::isfinite(distance) || distance < 0.0) {
    throw std::invalid_argument("two_sphere_union_exact: distance must be finite and >= 0");
  }
  if (distance > (radius_a + radius_b) * (1.0 + 1e-12)) {
    throw std::invalid_argument(
        "two_sphere_union_exact: the spheres are disjoint (distance > radius_a + radius_b)");
  }
  RawMoments raw;
  if (distance + radius_b <= radius_a) {  // B inside A
    raw = axial_raw(sphere_slab(radius_a, -radius_a, radius_a), 0.0);
  } else if (distance + radius_a <= radius_b) {  // A inside B
    raw = axial_raw(sphere_slab(radius_b, -radius_b, radius_b), distance);
  } else {
    raw = two_sphere_axial_raw(radius_a, radius_b, distance);
  }
  return finish(raw, Eigen::Vector3d::Zero());
}

ClumpTemplate ClumpTemplate::scaled(double s) const {
  if (!std::isfinite(s) || s <= 0.0) {
    throw std::invalid_argument("ClumpTemplate::scaled: scale factor must be finite and positive");
  }
  ClumpTemplate t = *this;
  for (auto& m : t.spheres) {
    m.centre *= s;
    m.radius *= s;
  }
  t.volume *= s * s * s;
  t.principal_moments_per_density *= std::pow(s, 5);
  t.bounding_radius *= s;
  t.equivalent_radius *= s;
  return t;
}

ClumpTemplate make_clump_template(std::string name, std::vector<MemberSphere> spheres) {
  const MassProperties mp = union_mass_properties(spheres);
  // Rotation to the principal frame. When the tensor is already diagonal to within the
  // quadrature's noise (off-diagonals ≤ 1e-6 of the trace; the axes then differ from the
  // eigenvectors by ~1e-6 rad at most) only permute the axes, so symmetric layouts keep
  // their orientation instead of an arbitrary rotation inside a degenerate eigenspace.
  Eigen::Matrix3d rot = mp.principal_axes;
  const Eigen::Matrix3d& inertia = mp.inertia_per_density;
  const double off =
      std::max({std::abs(inertia(0, 1)), std::abs(inertia(0, 2)), std::abs(inertia(1, 2))});
  Eigen::Vector3d moments = mp.principal_moments_per_density;
  if (off <= 1e-6 * inertia.trace()) {
    std::array<int, 3> order{0, 1, 2};
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return inertia(a, a) < inertia(b, b); });
    rot.setZero();
    for (int k = 0; k < 3; ++k) {
      rot(order[static_cast<std::size_t>(k)], k) = 1.0;
      moments[k] = inertia(order[static_cast<std::size_t>(k)], order[static_cast<std::size_t>(k)]);
    }
    if (rot.determinant() < 0.0) rot.col(2) = -rot.col(2);
  }
  ClumpTemplate t;
  t.name = std::move(name);
  t.volume = mp.volume;
  t.principal_moments_per_density = moments;
  t.spheres.reserve(spheres.size());
  for (const auto& s : spheres) {
    MemberSphere m;
    m.centre = rot.transpose() * (s.centre - mp.centre_of_mass);
    m.radius = s.radius;
    t.bounding_radius = std::max(t.bounding_radius, m.centre.norm() + m.radius);
    t.spheres.push_back(m);
  }
  t.equivalent_radius = std::cbrt(3.0 * t.volume / (4.0 * kPi));
  return t;
}

namespace {

ClumpTemplate unit_equivalent(std::string name, std::vector<MemberSphere> spheres) {
  ClumpTemplate t = make_clump_template(std::move(name), std::move(spheres));
  ClumpTemplate u = t.scaled(1.0 / t.equivalent_radius);
  u.equivalent_radius = 1.0;  // exact by construction; avoid a 1-ulp drift
  return u;
}

std::vector<ClumpTemplate> build_library() {
  const double r = 1.0;
  std::vector<ClumpTemplate> lib;
  lib.push_back(unit_equivalent("sphere", {{Eigen::Vector3d::Zero(), r}}));
  lib.push_back(unit_equivalent(
      "doublet", {{Eigen::Vector3d(-0.5 * r, 0, 0), r}, {Eigen::Vector3d(0.5 * r, 0, 0), r}}));
  {
    const double circum = r / std::sqrt(3.0);  // side r
    std::vector<MemberSphere> s;
    for (int k = 0; k < 3; ++k) {
      const double a = 2.0 * kPi * k / 3.0;
      s.push_back({Eigen::Vector3d(circum * std::cos(a), circum * std::sin(a), 0.0), r});
    }
    lib.push_back(unit_equivalent("triplet", std::move(s)));
  }
  {
    const double c = r / (2.0 * std::sqrt(2.0));  // corners (±c,±c,±c) with even parity: edge r
    lib.push_back(unit_equivalent("tetrad", {{Eigen::Vector3d(c, c, c), r},
                                             {Eigen::Vector3d(c, -c, -c), r},
                                             {Eigen::Vector3d(-c, c, -c), r},
                                             {Eigen::Vector3d(-c, -c, c), r}}));
  }
  lib.push_back(unit_equivalent("rod3", {{Eigen::Vector3d(-r, 0, 0), r},
                                         {Eigen::Vector3d::Zero(), r},
                                         {Eigen::Vector3d(r, 0, 0), r}}));
  return lib;
}

}  // namespace

const std::vector<ClumpTemplate>& clump_library() {
  static const std::vector<ClumpTemplate> library = build_library();
  return library;
}

const ClumpTemplate& clump_template(const std::string& name) {
  for (const auto& t : clump_library()) {
    if (t.name == name) return t;
  }
  std::string known;
  for (const auto& t : clump_library()) known += (known.empty() ? "" : ", ") + t.name;
  throw std::invalid_argument("clump_template: unknown clump shape \"" + name +
                              "\"; known shapes: " + known);
}

}  // namespace arenite::model
