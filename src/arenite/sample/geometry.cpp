// sample/geometry.cpp — specimen shapes. Every shape is a 2D profile extruded along one
// axis (a disc along z or y, a polygon along y), so the exact signed distance is that of a
// Cartesian product: inside max(d_profile, d_axis), outside |(d_profile⁺, d_axis⁺)|.
#include "arenite/sample/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace arenite::sample {
namespace {

constexpr double kPi = std::numbers::pi;

std::string mm(double metres) {
  std::ostringstream os;
  os << metres * 1e3;
  return os.str();
}

void require_positive(const char* who, const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    std::ostringstream os;
    os << who << ": " << name << " = " << value
       << " is not allowed; it must be a finite length > 0 (metres)";
    throw std::invalid_argument(os.str());
  }
}

// Signed distance in a 2D profile plane with the outward normal there.
struct ProfileDistance {
  double d = 0.0;
  Eigen::Vector2d n = Eigen::Vector2d::UnitX();
};

ProfileDistance circle_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& centre,
                                double radius) {
  const Eigen::Vector2d v = p - centre;
  const double rho = v.norm();
  ProfileDistance r;
  r.d = rho - radius;
  r.n = rho > 0.0 ? Eigen::Vector2d(v / rho) : Eigen::Vector2d::UnitX();
  return r;
}

// Exact signed distance to a simple polygon (vertices counter-clockwise).
ProfileDistance polygon_distance(const Eigen::Vector2d& p,
                                 const std::vector<Eigen::Vector2d>& poly) {
  double best2 = std::numeric_limits<double>::infinity();
  Eigen::Vector2d nearest = poly[0];
  Eigen::Vector2d edge_normal = Eigen::Vector2d::UnitX();
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = poly[j];
    const Eigen::Vector2d& b = poly[i];
    const Eigen::Vector2d e = b - a;
    const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d q = a + t * e;
    const double dist2 = (p - q).squaredNorm();
    if (dist2 < best2) {
      best2 = dist2;
      nearest = q;
      edge_normal = Eigen::Vector2d(e.y(), -e.x()).normalized();  // outward for CCW
    }
    // Crossing number (half-open rule on y).
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x_cross = a.x() + (p.y() - a.y()) * e.x() / e.y();
      if (p.x() < x_cross) inside = !inside;
    }
  }
  ProfileDistance r;
  const double dist = std::sqrt(best2);
  if (dist == 0.0) {
    r.d = 0.0;
    r.n = edge_normal;
    return r;
  }
  r.d = inside ? -dist : dist;
  r.n = (inside ? -1.0 : 1.0) * (p - nearest) / dist;
  return r;
}

// Combines the profile distance with the distance along the extrusion axis, s ∈ [s0, s1].
// `lift` maps a profile-plane vector to 3D; `axis` is the extrusion direction.
template <class Lift>
BoundaryDistance extrude(const ProfileDistance& prof, double s, double s0, double s1,
                         const Eigen::Vector3d& axis, Lift lift) {
  const double below = s0 - s, above = s - s1;
  const double ds = std::max(below, above);
  const Eigen::Vector3d n_axis = above >= below ? axis : Eigen::Vector3d(-axis);
  const Eigen::Vector3d n_prof = lift(prof.n);
  BoundaryDistance r;
  if (prof.d <= 0.0 && ds <= 0.0) {
    if (prof.d >= ds) {
      r.signed_distance_m = prof.d;
      r.outward_normal = n_prof;
    } else {
      r.signed_distance_m = ds;
      r.outward_normal = n_axis;
    }
    return r;
  }
  const double a = std::max(prof.d, 0.0), b = std::max(ds, 0.0);
  r.signed_distance_m = std::hypot(a, b);
  r.outward_normal = ((a * n_prof + b * n_axis) / r.signed_distance_m).normalized();
  return r;
}

PlaneBoundary plane(std::string name, const Eigen::Vector3d& centre, const Eigen::Vector3d& inward,
                    const Eigen::Vector3d& u) {
  PlaneBoundary p;
  p.name = std::move(name);
  p.centre = centre;
  p.inward_normal = inward.normalized();
  p.u = u.normalized();
  p.v = p.inward_normal.cross(p.u);
  return p;
}

PlaneBoundary facet(std::string name, const Eigen::Vector3d& centre, const Eigen::Vector3d& inward,
                    const Eigen::Vector3d& u, double half_u, double half_v) {
  PlaneBoundary p = plane(std::move(name), centre, inward, u);
  p.finite = true;
  p.half_extent_u_m = half_u;
  p.half_extent_v_m = half_v;
  return p;
}

// The six faces of x ∈ [−w/2, w/2], y ∈ [−t/2, t/2], z ∈ [0, h], as infinite planes.
void box_planes(double w, double t, double h, std::vector<PlaneBoundary>& out) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  out.push_back(plane("bottom", Eigen::Vector3d(0, 0, 0), Z, X));
  out.push_back(plane("top", Eigen::Vector3d(0, 0, h), -Z, Y));
  out.push_back(plane("x_min", Eigen::Vector3d(-0.5 * w, 0, 0.5 * h), X, Y));
  out.push_back(plane("x_max", Eigen::Vector3d(0.5 * w, 0, 0.5 * h), -X, Z));
  out.push_back(plane("y_min", Eigen::Vector3d(0, -0.5 * t, 0.5 * h), Y, Z));
  out.push_back(plane("y_max", Eigen::Vector3d(0, 0.5 * t, 0.5 * h), -Y, X));
}

LoadingLayout platens_on_z(double height, std::string description) {
  LoadingLayout l;
  l.description = std::move(description);
  l.platens.push_back(plane("bottom", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d::UnitZ(),
                            Eigen::Vector3d::UnitX()));
  l.platens.push_back(plane("top", Eigen::Vector3d(0, 0, height), -Eigen::Vector3d::UnitZ(),
                            Eigen::Vector3d::UnitY()));
  return l;
}

// Lifts (x, z) profile vectors to 3D.
Eigen::Vector3d lift_xz(const Eigen::Vector2d& v) {
  return {v.x(), 0.0, v.y()};
}
Eigen::Vector3d lift_xy(const Eigen::Vector2d& v) {
  return {v.x(), v.y(), 0.0};
}

}  // namespace

// ---- cylinder ------------------------------------------------------------------------

CylinderSpecimen::CylinderSpecimen(CylinderDimensions d) : d_(d) {
  require_positive("CylinderSpecimen", "diameter_m", d_.diameter_m);
  require_positive("CylinderSpecimen", "height_m", d_.height_m);
}

bool CylinderSpecimen::contains(const Eigen::Vector3d& p) const {
  const double r = radius_m();
  return p.z() >= 0.0 && p.z() <= d_.height_m && p.x() * p.x() + p.y() * p.y() <= r * r;
}

BoundaryDistance CylinderSpecimen::boundary_distance(const Eigen::Vector3d& p) const {
  const ProfileDistance prof =
      circle_distance(Eigen::Vector2d(p.x(), p.y()), Eigen::Vector2d::Zero(), radius_m());
  return extrude(prof, p.z(), 0.0, d_.height_m, Eigen::Vector3d::UnitZ(), lift_xy);
}

double CylinderSpecimen::volume_m3() const {
  return kPi * radius_m() * radius_m() * d_.height_m;
}

AxisAlignedBox CylinderSpecimen::bounding_box() const {
  const double r = radius_m();
  return {Eigen::Vector3d(-r, -r, 0.0), Eigen::Vector3d(r, r, d_.height_m)};
}

void CylinderSpecimen::chord_along_x(double y, double z, std::vector<Interval>& out) const {
  out.clear();
  const double r = radius_m();
  if (z < 0.0 || z > d_.height_m || std::abs(y) > r) return;
  const double h = std::sqrt(r * r - y * y);
  out.emplace_back(-h, h);
}

SpecimenWalls CylinderSpecimen::walls() const {
  SpecimenWalls w;
  w.planes.push_back(
      plane("bottom", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()));
  w.planes.push_back(plane("top", Eigen::Vector3d(0, 0, d_.height_m), -Eigen::Vector3d::UnitZ(),
                           Eigen::Vector3d::UnitY()));
  w.cylinders.push_back(
      {"lateral", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), radius_m(), d_.height_m});
  return w;
}

LoadingLayout CylinderSpecimen::loading() const {
  return platens_on_z(d_.height_m,
                      "axial compression along z between rigid platens at z = 0 and z = height");
}

std::string CylinderSpecimen::describe() const {
  return "cylinder " + mm(d_.diameter_m) + " mm diameter x " + mm(d_.height_m) + " mm height";
}

std::unique_ptr<SpecimenGeometry> CylinderSpecimen::clone() const {
  return std::make_unique<CylinderSpecimen>(*this);
}

// ---- cuboid --------------------------------------------------------------------------

CuboidSpecimen::CuboidSpecimen(CuboidDimensions d) : d_(d) {
  require_positive("CuboidSpecimen", "width_m", d_.width_m);
  require_positive("CuboidSpecimen", "thickness_m", d_.thickness_m);
  require_positive("CuboidSpecimen", "height_m", d_.height_m);
}

bool CuboidSpecimen::contains(const Eigen::Vector3d& p) const {
  return std::abs(p.x()) <= 0.5 * d_.width_m && std::abs(p.y()) <= 0.5 * d_.thickness_m &&
         p.z() >= 0.0 && p.z() <= d_.height_m;
}

BoundaryDistance CuboidSpecimen::boundary_distance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d centre(0.0, 0.0, 0.5 * d_.height_m);
  const Eigen::Vector3d half(0.5 * d_.width_m, 0.5 * d_.thickness_m, 0.5 * d_.height_m);
  const Eigen::Vector3d rel = p - centre;
  const Eigen::Vector3d sign = rel.unaryExpr([](double v) { return v < 0.0 ? -1.0 : 1.0; });
  const Eigen::Vector3d q = rel.cwiseAbs() - half;
  BoundaryDistance r;
  if ((q.array() <= 0.0).all()) {
    Eigen::Index k = 0;
    r.signed_distance_m = q.maxCoeff(&k);
    r.outward_normal = Eigen::Vector3d::Zero();
    r.outward_normal[k] = sign[k];
    return r;
  }
  const Eigen::Vector3d out = q.cwiseMax(0.0);
  r.signed_distance_m = out.norm();
  r.outward_normal = out.cwiseProduct(sign) / r.signed_distance_m;
  return r;
}

double CuboidSpecimen::volume_m3() const {
  return d_.width_m * d_.thickness_m * d_.height_m;
}

AxisAlignedBox CuboidSpecimen::bounding_box() const {
  return {Eigen::Vector3d(-0.5 * d_.width_m, -0.5 * d_.thickness_m, 0.0),
          Eigen::Vector3d(0.5 * d_.width_m, 0.5 * d_.thickness_m, d_.height_m)};
}

void CuboidSpecimen::chord_along_x(double y, double z, std::vector<Interval>& out) const {
  out.clear();
  if (std::abs(y) > 0.5 * d_.thickness_m || z < 0.0 || z > d_.height_m) return;
  out.emplace_back(-0.5 * d_.width_m, 0.5 * d_.width_m);
}

SpecimenWalls CuboidSpecimen::walls() const {
  SpecimenWalls w;
  box_planes(d_.width_m, d_.thickness_m, d_.height_m, w.planes);
  return w;
}

LoadingLayout CuboidSpecimen::loading() const {
  return platens_on_z(d_.height_m,
                      "axial compression along z between rigid platens at z = 0 and z = height");
}

std::string CuboidSpecimen::describe() const {
  return "cuboid " + mm(d_.width_m) + " x " + mm(d_.thickness_m) + " x " + mm(d_.height_m) +
         " mm (x, y, z)";
}

std::unique_ptr<SpecimenGeometry> CuboidSpecimen::clone() const {
  return std::make_unique<CuboidSpecimen>(*this);
}

// ---- V-notch block -------------------------------------------------------------------

VNotchBlock::VNotchBlock(VNotchBlockDimensions d) : d_(d) {
  require_positive("VNotchBlock", "width_m", d_.width_m);
  require_positive("VNotchBlock", "height_m", d_.height_m);
  require_positive("VNotchBlock", "thickness_m", d_.thickness_m);
  if (!std::isfinite(d_.notch_angle_deg) || d_.notch_angle_deg <= 0.0 ||
      d_.notch_angle_deg >= 180.0) {
    std::ostringstream os;
    os << "VNotchBlock: notch_angle_deg = " << d_.notch_angle_deg
       << " is outside the allowed range (0, 180) degrees";
    throw std::invalid_argument(os.str());
  }
  if (!std::isfinite(d_.notch_depth_m) || d_.notch_depth_m <= 0.0 ||
      d_.notch_depth_m >= d_.height_m) {
    std::ostringstream os;
    os << "VNotchBlock: notch_depth_m = " << d_.notch_depth_m
       << " is outside the allowed range (0, height_m = " << d_.height_m
       << ") metres; the notch must be shallower than the block";
    throw std::invalid_argument(os.str());
  }
  const double b = notch_mouth_half_width_m();
  if (2.0 * b >= d_.width_m) {
    std::ostringstream os;
    os << "VNotchBlock: the notch mouth 2·notch_depth_m·tan(notch_angle_deg/2) = " << 2.0 * b
       << " m must be narrower than width_m = " << d_.width_m
       << " m; reduce notch_depth_m or notch_angle_deg";
    throw std::invalid_argument(os.str());
  }
  const double w2 = 0.5 * d_.width_m, h = d_.height_m;
  profile_ = {{-w2, 0.0}, {w2, 0.0}, {w2, h}, {b, h}, {0.0, h - d_.notch_depth_m},
              {-b, h},    {-w2, h}};
}

double VNotchBlock::notch_half_angle_rad() const {
  return 0.5 * d_.notch_angle_deg * kPi / 180.0;
}

double VNotchBlock::notch_mouth_half_width_m() const {
  return d_.notch_depth_m * std::tan(notch_half_angle_rad());
}

Eigen::Vector3d VNotchBlock::notch_tip() const {
  return {0.0, 0.0, d_.height_m - d_.notch_depth_m};
}

bool VNotchBlock::contains(const Eigen::Vector3d& p) const {
  if (std::abs(p.x()) > 0.5 * d_.width_m || std::abs(p.y()) > 0.5 * d_.thickness_m || p.z() < 0.0 ||
      p.z() > d_.height_m) {
    return false;
  }
  // Outside the open notch prism z > h − depth + |x|·cot(angle/2).
  const double tip = d_.height_m - d_.notch_depth_m;
  return (p.z() - tip) * std::tan(notch_half_angle_rad()) <= std::abs(p.x());
}

BoundaryDistance VNotchBlock::boundary_distance(const Eigen::Vector3d& p) const {
  const ProfileDistance prof = polygon_distance(Eigen::Vector2d(p.x(), p.z()), profile_);
  return extrude(prof, p.y(), -0.5 * d_.thickness_m, 0.5 * d_.thickness_m, Eigen::Vector3d::UnitY(),
                 lift_xz);
}

double VNotchBlock::volume_m3() const {
  return (d_.width_m * d_.height_m - notch_mouth_half_width_m() * d_.notch_depth_m) *
         d_.thickness_m;
}

AxisAlignedBox VNotchBlock::bounding_box() const {
  return {Eigen::Vector3d(-0.5 * d_.width_m, -0.5 * d_.thickness_m, 0.0),
          Eigen::Vector3d(0.5 * d_.width_m, 0.5 * d_.thickness_m, d_.height_m)};
}

void VNotchBlock::chord_along_x(double y, double z, std::vector<Interval>& out) const {
  out.clear();
  if (std::abs(y) > 0.5 * d_.thickness_m || z < 0.0 || z > d_.height_m) return;
  const double w2 = 0.5 * d_.width_m;
  const double tip = d_.height_m - d_.notch_depth_m;
  if (z <= tip) {
    out.emplace_back(-w2, w2);
    return;
  }
  const double half = (z - tip) * std::tan(notch_half_angle_rad());
  out.emplace_back(-w2, -half);
  out.emplace_back(half, w2);
}

SpecimenWalls VNotchBlock::walls() const {
  SpecimenWalls w;
  box_planes(d_.width_m, d_.thickness_m, d_.height_m, w.planes);
  const double a = notch_half_angle_rad(), b = notch_mouth_half_width_m();
  const double depth = d_.notch_depth_m, h = d_.height_m;
  const double flank = std::hypot(b, depth);
  for (auto& p : w.planes) {  // the top plane's reference point: mid-shoulder, not the notch
    if (p.name == "top") p.centre = Eigen::Vector3d(-0.5 * (0.5 * d_.width_m + b), 0.0, h);
  }
  w.planes.push_back(facet("notch_left", Eigen::Vector3d(-0.5 * b, 0.0, h - 0.5 * depth),
                           Eigen::Vector3d(-std::cos(a), 0.0, -std::sin(a)),
                           Eigen::Vector3d(-b, 0.0, depth), 0.5 * flank, 0.5 * d_.thickness_m));
  w.planes.push_back(facet("notch_right", Eigen::Vector3d(0.5 * b, 0.0, h - 0.5 * depth),
                           Eigen::Vector3d(std::cos(a), 0.0, -std::sin(a)),
                           Eigen::Vector3d(b, 0.0, depth), 0.5 * flank, 0.5 * d_.thickness_m));
  return w;
}

LoadingLayout VNotchBlock::loading() const {
  LoadingLayout l;
  l.description =
      "V-notch line loading: a line load along y (across the thickness) on the bottom face at "
      "mid-width, pushing +z towards the notch tip; reaction by a rigid platen on the two top "
      "shoulders";
  LineLoad line;
  line.name = "bottom_line_load";
  line.point = Eigen::Vector3d::Zero();
  line.line_direction = Eigen::Vector3d::UnitY();
  line.load_direction = Eigen::Vector3d::UnitZ();
  line.length_m = d_.thickness_m;
  l.line_loads.push_back(line);
  l.platens.push_back(plane("top", Eigen::Vector3d(0, 0, d_.height_m), -Eigen::Vector3d::UnitZ(),
                            Eigen::Vector3d::UnitY()));
  return l;
}

std::string VNotchBlock::describe() const {
  std::ostringstream os;
  os << "V-notch block " << mm(d_.width_m) << " mm wide x " << mm(d_.height_m) << " mm high x "
     << mm(d_.thickness_m) << " mm thick, " << d_.notch_angle_deg << " deg notch "
     << mm(d_.notch_depth_m) << " mm deep";
  return os.str();
}

std::unique_ptr<SpecimenGeometry> VNotchBlock::clone() const {
  return std::make_unique<VNotchBlock>(*this);
}

// ---- Brazilian disc ------------------------------------------------------------------

BrazilianDisc::BrazilianDisc(BrazilianDiscDimensions d) : d_(d) {
  require_positive("BrazilianDisc", "diameter_m", d_.diameter_m);
  require_positive("BrazilianDisc", "thickness_m", d_.thickness_m);
}

bool BrazilianDisc::contains(const Eigen::Vector3d& p) const {
  const double r = radius_m(), dz = p.z() - r;
  return std::abs(p.y()) <= 0.5 * d_.thickness_m && p.x() * p.x() + dz * dz <= r * r;
}

BoundaryDistance BrazilianDisc::boundary_distance(const Eigen::Vector3d& p) const {
  const ProfileDistance prof =
      circle_distance(Eigen::Vector2d(p.x(), p.z()), Eigen::Vector2d(0.0, radius_m()), radius_m());
  return extrude(prof, p.y(), -0.5 * d_.thickness_m, 0.5 * d_.thickness_m, Eigen::Vector3d::UnitY(),
                 lift_xz);
}

double BrazilianDisc::volume_m3() const {
  return kPi * radius_m() * radius_m() * d_.thickness_m;
}

AxisAlignedBox BrazilianDisc::bounding_box() const {
  const double r = radius_m();
  return {Eigen::Vector3d(-r, -0.5 * d_.thickness_m, 0.0),
          Eigen::Vector3d(r, 0.5 * d_.thickness_m, 2.0 * r)};
}

void BrazilianDisc::chord_along_x(double y, double z, std::vector<Interval>& out) const {
  out.clear();
  const double r = radius_m(), dz = z - r;
  if (std::abs(y) > 0.5 * d_.thickness_m || std::abs(dz) > r) return;
  const double h = std::sqrt(r * r - dz * dz);
  out.emplace_back(-h, h);
}

SpecimenWalls BrazilianDisc::walls() const {
  SpecimenWalls w;
  const double t2 = 0.5 * d_.thickness_m, r = radius_m();
  w.planes.push_back(plane("y_min", Eigen::Vector3d(0, -t2, r), Eigen::Vector3d::UnitY(),
                           Eigen::Vector3d::UnitZ()));
  w.planes.push_back(plane("y_max", Eigen::Vector3d(0, t2, r), -Eigen::Vector3d::UnitY(),
                           Eigen::Vector3d::UnitX()));
  w.cylinders.push_back(
      {"rim", Eigen::Vector3d(0, -t2, r), Eigen::Vector3d::UnitY(), r, d_.thickness_m});
  return w;
}

LoadingLayout BrazilianDisc::loading() const {
  return platens_on_z(d_.diameter_m,
                      "diametral compression along z between flat rigid platens at z = 0 and "
                      "z = diameter, touching the rim along y");
}

std::string BrazilianDisc::describe() const {
  return "Brazilian disc " + mm(d_.diameter_m) + " mm diameter x " + mm(d_.thickness_m) +
         " mm thick";
}

std::unique_ptr<SpecimenGeometry> BrazilianDisc::clone() const {
  return std::make_unique<BrazilianDisc>(*this);
}

}  // namespace arenite::sample
