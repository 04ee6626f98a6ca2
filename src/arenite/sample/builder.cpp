// sample/builder.cpp — see builder.hpp; procedure and sources in docs/specimen.md.
#include "arenite/sample/builder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "arenite/io/errors.hpp"
#include "arenite/model/clump_shape.hpp"
#include "arenite/sample/packing.hpp"
#include "arenite/sample/size_distribution.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

namespace {

constexpr double kPi = std::numbers::pi;
using Clock = std::chrono::steady_clock;

// Documented bounds (docs/specimen.md): no random packing of the library shapes at a small
// stress is denser than porosity ~0.30 nor, frictionless, looser than ~0.50; in-place
// growth to four spheres per grain does not go below ~0.10.
constexpr double kFixedMixMinPorosity = 0.30, kFixedMixMaxPorosity = 0.50;
constexpr double kGrownMinPorosity = 0.10;

struct World {
  std::vector<std::vector<Vec3>> centres;  ///< per grain, world frame
  std::vector<std::vector<double>> radii;
};

class SphereGrid {
 public:
  explicit SphereGrid(double cell) : cell_(cell) {}
  std::int64_t key(const Vec3& x) const { return ckey(cellof(x)); }
  Eigen::Array3i cellof(const Vec3& x) const { return (x / cell_).array().floor().cast<int>(); }
  static std::int64_t ckey(const Eigen::Array3i& c) {
    return (static_cast<std::int64_t>(c.x() + (1 << 20)) << 42) |
           (static_cast<std::int64_t>(c.y() + (1 << 20)) << 21) | static_cast<std::int64_t>(c.z() + (1 << 20));
  }
  void insert(const Vec3& x, std::uint32_t grain, std::uint32_t member) {
    grid_[key(x)].push_back({grain, member});
  }
  template <class F>
  void near(const Vec3& x, F&& f) const {
    const auto c = cellof(x);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int d = -1; d <= 1; ++d) {
          const auto it = grid_.find(ckey(c + Eigen::Array3i(a, b, d)));
          if (it == grid_.end()) continue;
          for (const auto& e : it->second) f(e.first, e.second);
        }
  }

 private:
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> grid_;
};

/// Largest offset e ∈ [0, cap] of a sphere (radius r) from c0 along unit u that keeps
/// it from overlapping any sphere of another grain more than it does at e = 0, and inside
/// the specimen.
double free_offset(const World& w, const SphereGrid& grid, const SpecimenGeometry& geom,
                   std::uint32_t g, const Vec3& c0, double r, const Vec3& u, double cap) {
  double e_max = cap;
  grid.near(c0, [&](std::uint32_t h, std::uint32_t m) {
    if (h == g) return;
    const Vec3 wv = w.centres[h][m] - c0;
    const double d2 = wv.squaredNorm();
    const double R = std::min(r + w.radii[h][m], std::sqrt(d2));
    const double uw = u.dot(wv);
    if (uw <= 0.0) return;
    const double disc = uw * uw - (d2 - R * R);
    if (disc < 0.0) return;
    e_max = std::min(e_max, std::max(0.0, uw - std::sqrt(disc)));
  });
  // stay inside: bisection on the signed distance of the new centre
  const double sd0 = std::max(geom.signed_distance(c0), -r);
  auto inside = [&](double e) { return geom.signed_distance(c0 + e * u) <= sd0 + 1e-12 * r; };
  if (!inside(e_max)) {
    double lo = 0.0, hi = e_max;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (inside(mid) ? lo : hi) = mid;
    }
    e_max = lo;
  }
  return e_max;
}

/// The 14 directions of a cube's faces and corners.
std::vector<Vec3> base_directions() {
  std::vector<Vec3> d;
  for (int k = 0; k < 3; ++k) {
    Vec3 v = Vec3::Zero();
    v[k] = 1;
    d.push_back(v);
    d.push_back(-v);
  }
  for (int a : {-1, 1})
    for (int b : {-1, 1})
      for (int c : {-1, 1}) d.push_back(Vec3(a, b, c).normalized());
  return d;
}

std::vector<Eigen::Vector3d> flat_centres(const World& w) {
  std::vector<Eigen::Vector3d> c;
  for (const auto& v : w.centres) c.insert(c.end(), v.begin(), v.end());
  return c;
}
std::vector<double> flat_radii(const World& w) {
  std::vector<double> r;
  for (const auto& v : w.radii) r.insert(r.end(), v.begin(), v.end());
  return r;
}

engine::GrainSpec grain_from_world(const std::vector<Vec3>& c, const std::vector<double>& r,
                                   double rho) {
  std::vector<model::MemberSphere> ms;
  for (std::size_t i = 0; i < c.size(); ++i) ms.push_back({c[i], r[i]});
  const auto mp = model::union_mass_properties(ms, 1e-4);
  engine::GrainSpec g;
  g.position = mp.centre_of_mass;
  Mat3 R = mp.principal_axes;
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  g.orientation = Quat(R).normalized();
  const Mat3 Rq = g.orientation.toRotationMatrix();
  g.mass = rho * mp.volume;
  g.principal_inertia = rho * mp.principal_moments_per_density;
  for (std::size_t i = 0; i < c.size(); ++i) g.spheres.push_back({Rq.transpose() * (c[i] - g.position), r[i]});
  return g;
}

std::string range_text(double a, double b) { return fmt::format("{:.3f} to {:.3f}", a, b); }

}  // namespace

Specimen build_specimen(const SampleOptions& o, const model::Material& material,
                        const BuildProgress& progress) {
  const auto t0 = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  if (!o.geometry) throw std::invalid_argument("build_specimen: no geometry");
  const auto& geom = *o.geometry;
  std::vector<std::string> notes;

  // ---- refuse what no clump mix of this builder reaches, before packing ----
  const std::string mix_name = o.auto_clump_mix ? "auto (spheres grown into clumps of up to " +
                                                      std::to_string(o.max_spheres_per_grain) + ")"
                                                : "the given table";
  const double phi_lo = o.auto_clump_mix && o.max_spheres_per_grain > 1 ? kGrownMinPorosity
                                                                        : kFixedMixMinPorosity;
  if (o.target_porosity < phi_lo || o.target_porosity > kFixedMixMaxPorosity) {
    throw InputError(fmt::format(
        "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: the reachable "
        "porosity is about {} (a fixed mix of rigid clumps packs to 0.30-0.50; growing grains "
        "into clumps of overlapping spheres reaches down to about {:.2f})",
        o.target_porosity, mix_name, range_text(phi_lo, kFixedMixMaxPorosity), kGrownMinPorosity));
  }
  if (o.target_coordination_number < 3.0 || o.target_coordination_number > 13.0) {
    throw InputError(fmt::format(
        "sample.target_coordination_number = {:.2f} cannot be reached with clump mix {}: a bonded "
        "random packing has 3 to 13 bonded neighbours per grain (reachable: 3 to 13; touching "
        "contacts plus those within the gap tolerance sample.max_gap_fraction = {})",
        o.target_coordination_number, mix_name, o.max_gap_fraction));
  }

  // ---- (1) dynamic packing ----
  PackingOptions po;
  po.grains = o.grains;
  po.clump_mix = o.auto_clump_mix ? std::vector<ClumpMixEntry>{{"sphere", 1.0}} : o.clump_mix;
  po.radius_ratio = o.radius_ratio;
  po.target_porosity = o.target_porosity;
  po.seed = o.seed;
  po.relaxation_stress_pa = o.relaxation_stress_pa;
  po.threads = o.threads;
  po.progress = [&](const PackingProgress& p) {
    say(fmt::format("  [{:6.1f} s] {:<11} porosity {:.4f}  pressure {:.3g} Pa  steps {}", p.elapsed_s,
                    p.stage, p.porosity, p.pressure_pa, p.steps));
  };
  PackingResult pack = pack_grains(geom, material, po);
  say(fmt::format("  [{:6.1f} s] packed      porosity {:.4f} (dense random packing, {})", elapsed(),
                  pack.porosity, pack.notes.empty() ? "" : pack.notes.back()));
  notes.insert(notes.end(), pack.notes.begin(), pack.notes.end());
  const double phi_packed = pack.porosity;

  // carve: grains of the bounding block whose centre is outside the specimen
  World w;
  for (const auto& g : pack.grains) {
    if (geom.signed_distance(g.position) > 0.0) continue;
    const Mat3 R = g.orientation.toRotationMatrix();
    std::vector<Vec3> c;
    std::vector<double> r;
    for (const auto& s : g.spheres) {
      c.push_back(g.position + R * s.offset);
      r.push_back(s.radius);
    }
    w.centres.push_back(c);
    w.radii.push_back(r);
  }
  const std::size_t n = w.centres.size();
  double r_mean = 0.0, r_max = 0.0, r_min = 1e300;
  std::size_t n_sph = 0;
  for (const auto& v : w.radii)
    for (double r : v) {
      r_mean += r;
      r_max = std::max(r_max, r);
      r_min = std::min(r_min, r);
      ++n_sph;
    }
  r_mean /= static_cast<double>(n_sph);

  auto measure = [&](double lines) {
    PorosityOptions pm;
    pm.lines_per_mean_radius = lines;
    return measure_porosity(geom, flat_centres(w), flat_radii(w), pm);
  };
  PorosityMeasurement phi = measure(4.0);

  // ---- (2) clump mix: grow grains in place (auto), or check the fixed mix ----
  if (!o.auto_clump_mix || o.max_spheres_per_grain <= 1) {
    if (std::fabs(phi.porosity - o.target_porosity) > o.porosity_tolerance) {
      throw InputError(fmt::format(
          "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: its dense random "
          "packing has porosity {:.3f}; reachable with this mix: {} (use sample.clump_mix = "
          "\"auto\" for lower porosity)",
          o.target_porosity, mix_name, phi.porosity,
          range_text(phi.porosity - o.porosity_tolerance, phi.porosity + o.porosity_tolerance)));
    }
  } else if (phi.porosity < o.target_porosity - o.porosity_tolerance) {
    throw InputError(fmt::format(
        "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: the dense random "
        "packing already has porosity {:.3f} and growth only lowers it; reachable: {:.3f} down "
        "to about {:.2f}",
        o.target_porosity, mix_name, phi.porosity, phi.porosity, kGrownMinPorosity));
  } else {
    const double cell = 2.0 * r_max + r_max;  // neighbours within r + r_j + cap
    SphereGrid grid(cell);
    for (std::uint32_t g = 0; g < n; ++g)
      for (std::uint32_t m = 0; m < w.centres[g].size(); ++m) grid.insert(w.centres[g][m], g, m);
    SeededRandom rng(o.seed ^ 0xC1A3B5ULL);
    std::vector<std::uint32_t> order(n);
    for (std::uint32_t i = 0; i < n; ++i) order[i] = i;
    const auto dirs = base_directions();
    const double V = geom.volume_m3();
    for (int pass = 0; pass < 3 * o.max_spheres_per_grain; ++pass) {
      if (phi.porosity <= o.target_porosity + 0.25 * o.porosity_tolerance) break;
      for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.next_u64() % i]);
      // solid to add this pass (estimated from two-sphere unions, conservative: 70 %)
      double to_add = 0.7 * (phi.porosity - o.target_porosity) * V;
      const double cap_frac = 0.5;
      std::size_t grown = 0;
      for (std::uint32_t g : order) {
        if (to_add <= 0.0) break;
        if (static_cast<int>(w.centres[g].size()) >= o.max_spheres_per_grain) continue;
        const Vec3 c0 = w.centres[g][0];
        const double r = w.radii[g][0];
        const Quat q(Eigen::AngleAxisd(2 * kPi * rng.uniform(), Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 1).normalized()));
        double best = 0.0;
        Vec3 bu = Vec3::UnitZ();
        for (const auto& d : dirs) {
          const Vec3 u = q * d;
          // not towards an existing member of the same grain
          bool clash = false;
          for (std::size_t m = 1; m < w.centres[g].size(); ++m) {
            if ((w.centres[g][m] - c0).normalized().dot(u) > 0.5) clash = true;
          }
          if (clash) continue;
          const double e = free_offset(w, grid, geom, g, c0, r, u, cap_frac * r);
          if (e > best) {
            best = e;
            bu = u;
          }
        }
        if (best < 0.05 * r) continue;
        const Vec3 c = c0 + best * bu;
        w.centres[g].push_back(c);
        w.radii[g].push_back(r);
        grid.insert(c, g, static_cast<std::uint32_t>(w.centres[g].size() - 1));
        to_add -= kPi * r * r * best - kPi * best * best * best / 12.0;
        ++grown;
      }
      phi = measure(4.0);
      say(fmt::format("  [{:6.1f} s] growth      porosity {:.4f}  ({} grains grew a sphere, pass {})",
                      elapsed(), phi.porosity, grown, pass + 1));
      if (grown == 0) break;
    }
    if (phi.porosity > o.target_porosity + o.porosity_tolerance) {
      throw InputError(fmt::format(
          "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: growth stopped at "
          "porosity {:.3f} (no free pore space left for another member sphere); reachable: {} "
          "(raise sample.max_spheres_per_grain for lower porosity)",
          o.target_porosity, mix_name, phi.porosity, range_text(phi.porosity, phi_packed)));
    }
  }

  // ---- (3) grains: mass properties of the unions, clump mix ----
  Specimen sp;
  sp.geometry = o.geometry;
  sp.material = material;
  std::map<std::string, double> mix;
  static const char* kNames[] = {"", "sphere", "2-sphere clump", "3-sphere clump", "4-sphere clump",
                                 "5-sphere clump", "6-sphere clump", "7-sphere clump", "8-sphere clump"};
  for (std::size_t g = 0; g < n; ++g) {
    if (o.auto_clump_mix) {
      sp.grains.push_back(grain_from_world(w.centres[g], w.radii[g], material.grain_density_kg_m3));
      mix[kNames[std::min<std::size_t>(w.centres[g].size(), 8)]] += 1.0 / static_cast<double>(n);
    } else {
      // a library clump: keep the packed spec (exact template mass properties)
      std::size_t k = 0;
      for (std::size_t i = 0, seen = 0; i < pack.grains.size(); ++i) {
        if (geom.signed_distance(pack.grains[i].position) > 0.0) continue;
        if (seen++ == g) {
          k = i;
          break;
        }
      }
      sp.grains.push_back(pack.grains[k]);
      mix[pack.template_of_grain[k]] += 1.0 / static_cast<double>(n);
    }
  }
  say(fmt::format("  [{:6.1f} s] clumps      mass properties of {} grains", elapsed(), n));

  // ---- (4) bonds: closest sphere pair of each grain pair within the gap tolerance ----
  std::vector<std::size_t> grain_of;
  std::vector<std::uint32_t> first(n);
  for (std::size_t g = 0; g < n; ++g) {
    first[g] = static_cast<std::uint32_t>(grain_of.size());
    for (std::size_t m = 0; m < w.centres[g].size(); ++m) grain_of.push_back(g);
  }
  // sphere order in the specimen is grain order; spheres of a built grain keep the world
  // order (grain_from_world preserves it)
  std::vector<Eigen::Vector3d> cs = flat_centres(w);
  std::vector<double> rs = flat_radii(w);
  if (!o.auto_clump_mix) {  // fixed mix: the sphere order of the packed specs
    cs.clear();
    rs.clear();
    for (const auto& g : sp.grains) {
      const Mat3 R = g.orientation.toRotationMatrix();
      for (const auto& s : g.spheres) {
        cs.push_back(g.position + R * s.offset);
        rs.push_back(s.radius);
      }
    }
  }
  const double gap_max = o.max_gap_fraction * r_mean;
  const ContactCount cc = find_contacts(cs, rs, grain_of, gap_max);
  struct Pair {
    double gap;
    std::size_t a, b;
  };
  std::map<std::pair<std::size_t, std::size_t>, Pair> best;
  for (const auto& c : cc.sphere_contacts) {
    const auto key = std::minmax(grain_of[c.a], grain_of[c.b]);
    auto it = best.find(key);
    if (it == best.end() || c.gap_m < it->second.gap) best[key] = {c.gap_m, c.a, c.b};
  }
  std::vector<Pair> pairs;
  for (const auto& [k, p] : best) pairs.push_back(p);
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.gap != y.gap ? x.gap < y.gap : (x.a != y.a ? x.a < y.a : x.b < y.b);
  });
  const double touch = 1e-6 * r_mean;
  const auto touching = static_cast<std::size_t>(
      std::count_if(pairs.begin(), pairs.end(), [&](const Pair& p) { return p.gap <= touch; }));
  const double z_touch = 2.0 * static_cast<double>(touching) / static_cast<double>(n);
  const double z_max = 2.0 * static_cast<double>(pairs.size()) / static_cast<double>(n);
  const auto wanted = static_cast<std::size_t>(std::llround(o.target_coordination_number * static_cast<double>(n) / 2.0));
  if (wanted + static_cast<std::size_t>(o.coordination_tolerance * static_cast<double>(n) / 2.0) < touching ||
      wanted > pairs.size()) {
    throw InputError(fmt::format(
        "sample.target_coordination_number = {:.2f} cannot be reached with clump mix {} at porosity "
        "{:.3f}: touching grains alone give {:.2f} bonded neighbours per grain and bonding across "
        "gaps up to sample.max_gap_fraction = {} of the mean radius gives {:.2f}; reachable: {}",
        o.target_coordination_number, mix_name, phi.porosity, z_touch, o.max_gap_fraction, z_max,
        range_text(z_touch, z_max)));
  }
  const std::size_t nb = std::max(wanted, touching);
  const double tolerance = nb ? std::max(0.0, pairs[nb - 1].gap) : 0.0;
  SeededRandom srng(o.seed * 0xD1342543DE82EF95ULL + 7);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bond_pairs;
  for (std::size_t k = 0; k < nb; ++k) {
    bond_pairs.push_back({static_cast<std::uint32_t>(std::min(pairs[k].a, pairs[k].b)),
                          static_cast<std::uint32_t>(std::max(pairs[k].a, pairs[k].b))});
  }
  std::sort(bond_pairs.begin(), bond_pairs.end());
  for (const auto& [a, b] : bond_pairs) {
    SpecimenBond bd;
    bd.sphere_a = a;
    bd.sphere_b = b;
    bd.normal_strength_deviate = srng.standard_normal();
    bd.shear_strength_deviate = srng.standard_normal();
    sp.bonds.push_back(bd);
  }
  notes.push_back(fmt::format("bond gap tolerance {:.4g} m = {:.4f} x mean sphere radius (touching "
                              "pairs alone: coordination {:.2f}; up to the largest tolerance: {:.2f})",
                              tolerance, tolerance / r_mean, z_touch, z_max));

  // ---- (5) measurements and report ----
  const PorosityMeasurement fin = measure_porosity(geom, cs, rs);
  auto& st = sp.stats;
  st.grains = n;
  st.spheres = cs.size();
  st.bonds = sp.bonds.size();
  st.porosity = fin.porosity;
  st.porosity_uncertainty = fin.standard_error;
  st.coordination_number = coordination_number(sp.bonds.size(), n);
  st.radius_ratio = r_max / r_min;
  double req = 0.0;
  for (const auto& g : sp.grains) req += std::cbrt(3.0 * g.mass / (4.0 * kPi * material.grain_density_kg_m3));
  st.mean_grain_radius_m = req / static_cast<double>(n);
  SizeDistribution sd;
  sd.radius_ratio = std::max(1.0, material.grain_diameter_max_m / material.grain_diameter_min_m);
  const GrainScale scale = grain_scale_for_target(n, geom.volume_m3(), o.target_porosity, sd,
                                                  material.grain_diameter_min_m, material.grain_diameter_max_m);
  st.upscaling_factor = st.mean_grain_radius_m / scale.real_mean_radius_m;
  notes.push_back(fmt::format(
      "upscaling: the real {:.0f}-{:.0f} um grains would need N = {:.3g} grains in this specimen; "
      "this model's {} grains are x{:.1f} larger (mean equivalent radius {:.3g} mm vs {:.3g} mm)",
      material.grain_diameter_min_m * 1e6, material.grain_diameter_max_m * 1e6, scale.real_grain_count, n,
      st.upscaling_factor, st.mean_grain_radius_m * 1e3, scale.real_mean_radius_m * 1e3));
  st.relaxation_stress_pa = pack.wall_stress_pa;
  st.seed = o.seed;
  st.clump_mix = mix;
  st.notes = notes;
  if (std::fabs(st.porosity - o.target_porosity) > o.porosity_tolerance) {
    throw InputError(fmt::format("sample.target_porosity = {:.3f} was not reached: measured {:.4f} "
                                 "(tolerance {})",
                                 o.target_porosity, st.porosity, o.porosity_tolerance));
  }
  st.build_wall_s = elapsed();
  say(fmt::format("  [{:6.1f} s] bonded      {} bonds, coordination {:.3f}, porosity {:.4f}", st.build_wall_s,
                  st.bonds, st.coordination_number, st.porosity));
  return sp;
}

std::string specimen_report(const Specimen& sp) {
  const auto& s = sp.stats;
  std::string out;
  out += fmt::format("specimen: {}\n", sp.geometry ? sp.geometry->describe() : "?");
  out += fmt::format("  grains {}, spheres {}, bonds {}\n", s.grains, s.spheres, s.bonds);
  out += fmt::format("  porosity {:.4f} ± {:.4f} (union of grains ∩ specimen)\n", s.porosity,
                     s.porosity_uncertainty);
  out += fmt::format("  coordination number {:.3f} (2 x bonds / grains)\n", s.coordination_number);
  out += fmt::format("  radius ratio {:.3f} (largest / smallest sphere)\n", s.radius_ratio);
  out += "  clump mix:";
  for (const auto& [k, f] : s.clump_mix) out += fmt::format("  {} {:.3f}", k, f);
  out += "\n";
  std::vector<double> radii;
  for (const auto& g : sp.grains) {
    radii.push_back(std::cbrt(3.0 * g.mass / (4.0 * kPi * sp.material.grain_density_kg_m3)));
  }
  if (!radii.empty()) {
    const Histogram h = grain_size_histogram(radii, 8);
    out += "  grain-size histogram (equivalent radius, mm: count):\n";
    for (std::size_t k = 0; k < h.counts.size(); ++k) {
      out += fmt::format("    {:.3f}-{:.3f}: {}\n", h.edges[k] * 1e3, h.edges[k + 1] * 1e3, h.counts[k]);
    }
  }
  for (const auto& n : s.notes) out += "  note: " + n + "\n";
  out += fmt::format("  seed {}, build time {:.1f} s\n", s.seed, s.build_wall_s);
  return out;
}

}  // namespace arenite::sample
