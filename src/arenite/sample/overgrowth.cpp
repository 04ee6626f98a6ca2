// sample/overgrowth.cpp — see overgrowth.hpp; equations in docs/physics.md ("Specimen
// packing: cement overgrowth").
#include "arenite/sample/overgrowth.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "arenite/sample/size_distribution.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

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

/// SplitMix64 (Steele, Lea & Flood 2014): a stateless hash of (seed, pass, grain), so a
/// grain's random directions do not depend on the order or thread it is evaluated in.
std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
double unit_uniform(std::uint64_t x) {
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

/// Uniform random rotation (Shoemake 1992) from three uniforms.
Quat rotation_of(std::uint64_t key) {
  const double u1 = unit_uniform(splitmix(key)), u2 = unit_uniform(splitmix(key + 1)),
               u3 = unit_uniform(splitmix(key + 2));
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
              b * std::sin(2 * kPi * u3))
      .normalized();
}

/// A neighbour sphere seen along a direction u from the core centre c0: w = c_j − c0,
/// uw = u·w, d2 = |w|², rj its radius.
struct Ahead {
  double uw, d2, d, rj;  // d = |w|
};

/// Largest e ∈ [0, cap] such that the sphere (c0 + e·u, r) keeps |centre − c_j| ≥ r + r_j +
/// clearance from every neighbour j (one that is already closer at e = 0 only must not
/// come closer): the smaller root of |w − e·u|² = R², w = c_j − c0. Only neighbours ahead
/// (u·w > 0) can limit e; `ahead` holds those whose line distance allows a root.
double free_offset(const std::vector<Ahead>& ahead, double r, double cap, double clearance) {
  double e_max = cap;
  for (const Ahead& a : ahead) {
    const double R = std::min(r + a.rj + clearance, a.d);
    const double disc = a.uw * a.uw - (a.d2 - R * R);
    if (disc < 0.0) continue;
    e_max = std::min(e_max, std::max(0.0, a.uw - std::sqrt(disc)));
    if (e_max <= 0.0) return 0.0;
  }
  return e_max;
}

struct Candidate {
  double gain = 0.0;   ///< added solid volume (0: none)
  double score = 0.0;  ///< what the choice maximises: the gain, less any excess over the cap
  double r = 0.0;
  Vec3 c = Vec3::Zero();
};

/// Everything a grain's candidate search reads; the search itself writes nothing shared.
struct Grower {
  const SpecimenGeometry& geom;
  const GrainSpheres& w;
  const OvergrowthOptions& o;
  const std::vector<Vec3>& base;                        // unrotated directions
  const std::vector<std::vector<std::uint32_t>>& near;  // per grain: grains that may reach it
  const std::vector<double>& extent;                    // per grain: max |c_m − c_0| + r_m

  /// The best new member of grain g (largest added volume) over the rotated directions
  /// and the candidate radii, against the current state of the other grains.
  /// Per-search scratch: the neighbour spheres relative to the core centre (structure of
  /// arrays, so that the per-direction dot products vectorise).
  struct Scratch {
    std::vector<double> wx, wy, wz, d2, rj;
    std::vector<Ahead> ahead;
  };

  /// `allowance`: the volume the grain may still add (its cap; infinity without caps). A
  /// candidate scores its gain up to the allowance and loses 3× any excess, so the
  /// choice fills the allowance and overshoots it by at most a third — in terms of the
  /// pairwise-lens lower bound `gain`; the member's true gain can be larger.
  static double score_of(double gain, double allowance) {
    return gain <= allowance ? gain : allowance - 3.0 * (gain - allowance);
  }

  Candidate best(std::uint32_t g, std::uint64_t key, Scratch& sc, double allowance) const {
    const Vec3 c0 = w.centres[g][0];
    const double R0 = w.radii[g][0];
    const double reach_g = (2.0 + o.member_reach) * R0 + o.clearance_m;
    sc.wx.clear(), sc.wy.clear(), sc.wz.clear(), sc.d2.clear(), sc.rj.clear();
    for (const std::uint32_t h : near[g]) {
      const Vec3& ch = w.centres[h][0];
      if ((ch - c0).squaredNorm() >= (reach_g + extent[h]) * (reach_g + extent[h])) continue;
      for (std::size_t m = 0; m < w.centres[h].size(); ++m) {
        const Vec3 wj = w.centres[h][m] - c0;
        const double lim = reach_g + w.radii[h][m];
        const double dd = wj.squaredNorm();
        if (dd >= lim * lim) continue;
        sc.wx.push_back(wj.x());
        sc.wy.push_back(wj.y());
        sc.wz.push_back(wj.z());
        sc.d2.push_back(dd);
        sc.rj.push_back(w.radii[h][m]);
      }
    }
    const std::size_t nn = sc.d2.size();
    const Quat q = rotation_of(key);
    const double r_lo = std::min(o.min_member_radius_m, R0);
    const int nr = std::max(o.candidate_radii, 1);
    // the signed distance is 1-Lipschitz: c0 + e·u is at least rm inside the specimen when
    // sd(c0) + e ≤ −rm, and only candidates nearer the boundary need it evaluated
    const double sd0 = geom.signed_distance(c0);
    Candidate best;
    for (const auto& d : base) {
      const Vec3 u = q * d;
      // neighbours that can stop a member of radius ≤ R0 moving along u: ahead of the core
      // centre and within R0 + r_j + clearance of the line
      sc.ahead.clear();
      for (std::size_t j = 0; j < nn; ++j) {
        const double uw = u.x() * sc.wx[j] + u.y() * sc.wy[j] + u.z() * sc.wz[j];
        if (uw <= 0.0) continue;
        const double lim = R0 + sc.rj[j] + o.clearance_m;
        if (sc.d2[j] - uw * uw < lim * lim)
          sc.ahead.push_back({uw, sc.d2[j], std::sqrt(sc.d2[j]), sc.rj[j]});
      }
      for (int k = nr - 1; k >= 0; --k) {  // largest radius first
        const double rm = nr == 1 ? R0 : r_lo + (R0 - r_lo) * k / (nr - 1);
        if (k < nr - 1 && rm >= R0) continue;
        double e = free_offset(sc.ahead, rm, R0 + o.member_reach * rm, o.clearance_m);
        if (e <= 1e-3 * R0) continue;
        // inside the specimen: bisection on the signed distance
        if (sd0 + e > -rm && geom.signed_distance(c0 + e * u) > -rm) {
          if (sd0 > -rm) continue;
          double lo = 0.0, hi = e;
          for (int it = 0; it < 24; ++it) {
            const double mid = 0.5 * (lo + hi);
            (geom.signed_distance(c0 + mid * u) <= -rm ? lo : hi) = mid;
          }
          e = lo;
        }
        const Vec3 c = c0 + e * u;
        // a lower bound on the volume added to the grain's union: the member minus its
        // lenses with every existing member (inclusion–exclusion to first order)
        // (the gain only falls as lenses are subtracted, and the score is at most
        // min(gain, allowance): both bound the candidate from above)
        double gain = sphere_volume(rm) - lens_volume(R0, rm, e);
        if (std::min(gain, allowance) <= best.score) continue;
        for (std::size_t m = 1; m < w.centres[g].size() && std::min(gain, allowance) > best.score;
             ++m) {
          gain -= lens_volume(rm, w.radii[g][m], (c - w.centres[g][m]).norm());
        }
        const double sc_gain = score_of(gain, allowance);
        if (sc_gain > best.score) best = {gain, sc_gain, rm, c};
      }
    }
    if (best.score < 1e-3 * sphere_volume(R0)) return {};
    return best;
  }
};

}  // namespace

double lens_volume(double a, double b, double d) {
  if (d >= a + b) return 0.0;
  if (d <= std::fabs(a - b)) return sphere_volume(std::min(a, b));
  const double t = a + b - d;
  return kPi * t * t * (d * d + 2.0 * d * (a + b) - 3.0 * (a - b) * (a - b)) / (12.0 * d);
}

double member_added_volume(const Vec3& c, double r, const std::vector<Vec3>& centres,
                           const std::vector<double>& radii, int lines) {
  // chords along x through a lines x lines midpoint grid over the member's (y, z) square:
  // each line's uncovered length is exact (the member's chord minus the union of the
  // others' chords); the sum over the lines, over the sum of the member's own chords on
  // the same grid, is the uncovered fraction (the rim's quadrature error cancels)
  const double h = 2.0 * r / lines;
  double full = 0.0, open = 0.0;
  std::vector<std::pair<double, double>> iv;
  for (int i = 0; i < lines; ++i) {
    const double y = c.y() - r + (i + 0.5) * h;
    for (int j = 0; j < lines; ++j) {
      const double z = c.z() - r + (j + 0.5) * h;
      const double rho2 = r * r - (y - c.y()) * (y - c.y()) - (z - c.z()) * (z - c.z());
      if (rho2 <= 0.0) continue;
      const double half = std::sqrt(rho2);
      const double a = c.x() - half, b = c.x() + half;
      full += b - a;
      iv.clear();
      for (std::size_t m = 0; m < centres.size(); ++m) {
        const double dy = y - centres[m].y(), dz = z - centres[m].z();
        const double q = radii[m] * radii[m] - dy * dy - dz * dz;
        if (q <= 0.0) continue;
        const double hm = std::sqrt(q);
        const double lo = std::max(a, centres[m].x() - hm), hi = std::min(b, centres[m].x() + hm);
        if (hi > lo) iv.emplace_back(lo, hi);
      }
      std::sort(iv.begin(), iv.end());
      double covered = 0.0, end = a;
      for (const auto& [lo, hi] : iv) {
        if (hi <= end) continue;
        covered += hi - std::max(lo, end);
        end = hi;
      }
      open += (b - a) - covered;
    }
  }
  return full > 0.0 ? sphere_volume(r) * open / full : 0.0;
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
  // one fixed line spacing for every pass (from the spheres before growth): the members
  // are smaller, and a spacing from their mean radius would make each pass slower
  PorosityOptions po;
  po.line_spacing_m = r_mean / o.porosity_lines_per_mean_radius;
  auto measure = [&]() {
    std::vector<Eigen::Vector3d> c;
    std::vector<double> r;
    for (std::size_t g = 0; g < n; ++g) {
      c.insert(c.end(), w.centres[g].begin(), w.centres[g].end());
      r.insert(r.end(), w.radii[g].begin(), w.radii[g].end());
    }
    return measure_porosity(geom, c, r, po);
  };
  PorosityMeasurement phi = measure();
  res.porosity_start = phi.porosity;
  res.porosity = phi.porosity;
  res.porosity_uncertainty = phi.standard_error;
  if (n == 0) return res;

  // Grains whose members can come within reach of each other, found once (cores do not
  // move): a member of radius ≤ R0 centred within R0 + member_reach·r of its core reaches
  // at most (2 + member_reach)·R0 from the core centre.
  const double ext_max = (2.0 + o.member_reach) * r_max;
  std::vector<double> extent(n, 0.0);
  for (std::size_t g = 0; g < n; ++g)
    for (std::size_t m = 0; m < w.centres[g].size(); ++m)
      extent[g] = std::max(extent[g], (w.centres[g][m] - w.centres[g][0]).norm() + w.radii[g][m]);
  double ext_now = 0.0;
  for (double e : extent) ext_now = std::max(ext_now, e);
  const double pair_reach = 2.0 * std::max(ext_max, ext_now) + o.clearance_m;
  std::vector<std::vector<std::uint32_t>> near(n);
  {
    Vec3 lo = w.centres[0][0], hi = lo;
    for (std::size_t g = 0; g < n; ++g) {
      lo = lo.cwiseMin(w.centres[g][0]);
      hi = hi.cwiseMax(w.centres[g][0]);
    }
    long nc[3];
    for (int k = 0; k < 3; ++k)
      nc[k] = std::max(1L, static_cast<long>(std::floor((hi[k] - lo[k]) / pair_reach)) + 1);
    auto cell_index = [&](const Vec3& x, int da, int db, int dd) -> long {
      const int dk[3] = {da, db, dd};
      long idx = 0;
      for (int k = 0; k < 3; ++k) {
        const long c =
            std::clamp(static_cast<long>(std::floor((x[k] - lo[k]) / pair_reach)), 0L, nc[k] - 1) +
            dk[k];
        if (c < 0 || c >= nc[k]) return -1;
        idx = idx * nc[k] + c;
      }
      return idx;
    };
    std::vector<std::vector<std::uint32_t>> cell(static_cast<std::size_t>(nc[0] * nc[1] * nc[2]));
    for (std::uint32_t g = 0; g < n; ++g)
      cell[static_cast<std::size_t>(cell_index(w.centres[g][0], 0, 0, 0))].push_back(g);
    for (std::uint32_t g = 0; g < n; ++g) {
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int d = -1; d <= 1; ++d) {
            const long k = cell_index(w.centres[g][0], a, b, d);
            if (k < 0) continue;
            for (const std::uint32_t h : cell[static_cast<std::size_t>(k)]) {
              if (h != g && (w.centres[h][0] - w.centres[g][0]).norm() < pair_reach)
                near[g].push_back(h);
            }
          }
      std::sort(near[g].begin(), near[g].end());
    }
  }

  SeededRandom rng(o.seed * 0xA24BAED4963EE407ULL + 0x0C3E);
  std::vector<std::uint32_t> order(n);
  for (std::uint32_t i = 0; i < n; ++i) order[i] = i;
  const std::vector<Vec3> base = fibonacci_directions(std::max(o.directions, 6));
  const Grower grower{geom, w, o, base, near, extent};
  const double V = geom.volume_m3();
  // a grain that found no candidate in `retire_after_failures` passes in a row is not
  // tried again (its free space only shrinks as its neighbours grow)
  std::vector<int> failures(n, 0);
  std::vector<Candidate> cand(n);
  std::vector<int> grown_in_pass(n, -1);
  // proportional growth: volume of each grain before growth and now (plus the volume
  // each accepted member adds, member_added_volume), the common cap fraction f
  const bool capped = !o.grain_volume_m3.empty();
  if (capped && o.grain_volume_m3.size() != n) {
    throw std::invalid_argument("grow_overgrowth: grain_volume_m3 must have one entry per grain");
  }
  std::vector<double> vol = o.grain_volume_m3;
  double f_cap = 0.0;
  auto can_grow = [&](std::uint32_t g) {
    return static_cast<int>(w.centres[g].size()) < o.max_spheres_per_grain &&
           failures[g] < o.retire_after_failures;
  };
  auto allowance = [&](std::uint32_t g) {
    return capped ? (1.0 + f_cap) * o.grain_volume_m3[g] - vol[g]
                  : std::numeric_limits<double>::infinity();
  };
  const int max_passes = 4 * std::max(o.max_spheres_per_grain, 1);
  for (int pass = 0; pass < max_passes; ++pass) {
    if (phi.porosity <= o.target_porosity + o.stop_above_target) {
      res.reached = true;
      break;
    }
    if (capped) {
      // the water level: the smallest f ≥ the previous one at which the grains still able
      // to grow may add the measured excess (φ − φ_target)·V before they count as full,
      // by bisection
      const double excess = (phi.porosity - o.target_porosity) * V;
      auto room = [&](double f) {
        double sum = 0.0;
        for (std::uint32_t g = 0; g < n; ++g)
          if (can_grow(g))
            sum += std::max(0.0, (1.0 + f - o.full_fraction) * o.grain_volume_m3[g] - vol[g]);
        return sum;
      };
      double lo = f_cap, hi = f_cap + 4.0;
      if (room(lo) < excess) {
        if (room(hi) < excess) {
          lo = hi;
        } else {
          for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (lo + hi);
            (room(mid) < excess ? lo : hi) = mid;
          }
          lo = hi;
        }
      }
      f_cap = lo;
    }
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.next_u64() % i]);
    const std::uint64_t pass_key =
        splitmix(o.seed * 0xA24BAED4963EE407ULL + static_cast<std::uint64_t>(pass) + 0x0C3E);
    auto key_of = [&](std::uint32_t g) { return splitmix(pass_key ^ (std::uint64_t{g} << 2)); };
    auto eligible = [&](std::uint32_t g) {
      return can_grow(g) && (!capped || allowance(g) > o.full_fraction * o.grain_volume_m3[g]);
    };
    // (a) every eligible grain's best candidate against the state at the start of the pass,
    // in parallel (each grain reads the shared state and writes only its own slot)
#pragma omp parallel
    {
      Grower::Scratch sc;
#pragma omp for schedule(dynamic, 64)
      for (std::size_t g = 0; g < n; ++g) {
        const auto gi = static_cast<std::uint32_t>(g);
        cand[g] = eligible(gi) ? grower.best(gi, key_of(gi), sc, allowance(gi)) : Candidate{};
      }
    }
    // (b) in the pass's random order: take a grain's candidate unless a neighbour grew a
    // member this pass within its reach, in which case it is searched again against the
    // current state; serial, so the result does not depend on the thread count
    double to_add = (phi.porosity - o.target_porosity) * V;
    std::size_t grown = 0;
    Grower::Scratch sc;
    for (const std::uint32_t g : order) {
      if (to_add <= 0.0) break;
      if (!eligible(g)) continue;
      Candidate c = cand[g];
      bool stale = false;
      if (c.gain > 0.0) {
        for (const std::uint32_t h : near[g]) {
          if (grown_in_pass[h] != pass) continue;
          const Vec3& ch = w.centres[h].back();
          const double rh = w.radii[h].back();
          const double lim = std::min(c.r + rh + o.clearance_m, (ch - w.centres[g][0]).norm());
          if ((c.c - ch).squaredNorm() < lim * lim) {
            stale = true;
            break;
          }
        }
      }
      if (stale) c = grower.best(g, key_of(g), sc, allowance(g));
      if (c.gain <= 0.0) {
        ++failures[g];
        continue;
      }
      failures[g] = 0;
      extent[g] = std::max(extent[g], (c.c - w.centres[g][0]).norm() + c.r);
      grown_in_pass[g] = pass;
      // the volume the member really adds (the search's gain is a lower bound: it
      // subtracts every pairwise lens, so triple overlaps count twice)
      const double added =
          capped ? member_added_volume(c.c, c.r, w.centres[g], w.radii[g], o.added_volume_lines)
                 : c.gain;
      w.centres[g].push_back(c.c);
      w.radii[g].push_back(c.r);
      if (capped) vol[g] += added;
      to_add -= added;
      ++grown;
    }
    res.members_added += grown;
    res.passes = pass + 1;
    phi = measure();
    say(capped
            ? fmt::format("  overgrowth pass {}: {} grains grew a member sphere, porosity "
                          "{:.4f}, grain volume cap 1 + {:.4f}",
                          pass + 1, grown, phi.porosity, f_cap)
            : fmt::format("  overgrowth pass {}: {} grains grew a member sphere, porosity {:.4f}",
                          pass + 1, grown, phi.porosity));
    if (grown == 0) break;
  }
  if (phi.porosity <= o.target_porosity + o.stop_above_target) res.reached = true;
  res.porosity = phi.porosity;
  res.porosity_uncertainty = phi.standard_error;
  res.growth_cap_fraction = f_cap;
  return res;
}

}  // namespace arenite::sample
