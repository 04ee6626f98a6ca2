// sample/packing.cpp — see packing.hpp; procedure and sources in docs/specimen.md.
#include "arenite/sample/packing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "arenite/io/errors.hpp"
#include "arenite/model/clump_shape.hpp"
#include "arenite/sample/size_distribution.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

namespace {

constexpr double kPi = std::numbers::pi;
using Clock = std::chrono::steady_clock;

struct GrainPlan {
  const model::ClumpTemplate* shape = nullptr;
  double unit_scale = 0.0;  ///< length scale of the template at size factor 1
};

/// Uniformly distributed rotation (Shoemake 1992, "Uniform random rotations").
Quat random_rotation(SeededRandom& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
              b * std::sin(2 * kPi * u3))
      .normalized();
}

/// Grain spec of template `t` scaled by `s`, density rho.
engine::GrainSpec make_grain(const model::ClumpTemplate& t, double s, double rho, const Vec3& x,
                             const Quat& q) {
  engine::GrainSpec g;
  g.position = x;
  g.orientation = q;
  g.mass = rho * t.volume * s * s * s;
  g.principal_inertia = rho * t.principal_moments_per_density * std::pow(s, 5);
  for (const auto& m : t.spheres) g.spheres.push_back({m.centre * s, m.radius * s});
  return g;
}

struct State {
  std::vector<Vec3> pos, vel, angvel;
  std::vector<Quat> q;
};

class Packer {
 public:
  Packer(const SpecimenGeometry& pack_geometry, const model::Material& mat, const PackingOptions& o,
         Clock::time_point t0)
      : geom_(pack_geometry), mat_(mat), o_(o), t0_(t0) {}

  std::vector<GrainPlan> plan;
  State st;
  double factor = 0.0;  ///< current size factor (1 = target solid volume)
  std::uint64_t steps = 0;
  double wall_stress = 0.0;

  void report(const std::string& stage, double porosity, bool force = false) {
    if (!o_.progress) return;
    const double now = std::chrono::duration<double>(Clock::now() - t0_).count();
    if (!force && now - last_report_ < o_.progress_interval_s) return;
    last_report_ = now;
    o_.progress({stage, porosity, wall_stress, now, steps});
  }

  engine::Simulation make_sim(const model::Material& m, bool servo_walls, double stress_pa) const {
    engine::EngineOptions eo;
    eo.threads = o_.threads;
    eo.track_energy = false;
    eo.check_every_steps = 200;
    engine::Simulation sim(m, eo);
    for (std::size_t i = 0; i < plan.size(); ++i) {
      auto g = make_grain(*plan[i].shape, plan[i].unit_scale * factor, m.grain_density_kg_m3,
                          st.pos[i], st.q[i]);
      g.velocity = st.vel[i];
      g.angular_velocity = st.angvel[i];
      sim.add_grain(g);
    }
    const SpecimenWalls walls = geom_.walls();
    for (const auto& p : walls.planes) {
      model::PlaneWall w;
      w.name = p.name;
      w.point = p.centre;
      w.normal = p.inward_normal;
      if (servo_walls) {
        w.servo.enabled = true;
        w.servo.target = stress_pa * plane_area(p);
        w.servo.max_speed_m_s = 0.05;
      }
      sim.add_plane_wall(w);
    }
    for (const auto& c : walls.cylinders) {
      model::CylinderWall w;
      w.name = c.name;
      w.axis_point = c.axis_point;
      w.axis = c.axis;
      w.radius_m = c.radius_m;
      w.height_m = c.length_m;
      if (servo_walls) {
        w.servo.enabled = true;
        w.servo.target = stress_pa;
        w.servo.max_speed_m_s = 0.05;
      }
      sim.add_cylinder_wall(w);
    }
    const auto bb = geom_.bounding_box();
    const Vec3 margin = 0.5 * bb.size();
    sim.set_domain(bb.lo - margin, bb.hi + margin);
    return sim;
  }

  /// Area of a plane wall's contact with the specimen, for its servo target force.
  double plane_area(const PlaneBoundary& p) const {
    const auto bb = geom_.bounding_box();
    const Vec3 s = bb.size();
    const Vec3 n = p.inward_normal.cwiseAbs();
    if (geom_.kind() == "cylinder" || geom_.kind() == "brazilian_disc") {
      return geom_.volume_m3() / (n.dot(s));
    }
    return n.x() * s.y() * s.z() + n.y() * s.x() * s.z() + n.z() * s.x() * s.y();
  }

  void save(const engine::Simulation& sim) {
    // grain indices move on spatial re-sorts; grain_ids are stable
    const auto& ids = sim.grain_ids();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const std::size_t i = ids[k];
      st.pos[i] = sim.grain_positions()[k];
      st.vel[i] = sim.grain_velocities()[k];
      st.angvel[i] = sim.grain_angular_velocities()[k];
      st.q[i] = sim.grain_orientations()[k];
    }
  }

  double mean_wall_stress(const engine::Simulation& sim) const {
    const SpecimenWalls walls = geom_.walls();
    double sum = 0.0;
    int n = 0;
    for (std::size_t w = 0; w < sim.plane_walls().size(); ++w) {
      sum += sim.plane_walls()[w].normal_force() / plane_area(walls.planes[w]);
      ++n;
    }
    for (const auto& c : sim.cylinder_walls()) {
      sum += c.pressure();
      ++n;
    }
    return n ? sum / n : 0.0;
  }

  void run(engine::Simulation& sim, std::uint64_t n, const std::string& stage, double porosity) {
    const std::uint64_t chunk = 100;
    for (std::uint64_t done = 0; done < n; done += chunk) {
      sim.run(std::min(chunk, n - done));
      steps += std::min(chunk, n - done);
      wall_stress = mean_wall_stress(sim);
      report(stage, porosity);
    }
  }

  PorosityMeasurement porosity_now(double lines_per_mean_radius) const {
    std::vector<Eigen::Vector3d> c;
    std::vector<double> r;
    for (std::size_t i = 0; i < plan.size(); ++i) {
      const auto& t = *plan[i].shape;
      const double s = plan[i].unit_scale * factor;
      const Mat3 R = st.q[i].toRotationMatrix();
      for (const auto& m : t.spheres) {
        c.push_back(st.pos[i] + R * (m.centre * s));
        r.push_back(m.radius * s);
      }
    }
    PorosityOptions po;
    po.lines_per_mean_radius = lines_per_mean_radius;
    return measure_porosity(geom_, c, r, po);
  }

 private:
  const SpecimenGeometry& geom_;
  const model::Material& mat_;
  const PackingOptions& o_;
  Clock::time_point t0_;
  double last_report_ = -1e9;
};

double mean_overlap_fraction(const engine::Simulation& sim) {
  const auto cs = sim.contacts();
  if (cs.empty()) return 0.0;
  double sum = 0.0;
  const auto& r = sim.sphere_radii();
  for (const auto& c : cs) sum += c.overlap_m / std::min(r[c.sphere_a], r[c.sphere_b]);
  return sum / static_cast<double>(cs.size());
}

/// Internal mean stress from the contacts (Love–Weber): p = Σ fn·d / (3V).
double love_pressure(const engine::Simulation& sim, double volume_m3) {
  double sum = 0.0;
  const auto& x = sim.sphere_positions();
  for (const auto& c : sim.contacts()) sum += c.normal_force_n * (x[c.sphere_b] - x[c.sphere_a]).norm();
  return sum / (3.0 * volume_m3);
}

std::string mix_text(const std::vector<ClumpMixEntry>& mix) {
  std::string s;
  for (const auto& e : mix) s += fmt::format("{}{} {:.2f}", s.empty() ? "" : ", ", e.name, e.fraction);
  return s;
}

}  // namespace

PackingResult pack_grains(const SpecimenGeometry& geometry, const model::Material& material,
                          const PackingOptions& o) {
  const auto t0 = Clock::now();
  if (o.grains < 2) throw std::invalid_argument("pack_grains: need at least 2 grains");
  if (!(o.target_porosity > 0.0 && o.target_porosity < 1.0)) {
    throw std::invalid_argument("pack_grains: target porosity must be in (0, 1)");
  }
  if (!(o.radius_ratio >= 1.0 && o.radius_ratio <= 10.0)) {
    throw std::invalid_argument("pack_grains: radius ratio must be in [1, 10]");
  }
  if (o.clump_mix.empty()) throw std::invalid_argument("pack_grains: empty clump mix");
  double fsum = 0.0;
  for (const auto& e : o.clump_mix) {
    if (!(e.fraction >= 0.0)) throw std::invalid_argument("pack_grains: negative clump fraction");
    model::clump_template(e.name);  // throws for an unknown name
    fsum += e.fraction;
  }
  if (std::fabs(fsum - 1.0) > 1e-6) {
    throw std::invalid_argument(fmt::format("pack_grains: clump fractions sum to {}, not 1", fsum));
  }

  // A V-notch block is packed as its bounding block, then the notch is cut out.
  const bool carve = geometry.kind() == "v_notch_block";
  std::unique_ptr<SpecimenGeometry> pack_geom;
  std::size_t n_pack = o.grains;
  if (carve) {
    const auto bb = geometry.bounding_box();
    pack_geom = std::make_unique<CuboidSpecimen>(
        CuboidDimensions{bb.size().x(), bb.size().y(), bb.size().z()});
    n_pack = static_cast<std::size_t>(
        std::llround(static_cast<double>(o.grains) * pack_geom->volume_m3() / geometry.volume_m3()));
  } else {
    pack_geom = geometry.clone();
  }

  Packer P(*pack_geom, material, o, t0);
  PackingResult res;
  SeededRandom rng(o.seed * 0x9E3779B97F4A7C15ULL + 0x5A3D);

  // ---- grain shapes: counts by largest remainder, then shuffled ----
  {
    std::vector<std::size_t> count(o.clump_mix.size());
    std::vector<std::pair<double, std::size_t>> rem;
    std::size_t assigned = 0;
    for (std::size_t k = 0; k < o.clump_mix.size(); ++k) {
      const double exact = o.clump_mix[k].fraction * static_cast<double>(n_pack);
      count[k] = static_cast<std::size_t>(std::floor(exact));
      assigned += count[k];
      rem.push_back({-(exact - std::floor(exact)), k});
    }
    std::sort(rem.begin(), rem.end());
    for (std::size_t k = 0; assigned < n_pack; ++k, ++assigned) ++count[rem[k % rem.size()].second];
    for (std::size_t k = 0; k < count.size(); ++k) {
      for (std::size_t i = 0; i < count[k]; ++i) {
        P.plan.push_back({&model::clump_template(o.clump_mix[k].name), 0.0});
      }
    }
    for (std::size_t i = P.plan.size(); i > 1; --i) {
      std::swap(P.plan[i - 1], P.plan[rng.next_u64() % i]);
    }
  }
  // ---- member-sphere radii uniform in [1, ratio] (PFC's convention), then the size
  //      factor that makes the union volumes sum to (1 − φ)·V ----
  double unit_volume = 0.0, unit_bounding = 0.0;
  for (auto& g : P.plan) {
    const double r = rng.uniform(1.0, o.radius_ratio);
    g.unit_scale = r / g.shape->spheres.front().radius;
    unit_volume += g.shape->volume * std::pow(g.unit_scale, 3);
    unit_bounding += 4.0 / 3.0 * kPi * std::pow(g.shape->bounding_radius * g.unit_scale, 3);
  }
  const double target_solid = (1.0 - o.target_porosity) * pack_geom->volume_m3();
  const double length_unit = std::cbrt(target_solid / unit_volume);  // m per unit
  for (auto& g : P.plan) g.unit_scale *= length_unit;
  unit_bounding *= std::pow(length_unit, 3);

  // ---- (1) random sequential placement without overlap of bounding spheres ----
  const std::size_t n = P.plan.size();
  P.st.pos.assign(n, Vec3::Zero());
  P.st.vel.assign(n, Vec3::Zero());
  P.st.angvel.assign(n, Vec3::Zero());
  P.st.q.assign(n, Quat::Identity());
  double placement_fraction = 0.25;
  for (int attempt = 0;; ++attempt) {
    P.factor = std::cbrt(placement_fraction * pack_geom->volume_m3() / unit_bounding);
    double rb_max = 0.0;
    for (const auto& g : P.plan) rb_max = std::max(rb_max, g.shape->bounding_radius * g.unit_scale * P.factor);
    const auto bb = pack_geom->bounding_box();
    const double cell = 2.0 * rb_max;
    const auto dims = ((bb.size() / cell).array().floor() + 1.0).cast<long>().eval();
    std::unordered_map<long, std::vector<std::uint32_t>> grid;
    auto key = [&](long i, long j, long k) { return (i * dims.y() + j) * dims.z() + k; };
    bool ok = true;
    for (std::size_t i = 0; i < n && ok; ++i) {
      const double rb = P.plan[i].shape->bounding_radius * P.plan[i].unit_scale * P.factor;
      bool placed = false;
      for (int tries = 0; tries < 5000 && !placed; ++tries) {
        const Vec3 x(rng.uniform(bb.lo.x(), bb.hi.x()), rng.uniform(bb.lo.y(), bb.hi.y()),
                     rng.uniform(bb.lo.z(), bb.hi.z()));
        if (pack_geom->signed_distance(x) > -rb) continue;
        const Eigen::Array3d c = ((x - bb.lo) / cell).array().floor();
        bool clear = true;
        for (long a = -1; a <= 1 && clear; ++a)
          for (long b = -1; b <= 1 && clear; ++b)
            for (long d = -1; d <= 1 && clear; ++d) {
              const auto it = grid.find(key(static_cast<long>(c.x()) + a, static_cast<long>(c.y()) + b,
                                            static_cast<long>(c.z()) + d));
              if (it == grid.end()) continue;
              for (auto j : it->second) {
                const double rj = P.plan[j].shape->bounding_radius * P.plan[j].unit_scale * P.factor;
                if ((P.st.pos[j] - x).squaredNorm() < (rb + rj) * (rb + rj)) {
                  clear = false;
                  break;
                }
              }
            }
        if (!clear) continue;
        P.st.pos[i] = x;
        P.st.q[i] = random_rotation(rng);
        grid[key(static_cast<long>(c.x()), static_cast<long>(c.y()), static_cast<long>(c.z()))]
            .push_back(static_cast<std::uint32_t>(i));
        placed = true;
      }
      if (!placed) ok = false;
    }
    if (ok) break;
    if (attempt > 6) throw std::runtime_error("pack_grains: random placement failed repeatedly");
    placement_fraction *= 0.8;
  }
  P.report("placement", 1.0 - placement_fraction, true);

  // ---- (2) expansion to the target size with soft, frictionless grains ----
  model::Material soft = material;
  soft.friction_coefficient = 0.0;
  soft.contact_modulus_pa = material.contact_modulus_pa * o.packing_stiffness_factor;
  soft.contact_damping_ratio = std::max(material.contact_damping_ratio, 0.2);
  soft.local_damping = 0.7;
  const std::uint64_t steps_per_stage = 100;
  // target internal pressure of the soft packing: the same overlap strain as the real
  // grains at the relaxation stress
  const double p_soft = std::max(o.relaxation_stress_pa, 1e3) * o.packing_stiffness_factor;
  const double volume = pack_geom->volume_m3();
  // grow 2 % per stage until the contacts carry the target pressure (jammed), then let
  // the packing settle at that size
  // overlap strain of a static packing at p_soft: p ≈ Z·φ·E·δ/(8r) with Z·φ ≈ 4
  const double overlap_target = 2.0 * p_soft / soft.contact_modulus_pa;
  bool jammed = false;
  for (int stage = 0; stage < 300 && !jammed; ++stage) {
    auto sim = P.make_sim(soft, false, 0.0);
    P.run(sim, steps_per_stage, "expansion", 0.0);
    const double p = love_pressure(sim, volume);
    P.save(sim);
    P.wall_stress = p / o.packing_stiffness_factor;
    if (p >= p_soft) {
      // is it jammed, or only colliding? settle without growth and look again
      auto calm = P.make_sim(soft, false, 0.0);
      P.run(calm, 2 * steps_per_stage, "expansion", 0.0);
      const double p_calm = love_pressure(calm, volume);
      P.save(calm);
      // static contacts: the mean overlap strain carries the target pressure
      if (p_calm >= 0.5 * p_soft && mean_overlap_fraction(calm) >= overlap_target) jammed = true;
      else P.factor *= 1.002;
    } else {
      P.factor *= p < 0.1 * p_soft ? 1.01 : 1.002;
    }
  }
  if (!jammed) throw std::runtime_error("pack_grains: the packing did not jam in 300 expansion stages");
  {
    auto sim = P.make_sim(soft, false, 0.0);
    P.run(sim, 3 * steps_per_stage, "settling", 0.0);
    P.save(sim);
    P.wall_stress = love_pressure(sim, volume) / o.packing_stiffness_factor;
  }
  {
    auto sim = P.make_sim(soft, false, 0.0);
    res.mean_overlap_fraction = mean_overlap_fraction(sim);
  }
  auto meas = P.porosity_now(3.0);
  P.report("expansion", meas.porosity, true);
  res.notes.push_back(fmt::format("porosity {:.4f} at the target size (mix: {}), mean overlap {:.4f} r",
                                  meas.porosity, mix_text(o.clump_mix), res.mean_overlap_fraction));

  res.porosity = meas.porosity;
  res.porosity_uncertainty = meas.standard_error;
  res.steps = P.steps;
  res.wall_stress_pa = P.wall_stress;
  for (std::size_t i = 0; i < n; ++i) {
    auto g = make_grain(*P.plan[i].shape, P.plan[i].unit_scale * P.factor, material.grain_density_kg_m3,
                        P.st.pos[i], P.st.q[i]);
    res.grains.push_back(g);
    res.template_of_grain.push_back(P.plan[i].shape->name);
  }
  return res;
}

}  // namespace arenite::sample
