// sample/builder.cpp — see builder.hpp; procedure and sources in docs/specimen.md.
#include "arenite/sample/builder.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numbers>

#include "arenite/io/errors.hpp"
#include "arenite/model/clump_shape.hpp"
#include "arenite/sample/cementation.hpp"
#include "arenite/sample/packing.hpp"
#include "arenite/sample/size_distribution.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

namespace {

constexpr double kPi = std::numbers::pi;
using Clock = std::chrono::steady_clock;

// Documented bounds (docs/specimen.md): no random packing of rigid library clumps at
// jamming is denser than porosity ~0.30 nor looser than ~0.50; no overgrowth without
// overlaps goes below ~0.10; a bonded random packing has 3 to 13 bonded neighbours.
constexpr double kFixedMixMinPorosity = 0.30, kFixedMixMaxPorosity = 0.50;
constexpr double kGrownMinPorosity = 0.10;
constexpr double kMinCoordination = 3.0, kMaxCoordination = 13.0;
/// The grain radius ratio counts as reached within this (absolute; docs/specimen.md: the
/// max/min of 20 000 grains moves by ~0.01 between seeds, and one grain of the smallest
/// size that cannot grow at all lowers the minimum by (1 + f)^(1/3) ≈ 5 %).
constexpr double kRadiusRatioTolerance = 0.05;
/// Relative tolerance of the grains' union mass properties (model/clump_shape.hpp).
constexpr double kMassPropertiesTolerance = 3e-2;

/// The shapes packed before overgrowth with clump_mix = "auto": rigid doublets and
/// triplets (aspect ≈ 1.5) jam denser and with more contacts than spheres.
const std::vector<ClumpMixEntry>& auto_packing_mix() {
  static const std::vector<ClumpMixEntry> mix{{"doublet", 0.5}, {"triplet", 0.5}};
  return mix;
}

std::vector<Eigen::Vector3d> flat_centres(const GrainSpheres& w) {
  std::vector<Eigen::Vector3d> c;
  for (const auto& v : w.centres) c.insert(c.end(), v.begin(), v.end());
  return c;
}
std::vector<double> flat_radii(const GrainSpheres& w) {
  std::vector<double> r;
  for (const auto& v : w.radii) r.insert(r.end(), v.begin(), v.end());
  return r;
}

/// The part of the specimen farther than `margin_m` from its walls, when that is a shape
/// of its own kind (cylinder, cuboid); nullptr otherwise.
std::unique_ptr<SpecimenGeometry> core_region(const SpecimenGeometry& g, double margin_m) {
  if (const auto* c = dynamic_cast<const CylinderSpecimen*>(&g)) {
    const auto d = c->dimensions();
    if (d.diameter_m <= 4 * margin_m || d.height_m <= 4 * margin_m) return nullptr;
    return std::make_unique<CylinderSpecimen>(
        CylinderDimensions{d.diameter_m - 2 * margin_m, d.height_m - 2 * margin_m});
  }
  if (const auto* b = dynamic_cast<const CuboidSpecimen*>(&g)) {
    const auto d = b->dimensions();
    if (std::min({d.width_m, d.thickness_m, d.height_m}) <= 4 * margin_m) return nullptr;
    return std::make_unique<CuboidSpecimen>(CuboidDimensions{
        d.width_m - 2 * margin_m, d.thickness_m - 2 * margin_m, d.height_m - 2 * margin_m});
  }
  return nullptr;
}

engine::GrainSpec grain_from_world(const std::vector<Vec3>& c, const std::vector<double>& r,
                                   double rho) {
  std::vector<model::MemberSphere> ms;
  for (std::size_t i = 0; i < c.size(); ++i) ms.push_back({c[i], r[i]});
  // tolerance 3e-2 (docs/specimen.md): measured error at most 6e-4 (volume), 7e-4 (centre of
  // mass / size), 1.3e-3 (inertia) on 10-sphere grown clumps (tests/model/clump_shape_test)
  const auto mp = model::union_mass_properties(ms, kMassPropertiesTolerance);
  engine::GrainSpec g;
  g.position = mp.centre_of_mass;
  Mat3 R = mp.principal_axes;
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  g.orientation = Quat(R).normalized();
  const Mat3 Rq = g.orientation.toRotationMatrix();
  g.mass = rho * mp.volume;
  g.principal_inertia = rho * mp.principal_moments_per_density;
  for (std::size_t i = 0; i < c.size(); ++i)
    g.spheres.push_back({Rq.transpose() * (c[i] - g.position), r[i]});
  return g;
}

std::string range_text(double a, double b) {
  return fmt::format("{:.3f} to {:.3f}", a, b);
}

/// The closest sphere pair of each grain pair among `cc`'s contacts, sorted by gap (then
/// by sphere indices).
struct GrainPairContact {
  double gap;
  std::size_t a, b;
};
std::vector<GrainPairContact> closest_pair_of_each_grain_pair(
    const ContactCount& cc, const std::vector<std::size_t>& grain_of) {
  std::map<std::pair<std::size_t, std::size_t>, GrainPairContact> best;
  for (const auto& c : cc.sphere_contacts) {
    const auto key = std::minmax(grain_of[c.a], grain_of[c.b]);
    auto it = best.find(key);
    if (it == best.end() || c.gap_m < it->second.gap) best[key] = {c.gap_m, c.a, c.b};
  }
  std::vector<GrainPairContact> pairs;
  for (const auto& [k, p] : best) pairs.push_back(p);
  std::sort(pairs.begin(), pairs.end(), [](const GrainPairContact& x, const GrainPairContact& y) {
    return x.gap != y.gap ? x.gap < y.gap : (x.a != y.a ? x.a < y.a : x.b < y.b);
  });
  return pairs;
}

/// Bonds `pairs` in order of their sphere indices, with strength deviates drawn from the
/// seed in that order; `radii` (empty or one per pair): each bond's geometric radius.
void add_bonds(const std::vector<GrainPairContact>& pairs, std::uint64_t seed,
               const std::vector<double>& radii, Specimen& sp) {
  struct Bond {
    std::uint32_t a, b;
    double radius;
  };
  std::vector<Bond> bonds;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    bonds.push_back({static_cast<std::uint32_t>(std::min(pairs[k].a, pairs[k].b)),
                     static_cast<std::uint32_t>(std::max(pairs[k].a, pairs[k].b)),
                     radii.empty() ? 0.0 : radii[k]});
  }
  std::sort(bonds.begin(), bonds.end(),
            [](const Bond& x, const Bond& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  SeededRandom srng(seed * 0xD1342543DE82EF95ULL + 7);
  for (const auto& bd : bonds) {
    SpecimenBond b;
    b.sphere_a = bd.a;
    b.sphere_b = bd.b;
    b.normal_strength_deviate = srng.standard_normal();
    b.shear_strength_deviate = srng.standard_normal();
    b.radius_m = bd.radius;
    sp.bonds.push_back(b);
  }
}

/// Overgrowth: the closest sphere pair of every grain pair within
/// `max_gap_fraction`·r̄, sorted by gap, the first round(Z·N/2) bonded (at least all
/// touching pairs): the gap tolerance is the gap of the last bonded pair.
ContactCount bond_to_target(const SampleOptions& o, std::size_t n, double phi_now,
                            const std::string& mix_name, const std::vector<Eigen::Vector3d>& cs,
                            const std::vector<double>& rs, const std::vector<std::size_t>& grain_of,
                            double r_mean, Specimen& sp, std::vector<std::string>& notes) {
  const double gap_max = o.max_gap_fraction * r_mean;
  ContactCount cc = find_contacts(cs, rs, grain_of, gap_max);
  const std::vector<GrainPairContact> pairs = closest_pair_of_each_grain_pair(cc, grain_of);
  const double touch = 1e-6 * r_mean;
  const auto touching = static_cast<std::size_t>(std::count_if(
      pairs.begin(), pairs.end(), [&](const GrainPairContact& p) { return p.gap <= touch; }));
  const double z_touch = 2.0 * static_cast<double>(touching) / static_cast<double>(n);
  const double z_max = 2.0 * static_cast<double>(pairs.size()) / static_cast<double>(n);
  const auto wanted = static_cast<std::size_t>(
      std::llround(o.target_coordination_number * static_cast<double>(n) / 2.0));
  if (wanted + static_cast<std::size_t>(o.coordination_tolerance * static_cast<double>(n) / 2.0) <
          touching ||
      wanted > pairs.size()) {
    throw InputError(fmt::format(
        "sample.target_coordination_number = {:.2f} cannot be reached with clump mix {} at "
        "porosity "
        "{:.3f}: touching grains alone give {:.2f} bonded neighbours per grain and bonding across "
        "gaps up to sample.max_gap_fraction = {} of the mean radius gives {:.2f}; reachable: {}",
        o.target_coordination_number, mix_name, phi_now, z_touch, o.max_gap_fraction, z_max,
        range_text(z_touch, z_max)));
  }
  const std::size_t nb = std::max(wanted, touching);
  const double tolerance = nb ? std::max(0.0, pairs[nb - 1].gap) : 0.0;
  add_bonds(std::vector<GrainPairContact>(pairs.begin(), pairs.begin() + nb), o.seed, {}, sp);
  notes.push_back(
      fmt::format("bond gap tolerance {:.4g} m = {:.4f} x mean sphere radius (touching "
                  "pairs alone: coordination {:.2f}; up to the largest tolerance: {:.2f})",
                  tolerance, tolerance / r_mean, z_touch, z_max));
  return cc;
}

/// Overlap: every grain pair whose spheres overlap, plus those within the installation gap
/// (none with the neck rule: a pair apart has no neck), bonded at its closest sphere pair;
/// the coordination number is what emerges, checked against the target.
ContactCount bond_overlapping_grains(const SampleOptions& o, const model::Material& material,
                                     std::size_t n, double phi_now, const std::string& mix_name,
                                     const std::vector<Eigen::Vector3d>& cs,
                                     const std::vector<double>& rs,
                                     const std::vector<std::size_t>& grain_of, double r_mean,
                                     Specimen& sp, CementationStats& cement,
                                     std::vector<std::string>& notes) {
  const bool neck = o.bond_radius == BondRadiusRule::Neck;
  const double gap = neck ? 0.0 : o.bond_installation_gap_fraction * r_mean;
  ContactCount cc = find_contacts(cs, rs, grain_of, gap);
  std::vector<GrainPairContact> pairs = closest_pair_of_each_grain_pair(cc, grain_of);
  if (neck) {
    std::erase_if(pairs, [](const GrainPairContact& p) { return !(p.gap < 0.0); });
  }
  const auto overlapping = static_cast<std::size_t>(std::count_if(
      pairs.begin(), pairs.end(), [](const GrainPairContact& p) { return p.gap < 0.0; }));
  const double z = 2.0 * static_cast<double>(pairs.size()) / static_cast<double>(n);
  const double z_overlap = 2.0 * static_cast<double>(overlapping) / static_cast<double>(n);
  if (std::fabs(z - o.target_coordination_number) > o.coordination_tolerance) {
    // what the installation gap could give: from the overlapping pairs alone to its largest
    const double largest = 0.5;
    const ContactCount wide = find_contacts(cs, rs, grain_of, largest * r_mean);
    const double z_wide =
        2.0 * static_cast<double>(closest_pair_of_each_grain_pair(wide, grain_of).size()) /
        static_cast<double>(n);
    throw InputError(fmt::format(
        "sample.target_coordination_number = {:.2f} (tolerance {:.2f}) is not what clump mix {} "
        "gives at porosity {:.3f}: the emergent coordination number is {:.2f} ({:.2f} from the "
        "overlapping grain pairs, the rest within the installation gap "
        "sample.bond_installation_gap_fraction = {} of the mean sphere radius{}); reachable "
        "with the installation gap from 0 to {}: {}",
        o.target_coordination_number, o.coordination_tolerance, mix_name, phi_now, z, z_overlap,
        o.bond_installation_gap_fraction, neck ? ", 0 with bond_radius = \"neck\"" : "", largest,
        range_text(z_overlap, z_wide)));
  }
  std::vector<double> radii;
  if (neck) {
    for (const auto& p : pairs) {
      const double d = rs[p.a] + rs[p.b] + p.gap;
      radii.push_back(lens_neck_radius(rs[p.a], rs[p.b], d));
    }
  }
  add_bonds(pairs, o.seed, radii, sp);
  // the record: reference overlaps, bond radii (with the material's λ̄)
  cement.installation_gap_m = gap;
  cement.bond_radius = to_string(o.bond_radius);
  double ov_sum = 0.0, ov_max = 0.0;
  for (const auto& c : cc.sphere_contacts) {
    if (!(c.gap_m < 0.0)) continue;
    const double f = -c.gap_m / std::min(rs[c.a], rs[c.b]);
    ov_sum += f;
    ov_max = std::max(ov_max, f);
    ++cement.overlapping_pairs;
  }
  cement.reference_overlap_mean_fraction =
      cement.overlapping_pairs ? ov_sum / static_cast<double>(cement.overlapping_pairs) : 0.0;
  cement.reference_overlap_max_fraction = ov_max;
  double r_sum = 0.0, r_lo = 1e300, r_hi = 0.0;
  for (const auto& b : sp.bonds) {
    const double r = material.bond_radius_multiplier *
                     (b.radius_m > 0.0 ? b.radius_m : std::min(rs[b.sphere_a], rs[b.sphere_b]));
    r_sum += r;
    r_lo = std::min(r_lo, r);
    r_hi = std::max(r_hi, r);
  }
  if (!sp.bonds.empty()) {
    cement.bond_radius_mean_m = r_sum / static_cast<double>(sp.bonds.size());
    cement.bond_radius_min_m = r_lo;
    cement.bond_radius_max_m = r_hi;
  }
  notes.push_back(fmt::format(
      "bonds: the {} grain pairs whose spheres overlap (coordination {:.2f}) plus {} within the "
      "installation gap {:.4g} m = {:.3f} x mean sphere radius: emergent coordination {:.2f} "
      "(target {:.2f} +- {:.2f}); reference overlaps delta0 / min(Ra, Rb): mean {:.4f}, max "
      "{:.4f} over {} sphere pairs; bond radius ({}) mean {:.3f} mm ({:.3f} x mean sphere "
      "radius), {:.3f}-{:.3f} mm",
      overlapping, z_overlap, pairs.size() - overlapping, gap, gap / r_mean, z,
      o.target_coordination_number, o.coordination_tolerance,
      cement.reference_overlap_mean_fraction, cement.reference_overlap_max_fraction,
      cement.overlapping_pairs, cement.bond_radius, cement.bond_radius_mean_m * 1e3,
      cement.bond_radius_mean_m / r_mean, cement.bond_radius_min_m * 1e3,
      cement.bond_radius_max_m * 1e3));
  return cc;
}

}  // namespace

Specimen build_specimen(const SampleOptions& o, const model::Material& material,
                        const BuildProgress& progress) {
  const auto t0 = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  if (!o.geometry) throw std::invalid_argument("build_specimen: no geometry");
  // Threads: the results are the same bits with any number (per-sphere / per-grain slots,
  // fixed-chunk sums), so the count only sets the speed. It is what the caller asked for
  // (0: the current OpenMP setting); a machine already busy is reported, not second-guessed.
  const int requested = o.threads > 0 ? o.threads : omp_get_max_threads();
  const int previous_threads = omp_get_max_threads();
  const int threads = requested;
  {
    double load[1] = {0.0};
    const int cores = omp_get_num_procs();
    const bool have_load = getloadavg(load, 1) == 1;
    say(fmt::format("  [{:6.1f} s] threads     {} (load average {:.2f} on {} cores)", elapsed(),
                    threads, load[0], cores));
    if (have_load && load[0] + threads > cores + 0.5)
      say(
          fmt::format("  [{:6.1f} s] note        the machine is already busy (load average {:.2f} "
                      "on {} cores): {} more threads oversubscribe it, and the build runs slower "
                      "(the result is the same bits with any thread count)",
                      elapsed(), load[0], cores, threads));
  }
  omp_set_num_threads(threads);
  struct RestoreThreads {
    int n;
    ~RestoreThreads() { omp_set_num_threads(n); }
  } restore_threads{o.threads > 0 ? o.threads : previous_threads};
  const auto& geom = *o.geometry;
  std::vector<std::string> notes;

  // ---- refuse what no clump mix of this builder reaches, before packing ----
  const bool overlap = o.cementation == Cementation::Overlap;
  const bool grow = !overlap && o.auto_clump_mix && o.max_spheres_per_grain > 3;
  const std::string mix_name =
      overlap ? fmt::format("{} inflated into cemented-contact overlap",
                            o.auto_clump_mix ? "auto (doublets and triplets)" : "the given table")
      : o.auto_clump_mix
          ? fmt::format("auto (doublets and triplets grown into clumps of up to {} spheres)",
                        o.max_spheres_per_grain)
          : "the given table";
  const double phi_lo = grow || overlap ? kGrownMinPorosity : kFixedMixMinPorosity;
  if (o.target_porosity < phi_lo || o.target_porosity > kFixedMixMaxPorosity) {
    throw InputError(fmt::format(
        "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: the reachable "
        "porosity is about {:.3f} to {:.3f} (rigid clumps jam at 0.30-0.50; growing grains "
        "into clumps of overlapping spheres reaches down to about {:.2f} at most)",
        o.target_porosity, mix_name, phi_lo, kFixedMixMaxPorosity, kGrownMinPorosity));
  }
  if (o.target_coordination_number < kMinCoordination ||
      o.target_coordination_number > kMaxCoordination) {
    throw InputError(fmt::format(
        "sample.target_coordination_number = {:.2f} cannot be reached with clump mix {}: a bonded "
        "random packing has {:.0f} to {:.0f} bonded neighbours per grain (reachable: {:.0f} to "
        "{:.0f}; "
        "touching contacts plus those within the gap tolerance sample.max_gap_fraction = {})",
        o.target_coordination_number, mix_name, kMinCoordination, kMaxCoordination,
        kMinCoordination, kMaxCoordination, o.max_gap_fraction));
  }
  if (!(o.min_member_radius_fraction > 0.0 && o.min_member_radius_fraction <= 1.0)) {
    throw InputError(
        fmt::format("sample.min_member_radius_fraction = {} is outside the allowed range (0, 1]",
                    o.min_member_radius_fraction));
  }

  // ---- (1) packing to the jamming point (FIRE) ----
  PackingOptions po;
  po.grains = o.grains;
  po.clump_mix = o.auto_clump_mix ? auto_packing_mix() : o.clump_mix;
  po.radius_ratio = o.radius_ratio;
  po.seed = o.seed;
  po.progress = [&](const std::string& line) {
    say(fmt::format("  [{:6.1f} s]{}", elapsed(), line));
  };
  PackingResult pack = pack_grains(geom, po);
  GrainSpheres w = std::move(pack.grains);
  const std::size_t n = w.centres.size();
  const double phi_packed = pack.porosity;
  say(fmt::format(
      "  [{:6.1f} s] packed      porosity {:.4f} at the jamming point ({} FIRE iterations, "
      "max overlap {:.2e} r)",
      elapsed(), phi_packed, pack.fire_iterations, pack.max_overlap_fraction));
  notes.push_back(
      fmt::format("packing: {} jammed by FIRE energy minimisation (solid fraction {:.4f} jammed, "
                  "result {:.4f} just "
                  "below, {} stages, {} iterations); porosity {:.4f}",
                  o.auto_clump_mix ? "doublets 0.5 + triplets 0.5" : "the given clump mix",
                  pack.jammed_solid_fraction, pack.nominal_solid_fraction, pack.stages,
                  pack.fire_iterations, phi_packed));
  double r_min = 1e300, r_max = 0.0;
  for (const auto& v : w.radii)
    for (double r : v) r_min = std::min(r_min, r), r_max = std::max(r_max, r);
  const double packed_ratio = r_max / r_min;
  const double packed_grain_ratio = grain_radius_ratio(pack.grain_volume_m3);

  // ---- (2) cemented-contact overlap, cement overgrowth (auto), or check the fixed mix ----
  double phi_now = phi_packed;
  CementationStats cement;
  cement.method = to_string(o.cementation);
  cement.packed_porosity = phi_packed;
  if (overlap) {
    if (phi_packed < o.target_porosity - o.porosity_tolerance) {
      throw InputError(fmt::format(
          "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: the jammed "
          "packing already has porosity {:.3f} and the overlap only lowers it; reachable: {:.3f} "
          "and below",
          o.target_porosity, mix_name, phi_packed, phi_packed));
    }
    InflationOptions io;
    io.target_porosity = o.target_porosity;
    io.tolerance = std::min(2e-4, 0.5 * o.porosity_tolerance);
    const InflationResult ir = inflate_to_porosity(geom, w, io);
    phi_now = ir.porosity;
    cement.inflation_factor = ir.inflation_factor;
    cement.reference_overlaps = true;
    notes.push_back(fmt::format(
        "cemented-contact overlap: every sphere inflated about its own centre by s = {:.5f} "
        "(bisection on the measured porosity, {} measurements): porosity {:.4f} -> {:.4f}; the "
        "overlaps at the contacts are kept as reference overlaps (force-free as built)",
        ir.inflation_factor, ir.iterations, phi_packed, ir.porosity));
    say(fmt::format("  [{:6.1f} s] inflated    spheres x {:.5f}, porosity {:.4f}", elapsed(),
                    ir.inflation_factor, ir.porosity));
  } else if (!grow) {
    if (std::fabs(phi_packed - o.target_porosity) > o.porosity_tolerance) {
      throw InputError(fmt::format(
          "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: its jammed random "
          "packing has porosity {:.3f}; reachable with this mix: {:.3f} to {:.3f} (use "
          "sample.clump_mix = "
          "\"auto\" with sample.max_spheres_per_grain > 3 for lower porosity)",
          o.target_porosity, mix_name, phi_packed, phi_packed - o.porosity_tolerance,
          phi_packed + o.porosity_tolerance));
    }
  } else if (phi_packed < o.target_porosity - o.porosity_tolerance) {
    throw InputError(fmt::format(
        "sample.target_porosity = {:.3f} cannot be reached with clump mix {}: the jammed packing "
        "already has porosity {:.3f} and overgrowth only lowers it; reachable: {:.3f} and below",
        o.target_porosity, mix_name, phi_packed, phi_packed));
  } else {
    OvergrowthOptions go;
    go.target_porosity = o.target_porosity;
    go.stop_above_target = 0.5 * o.porosity_tolerance;
    go.min_member_radius_m = r_min * o.min_member_radius_fraction;
    go.max_spheres_per_grain = o.max_spheres_per_grain;
    go.member_reach = o.member_reach;
    // proportional overgrowth: every grain grows to at most (1 + f) x its packed volume,
    // one f for all, so the grains keep the packed grain radius ratio
    go.grain_volume_m3 = pack.grain_volume_m3;
    double r_packed = 0.0;
    std::size_t n_packed = 0;
    for (const auto& v : w.radii)
      for (double r : v) r_packed += r, ++n_packed;
    go.clearance_m = o.overgrowth_clearance_fraction * r_packed / static_cast<double>(n_packed);

    go.seed = o.seed;
    go.progress = [&](const std::string& line) {
      say(fmt::format("  [{:6.1f} s]{}", elapsed(), line));
    };
    const OvergrowthResult gr = grow_overgrowth(geom, w, go);
    phi_now = gr.porosity;
    notes.push_back(fmt::format(
        "cement overgrowth: {} member spheres (radius {:.3g}-{:.3g} mm) grown into the "
        "pores in {} passes, leaving {:.3g} mm to other grains, each grain at most 1 + {:.4f} "
        "times its packed volume, porosity {:.4f} -> {:.4f}",
        gr.members_added, go.min_member_radius_m * 1e3, r_max * 1e3, gr.passes,
        go.clearance_m * 1e3, gr.growth_cap_fraction, phi_packed, gr.porosity));
    if (phi_now > o.target_porosity + o.porosity_tolerance) {
      throw InputError(
          fmt::format("sample.target_porosity = {:.3f} cannot be reached with clump mix {} and "
                      "member spheres of at "
                      "least {:.2f} x the smallest sphere (sample.min_member_radius_fraction): "
                      "overgrowth stopped "
                      "at porosity {:.3f} ({}); reachable: {:.3f} to {:.3f} (raise "
                      "sample.max_spheres_per_grain "
                      "or lower sample.min_member_radius_fraction for lower porosity)",
                      o.target_porosity, mix_name, o.min_member_radius_fraction, phi_now,
                      gr.members_added > 0 && gr.passes > 0
                          ? "no grain could grow further without overlapping another"
                          : "no grain could grow",
                      phi_now, phi_packed));
    }
  }
  r_min = 1e300;
  r_max = 0.0;
  for (const auto& v : w.radii)
    for (double r : v) r_min = std::min(r_min, r), r_max = std::max(r_max, r);
  double r_mean = 0.0;
  std::size_t n_sph = 0;
  for (const auto& v : w.radii)
    for (double r : v) r_mean += r, ++n_sph;
  r_mean /= static_cast<double>(n_sph);

  // ---- (3) grains: mass properties of the unions, clump mix ----
  Specimen sp;
  sp.geometry = o.geometry;
  sp.material = material;
  std::map<std::string, double> mix;
  sp.grains.resize(n);
  // mass properties of each union (independent per grain: the same bits for any thread count)
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t g = 0; g < n; ++g) {
    sp.grains[g] = grain_from_world(w.centres[g], w.radii[g], material.grain_density_kg_m3);
  }
  for (std::size_t g = 0; g < n; ++g) {
    const std::size_t k = w.centres[g].size();
    mix[k == 1 ? std::string("sphere") : fmt::format("{}-sphere clump", k)] +=
        1.0 / static_cast<double>(n);
  }
  if (!o.auto_clump_mix) {
    mix.clear();
    for (const auto& t : pack.template_of_grain) mix[t] += 1.0 / static_cast<double>(n);
  }
  say(fmt::format("  [{:6.1f} s] clumps      mass properties of {} grains", elapsed(), n));

  // ---- (4) bonds: the closest sphere pair of each bonded grain pair ----
  std::vector<std::size_t> grain_of;
  for (std::size_t g = 0; g < n; ++g)
    for (std::size_t m = 0; m < w.centres[g].size(); ++m) grain_of.push_back(g);
  // sphere order in the specimen is grain order; spheres of a built grain keep the world
  // order (grain_from_world preserves it)
  const std::vector<Eigen::Vector3d> cs = flat_centres(w);
  const std::vector<double> rs = flat_radii(w);
  const ContactCount cc =
      overlap ? bond_overlapping_grains(o, material, n, phi_now, mix_name, cs, rs, grain_of, r_mean,
                                        sp, cement, notes)
              : bond_to_target(o, n, phi_now, mix_name, cs, rs, grain_of, r_mean, sp, notes);

  // ---- (5) measurements and report ----
  const PorosityMeasurement fin = measure_porosity(geom, cs, rs);
  {
    double ov_sum = 0.0, ov_max = 0.0;
    std::size_t ov_n = 0;
    for (const auto& c : cc.sphere_contacts) {
      if (c.gap_m >= 0.0) continue;
      const double f = -c.gap_m / std::min(rs[c.a], rs[c.b]);
      ov_sum += f;
      ov_max = std::max(ov_max, f);
      ++ov_n;
    }
    notes.push_back(fmt::format(
        "overlaps between grains: {} sphere pairs, mean {:.2e}, max {:.2e} of the smaller "
        "radius (packing max incl. walls {:.2e})",
        ov_n, ov_n ? ov_sum / static_cast<double>(ov_n) : 0.0, ov_max, pack.max_overlap_fraction));
    const double margin = 4.0 * r_mean;
    if (const auto core = core_region(geom, margin)) {
      const PorosityMeasurement pc = measure_porosity(*core, cs, rs);
      cement.core_porosity = pc.porosity;
      notes.push_back(fmt::format(
          "core porosity {:.4f} (more than {:.3g} mm = 2 mean sphere diameters from the "
          "walls); whole specimen {:.4f}",
          pc.porosity, margin * 1e3, fin.porosity));
    }
  }
  auto& st = sp.stats;
  st.grains = n;
  st.spheres = cs.size();
  st.bonds = sp.bonds.size();
  st.porosity = fin.porosity;
  st.porosity_uncertainty = fin.standard_error;
  st.coordination_number = coordination_number(sp.bonds.size(), n);
  {
    std::vector<double> volumes(n);
    for (std::size_t g = 0; g < n; ++g)
      volumes[g] = sp.grains[g].mass / material.grain_density_kg_m3;
    st.radius_ratio = grain_radius_ratio(volumes);
    if (grow) {
      // how evenly the overgrowth enlarged the grains: volume gained / packed volume
      std::vector<double> fr(n);
      for (std::size_t g = 0; g < n; ++g) fr[g] = volumes[g] / pack.grain_volume_m3[g] - 1.0;
      std::sort(fr.begin(), fr.end());
      notes.push_back(fmt::format(
          "overgrowth per grain (volume gained / packed volume): min {:.3f}, 1 % {:.3f}, median "
          "{:.3f}, 99 % {:.3f}, max {:.3f}",
          fr.front(), fr[(n - 1) / 100], fr[(n - 1) / 2], fr[(n - 1) - (n - 1) / 100], fr.back()));
    }
  }
  st.sphere_radius_ratio = r_max / r_min;
  st.packed_sphere_radius_ratio = packed_ratio;
  notes.push_back(fmt::format(
      "radius ratio: grains (equivalent-volume radius of the clump unions) {:.3f}, target "
      "sample.radius_ratio = {:.3f} ± {:.2f} {} (packed grains {:.3f}); spheres packed {:.3f}, all "
      "spheres {} {:.3f}",
      st.radius_ratio, o.radius_ratio, kRadiusRatioTolerance,
      std::fabs(st.radius_ratio - o.radius_ratio) <= kRadiusRatioTolerance ? "reached"
                                                                           : "NOT reached",
      packed_grain_ratio, packed_ratio,
      overlap ? "(inflated)"
      : grow  ? "incl. overgrowth members"
              : "",
      st.sphere_radius_ratio));
  double req = 0.0;
  for (const auto& g : sp.grains)
    req += std::cbrt(3.0 * g.mass / (4.0 * kPi * material.grain_density_kg_m3));
  st.mean_grain_radius_m = req / static_cast<double>(n);
  SizeDistribution sd;
  sd.radius_ratio = std::max(1.0, material.grain_diameter_max_m / material.grain_diameter_min_m);
  const GrainScale scale =
      grain_scale_for_target(n, geom.volume_m3(), o.target_porosity, sd,
                             material.grain_diameter_min_m, material.grain_diameter_max_m);
  st.upscaling_factor = st.mean_grain_radius_m / scale.real_mean_radius_m;
  notes.push_back(fmt::format(
      "upscaling: the real {:.0f}-{:.0f} um grains would need N = {:.3g} grains in this specimen; "
      "this model's {} grains are x{:.1f} larger (mean equivalent radius {:.3g} mm vs {:.3g} mm)",
      material.grain_diameter_min_m * 1e6, material.grain_diameter_max_m * 1e6,
      scale.real_grain_count, n, st.upscaling_factor, st.mean_grain_radius_m * 1e3,
      scale.real_mean_radius_m * 1e3));
  st.relaxation_stress_pa = 0.0;  // the packing is force-free (energy minimised to zero)
  st.seed = o.seed;
  st.clump_mix = mix;
  st.notes = notes;
  st.cementation = cement;
  if (std::fabs(st.porosity - o.target_porosity) > o.porosity_tolerance) {
    throw InputError(
        fmt::format("sample.target_porosity = {:.3f} was not reached: measured {:.4f} "
                    "(tolerance {})",
                    o.target_porosity, st.porosity, o.porosity_tolerance));
  }
  st.build_wall_s = elapsed();
  say(fmt::format("  [{:6.1f} s] bonded      {} bonds, coordination {:.3f}, porosity {:.4f}",
                  st.build_wall_s, st.bonds, st.coordination_number, st.porosity));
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
  out += fmt::format(
      "  radius ratio {:.3f} (grains: largest / smallest equivalent-volume radius); spheres "
      "{:.3f} (all), {:.3f} (packed)\n",
      s.radius_ratio, s.sphere_radius_ratio, s.packed_sphere_radius_ratio);
  {
    const auto& c = s.cementation;
    if (c.method == "overlap") {
      out += fmt::format(
          "  cementation: overlap, spheres inflated x {:.5f} (porosity {:.4f} jammed); reference "
          "overlaps {} sphere pairs, delta0/r mean {:.4f}, max {:.4f}; bond radius {} mean {:.3f} "
          "mm\n",
          c.inflation_factor, c.packed_porosity, c.overlapping_pairs,
          c.reference_overlap_mean_fraction, c.reference_overlap_max_fraction, c.bond_radius,
          c.bond_radius_mean_m * 1e3);
    } else {
      out += "  cementation: overgrowth (members grown into the pores)\n";
    }
  }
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
      out += fmt::format("    {:.3f}-{:.3f}: {}\n", h.edges[k] * 1e3, h.edges[k + 1] * 1e3,
                         h.counts[k]);
    }
  }
  if (s.skeleton.done) {
    out += fmt::format(
        "  skeleton check ({}-grain proxy, sigma3 {:g} MPa, bonds removed, mu {:g}): friction "
        "angle {:.1f} deg at the peak, {:.1f} deg at the end\n",
        s.skeleton.grains, s.skeleton.confining_pressure_pa * 1e-6, s.skeleton.friction_coefficient,
        s.skeleton.friction_angle_peak_deg, s.skeleton.friction_angle_end_deg);
  }
  for (const auto& n : s.notes) out += "  note: " + n + "\n";
  out += fmt::format("  seed {}, build time {:.1f} s\n", s.seed, s.build_wall_s);
  return out;
}

}  // namespace arenite::sample
