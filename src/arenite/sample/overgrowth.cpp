// sample/overgrowth.cpp — see overgrowth.hpp; equations in docs/physics.md ("Specimen
// packing: cement overgrowth").
#include "arenite/sample/overgrowth.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "arenite/sample/size_distribution.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

/// Spheres binned in cubic cells (hash map keyed by the cell's integer coordinates).
class SphereCells {
 public:
  explicit SphereCells(double cell) : cell_(cell) {}
  void insert(const Vec3& x, std::uint32_t grain, std::uint32_t member) {
    cells_[key(cell_of(x))].push_back({grain, member});
  }
  template <class F>
  void near(const Vec3& x, F&& f) const {
    const Eigen::Array3i c = cell_of(x);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int d = -1; d <= 1; ++d) {
          const auto it = cells_.find(key(c + Eigen::Array3i(a, b, d)));
          if (it == cells_.end()) continue;
          for (const auto& e : it->second) f(e.first, e.second);
        }
  }

 private:
  Eigen::Array3i cell_of(const Vec3& x) const { return (x / cell_).array().floor().cast<int>(); }
  static std::int64_t key(const Eigen::Array3i& c) {
    return (static_cast<std::int64_t>(c.x() + (1 << 20)) << 42) |
           (static_cast<std::int64_t>(c.y() + (1 << 20)) << 21) |
           static_cast<std::int64_t>(c.z() + (1 << 20));
  }
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> cells_;
};

/// `n` nearly uniform directions on the unit sphere (Fibonacci lattice).
std::vector<Vec3> fibonacci_directions(int n) {
  std::vector<Vec3> d;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    d.emplace_back(rho * std::cos(golden * k), rho * std::sin(golden * k), z);
  }
  return d;
}

/// Uniform random rotation (Shoemake 1992).
Quat random_rotation(SeededRandom& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
              b * std::sin(2 * kPi * u3))
      .normalized();
}

struct Neighbour {
  Vec3 c;
  double r;
};

/// Largest e ∈ [0, cap] such that the sphere (c0 + e·u, r) keeps |centre − c_j| ≥ r + r_j +
/// clearance from every neighbour j (one that is already closer at e = 0 only must not
/// come closer): the smaller root of |w − e·u|² = R², w = c_j − c0. `uw[j]` = u·w_j.
double free_offset(const std::vector<Neighbour>& nb, const std::vector<double>& uw,
                   const std::vector<double>& d2, double r, double cap, double clearance) {
  double e_max = cap;
  for (std::size_t j = 0; j < nb.size(); ++j) {
    if (uw[j] <= 0.0) continue;
    const double R = std::min(r + nb[j].r + clearance, std::sqrt(d2[j]));
    const double disc = uw[j] * uw[j] - (d2[j] - R * R);
    if (disc < 0.0) continue;
    e_max = std::min(e_max, std::max(0.0, uw[j] - std::sqrt(disc)));
    if (e_max <= 0.0) return 0.0;
  }
  return e_max;
}

}  // namespace

double lens_volume(double a, double b, double d) {
  if (d >= a + b) return 0.0;
  if (d <= std::fabs(a - b)) return sphere_volume(std::min(a, b));
  const double t = a + b - d;
  return kPi * t * t * (d * d + 2.0 * d * (a + b) - 3.0 * (a - b) * (a - b)) / (12.0 * d);
}

OvergrowthResult grow_overgrowth(const SpecimenGeometry& geom, GrainSpheres& w,
                                 const OvergrowthOptions& o) {
  OvergrowthResult res;
  const std::size_t n = w.centres.size();
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  double r_max = 0.0, r_sum = 0.0;
  std::size_t n_sph = 0;
  for (const auto& v : w.radii)
    for (double r : v) r_max = std::max(r_max, r), r_sum += r, ++n_sph;
  const double r_mean = r_sum / static_cast<double>(std::max<std::size_t>(n_sph, 1));
  auto measure = [&]() {
    std::vector<Eigen::Vector3d> c;
    std::vector<double> r;
    for (std::size_t g = 0; g < n; ++g) {
      c.insert(c.end(), w.centres[g].begin(), w.centres[g].end());
      r.insert(r.end(), w.radii[g].begin(), w.radii[g].end());
    }
    PorosityOptions po;
    po.lines_per_mean_radius = o.porosity_lines_per_mean_radius;
    return measure_porosity(geom, c, r, po);
  };
  PorosityMeasurement phi = measure();
  res.porosity_start = phi.porosity;
  res.porosity = phi.porosity;
  res.porosity_uncertainty = phi.standard_error;
  if (n == 0) return res;

  // a member of radius ≤ core radius centred within (1 + member_reach)·r_core of the core
  // centre reaches at most (2 + member_reach)·r_core; its neighbours lie within that plus
  // r_max + clearance
  const double reach = (3.0 + o.member_reach) * r_max + o.clearance_m;
  SphereCells cells(reach);
  for (std::uint32_t g = 0; g < n; ++g)
    for (std::uint32_t m = 0; m < w.centres[g].size(); ++m) cells.insert(w.centres[g][m], g, m);

  SeededRandom rng(o.seed * 0xA24BAED4963EE407ULL + 0x0C3E);
  std::vector<std::uint32_t> order(n);
  for (std::uint32_t i = 0; i < n; ++i) order[i] = i;
  const std::vector<Vec3> base = fibonacci_directions(std::max(o.directions, 6));
  const double V = geom.volume_m3();
  std::vector<Neighbour> nb;
  std::vector<double> nb_uw, nb_d2;
  const int max_passes = 4 * std::max(o.max_spheres_per_grain, 1);
  for (int pass = 0; pass < max_passes; ++pass) {
    if (phi.porosity <= o.target_porosity + o.stop_above_target) {
      res.reached = true;
      break;
    }
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.next_u64() % i]);
    double to_add = (phi.porosity - o.target_porosity) * V;
    std::size_t grown = 0;
    for (const std::uint32_t g : order) {
      if (to_add <= 0.0) break;
      if (static_cast<int>(w.centres[g].size()) >= o.max_spheres_per_grain) continue;
      const Vec3 c0 = w.centres[g][0];
      const double R0 = w.radii[g][0];
      nb.clear();
      cells.near(c0, [&](std::uint32_t h, std::uint32_t m) {
        if (h == g) return;
        const Vec3& c = w.centres[h][m];
        const double r = w.radii[h][m];
        if ((c - c0).norm() < (2.0 + o.member_reach) * R0 + r + o.clearance_m) nb.push_back({c, r});
      });
      nb_d2.resize(nb.size());
      nb_uw.resize(nb.size());
      for (std::size_t j = 0; j < nb.size(); ++j) nb_d2[j] = (nb[j].c - c0).squaredNorm();
      const Quat q = random_rotation(rng);
      const double r_lo = std::min(o.min_member_radius_m, R0);
      const double radii[3] = {r_lo, 0.5 * (r_lo + R0), R0};
      double best_gain = 0.0, best_r = 0.0;
      Vec3 best_c = c0;
      for (const auto& d : base) {
        const Vec3 u = q * d;
        for (std::size_t j = 0; j < nb.size(); ++j) nb_uw[j] = u.dot(nb[j].c - c0);
        for (int k = 0; k < 3; ++k) {
          if (k > 0 && radii[k] <= radii[k - 1]) continue;
          const double rm = radii[k];
          double e = free_offset(nb, nb_uw, nb_d2, rm, R0 + o.member_reach * rm, o.clearance_m);
          if (e <= 1e-3 * R0) continue;
          // inside the specimen: bisection on the signed distance (1-Lipschitz)
          if (geom.signed_distance(c0 + e * u) > -rm) {
            double lo = 0.0, hi = e;
            if (geom.signed_distance(c0) > -rm) continue;
            for (int it = 0; it < 24; ++it) {
              const double mid = 0.5 * (lo + hi);
              (geom.signed_distance(c0 + mid * u) <= -rm ? lo : hi) = mid;
            }
            e = lo;
          }
          const Vec3 c = c0 + e * u;
          double gain = sphere_volume(rm) - lens_volume(R0, rm, e);
          for (std::size_t m = 1; m < w.centres[g].size(); ++m) {
            gain -= lens_volume(rm, w.radii[g][m], (c - w.centres[g][m]).norm());
          }
          if (gain > best_gain) {
            best_gain = gain;
            best_r = rm;
            best_c = c;
          }
        }
      }
      if (best_gain < 1e-3 * sphere_volume(R0)) continue;
      w.centres[g].push_back(best_c);
      w.radii[g].push_back(best_r);
      cells.insert(best_c, g, static_cast<std::uint32_t>(w.centres[g].size() - 1));
      to_add -= best_gain;
      ++grown;
    }
    res.members_added += grown;
    res.passes = pass + 1;
    phi = measure();
    say(fmt::format("  overgrowth pass {}: {} grains grew a member sphere, porosity {:.4f}",
                    pass + 1, grown, phi.porosity));
    if (grown == 0) break;
  }
  if (phi.porosity <= o.target_porosity + o.stop_above_target) res.reached = true;
  res.porosity = phi.porosity;
  res.porosity_uncertainty = phi.standard_error;
  (void)r_mean;
  return res;
}

}  // namespace arenite::sample
