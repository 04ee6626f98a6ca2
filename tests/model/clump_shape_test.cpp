// tests/model/clump_shape_test.cpp — mass properties of sphere unions against closed
// forms: one sphere, the two-sphere lens formula, inclusion–exclusion for chains of three,
// symmetry of the library shapes, template normalisation, rejection of invalid clumps.
#include "arenite/model/clump_shape.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace arenite::model {
namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

// Lens (intersection) volume of two spheres, the textbook formula, independent of the
// slab integrals inside two_sphere_union_exact.
double lens_volume(double a, double b, double d) {
  return kPi * (a + b - d) * (a + b - d) *
         (d * d + 2 * d * b - 3 * b * b + 2 * d * a + 6 * a * b - 3 * a * a) / (12 * d);
}

// Raw moments about the frame origin recovered from MassProperties.
struct Raw {
  double volume;
  Eigen::Vector3d first;
  Eigen::Matrix3d second;
};

Raw raw_of(const MassProperties& m) {
  // I = tr(S)1 − S  ⇒  S = tr(I)/2·1 − I (about the COM); then shift to the origin.
  const Eigen::Matrix3d s_com =
      0.5 * m.inertia_per_density.trace() * Eigen::Matrix3d::Identity() - m.inertia_per_density;
  const Eigen::Vector3d c = m.centre_of_mass;
  return {m.volume, m.volume * c, s_com + m.volume * c * c.transpose()};
}

Raw combine(const Raw& a, const Raw& b, double sign) {
  return {a.volume + sign * b.volume, a.first + sign * b.first, a.second + sign * b.second};
}

Eigen::Matrix3d inertia_about_com(const Raw& r) {
  const Eigen::Vector3d c = r.first / r.volume;
  const Eigen::Matrix3d s = r.second - r.volume * c * c.transpose();
  return s.trace() * Eigen::Matrix3d::Identity() - s;
}

// An arbitrary rotation, used to place shapes off the coordinate axes.
Eigen::Matrix3d some_rotation() {
  return (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) *
          Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

void expect_tensor_near(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double rel) {
  const double scale = b.cwiseAbs().maxCoeff();
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), rel * scale) << "got\n" << a << "\nexpected\n" << b;
}

void expect_principal_frame_consistent(const MassProperties& m) {
  const auto& ax = m.principal_axes;
  EXPECT_NEAR(ax.determinant(), 1.0, 1e-12);
  EXPECT_LE((ax.transpose() * ax - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(m.principal_moments_per_density[0], m.principal_moments_per_density[1]);
  EXPECT_LE(m.principal_moments_per_density[1], m.principal_moments_per_density[2]);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d lhs = m.inertia_per_density * ax.col(k);
    const Eigen::Vector3d rhs = m.principal_moments_per_density[k] * ax.col(k);
    EXPECT_LE((lhs - rhs).norm(), 1e-10 * m.principal_moments_per_density.maxCoeff());
  }
}

TEST(UnionMassProperties, SingleSphereIsExact) {
  const Eigen::Vector3d c(0.3, -1.2, 2.5);
  const double r = 0.7;
  const MassProperties m = union_mass_properties({{c, r}});
  const double v = sphere_volume(r);
  EXPECT_NEAR(m.volume, v, 1e-15 * v);
  EXPECT_LE((m.centre_of_mass - c).norm(), 1e-15);
  expect_tensor_near(m.inertia_per_density, 0.4 * r * r * v * Eigen::Matrix3d::Identity(), 1e-14);
  expect_principal_frame_consistent(m);
}

TEST(UnionMassProperties, OctreeOnOneSphereIsAccurate) {
  const Eigen::Vector3d c(0.3, -1.2, 2.5);
  const double r = 0.7;
  const MassProperties m = union_mass_properties_octree({{c, r}}, 1e-5);
  const double v = sphere_volume(r);
  EXPECT_NEAR(m.volume, v, 1e-5 * v);
  EXPECT_LE((m.centre_of_mass - c).norm(), 1e-5 * r);
  expect_tensor_near(m.inertia_per_density, 0.4 * r * r * v * Eigen::Matrix3d::Identity(), 1e-5);
}

TEST(TwoSphereUnionExact, VolumeMatchesTheLensFormula) {
  for (const auto& [a, b, d] :
       {std::tuple{1.0, 1.0, 1.0}, {1.0, 0.5, 0.8}, {2.0, 1.0, 2.5}, {1.0, 1.3, 0.4}}) {
    const MassProperties m = two_sphere_union_exact(a, b, d);
    const double expected = sphere_volume(a) + sphere_volume(b) - lens_volume(a, b, d);
    EXPECT_NEAR(m.volume, expected, 1e-13 * expected) << a << " " << b << " " << d;
  }
}

TEST(TwoSphereUnionExact, EqualSpheresHaveTheCentreOfMassMidway) {
  const MassProperties m = two_sphere_union_exact(1.0, 1.0, 1.3);
  EXPECT_NEAR(m.centre_of_mass.x(), 0.65, 1e-14);
  EXPECT_NEAR(m.centre_of_mass.y(), 0.0, 1e-15);
  // Axial moment smallest, transverse pair equal, axis along x.
  EXPECT_NEAR(m.principal_moments_per_density[1], m.principal_moments_per_density[2], 1e-13);
  EXPECT_LT(m.principal_moments_per_density[0], m.principal_moments_per_density[1]);
  EXPECT_NEAR(std::abs(m.principal_axes.col(0).x()), 1.0, 1e-12);
  expect_principal_frame_consistent(m);
}

TEST(TwoSphereUnionExact, TouchingLimitIsTheParallelAxisSumOfTwoSpheres) {
  const double a = 1.0, b = 0.6, d = 1.6;
  const MassProperties m = two_sphere_union_exact(a, b, d);
  const double va = sphere_volume(a), vb = sphere_volume(b);
  EXPECT_NEAR(m.volume, va + vb, 1e-14 * (va + vb));
  const double xc = vb * d / (va + vb);
  EXPECT_NEAR(m.centre_of_mass.x(), xc, 1e-14);
  const double axial = 0.4 * (va * a * a + vb * b * b);
  const double transverse = axial + va * xc * xc + vb * (d - xc) * (d - xc);
  EXPECT_NEAR(m.inertia_per_density(0, 0), axial, 1e-13 * axial);
  EXPECT_NEAR(m.inertia_per_density(1, 1), transverse, 1e-13 * transverse);
  EXPECT_NEAR(m.inertia_per_density(2, 2), transverse, 1e-13 * transverse);
}

TEST(TwoSphereUnionExact, FullContainmentIsTheLargerSphere) {
  const MassProperties inner_b = two_sphere_union_exact(2.0, 0.5, 1.0);
  EXPECT_NEAR(inner_b.volume, sphere_volume(2.0), 1e-13);
  EXPECT_NEAR(inner_b.centre_of_mass.x(), 0.0, 1e-15);
  const MassProperties inner_a = two_sphere_union_exact(0.5, 2.0, 1.0);
  EXPECT_NEAR(inner_a.volume, sphere_volume(2.0), 1e-13);
  EXPECT_NEAR(inner_a.centre_of_mass.x(), 1.0, 1e-15);
  // The boundary case: internally tangent.
  const MassProperties tangent = two_sphere_union_exact(2.0, 0.5, 1.5);
  EXPECT_NEAR(tangent.volume, sphere_volume(2.0), 1e-13);
  // Just beyond containment the lens formula takes over continuously.
  const MassProperties beyond = two_sphere_union_exact(2.0, 0.5, 1.5 + 1e-9);
  EXPECT_NEAR(beyond.volume, sphere_volume(2.0), 1e-6);
}

TEST(TwoSphereUnionExact, RejectsDisjointAndInvalidInput) {
  EXPECT_THROW(two_sphere_union_exact(1.0, 1.0, 2.1), std::invalid_argument);
  EXPECT_THROW(two_sphere_union_exact(0.0, 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(two_sphere_union_exact(1.0, -1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(two_sphere_union_exact(1.0, 1.0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(two_sphere_union_exact(1.0, 1.0, -0.1), std::invalid_argument);
}

// The quadrature against the closed form, for shapes placed off-axis at an arbitrary
// orientation: volume, centre of mass and the full inertia tensor within 1e-4.
TEST(UnionMassPropertiesOctree, MatchesTheTwoSphereClosedForm) {
  const Eigen::Matrix3d rot = some_rotation();
  const Eigen::Vector3d origin(0.4, -0.2, 1.1);
  for (const auto& [a, b, d] : {std::tuple{1.0, 1.0, 1.0},
                                {1.0, 1.0, 0.3},
                                {1.0, 1.0, 1.95},
                                {1.0, 0.6, 1.2},
                                {1.0, 0.3, 0.9},
                                {2.0, 1.0, 1.5},
                                {1.0, 1.66, 2.0}}) {
    const MassProperties exact = two_sphere_union_exact(a, b, d);
    const Eigen::Vector3d e = rot.col(0);
    const MassProperties q = union_mass_properties_octree({{origin, a}, {origin + d * e, b}});
    SCOPED_TRACE(std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(d));
    EXPECT_NEAR(q.volume, exact.volume, 1e-4 * exact.volume);
    const Eigen::Vector3d com = origin + exact.centre_of_mass.x() * e;
    EXPECT_LE((q.centre_of_mass - com).norm(), 1e-4 * std::max(a, b));
    const Eigen::Matrix3d inertia = rot * exact.inertia_per_density * rot.transpose();
    expect_tensor_near(q.inertia_per_density, inertia, 1e-4);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(q.principal_moments_per_density[k], exact.principal_moments_per_density[k],
                  1e-4 * exact.principal_moments_per_density.maxCoeff());
    }
    expect_principal_frame_consistent(q);
  }
}

TEST(UnionMassPropertiesOctree, TighterToleranceIsMoreAccurate) {
  const MassProperties exact = two_sphere_union_exact(1.0, 0.7, 1.1);
  const std::vector<MemberSphere> s{{Eigen::Vector3d::Zero(), 1.0},
                                    {Eigen::Vector3d(1.1, 0, 0), 0.7}};
  const double coarse = std::abs(union_mass_properties_octree(s, 1e-2).inertia_per_density(1, 1) /
                                     exact.inertia_per_density(1, 1) -
                                 1.0);
  const double fine = std::abs(union_mass_properties_octree(s, 1e-5).inertia_per_density(1, 1) /
                                   exact.inertia_per_density(1, 1) -
                               1.0);
  EXPECT_LT(fine, 1e-5);
  EXPECT_LT(fine, coarse);
  EXPECT_LT(octree_leaf_level(s, 1e-2), octree_leaf_level(s, 1e-5));
}

// The tolerance is a promise: over random one- and two-sphere shapes (radii, overlaps,
// positions, orientations) the octree's relative error stays below it.
TEST(UnionMassPropertiesOctree, HonoursItsTolerance) {
  std::mt19937_64 rng(2718);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const double tol : {1e-3, 1e-4}) {
    for (int trial = 0; trial < (tol > 5e-4 ? 24 : 8); ++trial) {
      const double a = 0.5 + u(rng);
      const Eigen::Vector3d c0(u(rng), u(rng), u(rng));
      std::vector<MemberSphere> s{{c0, a}};
      if (trial % 3 != 0) {
        const double b = 0.3 + u(rng);
        const double d = std::abs(a - b) + (a + b - std::abs(a - b)) * u(rng);
        const Eigen::Vector3d e =
            Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
        s.push_back({c0 + d * e, b});
      }
      const MassProperties exact = union_mass_properties(s);  // closed forms
      const MassProperties q = union_mass_properties_octree(s, tol);
      SCOPED_TRACE("tol " + std::to_string(tol) + " trial " + std::to_string(trial));
      EXPECT_LT(std::abs(q.volume / exact.volume - 1.0), tol);
      EXPECT_LT((q.centre_of_mass - exact.centre_of_mass).norm(), tol * a);
      EXPECT_LT((q.inertia_per_density - exact.inertia_per_density).cwiseAbs().maxCoeff(),
                tol * exact.inertia_per_density.cwiseAbs().maxCoeff());
    }
  }
}

TEST(UnionMassProperties, TwoSpheresInAnyOrientationUseTheClosedForm) {
  const Eigen::Matrix3d rot = some_rotation();
  const Eigen::Vector3d origin(-3.0, 2.0, 0.5);
  const double a = 0.9, b = 0.5, d = 0.8;
  const MassProperties exact = two_sphere_union_exact(a, b, d);
  const MassProperties m = union_mass_properties({{origin, a}, {origin + d * rot.col(1), b}});
  EXPECT_NEAR(m.volume, exact.volume, 1e-13 * exact.volume);
  EXPECT_LE((m.centre_of_mass - (origin + exact.centre_of_mass.x() * rot.col(1))).norm(), 1e-13);
  // The axial moment belongs to the pair's axis.
  EXPECT_NEAR(rot.col(1).dot(m.inertia_per_density * rot.col(1)), exact.inertia_per_density(0, 0),
              1e-13);
}

// A chain of three spheres whose end members do not overlap: by inclusion–exclusion the
// union's raw moments are m(A∪B) + m(B∪C) − m(B), all from closed forms. This checks the
// octree for three members and the parallel-axis bookkeeping of the pieces.
TEST(UnionMassPropertiesOctree, ThreeSphereChainMatchesInclusionExclusion) {
  const Eigen::Matrix3d rot = some_rotation();
  for (const auto& [ra, rb, rc, dab, dbc, bend] : {std::tuple{1.0, 1.0, 1.0, 1.0, 1.0, 0.0},
                                                   {1.0, 0.8, 0.6, 1.2, 1.0, 0.5},
                                                   {0.7, 1.0, 0.9, 1.3, 1.1, 1.0}}) {
    SCOPED_TRACE(std::to_string(bend));
    const Eigen::Vector3d cb(0.2, 0.1, -0.3);
    const Eigen::Vector3d ca = cb - dab * rot.col(0);
    const Eigen::Vector3d dir_c =
        (std::cos(bend) * rot.col(0) + std::sin(bend) * rot.col(1)).normalized();
    const Eigen::Vector3d cc = cb + dbc * dir_c;
    ASSERT_GE((cc - ca).norm(), ra + rc);  // end members disjoint
    auto pair = [](const Eigen::Vector3d& p, double rp, const Eigen::Vector3d& q, double rq) {
      return raw_of(union_mass_properties({{p, rp}, {q, rq}}));
    };
    const Raw expected = combine(combine(pair(ca, ra, cb, rb), pair(cb, rb, cc, rc), 1.0),
                                 raw_of(union_mass_properties({{cb, rb}})), -1.0);
    const MassProperties q = union_mass_properties_octree({{ca, ra}, {cb, rb}, {cc, rc}});
    EXPECT_NEAR(q.volume, expected.volume, 1e-4 * expected.volume);
    EXPECT_LE((q.centre_of_mass - expected.first / expected.volume).norm(), 1e-4);
    expect_tensor_near(q.inertia_per_density, inertia_about_com(expected), 1e-4);
  }
}

TEST(UnionMassProperties, ContainedMembersDoNotCount) {
  // A small sphere wholly inside a big one, plus a third overlapping the big one: the
  // union is the two-sphere union of the others.
  const std::vector<MemberSphere> s{{Eigen::Vector3d::Zero(), 1.0},
                                    {Eigen::Vector3d(0.2, 0.3, 0.1), 0.4},
                                    {Eigen::Vector3d(1.2, 0, 0), 0.5}};
  const MassProperties exact = two_sphere_union_exact(1.0, 0.5, 1.2);
  const MassProperties m = union_mass_properties(s);
  EXPECT_NEAR(m.volume, exact.volume, 1e-13 * exact.volume);
  const MassProperties q = union_mass_properties_octree(s);
  EXPECT_NEAR(q.volume, exact.volume, 1e-4 * exact.volume);
  expect_tensor_near(q.inertia_per_density, exact.inertia_per_density, 1e-4);
  // Identical duplicates: the union is one sphere.
  const MassProperties dup =
      union_mass_properties({{Eigen::Vector3d::Ones(), 0.5}, {Eigen::Vector3d::Ones(), 0.5}});
  EXPECT_NEAR(dup.volume, sphere_volume(0.5), 1e-15);
}

TEST(UnionMassProperties, TouchingMembersFormAClump) {
  const MassProperties m =
      union_mass_properties({{Eigen::Vector3d::Zero(), 1.0}, {Eigen::Vector3d(0, 0, 2.0), 1.0}});
  EXPECT_NEAR(m.volume, 2.0 * sphere_volume(1.0), 1e-13);
}

TEST(UnionMassProperties, RejectsInvalidClumps) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  EXPECT_THROW(union_mass_properties({}), std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{o, 0.0}}), std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{o, -1.0}}), std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{o, std::nan("")}}), std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{o, INFINITY}}), std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{Eigen::Vector3d(NAN, 0, 0), 1.0}}), std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{o, 1.0}, {Eigen::Vector3d(2.01, 0, 0), 1.0}}),
               std::invalid_argument);
  // Two connected pairs that do not touch each other.
  EXPECT_THROW(union_mass_properties({{o, 1.0},
                                      {Eigen::Vector3d(1, 0, 0), 1.0},
                                      {Eigen::Vector3d(10, 0, 0), 1.0},
                                      {Eigen::Vector3d(11, 0, 0), 1.0}}),
               std::invalid_argument);
  EXPECT_THROW(union_mass_properties_octree({{o, 1.0}, {Eigen::Vector3d(0, 3, 0), 1.0}}),
               std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{o, 1.0}}, 0.0), std::invalid_argument);
  EXPECT_THROW(union_mass_properties({{o, 1.0}}, 0.5), std::invalid_argument);
  try {
    union_mass_properties({{o, 1.0}, {Eigen::Vector3d(5, 0, 0), 1.0}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disjoint"), std::string::npos) << e.what();
  }
}

TEST(UnionMassProperties, InertiaRotatesWithTheClump) {
  const std::vector<MemberSphere> body{{Eigen::Vector3d(0, 0, 0), 1.0},
                                       {Eigen::Vector3d(1.1, 0, 0), 0.8},
                                       {Eigen::Vector3d(0.3, 0.9, 0.2), 0.6}};
  const Eigen::Matrix3d rot = some_rotation();
  const Eigen::Vector3d shift(5, -2, 7);
  std::vector<MemberSphere> moved = body;
  for (auto& s : moved) s.centre = rot * s.centre + shift;
  const MassProperties a = union_mass_properties(body);
  const MassProperties b = union_mass_properties(moved);
  EXPECT_NEAR(a.volume, b.volume, 1e-4 * a.volume);
  EXPECT_LE((rot * a.centre_of_mass + shift - b.centre_of_mass).norm(), 1e-4);
  expect_tensor_near(b.inertia_per_density, rot * a.inertia_per_density * rot.transpose(), 1e-4);
}

TEST(ClumpLibrary, HasTheDocumentedShapesWithUnitEquivalentRadius) {
  const auto& lib = clump_library();
  ASSERT_EQ(lib.size(), 5u);
  for (const char* name : {"sphere", "doublet", "triplet", "tetrad", "rod3"}) {
    const ClumpTemplate& t = clump_template(name);
    EXPECT_EQ(t.name, name);
    EXPECT_NEAR(t.equivalent_radius, 1.0, 1e-15);
    EXPECT_NEAR(t.volume, sphere_volume(1.0), 1e-12) << name;
  }
  EXPECT_EQ(clump_template("sphere").spheres.size(), 1u);
  EXPECT_EQ(clump_template("doublet").spheres.size(), 2u);
  EXPECT_EQ(clump_template("triplet").spheres.size(), 3u);
  EXPECT_EQ(clump_template("tetrad").spheres.size(), 4u);
  EXPECT_EQ(clump_template("rod3").spheres.size(), 3u);
}

TEST(ClumpLibrary, MemberLayoutsMatchTheirDefinitions) {
  auto dist = [](const ClumpTemplate& t, std::size_t i, std::size_t j) {
    return (t.spheres[i].centre - t.spheres[j].centre).norm();
  };
  for (const char* name : {"doublet", "triplet", "tetrad"}) {
    const ClumpTemplate& t = clump_template(name);
    const double r = t.spheres[0].radius;
    for (std::size_t i = 0; i < t.spheres.size(); ++i) {
      EXPECT_NEAR(t.spheres[i].radius, r, 1e-15);
      for (std::size_t j = i + 1; j < t.spheres.size(); ++j) {
        EXPECT_NEAR(dist(t, i, j), r, 1e-12) << name << " " << i << " " << j;
      }
    }
  }
  const ClumpTemplate& rod = clump_template("rod3");
  const double r = rod.spheres[0].radius;
  EXPECT_NEAR(dist(rod, 0, 1), r, 1e-12);
  EXPECT_NEAR(dist(rod, 1, 2), r, 1e-12);
  EXPECT_NEAR(dist(rod, 0, 2), 2 * r, 1e-12);
  // The principal frame keeps the symmetric layouts aligned: rods along x, the triangle
  // in the xy plane.
  // (To the quadrature's accuracy: the centre of mass of a 3- or 4-sphere layout comes
  // from the octree, ~1e-7 of the size off the symmetry point.)
  for (const char* name : {"doublet", "rod3"}) {
    for (const auto& m : clump_template(name).spheres) {
      EXPECT_NEAR(m.centre.y(), 0.0, 1e-5) << name;
      EXPECT_NEAR(m.centre.z(), 0.0, 1e-5) << name;
    }
  }
  for (const auto& m : clump_template("triplet").spheres) EXPECT_NEAR(m.centre.z(), 0.0, 1e-5);
  // The doublet uses the closed form: exactly on the axis.
  for (const auto& m : clump_template("doublet").spheres) EXPECT_EQ(m.centre.y(), 0.0);
  // Doublet: union volume exactly 2V − lens with d = r.
  const ClumpTemplate& d = clump_template("doublet");
  const double rd = d.spheres[0].radius;
  EXPECT_NEAR(d.volume, 2 * sphere_volume(rd) - lens_volume(rd, rd, rd), 1e-12);
  EXPECT_NEAR(d.bounding_radius, 1.5 * rd, 1e-12);
}

TEST(ClumpLibrary, SymmetricShapesHaveDegenerateMoments) {
  auto moments = [](const char* n) { return clump_template(n).principal_moments_per_density; };
  const double tol = 1e-5;
  const Eigen::Vector3d s = moments("sphere");
  EXPECT_NEAR(s[0], 0.4 * sphere_volume(1.0), 1e-12);
  EXPECT_NEAR(s[0], s[2], 1e-12);
  for (const char* rodlike : {"doublet", "rod3"}) {
    const Eigen::Vector3d m = moments(rodlike);
    EXPECT_LT(m[0], 0.9 * m[1]) << rodlike;
    EXPECT_NEAR(m[1], m[2], tol * m[2]) << rodlike;
  }
  const Eigen::Vector3d tri = moments("triplet");  // oblate: in-plane pair, normal largest
  EXPECT_NEAR(tri[0], tri[1], tol * tri[2]);
  EXPECT_LT(tri[1], 0.99 * tri[2]);
  const Eigen::Vector3d tet = moments("tetrad");  // tetrahedral symmetry: isotropic
  EXPECT_NEAR(tet[0], tet[2], tol * tet[2]);
  // Perpendicular-axis check for the planar-symmetric triplet is not exact (it has
  // thickness), but the normal moment must not exceed the sum of the in-plane ones.
  EXPECT_LE(tri[2], tri[0] + tri[1]);
}

TEST(ClumpTemplate, IsNormalisedToThePrincipalFrame) {
  // An asymmetric clump given off-origin and rotated.
  const Eigen::Matrix3d rot = some_rotation();
  std::vector<MemberSphere> s{{Eigen::Vector3d(0, 0, 0), 1.0},
                              {Eigen::Vector3d(1.2, 0, 0), 0.7},
                              {Eigen::Vector3d(0.2, 0.9, 0.3), 0.5}};
  for (auto& m : s) m.centre = rot * m.centre + Eigen::Vector3d(3, 4, 5);
  const ClumpTemplate t = make_clump_template("odd", s);
  const MassProperties again = union_mass_properties(t.spheres);
  EXPECT_LE(again.centre_of_mass.norm(), 1e-5);
  const Eigen::Matrix3d& inertia = again.inertia_per_density;
  const double scale = inertia.trace();
  EXPECT_LE(std::abs(inertia(0, 1)), 1e-5 * scale);
  EXPECT_LE(std::abs(inertia(0, 2)), 1e-5 * scale);
  EXPECT_LE(std::abs(inertia(1, 2)), 1e-5 * scale);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(inertia(k, k), t.principal_moments_per_density[k], 1e-4 * scale);
  }
  EXPECT_LT(t.principal_moments_per_density[0], t.principal_moments_per_density[1]);
  EXPECT_LT(t.principal_moments_per_density[1], t.principal_moments_per_density[2]);
  EXPECT_NEAR(t.volume, again.volume, 1e-4 * t.volume);
  EXPECT_NEAR(t.equivalent_radius, std::cbrt(3 * t.volume / (4 * kPi)), 1e-12);
  double bound = 0.0;
  for (const auto& m : t.spheres) bound = std::max(bound, m.centre.norm() + m.radius);
  EXPECT_NEAR(t.bounding_radius, bound, 1e-12);
  // Member distances (the shape) are unchanged by the normalisation.
  EXPECT_NEAR((t.spheres[0].centre - t.spheres[1].centre).norm(), 1.2, 1e-12);
}

TEST(ClumpLibrary, TemplatesHaveCentreOfMassAtOriginAndDiagonalInertia) {
  for (const auto& t : clump_library()) {
    SCOPED_TRACE(t.name);
    const MassProperties m = union_mass_properties(t.spheres);
    EXPECT_LE(m.centre_of_mass.norm(), 1e-5);
    const double scale = m.inertia_per_density.trace();
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(m.inertia_per_density(i, i), t.principal_moments_per_density[i], 1e-4 * scale);
      for (int j = i + 1; j < 3; ++j) {
        EXPECT_LE(std::abs(m.inertia_per_density(i, j)), 1e-5 * scale);
      }
    }
  }
}

TEST(ClumpTemplate, ScalingFollowsDimensions) {
  const ClumpTemplate& t = clump_template("triplet");
  const ClumpTemplate u = t.scaled(2.0);
  EXPECT_NEAR(u.volume, 8.0 * t.volume, 1e-12);
  EXPECT_NEAR(u.principal_moments_per_density[2], 32.0 * t.principal_moments_per_density[2], 1e-12);
  EXPECT_NEAR(u.bounding_radius, 2.0 * t.bounding_radius, 1e-12);
  EXPECT_NEAR(u.equivalent_radius, 2.0, 1e-12);
  EXPECT_NEAR(u.spheres[1].centre.norm(), 2.0 * t.spheres[1].centre.norm(), 1e-12);
  EXPECT_THROW(t.scaled(0.0), std::invalid_argument);
  EXPECT_THROW(t.scaled(-1.0), std::invalid_argument);
}

TEST(ClumpLibrary, UnknownNameListsTheKnownShapes) {
  try {
    clump_template("pentad");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("pentad"), std::string::npos);
    for (const char* name : {"sphere", "doublet", "triplet", "tetrad", "rod3"}) {
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
    }
  }
}

}  // namespace
}  // namespace arenite::model

namespace arenite::model {
namespace {

// Clumps like the builder's overgrown grains (a core of radius 1 and nine members of
// radius 0.3–1 centred within 1 + 0.8 r of the core centre): the leaf edge follows the
// members' summed radii, so the small members do not refine the whole union, and the error
// at the builder's tolerance 3e-2 (sample/builder.cpp) stays below the documented
// 2e-3 (volume, centre of mass over the size) and 3e-3 (inertia) — the reference is the
// same quadrature at 1e-4 (error below 1e-4).
TEST(UnionMassPropertiesOctree, GrownClumpsAtTheBuilderTolerance) {
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_v = 0.0, worst_c = 0.0, worst_i = 0.0;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<MemberSphere> s{{Eigen::Vector3d::Zero(), 1.0}};
    for (int m = 1; m < 10; ++m) {
      const double r = 0.3 + 0.7 * u(rng);
      const Eigen::Vector3d e =
          Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
      s.push_back({(1.0 + 0.8 * r) * std::sqrt(u(rng)) * e, r});
    }
    const MassProperties ref = union_mass_properties(s, 1e-4);
    const MassProperties q = union_mass_properties(s, 3e-2);
    worst_v = std::max(worst_v, std::abs(q.volume / ref.volume - 1.0));
    worst_c =
        std::max(worst_c, (q.centre_of_mass - ref.centre_of_mass).norm() / std::cbrt(ref.volume));
    worst_i = std::max(worst_i, (q.inertia_per_density - ref.inertia_per_density).norm() /
                                    ref.inertia_per_density.norm());
    // more members never make the leaves finer than the largest member asks for alone
    EXPECT_LE(octree_leaf_level(s, 3e-2), octree_leaf_level(s, 1e-4));
  }
  EXPECT_LT(worst_v, 2e-3);
  EXPECT_LT(worst_c, 2e-3);
  EXPECT_LT(worst_i, 3e-3);
  EXPECT_GT(worst_v + worst_c + worst_i, 1e-6);  // a real quadrature error, not the reference
}

// One sphere: the rule 0.15·h²·Σr/r_max³ = tol reduces to the calibrated 0.15·(h/r)² = tol;
// a second, much smaller member that overlaps the first asks for only slightly finer leaves
// (Σr grows by its radius), where a rule on the smallest radius would refine 10×.
TEST(UnionMassPropertiesOctree, SmallMemberDoesNotRefineTheWholeUnion) {
  const std::vector<MemberSphere> one{{Eigen::Vector3d::Zero(), 1.0}};
  const std::vector<MemberSphere> two{{Eigen::Vector3d::Zero(), 1.0},
                                      {Eigen::Vector3d(1.0, 0.0, 0.0), 0.1}};
  EXPECT_LE(octree_leaf_level(two, 1e-3) - octree_leaf_level(one, 1e-3), 1);
  const MassProperties exact = two_sphere_union_exact(1.0, 0.1, 1.0);
  const MassProperties q = union_mass_properties_octree(two, 1e-3);
  EXPECT_LT(std::abs(q.volume / exact.volume - 1.0), 1e-3);
}

}  // namespace
}  // namespace arenite::model
