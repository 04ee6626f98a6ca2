// tests/sample/geometry_test.cpp — specimen shapes: exact volumes, containment, signed
// distances (value, normal, and that the distance really is the nearest one), notch
// geometry, walls and loading layout, chords, and the validation of dimensions.
#include "arenite/sample/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace arenite::sample {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<std::unique_ptr<SpecimenGeometry>> all_defaults() {
  std::vector<std::unique_ptr<SpecimenGeometry>> g;
  g.push_back(std::make_unique<CylinderSpecimen>());
  g.push_back(std::make_unique<CuboidSpecimen>());
  g.push_back(std::make_unique<VNotchBlock>());
  g.push_back(std::make_unique<BrazilianDisc>());
  return g;
}

Eigen::Vector3d random_point(std::mt19937_64& rng, const AxisAlignedBox& box, double margin) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d lo = box.lo - Eigen::Vector3d::Constant(margin);
  const Eigen::Vector3d size = box.size() + Eigen::Vector3d::Constant(2 * margin);
  return lo + Eigen::Vector3d(u(rng) * size.x(), u(rng) * size.y(), u(rng) * size.z());
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

void expect_vec_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) {
  EXPECT_LE((a - b).norm(), tol) << "got " << a.transpose() << " expected " << b.transpose();
}

TEST(CylinderSpecimen, DefaultsAreThePapersSpecimen) {
  const CylinderSpecimen c;
  EXPECT_EQ(c.kind(), "cylinder");
  EXPECT_DOUBLE_EQ(c.dimensions().diameter_m, 0.038);
  EXPECT_DOUBLE_EQ(c.dimensions().height_m, 0.090);
  EXPECT_NEAR(c.volume_m3(), kPi * 0.019 * 0.019 * 0.090, 1e-18);
  const AxisAlignedBox b = c.bounding_box();
  expect_vec_near(b.lo, Eigen::Vector3d(-0.019, -0.019, 0.0), 1e-15);
  expect_vec_near(b.hi, Eigen::Vector3d(0.019, 0.019, 0.090), 1e-15);
  EXPECT_NE(c.describe().find("38 mm diameter"), std::string::npos) << c.describe();
}

TEST(CylinderSpecimen, ContainmentAndSignedDistances) {
  const CylinderSpecimen c;
  EXPECT_TRUE(c.contains({0.0, 0.0, 0.045}));
  EXPECT_TRUE(c.contains({0.0189, 0.0, 0.001}));
  EXPECT_FALSE(c.contains({0.0135, 0.0135, 0.045}));  // ρ = 0.0191
  EXPECT_FALSE(c.contains({0.0, 0.0, -1e-6}));
  EXPECT_FALSE(c.contains({0.0, 0.0, 0.0901}));

  BoundaryDistance d = c.boundary_distance({0.005, 0.0, 0.045});
  EXPECT_NEAR(d.signed_distance_m, -0.014, 1e-15);
  expect_vec_near(d.outward_normal, Eigen::Vector3d::UnitX(), 1e-15);
  d = c.boundary_distance({0.001, 0.0, 0.002});  // nearest: the base
  EXPECT_NEAR(d.signed_distance_m, -0.002, 1e-15);
  expect_vec_near(d.outward_normal, -Eigen::Vector3d::UnitZ(), 1e-15);
  d = c.boundary_distance({0.0, 0.03, 0.045});  // outside, radially
  EXPECT_NEAR(d.signed_distance_m, 0.011, 1e-15);
  expect_vec_near(d.outward_normal, Eigen::Vector3d::UnitY(), 1e-15);
  d = c.boundary_distance({0.022, 0.0, -0.004});  // outside, nearest the base rim
  EXPECT_NEAR(d.signed_distance_m, 0.005, 1e-15);
  expect_vec_near(d.outward_normal, Eigen::Vector3d(0.6, 0.0, -0.8), 1e-12);
}

TEST(CuboidSpecimen, VolumeAndDistances) {
  const CuboidSpecimen b({0.02, 0.03, 0.04});
  EXPECT_NEAR(b.volume_m3(), 0.02 * 0.03 * 0.04, 1e-18);
  const BoundaryDistance d = b.boundary_distance({0.009, 0.0, 0.02});
  EXPECT_NEAR(d.signed_distance_m, -0.001, 1e-15);
  expect_vec_near(d.outward_normal, Eigen::Vector3d::UnitX(), 1e-15);
  const BoundaryDistance corner = b.boundary_distance({0.013, 0.019, 0.044});
  EXPECT_NEAR(corner.signed_distance_m, std::sqrt(9e-6 + 16e-6 + 16e-6), 1e-15);
}

TEST(VNotchBlock, DefaultNotchGeometry) {
  const VNotchBlock v;
  const auto& d = v.dimensions();
  EXPECT_DOUBLE_EQ(d.width_m, 0.060);
  EXPECT_DOUBLE_EQ(d.height_m, 0.060);
  EXPECT_DOUBLE_EQ(d.thickness_m, 0.020);
  EXPECT_DOUBLE_EQ(d.notch_angle_deg, 50.0);
  EXPECT_DOUBLE_EQ(d.notch_depth_m, 0.010);
  const double half = 25.0 * kPi / 180.0;
  EXPECT_NEAR(v.notch_half_angle_rad(), half, 1e-15);
  EXPECT_NEAR(v.notch_mouth_half_width_m(), 0.010 * std::tan(half), 1e-15);
  expect_vec_near(v.notch_tip(), Eigen::Vector3d(0, 0, 0.050), 1e-15);
  // Block minus the triangular notch prism.
  const double notch_area = 0.010 * std::tan(half) * 0.010;
  EXPECT_NEAR(v.volume_m3(), (0.06 * 0.06 - notch_area) * 0.02, 1e-18);

  EXPECT_TRUE(v.contains({0.0, 0.0, 0.0499}));   // just below the tip
  EXPECT_FALSE(v.contains({0.0, 0.0, 0.0501}));  // just above: in the notch
  // At z = 59 mm the notch half-width is 9 mm · tan 25° = 4.20 mm.
  EXPECT_FALSE(v.contains({0.0040, 0.0, 0.059}));
  EXPECT_TRUE(v.contains({0.0044, 0.0, 0.059}));
  EXPECT_FALSE(v.contains({-0.0040, 0.0, 0.059}));
  EXPECT_TRUE(v.contains({-0.0044, 0.0, 0.059}));
  EXPECT_TRUE(v.contains({0.029, 0.0099, 0.0599}));
  EXPECT_FALSE(v.contains({0.029, 0.0101, 0.03}));
}

TEST(VNotchBlock, DistancesAroundTheNotch) {
  const VNotchBlock v;
  const double a = v.notch_half_angle_rad();
  // In the notch on its bisector, δ above the tip: δ·sin(a) from both flanks.
  const double delta = 0.002;
  BoundaryDistance d = v.boundary_distance({0.0, 0.0, 0.050 + delta});
  EXPECT_NEAR(d.signed_distance_m, delta * std::sin(a), 1e-15);
  EXPECT_NEAR(std::abs(d.outward_normal.x()), std::cos(a), 1e-12);
  EXPECT_NEAR(d.outward_normal.z(), std::sin(a), 1e-12);
  // Below the tip: the reflex corner is nearest, the normal points at it.
  d = v.boundary_distance({0.0, 0.0, 0.050 - delta});
  EXPECT_NEAR(d.signed_distance_m, -delta, 1e-15);
  expect_vec_near(d.outward_normal, Eigen::Vector3d::UnitZ(), 1e-12);
  // Near a face of the thickness.
  d = v.boundary_distance({0.01, 0.0095, 0.02});
  EXPECT_NEAR(d.signed_distance_m, -0.0005, 1e-15);
  expect_vec_near(d.outward_normal, Eigen::Vector3d::UnitY(), 1e-15);
}

TEST(BrazilianDisc, DefaultsAndDistances) {
  const BrazilianDisc b;
  EXPECT_DOUBLE_EQ(b.dimensions().diameter_m, 0.038);
  EXPECT_DOUBLE_EQ(b.dimensions().thickness_m, 0.019);
  EXPECT_NEAR(b.volume_m3(), kPi * 0.019 * 0.019 * 0.019, 1e-18);
  EXPECT_TRUE(b.contains({0.0, 0.0, 0.019}));
  EXPECT_TRUE(b.contains({0.0, 0.0, 0.0001}));
  EXPECT_FALSE(b.contains({0.018, 0.0, 0.001}));  // outside the rim near the bottom
  EXPECT_FALSE(b.contains({0.0, 0.0096, 0.019}));
  const BoundaryDistance centre = b.boundary_distance({0.0, 0.0, 0.019});
  EXPECT_NEAR(centre.signed_distance_m, -0.0095, 1e-15);
  EXPECT_NEAR(std::abs(centre.outward_normal.y()), 1.0, 1e-15);
  const BoundaryDistance rim = b.boundary_distance({0.0, 0.0, 0.037});
  EXPECT_NEAR(rim.signed_distance_m, -0.001, 1e-15);
  expect_vec_near(rim.outward_normal, Eigen::Vector3d::UnitZ(), 1e-15);
  // The loading platens are tangent to the disc.
  const LoadingLayout l = b.loading();
  ASSERT_EQ(l.platens.size(), 2u);
  for (const auto& p : l.platens) EXPECT_NEAR(b.signed_distance(p.centre), 0.0, 1e-15) << p.name;
}

// For every shape: the sign agrees with contains(); the reported nearest point is on the
// boundary at |d|; and no boundary is closer (a sphere of radius 0.999|d| about p stays
// on p's side). This is what makes the distance the exact Euclidean one.
TEST(SpecimenGeometry, SignedDistanceIsTheExactNearestBoundaryDistance) {
  std::mt19937_64 rng(12345);
  for (const auto& g : all_defaults()) {
    SCOPED_TRACE(g->kind());
    const AxisAlignedBox box = g->bounding_box();
    const double margin = 0.2 * box.size().minCoeff();
    for (int trial = 0; trial < 400; ++trial) {
      const Eigen::Vector3d p = random_point(rng, box, margin);
      const BoundaryDistance d = g->boundary_distance(p);
      const bool inside = g->contains(p);
      EXPECT_EQ(inside, d.signed_distance_m <= 0.0) << p.transpose();
      EXPECT_NEAR(d.outward_normal.norm(), 1.0, 1e-12);
      const Eigen::Vector3d q = d.nearest_point(p);
      EXPECT_NEAR(g->signed_distance(q), 0.0, 1e-12) << p.transpose();
      const double r = 0.999 * std::abs(d.signed_distance_m);
      for (int k = 0; k < 40; ++k) {
        const Eigen::Vector3d s = p + r * random_unit(rng);
        EXPECT_EQ(g->contains(s), inside) << "closer boundary near " << p.transpose();
      }
      // A small step along the outward normal increases the signed distance by that step
      // (away from the medial axis).
      if (std::abs(d.signed_distance_m) > 1e-4) {
        const double h = 1e-7;
        EXPECT_NEAR(g->signed_distance(p + h * d.outward_normal) - d.signed_distance_m, h, 1e-9);
      }
    }
  }
}

TEST(SpecimenGeometry, VolumeAgreesWithChordsAndWithSampling) {
  std::mt19937_64 rng(99);
  for (const auto& g : all_defaults()) {
    SCOPED_TRACE(g->kind());
    const AxisAlignedBox box = g->bounding_box();
    // Midpoint rule over (y, z) of the exact chord lengths.
    const int n = 400;
    const double dy = box.size().y() / n, dz = box.size().z() / n;
    std::vector<Interval> chord;
    double chord_volume = 0.0;
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        g->chord_along_x(box.lo.y() + (j + 0.5) * dy, box.lo.z() + (k + 0.5) * dz, chord);
        for (const auto& [a, b] : chord) chord_volume += (b - a) * dy * dz;
      }
    }
    EXPECT_NEAR(chord_volume, g->volume_m3(), 2e-4 * g->volume_m3());
    // Point sampling of contains().
    const int samples = 200000;
    int hits = 0;
    for (int s = 0; s < samples; ++s) hits += g->contains(random_point(rng, box, 0.0)) ? 1 : 0;
    const double f = static_cast<double>(hits) / samples;
    const double box_volume = box.size().prod();
    const double sigma = std::sqrt(f * (1 - f) / samples) * box_volume;
    EXPECT_NEAR(f * box_volume, g->volume_m3(), 5 * sigma);
  }
}

TEST(SpecimenGeometry, ChordsAgreeWithContainment) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& g : all_defaults()) {
    SCOPED_TRACE(g->kind());
    const AxisAlignedBox box = g->bounding_box();
    std::vector<Interval> chord;
    for (int t = 0; t < 500; ++t) {
      const double y = box.lo.y() + u(rng) * box.size().y();
      const double z = box.lo.z() + u(rng) * box.size().z();
      g->chord_along_x(y, z, chord);
      for (std::size_t i = 0; i < chord.size(); ++i) {
        const auto [a, b] = chord[i];
        ASSERT_LE(a, b);
        if (i > 0) {
          EXPECT_LT(chord[i - 1].second, a);
        }
        EXPECT_TRUE(g->contains({0.5 * (a + b), y, z}));
        EXPECT_FALSE(g->contains({a - 1e-9, y, z}));
        EXPECT_FALSE(g->contains({b + 1e-9, y, z}));
      }
      if (chord.empty()) {
        for (int k = 0; k <= 20; ++k) {
          EXPECT_FALSE(g->contains({box.lo.x() + k * box.size().x() / 20, y, z}));
        }
      }
    }
  }
}

TEST(SpecimenGeometry, WallsBoundTheSpecimen) {
  for (const auto& g : all_defaults()) {
    SCOPED_TRACE(g->kind());
    const SpecimenWalls w = g->walls();
    const AxisAlignedBox box = g->bounding_box();
    for (const auto& p : w.planes) {
      SCOPED_TRACE(p.name);
      EXPECT_NEAR(p.inward_normal.norm(), 1.0, 1e-15);
      EXPECT_NEAR(p.u.dot(p.inward_normal), 0.0, 1e-15);
      expect_vec_near(p.u.cross(p.v), p.inward_normal, 1e-15);
      // The plane's centre is on the boundary and the normals agree there.
      const BoundaryDistance d = g->boundary_distance(p.centre);
      EXPECT_NEAR(d.signed_distance_m, 0.0, 1e-15);
      const Eigen::Vector3d inside = p.centre + 1e-6 * p.inward_normal;
      EXPECT_TRUE(g->contains(inside));
      EXPECT_FALSE(g->contains(p.centre - 1e-6 * p.inward_normal));
      if (!p.finite) {
        // An infinite wall: the whole specimen lies on its inner side.
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3d corner((c & 1) ? box.hi.x() : box.lo.x(),
                                       (c & 2) ? box.hi.y() : box.lo.y(),
                                       (c & 4) ? box.hi.z() : box.lo.z());
          EXPECT_GE((corner - p.centre).dot(p.inward_normal), -1e-15);
        }
      } else {
        // A finite facet: its four corners are on the boundary.
        for (const double su : {-1.0, 1.0}) {
          for (const double sv : {-1.0, 1.0}) {
            const Eigen::Vector3d corner =
                p.centre + su * p.half_extent_u_m * p.u + sv * p.half_extent_v_m * p.v;
            EXPECT_NEAR(g->signed_distance(corner), 0.0, 1e-15);
          }
        }
      }
    }
    for (const auto& c : w.cylinders) {
      SCOPED_TRACE(c.name);
      const Eigen::Vector3d mid = c.axis_point + 0.5 * c.length_m * c.axis;
      const Eigen::Vector3d radial = c.axis.unitOrthogonal();
      EXPECT_NEAR(g->signed_distance(mid + c.radius_m * radial), 0.0, 1e-15);
      EXPECT_NEAR(g->signed_distance(c.axis_point + c.length_m * c.axis + c.radius_m * radial), 0.0,
                  1e-15);
    }
  }
}

TEST(CylinderSpecimen, WallsAndLoading) {
  const CylinderSpecimen c;
  const SpecimenWalls w = c.walls();
  ASSERT_EQ(w.planes.size(), 2u);
  ASSERT_EQ(w.cylinders.size(), 1u);
  EXPECT_NEAR(w.cylinders[0].radius_m, 0.019, 1e-15);
  EXPECT_NEAR(w.cylinders[0].length_m, 0.090, 1e-15);
  const LoadingLayout l = c.loading();
  ASSERT_EQ(l.platens.size(), 2u);
  EXPECT_TRUE(l.line_loads.empty());
}

TEST(VNotchBlock, NotchFacetsMustStayFinite) {
  const VNotchBlock v;
  const SpecimenWalls w = v.walls();
  int facets = 0;
  for (const auto& p : w.planes) {
    if (!p.finite) continue;
    ++facets;
    // Extended to infinity the flank plane would cut away the opposite shoulder.
    const Eigen::Vector3d opposite_shoulder(p.centre.x() > 0 ? -0.029 : 0.029, 0.0, 0.0599);
    EXPECT_TRUE(v.contains(opposite_shoulder));
    EXPECT_LT((opposite_shoulder - p.centre).dot(p.inward_normal), 0.0) << p.name;
    EXPECT_NEAR(2 * p.half_extent_u_m, std::hypot(0.010, v.notch_mouth_half_width_m()), 1e-15);
  }
  EXPECT_EQ(facets, 2);
  const LoadingLayout l = v.loading();
  ASSERT_EQ(l.line_loads.size(), 1u);
  expect_vec_near(l.line_loads[0].point, Eigen::Vector3d::Zero(), 0.0);
  expect_vec_near(l.line_loads[0].line_direction, Eigen::Vector3d::UnitY(), 0.0);
  expect_vec_near(l.line_loads[0].load_direction, Eigen::Vector3d::UnitZ(), 0.0);
  EXPECT_NEAR(l.line_loads[0].length_m, 0.020, 0.0);
  ASSERT_EQ(l.platens.size(), 1u);
  EXPECT_NEAR(l.platens[0].centre.z(), 0.060, 1e-15);
}

TEST(VNotchBlock, CustomDimensions) {
  const VNotchBlock v({0.1, 0.05, 0.01, 90.0, 0.02});
  // 90° notch 20 mm deep: mouth 40 mm, notch area 400 mm².
  EXPECT_NEAR(v.notch_mouth_half_width_m(), 0.02, 1e-15);
  EXPECT_NEAR(v.volume_m3(), (0.1 * 0.05 - 0.02 * 0.02) * 0.01, 1e-18);
  // At z = 49.9 mm the 90° notch is 19.9 mm wide either side of the axis.
  EXPECT_FALSE(v.contains({0.0195, 0.0, 0.0499}));
  EXPECT_TRUE(v.contains({0.0205, 0.0, 0.0499}));
}

void expect_invalid(const std::function<void()>& make, const std::string& must_mention) {
  try {
    make();
    ADD_FAILURE() << "expected std::invalid_argument mentioning " << must_mention;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(must_mention), std::string::npos) << e.what();
  }
}

TEST(SpecimenGeometry, RejectsImpossibleDimensions) {
  expect_invalid([] { CylinderSpecimen({0.0, 0.09}); }, "diameter_m");
  expect_invalid([] { CylinderSpecimen({0.038, -1.0}); }, "height_m");
  expect_invalid([] { CylinderSpecimen({std::nan(""), 0.09}); }, "diameter_m");
  expect_invalid([] { CuboidSpecimen({0.01, 0.0, 0.01}); }, "thickness_m");
  expect_invalid([] { BrazilianDisc({0.038, 0.0}); }, "thickness_m");
  expect_invalid([] { BrazilianDisc({-0.038, 0.019}); }, "diameter_m");
  expect_invalid([] { VNotchBlock({0.0, 0.06, 0.02, 50.0, 0.01}); }, "width_m");
  expect_invalid([] { VNotchBlock({0.06, 0.06, 0.0, 50.0, 0.01}); }, "thickness_m");
  for (const double angle : {0.0, 180.0, -5.0, 200.0, std::nan("")}) {
    expect_invalid([angle] { VNotchBlock({0.06, 0.06, 0.02, angle, 0.01}); }, "(0, 180)");
  }
  for (const double depth : {0.0, 0.06, 0.07, -0.01}) {
    expect_invalid([depth] { VNotchBlock({0.06, 0.06, 0.02, 50.0, depth}); }, "notch_depth_m");
  }
  expect_invalid([] { VNotchBlock({0.06, 0.06, 0.02, 170.0, 0.01}); }, "narrower than width_m");
  EXPECT_NO_THROW(VNotchBlock({0.06, 0.06, 0.02, 179.0, 1e-4}));
}

TEST(SpecimenGeometry, CloneKeepsTheShape) {
  for (const auto& g : all_defaults()) {
    const auto c = g->clone();
    EXPECT_EQ(c->kind(), g->kind());
    EXPECT_EQ(c->volume_m3(), g->volume_m3());
    EXPECT_EQ(c->describe(), g->describe());
  }
}

}  // namespace
}  // namespace arenite::sample
