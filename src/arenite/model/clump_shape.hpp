// model/clump_shape.hpp — geometry and mass properties of a rigid clump of overlapping spheres.
//
// Promise: volume, centre of mass and inertia tensor are those of the *union* of the
// member spheres (overlaps counted once), computed by adaptive octree quadrature to
// the requested relative accuracy (default 1e-5; exact formulas for one sphere and two
// spheres; the leaf edge follows the members' summed radii, see clump_shape.cpp);
// principal moments and axes are those of that tensor. Shapes are given in a local frame
// and normalise()d to have their centre of mass at the origin and principal axes along
// x, y, z. Templates are the grain shapes the specimen builder mixes.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace arenite::model {

struct MemberSphere {
  Eigen::Vector3d centre;  ///< local frame
  double radius = 0.0;
};

struct MassProperties {
  double volume = 0.0;                            ///< of the union
  Eigen::Vector3d centre_of_mass;                 ///< in the input frame
  Eigen::Matrix3d inertia_per_density;            ///< about the centre of mass, input frame axes
  Eigen::Vector3d principal_moments_per_density;  ///< ascending
  Eigen::Matrix3d principal_axes;                 ///< columns = principal directions (right-handed)
};

/// Throws std::invalid_argument for an empty list, a non-positive or non-finite radius,
/// or a member sphere disjoint from the others (a clump must be connected).
MassProperties union_mass_properties(const std::vector<MemberSphere>& spheres,
                                     double relative_tolerance = 1e-5);

/// The octree quadrature alone (no one-/two-sphere fast paths), for checks against the
/// exact formulas and for unions of three or more spheres. Same errors as above; also
/// throws std::invalid_argument when relative_tolerance is not in (0, 0.1].
MassProperties union_mass_properties_octree(const std::vector<MemberSphere>& spheres,
                                            double relative_tolerance = 1e-5);

/// Leaf level of the octree that union_mass_properties_octree uses for this tolerance
/// (leaf edge = bounding-cube edge / 2^level; clamped to [3, 11]).
int octree_leaf_level(const std::vector<MemberSphere>& spheres, double relative_tolerance);

/// Exact mass properties of two overlapping spheres (union), independent of the
/// quadrature; the pair's axis is along x after placing centres at (0,0,0) and (d,0,0).
MassProperties two_sphere_union_exact(double radius_a, double radius_b, double distance);

struct ClumpTemplate {
  std::string name;                               ///< e.g. "sphere", "doublet", "triplet"
  std::vector<MemberSphere> spheres;              ///< in the principal frame, COM at origin
  double volume = 0.0;                            ///< union volume
  Eigen::Vector3d principal_moments_per_density;  ///< I/ρ about principal axes
  double bounding_radius = 0.0;                   ///< max |c|+r over members
  double equivalent_radius = 0.0;                 ///< radius of the sphere of the same volume
  /// Scales lengths by s (volume s^3, moments s^5).
  ClumpTemplate scaled(double s) const;
};

/// Moves the COM to the origin and rotates to principal axes; fills the derived fields.
ClumpTemplate make_clump_template(std::string name, std::vector<MemberSphere> spheres);

/// The built-in library, each with equivalent radius 1: "sphere"; "doublet" (two equal
/// spheres, centre distance = radius); "triplet" (three equal spheres in a triangle);
/// "tetrad" (four equal spheres at tetrahedron corners); "rod3" (three in a line).
const std::vector<ClumpTemplate>& clump_library();
/// Throws std::invalid_argument listing the known names when `name` is not one.
const ClumpTemplate& clump_template(const std::string& name);

}  // namespace arenite::model
