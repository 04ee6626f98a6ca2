// tests/sample/structure_test.cpp — porosity against hand-computable arrangements (simple
// cubic and FCC lattices, spheres clipped by faces, edges, corners and the notch), against
// an independent point-sampling estimate, and its error estimate; coordination numbers of
// lattices and clumps; histograms.
#include "arenite/sample/structure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace arenite::sample {
namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

struct Spheres {
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  void add(const Eigen::Vector3d& c, double r) {
    centres.push_back(c);
    radii.push_back(r);
  }
};

// n³ touching spheres of radius r filling the cube x, y ∈ [−n r, n r], z ∈ [0, 2 n r].
Spheres simple_cubic(int n, double r) {
  Spheres s;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        s.add({(2 * i + 1 - n) * r, (2 * j + 1 - n) * r, (2 * k + 1) * r}, r);
      }
    }
  }
  return s;
}

// FCC lattice with cubic cell a (touching spheres, r = a/(2√2)), lattice points from
// `origin` over cells [lo, hi) in each direction.
Spheres fcc(double a, const Eigen::Vector3d& origin, int lo, int hi) {
  const double r = a / (2.0 * std::sqrt(2.0));
  const Eigen::Vector3d basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Spheres s;
  for (int i = lo; i < hi; ++i) {
    for (int j = lo; j < hi; ++j) {
      for (int k = lo; k < hi; ++k) {
        for (const auto& b : basis) s.add(origin + a * (Eigen::Vector3d(i, j, k) + b), r);
      }
    }
  }
  return s;
}

void expect_porosity(const PorosityMeasurement& m, double expected, double abs_tol) {
  EXPECT_NEAR(m.porosity, expected, abs_tol) << "standard error " << m.standard_error;
  EXPECT_NEAR(m.porosity, expected, 5.0 * m.standard_error + 1e-12)
      << "error beyond 5 standard errors (" << m.standard_error << ")";
  EXPECT_LT(m.standard_error, abs_tol);
}

TEST(MeasurePorosity, SimpleCubicLatticeIsOneMinusPiOverSix) {
  const double r = 0.001;
  const int n = 6;
  const Spheres s = simple_cubic(n, r);
  const CuboidSpecimen box({2 * n * r, 2 * n * r, 2 * n * r});
  // Few spheres: sample finely (the error falls as spacing², see docs/specimen.md).
  PorosityOptions o;
  o.lines_per_mean_radius = 32;
  const PorosityMeasurement m = measure_porosity(box, s.centres, s.radii, o);
  expect_porosity(m, 1.0 - kPi / 6.0, 3e-4);
  EXPECT_NEAR(m.specimen_volume_m3, std::pow(2 * n * r, 3), 1e-18);
  EXPECT_GT(m.lines, 1000u);
}

TEST(MeasurePorosity, FccLatticeClippedByTheBoxHasTheFccPackingFraction) {
  // Spheres straddle all six faces; clipping them leaves exactly π/(3√2) of the box solid.
  const double a = 0.002;
  const int cells = 4;
  const CuboidSpecimen box({cells * a, cells * a, cells * a});
  const Spheres s = fcc(a, Eigen::Vector3d(-0.5 * cells * a, -0.5 * cells * a, 0.0), -1, cells + 1);
  PorosityOptions o;
  o.lines_per_mean_radius = 32;
  const PorosityMeasurement m = measure_porosity(box, s.centres, s.radii, o);
  expect_porosity(m, 1.0 - kPi / (3.0 * std::sqrt(2.0)), 3e-4);
}

// One sphere cut by the boundary: the solid volume is a known fraction of the sphere.
struct ClippedCase {
  const char* name;
  std::unique_ptr<SpecimenGeometry> specimen;
  Eigen::Vector3d centre;
  double radius;
  double fraction_inside;
};

TEST(MeasurePorosity, SpheresClippedByTheBoundary) {
  // Small specimens keep the fine line grid cheap.
  const CylinderDimensions cyl{0.012, 0.020};
  const CuboidDimensions cube{0.012, 0.012, 0.012};
  std::vector<ClippedCase> cases;
  cases.push_back({"half, on the cylinder top", std::make_unique<CylinderSpecimen>(cyl),
                   Eigen::Vector3d(0, 0, 0.020), 0.003, 0.5});
  cases.push_back({"whole, inside the cylinder", std::make_unique<CylinderSpecimen>(cyl),
                   Eigen::Vector3d(0.002, -0.001, 0.010), 0.003, 1.0});
  cases.push_back({"none, outside the cylinder", std::make_unique<CylinderSpecimen>(cyl),
                   Eigen::Vector3d(0.0, 0.0, 0.0235), 0.003, 0.0});
  cases.push_back({"quarter, on a cuboid edge", std::make_unique<CuboidSpecimen>(cube),
                   Eigen::Vector3d(0.006, 0.006, 0.006), 0.004, 0.25});
  cases.push_back({"eighth, on a cuboid corner", std::make_unique<CuboidSpecimen>(cube),
                   Eigen::Vector3d(-0.006, 0.006, 0.0), 0.004, 0.125});
  cases.push_back({"half, on a disc face",
                   std::make_unique<BrazilianDisc>(BrazilianDiscDimensions{0.016, 0.008}),
                   Eigen::Vector3d(0.0, 0.004, 0.008), 0.003, 0.5});
  // Centred on the notch tip line: the 50° notch removes 50/360 of the sphere.
  cases.push_back(
      {"at the notch tip",
       std::make_unique<VNotchBlock>(VNotchBlockDimensions{0.02, 0.02, 0.01, 50.0, 0.005}),
       Eigen::Vector3d(0.0, 0.0, 0.015), 0.002, 310.0 / 360.0});
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    PorosityOptions o;
    o.line_spacing_m = c.radius / 100.0;
    const PorosityMeasurement m = measure_porosity(*c.specimen, {c.centre}, {c.radius}, o);
    const double expected = c.fraction_inside * sphere_volume(c.radius);
    const double se_volume = m.standard_error * m.specimen_volume_m3;
    EXPECT_NEAR(m.solid_volume_m3, expected, 2e-4 * sphere_volume(c.radius));
    EXPECT_NEAR(m.solid_volume_m3, expected, 5 * se_volume + 1e-18);
    EXPECT_NEAR(m.porosity, 1.0 - m.solid_volume_m3 / c.specimen->volume_m3(), 1e-15);
  }
}

TEST(MeasurePorosity, OverlapsAreCountedOnce) {
  const CylinderSpecimen cyl({0.012, 0.012});
  PorosityOptions o;
  o.line_spacing_m = 4e-5;
  const Eigen::Vector3d c(0.0, 0.0, 0.006);
  const PorosityMeasurement one = measure_porosity(cyl, {c}, {0.004}, o);
  const PorosityMeasurement two = measure_porosity(cyl, {c, c}, {0.004, 0.004}, o);
  EXPECT_DOUBLE_EQ(one.solid_volume_m3, two.solid_volume_m3);
  // A small sphere inside a bigger one adds nothing.
  const PorosityMeasurement nested =
      measure_porosity(cyl, {c, c + Eigen::Vector3d(0.001, 0, 0)}, {0.004, 0.002}, o);
  EXPECT_NEAR(one.solid_volume_m3, nested.solid_volume_m3, 1e-12 * one.solid_volume_m3);
  EXPECT_NEAR(one.solid_volume_m3, sphere_volume(0.004), 1e-4 * sphere_volume(0.004));
}

TEST(MeasurePorosity, EmptySpecimenIsAllPore) {
  const VNotchBlock v;
  const PorosityMeasurement m = measure_porosity(v, {}, {});
  EXPECT_EQ(m.porosity, 1.0);
  EXPECT_EQ(m.solid_volume_m3, 0.0);
  EXPECT_EQ(m.standard_error, 0.0);
}

// Random overlapping spheres, some cut by the boundary, against plain point sampling.
Spheres random_spheres(const SpecimenGeometry& g, int count, double r_lo, double r_hi,
                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const AxisAlignedBox box = g.bounding_box();
  Spheres s;
  while (static_cast<int>(s.radii.size()) < count) {
    const Eigen::Vector3d p =
        box.lo + box.size().cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    if (g.signed_distance(p) > 0.5 * r_hi) continue;
    s.add(p, r_lo + (r_hi - r_lo) * u(rng));
  }
  return s;
}

TEST(MeasurePorosity, AgreesWithIndependentPointSampling) {
  std::vector<std::unique_ptr<SpecimenGeometry>> shapes;
  shapes.push_back(std::make_unique<VNotchBlock>());
  shapes.push_back(std::make_unique<BrazilianDisc>());
  shapes.push_back(std::make_unique<CylinderSpecimen>(CylinderDimensions{0.02, 0.03}));
  for (const auto& g : shapes) {
    SCOPED_TRACE(g->kind());
    const Spheres s = random_spheres(*g, 400, 0.001, 0.002, 17);
    const PorosityMeasurement m = measure_porosity(*g, s.centres, s.radii);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const AxisAlignedBox box = g->bounding_box();
    int in_specimen = 0, in_solid = 0;
    const int samples = 400000;
    for (int k = 0; k < samples; ++k) {
      const Eigen::Vector3d p =
          box.lo + box.size().cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      if (!g->contains(p)) continue;
      ++in_specimen;
      for (std::size_t i = 0; i < s.radii.size(); ++i) {
        if ((p - s.centres[i]).squaredNorm() <= s.radii[i] * s.radii[i]) {
          ++in_solid;
          break;
        }
      }
    }
    const double phi_mc = 1.0 - static_cast<double>(in_solid) / in_specimen;
    const double sigma_mc = std::sqrt(phi_mc * (1 - phi_mc) / in_specimen);
    EXPECT_NEAR(m.porosity, phi_mc, 4.0 * std::hypot(sigma_mc, m.standard_error));
    EXPECT_GT(m.porosity, 0.05);
    EXPECT_LT(m.porosity, 0.95);
  }
}

TEST(MeasurePorosity, ReproducibleFromTheSeedWithAnHonestErrorEstimate) {
  const CylinderSpecimen cyl({0.02, 0.02});
  const Spheres s = random_spheres(cyl, 3000, 0.0005, 0.0008, 5);
  PorosityOptions o;
  o.lines_per_mean_radius = 3.0;
  const PorosityMeasurement a = measure_porosity(cyl, s.centres, s.radii, o);
  const PorosityMeasurement b = measure_porosity(cyl, s.centres, s.radii, o);
  EXPECT_EQ(a.porosity, b.porosity);  // bit for bit
  EXPECT_EQ(a.standard_error, b.standard_error);
  // Over many seeds the estimates scatter by no more than the reported standard error
  // (the collapsed-strata estimate is conservative), and not by orders of magnitude less.
  const int seeds = 24;
  double mean = 0.0, sq = 0.0, se = 0.0;
  for (int k = 0; k < seeds; ++k) {
    o.seed = 1000 + k;
    const PorosityMeasurement m = measure_porosity(cyl, s.centres, s.radii, o);
    mean += m.porosity;
    sq += m.porosity * m.porosity;
    se += m.standard_error;
    if (k == 0) {
      EXPECT_NE(m.porosity, a.porosity);
    }
  }
  mean /= seeds;
  se /= seeds;
  const double spread = std::sqrt((sq / seeds - mean * mean) * seeds / (seeds - 1));
  RecordProperty("spread_over_standard_error", std::to_string(spread / se));
  EXPECT_LT(spread, 1.5 * se);
  EXPECT_GT(spread, 0.1 * se);
  EXPECT_NEAR(a.porosity, mean, 5.0 * se);
}

TEST(MeasurePorosity, RejectsInvalidInput) {
  const CylinderSpecimen cyl;
  const Eigen::Vector3d c(0, 0, 0.045);
  EXPECT_THROW(measure_porosity(cyl, {c}, {}), std::invalid_argument);
  EXPECT_THROW(measure_porosity(cyl, {c}, {0.0}), std::invalid_argument);
  EXPECT_THROW(measure_porosity(cyl, {c}, {std::nan("")}), std::invalid_argument);
  EXPECT_THROW(measure_porosity(cyl, {Eigen::Vector3d(NAN, 0, 0)}, {0.001}), std::invalid_argument);
  PorosityOptions o;
  o.line_spacing_m = 1e-7;  // ~1e11 lines
  EXPECT_THROW(measure_porosity(cyl, {c}, {0.001}, o), std::invalid_argument);
  o.line_spacing_m = -1.0;
  EXPECT_THROW(measure_porosity(cyl, {c}, {0.001}, o), std::invalid_argument);
}

// ---- contacts and coordination -----------------------------------------------------------

TEST(FindContacts, SimpleCubicLatticeHasSixNeighboursInside) {
  const int n = 5;
  const double r = 0.001;
  const Spheres s = simple_cubic(n, r);
  const ContactCount c = find_contacts(s.centres, s.radii, {}, 1e-9);
  EXPECT_EQ(c.grains, static_cast<std::size_t>(n * n * n));
  EXPECT_EQ(c.grain_contacts, static_cast<std::size_t>(3 * n * n * (n - 1)));
  EXPECT_EQ(c.sphere_contacts.size(), c.grain_contacts);
  EXPECT_NEAR(coordination_number(c), 6.0 * (n - 1) / n, 1e-12);
  std::vector<std::size_t> interior;
  for (std::size_t i = 0; i < s.centres.size(); ++i) {
    const Eigen::Vector3d& p = s.centres[i];
    const bool inner = std::abs(p.x()) < (n - 2) * r && std::abs(p.y()) < (n - 2) * r &&
                       p.z() > 2 * r && p.z() < 2 * (n - 1) * r;
    if (inner) {
      interior.push_back(i);
      EXPECT_EQ(c.contacts_per_grain[i], 6u);
    }
  }
  EXPECT_EQ(interior.size(), static_cast<std::size_t>((n - 2) * (n - 2) * (n - 2)));
  EXPECT_DOUBLE_EQ(mean_coordination_number(c, interior), 6.0);
  // Corners touch three.
  EXPECT_EQ(c.contacts_per_grain[0], 3u);
  for (const auto& sc : c.sphere_contacts) EXPECT_NEAR(sc.gap_m, 0.0, 1e-15);
}

TEST(FindContacts, GapToleranceReachesTheNextShell) {
  // Simple cubic: second neighbours at 2√2 r, i.e. a gap of (2√2 − 2) r = 0.83 r.
  const double r = 0.001;
  const Spheres s = simple_cubic(5, r);
  const std::size_t centre = 2 * 25 + 2 * 5 + 2;  // (2, 2, 2)
  EXPECT_EQ(find_contacts(s.centres, s.radii, {}, 0.8 * r).contacts_per_grain[centre], 6u);
  EXPECT_EQ(find_contacts(s.centres, s.radii, {}, 0.9 * r).contacts_per_grain[centre], 18u);
}

TEST(FindContacts, FccLatticeHasTwelveNeighboursInside) {
  const double a = 0.002;
  const int cells = 4;
  const Spheres s = fcc(a, Eigen::Vector3d::Zero(), 0, cells);
  const ContactCount c = find_contacts(s.centres, s.radii, {}, 1e-6 * a);
  std::size_t interior = 0;
  for (std::size_t i = 0; i < s.centres.size(); ++i) {
    const Eigen::Vector3d& p = s.centres[i];
    if ((p.array() >= a).all() && (p.array() <= (cells - 1) * a).all()) {
      ++interior;
      EXPECT_EQ(c.contacts_per_grain[i], 12u) << p.transpose();
    }
  }
  EXPECT_GT(interior, 20u);
  EXPECT_LT(coordination_number(c), 12.0);
  EXPECT_GT(coordination_number(c), 6.0);
}

TEST(FindContacts, SpheresOfOneGrainDoNotCount) {
  // Two doublets side by side, touching through both pairs of member spheres, plus a
  // single sphere touching one member of the second doublet.
  const double r = 0.001;
  Spheres s;
  s.add({0, 0, 0}, r);
  s.add({r, 0, 0}, r);  // grain 0 (overlapping members)
  s.add({0, 2 * r, 0}, r);
  s.add({r, 2 * r, 0}, r);  // grain 1
  s.add({r, 4 * r, 0}, r);  // grain 2
  const std::vector<std::size_t> grain{0, 0, 1, 1, 2};
  const ContactCount c = find_contacts(s.centres, s.radii, grain, 1e-12);
  EXPECT_EQ(c.grains, 3u);
  EXPECT_EQ(c.grain_contacts, 2u);
  EXPECT_EQ(c.sphere_contacts.size(), 3u);
  EXPECT_EQ(c.contacts_per_grain, (std::vector<std::size_t>{1, 2, 1}));
  EXPECT_NEAR(coordination_number(c), 4.0 / 3.0, 1e-15);
  // Without the grouping the overlapping members count as contacts too.
  EXPECT_EQ(find_contacts(s.centres, s.radii, {}, 1e-12).sphere_contacts.size(), 5u);
}

TEST(FindContacts, MatchesBruteForceOnARandomCloud) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Spheres s;
  for (int i = 0; i < 1500; ++i) {
    s.add(Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng)) * 0.02, 0.0004 + 0.0004 * u(rng));
  }
  const double gap = 0.0001;
  const ContactCount c = find_contacts(s.centres, s.radii, {}, gap);
  std::vector<std::pair<std::size_t, std::size_t>> expected;
  for (std::size_t i = 0; i < s.radii.size(); ++i) {
    for (std::size_t j = i + 1; j < s.radii.size(); ++j) {
      if ((s.centres[i] - s.centres[j]).norm() <= s.radii[i] + s.radii[j] + gap) {
        expected.emplace_back(i, j);
      }
    }
  }
  ASSERT_EQ(c.sphere_contacts.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(c.sphere_contacts[k].a, expected[k].first);
    EXPECT_EQ(c.sphere_contacts[k].b, expected[k].second);
  }
  EXPECT_GT(expected.size(), 1000u);
}

TEST(Coordination, TwiceBondsPerGrain) {
  EXPECT_DOUBLE_EQ(coordination_number(45, 10), 9.0);
  EXPECT_THROW(coordination_number(3, 0), std::invalid_argument);
  const Spheres s = simple_cubic(2, 0.001);
  EXPECT_THROW(find_contacts(s.centres, s.radii, {0, 1}, 0.0), std::invalid_argument);
  EXPECT_THROW(find_contacts(s.centres, s.radii, {}, -1e-6), std::invalid_argument);
  EXPECT_THROW(find_contacts(s.centres, {0.001}, {}, 0.0), std::invalid_argument);
  const ContactCount c = find_contacts(s.centres, s.radii, {}, 0.0);
  EXPECT_THROW(mean_coordination_number(c, {}), std::invalid_argument);
  EXPECT_THROW(mean_coordination_number(c, {99}), std::invalid_argument);
}

// ---- histograms --------------------------------------------------------------------------

TEST(Histogram, CountsPerBinWithClosedLastBin) {
  const Histogram h = histogram({1.0, 2.0, 2.0, 3.0, 4.0, 5.0, 0.5, 7.0}, 4, 1.0, 5.0);
  EXPECT_EQ(h.edges, (std::vector<double>{1.0, 2.0, 3.0, 4.0, 5.0}));
  EXPECT_EQ(h.counts, (std::vector<std::size_t>{1, 2, 1, 2}));
  EXPECT_EQ(h.below, 1u);
  EXPECT_EQ(h.above, 1u);
  EXPECT_EQ(h.total(), 8u);
  // Values on interior edges go to the upper bin.
  const Histogram t = histogram({0.3, 0.6}, 10, 0.0, 1.0);
  EXPECT_EQ(t.counts[3], 1u);
  EXPECT_EQ(t.counts[6], 1u);
  // Every value lands in the bin whose edges bracket it.
  std::vector<double> values;
  for (int i = 0; i <= 1000; ++i) values.push_back(0.1 + 0.7 * i / 1000.0);
  const Histogram many = histogram(values, 7, 0.1, 0.8);
  std::vector<std::size_t> direct(7, 0);
  for (double v : values) {
    for (std::size_t k = 0; k < 7; ++k) {
      if (v >= many.edges[k] && (v < many.edges[k + 1] || (k == 6 && v <= many.edges[7]))) {
        ++direct[k];
        break;
      }
    }
  }
  EXPECT_EQ(many.counts, direct);
  EXPECT_EQ(many.total(), values.size());
  EXPECT_THROW(histogram({1.0}, 0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(histogram({1.0}, 3, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(histogram({std::nan("")}, 3, 0.0, 1.0), std::invalid_argument);
}

TEST(Histogram, GrainSizesSpanTheRadii) {
  std::vector<double> radii;
  for (int i = 0; i <= 100; ++i) radii.push_back(0.001 * (1.0 + 0.66 * i / 100.0));
  const Histogram h = grain_size_histogram(radii, 10);
  EXPECT_DOUBLE_EQ(h.edges.front(), 0.001);
  EXPECT_DOUBLE_EQ(h.edges.back(), 0.00166);
  EXPECT_EQ(h.total(), 101u);
  EXPECT_EQ(h.below + h.above, 0u);
  for (std::size_t k = 0; k < 10; ++k) EXPECT_NEAR(static_cast<double>(h.counts[k]), 10.0, 1.0);
  const Histogram one = grain_size_histogram({0.002, 0.002}, 3);
  EXPECT_EQ(one.total(), 2u);
  EXPECT_THROW(grain_size_histogram({}, 3), std::invalid_argument);
}

}  // namespace
}  // namespace arenite::sample
