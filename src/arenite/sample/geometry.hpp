// sample/geometry.hpp — the shapes of the virtual specimens: cylinder (UCS, triaxial),
// V-notch block (line loading, Fig. 1 of the paper), Brazilian disc (indirect tension) and
// a plain cuboid (calibration boxes, tests).
//
// Promise: every geometry is a closed solid given in metres in one specimen frame (it
// rests on z = 0 and is centred on the z axis); it answers exactly
//   contains(p)                — p inside or on the boundary;
//   boundary_distance(p)       — the Euclidean signed distance to the boundary (negative
//                                inside) and the outward unit normal at the nearest
//                                boundary point (the gradient of the signed distance);
//   volume_m3()                — the exact solid volume;
//   bounding_box()             — the tight axis-aligned box;
//   chord_along_x(y, z)        — the intervals where the line {(x, y, z) : x ∈ ℝ} is inside
//                                (used by the porosity measurement, sample/structure.hpp);
//   walls()                    — the planes / facets / cylinder that confine a packing
//                                (plane point + inward normal; cylinder axis and radius);
//   loading()                  — where the lab test puts its platens or line loads.
// Invalid dimensions throw std::invalid_argument naming the parameter and its allowed
// range. Defaults and sources: docs/specimen.md.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace arenite::sample {

/// A plane boundary of the specimen: the material lies on the side `inward_normal` points
/// to. When `finite` is false the plane may be used as an infinite wall (the specimen lies
/// entirely on its inner side); when true it is the rectangular facet
/// { centre + s·u + t·v : |s| ≤ half_extent_u_m, |t| ≤ half_extent_v_m } and must be used
/// as a finite wall (e.g. the notch flanks of the V-notch block: extended to infinity they
/// would cut the opposite shoulder away). `centre` is always a point on the plane.
struct PlaneBoundary {
  std::string name;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d inward_normal = Eigen::Vector3d::UnitZ();  ///< unit
  bool finite = false;
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();  ///< unit, in the plane
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();  ///< unit, in the plane, u × v = inward_normal
  double half_extent_u_m = std::numeric_limits<double>::infinity();
  double half_extent_v_m = std::numeric_limits<double>::infinity();
};

/// A circular-cylinder boundary: the material is inside radius `radius_m` of the axis
/// segment from `axis_point` to `axis_point + length_m·axis` (maps onto
/// model::CylinderWall with height_m = length_m).
struct CylinderBoundary {
  std::string name;
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();  ///< start of the axis segment
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();       ///< unit
  double radius_m = 0.0;
  double length_m = 0.0;
};

struct SpecimenWalls {
  std::vector<PlaneBoundary> planes;
  std::vector<CylinderBoundary> cylinders;
};

/// A line load (knife edge / loading rod) along `line_direction` through `point`, over
/// `length_m` centred on `point`, pushing the specimen along `load_direction` (unit).
struct LineLoad {
  std::string name;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d line_direction = Eigen::Vector3d::UnitY();
  Eigen::Vector3d load_direction = Eigen::Vector3d::UnitZ();
  double length_m = 0.0;
};

/// How the documented lab test loads this specimen; the lab_tests controllers build their
/// platens (PlaneBoundary.centre / inward_normal → model::PlaneWall point / normal) and
/// line loaders from it.
struct LoadingLayout {
  std::string description;
  std::vector<PlaneBoundary> platens;  ///< rigid loading platens, inward normal into the specimen
  std::vector<LineLoad> line_loads;
};

struct AxisAlignedBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  Eigen::Vector3d size() const { return hi - lo; }
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
};

struct BoundaryDistance {
  double signed_distance_m = 0.0;  ///< negative inside, zero on the boundary
  Eigen::Vector3d outward_normal = Eigen::Vector3d::UnitZ();  ///< at the nearest boundary point
  /// The nearest boundary point: p − signed_distance_m · outward_normal.
  Eigen::Vector3d nearest_point(const Eigen::Vector3d& p) const {
    return p - signed_distance_m * outward_normal;
  }
};

/// An x interval [x0, x1] with x0 ≤ x1.
using Interval = std::pair<double, double>;

class SpecimenGeometry {
 public:
  virtual ~SpecimenGeometry() = default;
  /// "cylinder", "cuboid", "vnotch" or "brazilian": the words of sample.geometry (a
  /// specimen file of an older arenite may say "v_notch_block" or "brazilian_disc": read too).
  virtual std::string kind() const = 0;
  virtual bool contains(const Eigen::Vector3d& p) const = 0;
  virtual BoundaryDistance boundary_distance(const Eigen::Vector3d& p) const = 0;
  double signed_distance(const Eigen::Vector3d& p) const {
    return boundary_distance(p).signed_distance_m;
  }
  virtual double volume_m3() const = 0;
  virtual AxisAlignedBox bounding_box() const = 0;
  /// Replaces `out` by the sorted, disjoint intervals where the line parallel to x through
  /// (y, z) is inside the specimen (at most two: the notch splits the block's top).
  virtual void chord_along_x(double y, double z, std::vector<Interval>& out) const = 0;
  virtual SpecimenWalls walls() const = 0;
  virtual LoadingLayout loading() const = 0;
  /// One line naming the shape and its dimensions in mm, for logs and reports.
  virtual std::string describe() const = 0;
  virtual std::unique_ptr<SpecimenGeometry> clone() const = 0;
};

// ---- cylinder ------------------------------------------------------------------------

/// The paper's specimen: 38 mm diameter × 90 mm height.
struct CylinderDimensions {
  double diameter_m = 0.038;
  double height_m = 0.090;
};

/// Axis z, base at z = 0, top at z = height, centred on x = y = 0.
/// Walls: planes "bottom" (inward +z), "top" (−z), cylinder "lateral".
/// Loading: axial compression between platens "bottom" and "top".
class CylinderSpecimen final : public SpecimenGeometry {
 public:
  explicit CylinderSpecimen(CylinderDimensions d = {});
  const CylinderDimensions& dimensions() const { return d_; }
  double radius_m() const { return 0.5 * d_.diameter_m; }
  std::string kind() const override { return "cylinder"; }
  bool contains(const Eigen::Vector3d& p) const override;
  BoundaryDistance boundary_distance(const Eigen::Vector3d& p) const override;
  double volume_m3() const override;
  AxisAlignedBox bounding_box() const override;
  void chord_along_x(double y, double z, std::vector<Interval>& out) const override;
  SpecimenWalls walls() const override;
  LoadingLayout loading() const override;
  std::string describe() const override;
  std::unique_ptr<SpecimenGeometry> clone() const override;

 private:
  CylinderDimensions d_;
};

// ---- cuboid --------------------------------------------------------------------------

struct CuboidDimensions {
  double width_m = 0.050;      ///< along x
  double thickness_m = 0.050;  ///< along y
  double height_m = 0.050;     ///< along z
};

/// x ∈ [−w/2, w/2], y ∈ [−t/2, t/2], z ∈ [0, h]. Walls: six planes "x_min", "x_max",
/// "y_min", "y_max", "bottom", "top". Loading: platens "bottom" and "top".
class CuboidSpecimen final : public SpecimenGeometry {
 public:
  explicit CuboidSpecimen(CuboidDimensions d = {});
  const CuboidDimensions& dimensions() const { return d_; }
  std::string kind() const override { return "cuboid"; }
  bool contains(const Eigen::Vector3d& p) const override;
  BoundaryDistance boundary_distance(const Eigen::Vector3d& p) const override;
  double volume_m3() const override;
  AxisAlignedBox bounding_box() const override;
  void chord_along_x(double y, double z, std::vector<Interval>& out) const override;
  SpecimenWalls walls() const override;
  LoadingLayout loading() const override;
  std::string describe() const override;
  std::unique_ptr<SpecimenGeometry> clone() const override;

 private:
  CuboidDimensions d_;
};

// ---- V-notch block -------------------------------------------------------------------

/// Defaults (the paper's Fig. 1 gives no dimensions in the text; docs/specimen.md):
/// 60 mm wide × 60 mm high × 20 mm thick, a 50° V notch 10 mm deep in the top face at
/// mid-width (the paper's 50°). Ranges: width, height, thickness > 0; notch angle in
/// (0°, 180°); notch depth in (0, height); notch mouth 2·depth·tan(angle/2) < width.
struct VNotchBlockDimensions {
  double width_m = 0.060;      ///< along x
  double height_m = 0.060;     ///< along z
  double thickness_m = 0.020;  ///< along y, the direction of the line load
  double notch_angle_deg = 50.0;
  double notch_depth_m = 0.010;
};

/// x ∈ [−w/2, w/2], y ∈ [−t/2, t/2], z ∈ [0, h] minus the notch prism
/// { z ≥ h − depth + |x|·cot(angle/2) }: tip at (0, y, h − depth), mouth half-width
/// depth·tan(angle/2) on the top face. Walls: infinite planes "bottom", "x_min", "x_max",
/// "y_min", "y_max", "top" (the shoulders; the whole block lies below z = h) and finite
/// facets "notch_left", "notch_right".
/// Loading (our reading of "axial line loading across its thickness"): a line load along
/// y (the thickness) on the bottom face at mid-width, pushing +z, directly beneath the
/// notch; the reaction is a rigid platen "top" resting on both shoulders. The ligament
/// between the load line and the notch tip is split from the notch tip.
class VNotchBlock final : public SpecimenGeometry {
 public:
  explicit VNotchBlock(VNotchBlockDimensions d = {});
  const VNotchBlockDimensions& dimensions() const { return d_; }
  double notch_half_angle_rad() const;
  double notch_mouth_half_width_m() const;
  Eigen::Vector3d notch_tip() const;  ///< at y = 0
  std::string kind() const override { return "vnotch"; }
  bool contains(const Eigen::Vector3d& p) const override;
  BoundaryDistance boundary_distance(const Eigen::Vector3d& p) const override;
  double volume_m3() const override;
  AxisAlignedBox bounding_box() const override;
  void chord_along_x(double y, double z, std::vector<Interval>& out) const override;
  SpecimenWalls walls() const override;
  LoadingLayout loading() const override;
  std::string describe() const override;
  std::unique_ptr<SpecimenGeometry> clone() const override;

 private:
  VNotchBlockDimensions d_;
  std::vector<Eigen::Vector2d> profile_;  ///< (x, z) polygon, counter-clockwise
};

// ---- Brazilian disc ------------------------------------------------------------------

/// Default 38 mm diameter × 19 mm thick (ISRM: thickness ≈ radius).
struct BrazilianDiscDimensions {
  double diameter_m = 0.038;
  double thickness_m = 0.019;
};

/// Axis along y through (0, 0, R), y ∈ [−t/2, t/2]; the disc touches z = 0 and z = 2R.
/// Walls: planes "y_min", "y_max", cylinder "rim". Loading: diametral compression along z
/// by flat platens "bottom" (z = 0) and "top" (z = 2R), touching along the generator
/// lines (0, y, 0) and (0, y, 2R).
class BrazilianDisc final : public SpecimenGeometry {
 public:
  explicit BrazilianDisc(BrazilianDiscDimensions d = {});
  const BrazilianDiscDimensions& dimensions() const { return d_; }
  double radius_m() const { return 0.5 * d_.diameter_m; }
  std::string kind() const override { return "brazilian"; }
  bool contains(const Eigen::Vector3d& p) const override;
  BoundaryDistance boundary_distance(const Eigen::Vector3d& p) const override;
  double volume_m3() const override;
  AxisAlignedBox bounding_box() const override;
  void chord_along_x(double y, double z, std::vector<Interval>& out) const override;
  SpecimenWalls walls() const override;
  LoadingLayout loading() const override;
  std::string describe() const override;
  std::unique_ptr<SpecimenGeometry> clone() const override;

 private:
  BrazilianDiscDimensions d_;
};

}  // namespace arenite::sample
