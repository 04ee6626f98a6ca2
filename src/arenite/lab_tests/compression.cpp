// lab_tests/compression.cpp — see compression.hpp.
#include "arenite/lab_tests/compression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kConsolidationChunkSteps = 200;

void check_options(const CompressionTestOptions& o) {
  auto bad = [](const char* what) {
    throw std::invalid_argument(std::string("compression test: ") + what);
  };
  if (o.kind == TestKind::Triaxial && !(o.confining_pressure_pa > 0))
    bad("a triaxial test needs confining pressure > 0");
  if (o.kind == TestKind::Ucs && o.confining_pressure_pa != 0)
    bad("a UCS test has no confining pressure");
  if (!(o.axial_strain_rate_per_s >= 0)) bad("axial_strain_rate_per_s must be >= 0");
  if (!(o.max_inertial_number > 0)) bad("max_inertial_number must be > 0");
  if (!(o.wave_transits_to_peak > 0)) bad("wave_transits_to_peak must be > 0");
  if (!(o.stop_stress_fraction > 0 && o.stop_stress_fraction < 1))
    bad("stop_stress_fraction in (0, 1)");
  if (!(o.max_axial_strain > 0)) bad("max_axial_strain must be > 0");
  if (!(o.record_every_axial_strain > 0)) bad("record_every_axial_strain must be > 0");
  if (o.membrane_update_steps < 1) bad("membrane_update_steps must be >= 1");
  if (o.skeleton && o.kind != TestKind::Triaxial) bad("the skeleton check is a triaxial test");
  if (!(o.membrane_cell_diameters > 0)) bad("membrane_cell_diameters must be > 0");
}

/// Steps the simulation n times, keeping the membrane and the cylinder height up to date.
void run_steps(engine::Simulation& sim, CompressionTestState& st, const CompressionTestOptions& o,
               std::uint64_t n) {
  const bool membrane = o.kind == TestKind::Triaxial && o.confinement == Confinement::Membrane;
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto& top = sim.plane_walls()[st.top_platen];
    const auto& bottom = sim.plane_walls()[st.bottom_platen];
    if (membrane && sim.steps() % static_cast<std::uint64_t>(o.membrane_update_steps) == 0) {
      apply_membrane(sim, st.membrane, bottom.point.z(), top.point.z());
    }
    if (st.has_cylinder) {
      auto& c = sim.cylinder_walls()[st.cylinder];
      c.axis_point = Vec3(st.frame.axis_x_m, st.frame.axis_y_m, bottom.point.z());
      c.height_m = top.point.z() - bottom.point.z();
    }
    sim.step();
  }
}

double confining_stress_now(const engine::Simulation& sim, const CompressionTestState& st,
                            const CompressionTestOptions& o) {
  if (o.kind == TestKind::Ucs) return 0.0;
  if (st.has_cylinder) return sim.cylinder_walls()[st.cylinder].pressure();
  return st.membrane.pressure_pa;
}

measure::CurvePoint read_point(const engine::Simulation& sim, const CompressionTestState& st,
                               const CompressionTestOptions& o) {
  const auto& top = sim.plane_walls()[st.top_platen];
  const auto& bottom = sim.plane_walls()[st.bottom_platen];
  measure::CurvePoint p;
  p.time_s = sim.time() - st.loading_start_time_s;
  p.step = sim.steps();
  p.axial_strain =
      measure::axial_strain(st.gap_at_loading_start_m, top.point.z() - bottom.point.z());
  p.lateral_strain = st.gauge.read(sim);
  p.volumetric_strain = measure::volumetric_strain(p.axial_strain, p.lateral_strain);
  p.axial_stress_pa =
      measure::axial_stress_pa(top.normal_force(), bottom.normal_force(), st.frame.area_m2);
  p.confining_stress_pa = o.kind == TestKind::Ucs ? 0.0 : o.confining_pressure_pa;
  if (st.has_cylinder) p.confining_stress_pa = confining_stress_now(sim, st, o);
  p.deviator_stress_pa = measure::deviator_stress_pa(p.axial_stress_pa, p.confining_stress_pa);
  p.cracks_tensile = sim.cracks_of_mode(engine::CrackMode::Tensile);
  p.cracks_shear = sim.cracks_of_mode(engine::CrackMode::Shear);
  p.kinetic_energy_j = sim.kinetic_energy();
  return p;
}

void begin_loading(engine::Simulation& sim, CompressionTestState& st,
                   const CompressionTestOptions& o, const CompressionTestObserver& obs) {
  auto& top = sim.plane_walls()[st.top_platen];
  auto& bottom = sim.plane_walls()[st.bottom_platen];
  top.servo.enabled = false;
  bottom.servo.enabled = false;
  st.gap_at_loading_start_m = top.point.z() - bottom.point.z();
  st.platen_speed_m_s = st.strain_rate_per_s * st.gap_at_loading_start_m;
  top.velocity = Vec3(0, 0, -0.5 * st.platen_speed_m_s);
  bottom.velocity = Vec3(0, 0, 0.5 * st.platen_speed_m_s);
  const double mid = 0.5 * (top.point.z() + bottom.point.z());
  st.gauge = measure::LateralGauge(sim, st.frame.axis_x_m, st.frame.axis_y_m, st.frame.radius_m,
                                   mid, st.frame.mean_grain_diameter_m,
                                   o.gauge_half_height_fraction * st.gap_at_loading_start_m);
  st.loading_start_step = sim.steps();
  st.loading_start_time_s = sim.time();
  st.phase = TestPhase::Loading;
  st.curve.clear();
  st.curve.push_back(read_point(sim, st, o));
  st.peak_index = 0;
  st.peak_deviator_pa = st.curve.back().deviator_stress_pa;
  if (obs.on_loading_start) obs.on_loading_start(sim, st);
  if (obs.on_record) obs.on_record(sim, st, st.curve.back());
}

}  // namespace

const char* to_string(TestKind k) {
  return k == TestKind::Ucs ? "ucs" : "triaxial";
}
const char* to_string(Confinement c) {
  return c == Confinement::Membrane ? "membrane" : "servo_cylinder";
}

SpecimenFrame measure_frame(const engine::Simulation& sim, double porosity) {
  if (sim.grain_count() == 0)
    throw std::invalid_argument("compression test: the simulation has no grains");
  SpecimenFrame f;
  f.porosity = porosity;
  const auto& gp = sim.grain_positions();
  for (const auto& p : gp) {
    f.axis_x_m += p.x();
    f.axis_y_m += p.y();
  }
  f.axis_x_m /= static_cast<double>(gp.size());
  f.axis_y_m /= static_cast<double>(gp.size());
  const auto& sp = sim.sphere_positions();
  const auto& sr = sim.sphere_radii();
  f.bottom_z_m = 1e300;
  f.top_z_m = -1e300;
  for (std::size_t s = 0; s < sp.size(); ++s) {
    f.radius_m =
        std::max(f.radius_m, std::hypot(sp[s].x() - f.axis_x_m, sp[s].y() - f.axis_y_m) + sr[s]);
    f.bottom_z_m = std::min(f.bottom_z_m, sp[s].z() - sr[s]);
    f.top_z_m = std::max(f.top_z_m, sp[s].z() + sr[s]);
  }
  f.area_m2 = kPi * f.radius_m * f.radius_m;
  const double rho = sim.material().grain_density_kg_m3;
  double dsum = 0.0;
  for (const double m : sim.grain_masses()) dsum += 2.0 * std::cbrt(3.0 * m / (4.0 * kPi * rho));
  f.mean_grain_diameter_m = dsum / static_cast<double>(sim.grain_count());
  return f;
}

CompressionTestState start_compression_test(engine::Simulation& sim,
                                            const CompressionTestOptions& o, double porosity) {
  check_options(o);
  CompressionTestState st;
  st.frame = measure_frame(sim, porosity);
  const auto& f = st.frame;
  model::PlaneWall bottom, top;
  bottom.name = "bottom_platen";
  bottom.point = Vec3(f.axis_x_m, f.axis_y_m, f.bottom_z_m);
  bottom.normal = Vec3::UnitZ();
  bottom.friction_coefficient = o.platen_friction_coefficient;
  top.name = "top_platen";
  top.point = Vec3(f.axis_x_m, f.axis_y_m, f.top_z_m);
  top.normal = -Vec3::UnitZ();
  top.friction_coefficient = o.platen_friction_coefficient;
  st.bottom_platen = sim.add_plane_wall(bottom);
  st.top_platen = sim.add_plane_wall(top);
  if (o.kind == TestKind::Triaxial) {
    if (o.confinement == Confinement::ServoCylinder) {
      model::CylinderWall c;
      c.name = "confining_cylinder";
      c.axis_point = Vec3(f.axis_x_m, f.axis_y_m, f.bottom_z_m);
      c.axis = Vec3::UnitZ();
      c.radius_m = f.radius_m;
      c.height_m = f.top_z_m - f.bottom_z_m;
      c.servo.enabled = true;
      c.servo.target = o.confining_pressure_pa;
      st.cylinder = sim.add_cylinder_wall(c);
      st.has_cylinder = true;
    } else {
      st.membrane.pressure_pa = o.confining_pressure_pa;
      st.membrane.cell_size_m = o.membrane_cell_diameters * f.mean_grain_diameter_m;
      st.membrane.axis_x = f.axis_x_m;
      st.membrane.axis_y = f.axis_y_m;
    }
  }
  sim.step();  // fixes the time step (grains at rest, platens touching)
  // loading rate
  const auto& m = sim.material();
  const double height = f.top_z_m - f.bottom_z_m;
  st.reference_pressure_pa = o.confining_pressure_pa + m.bond_normal_strength_mean_pa / 3.0;
  st.strain_rate_inertial_limit_per_s =
      measure::strain_rate_for_inertial_number(o.max_inertial_number, f.mean_grain_diameter_m,
                                               m.grain_density_kg_m3, st.reference_pressure_pa);
  const double wave_speed = std::sqrt(m.youngs_modulus_pa / m.bulk_density_kg_m3);
  const double strain_ref = m.bond_normal_strength_mean_pa / m.youngs_modulus_pa;
  st.strain_rate_wave_limit_per_s = strain_ref / (o.wave_transits_to_peak * height / wave_speed);
  st.strain_rate_per_s =
      o.axial_strain_rate_per_s > 0
          ? o.axial_strain_rate_per_s
          : std::min(st.strain_rate_inertial_limit_per_s, st.strain_rate_wave_limit_per_s);
  st.inertial_number_reference =
      measure::inertial_number(st.strain_rate_per_s, f.mean_grain_diameter_m, m.grain_density_kg_m3,
                               st.reference_pressure_pa);
  const double steps_per_record =
      std::ceil(o.record_every_axial_strain / (st.strain_rate_per_s * sim.timestep()));
  if (!(steps_per_record <= 1e12))  // also NaN: the cast below would be undefined
    throw InputError(fmt::format(
        "the loading would take {:.3g} steps per curve record (rate {:.3g} /s, time step {:.3g} "
        "s, a record every {:g} of axial strain): no run can finish that; raise the rate or the "
        "record interval",
        steps_per_record, st.strain_rate_per_s, sim.timestep(), o.record_every_axial_strain));
  st.steps_per_record = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(steps_per_record));
  if (o.kind == TestKind::Triaxial) {
    st.phase = TestPhase::Consolidation;
    auto& pb = sim.plane_walls()[st.bottom_platen];
    auto& pt = sim.plane_walls()[st.top_platen];
    for (auto* p : {&pb, &pt}) {
      p->servo.enabled = true;
      p->servo.target = o.confining_pressure_pa * f.area_m2;
    }
  } else {
    begin_loading(sim, st, o, {});
  }
  return st;
}

bool advance_compression_test(engine::Simulation& sim, CompressionTestState& st,
                              const CompressionTestOptions& o, const CompressionTestObserver& obs,
                              std::uint64_t step_budget) {
  if (st.phase == TestPhase::Done) return false;
  if (st.phase == TestPhase::Consolidation) {
    run_steps(sim, st, o, kConsolidationChunkSteps);
    st.consolidation_steps += kConsolidationChunkSteps;
    const auto& top = sim.plane_walls()[st.top_platen];
    const auto& bottom = sim.plane_walls()[st.bottom_platen];
    const double s3 = o.confining_pressure_pa;
    const double st_top = top.normal_force() / st.frame.area_m2,
                 st_bot = bottom.normal_force() / st.frame.area_m2;
    const double lateral = confining_stress_now(sim, st, o);
    const double speed_limit =
        0.05 * st.strain_rate_per_s * (st.frame.top_z_m - st.frame.bottom_z_m);
    const bool converged = st.consolidation_steps >= 3 * kConsolidationChunkSteps &&
                           std::fabs(st_top / s3 - 1) < o.consolidation_tolerance &&
                           std::fabs(st_bot / s3 - 1) < o.consolidation_tolerance &&
                           std::fabs(lateral / s3 - 1) < o.consolidation_tolerance &&
                           top.velocity.norm() + bottom.velocity.norm() < speed_limit;
    if (obs.on_consolidation_chunk) obs.on_consolidation_chunk(sim, st);
    if (converged && o.skeleton && !st.bonds_removed) {
      // the skeleton check: consolidated with its cement, now without it, then loaded
      sim.remove_all_bonds();
      st.bonds_removed = true;
      st.consolidation_steps = 0;
      return true;
    }
    if (converged || st.consolidation_steps >= o.max_consolidation_steps) {
      if (o.skeleton && !st.bonds_removed) {
        sim.remove_all_bonds();  // never converged with bonds: load the skeleton anyway
        st.bonds_removed = true;
      }
      st.consolidation_converged = converged;
      begin_loading(sim, st, o, obs);
    }
    return true;
  }
  // the rest of this record interval, cut at max_steps and at the caller's budget
  const std::uint64_t loaded = sim.steps() - st.loading_start_step;
  std::uint64_t todo = st.steps_per_record - std::min(st.record_steps_done, st.steps_per_record);
  const bool capped = o.max_steps > 0 && loaded + todo >= o.max_steps;
  if (capped) todo = o.max_steps > loaded ? o.max_steps - loaded : 0;
  const std::uint64_t now = std::min(todo, std::max<std::uint64_t>(step_budget, 1));
  run_steps(sim, st, o, now);
  st.record_steps_done += now;
  if (now < todo) return true;  // the budget ran out inside the interval: no record yet
  st.record_steps_done = 0;
  st.curve.push_back(read_point(sim, st, o));
  const auto& p = st.curve.back();
  if (p.deviator_stress_pa > st.peak_deviator_pa) {
    st.peak_deviator_pa = p.deviator_stress_pa;
    st.peak_index = st.curve.size() - 1;
  }
  const double guard = o.peak_guard_fraction * sim.material().bond_normal_strength_mean_pa;
  if (st.peak_deviator_pa > guard) st.stop_rule_armed = true;
  const double peak_strain = st.curve[st.peak_index].axial_strain;
  if (st.stop_rule_armed && p.deviator_stress_pa < o.stop_stress_fraction * st.peak_deviator_pa) {
    st.stop_reason = fmt::format("{} fell to {:.0f} % of its peak",
                                 o.kind == TestKind::Ucs ? "axial stress" : "deviator stress",
                                 100 * o.stop_stress_fraction);
  } else if (p.axial_strain >= o.max_axial_strain) {
    st.stop_reason = fmt::format("axial strain reached max_axial_strain = {}", o.max_axial_strain);
  } else if (st.stop_rule_armed && o.post_peak_axial_strain > 0 &&
             p.axial_strain - peak_strain >= o.post_peak_axial_strain) {
    st.stop_reason = fmt::format("axial strain {:.4f} past the peak (post_peak_axial_strain)",
                                 o.post_peak_axial_strain);
  } else if (o.max_steps > 0 && sim.steps() - st.loading_start_step >= o.max_steps) {
    st.stop_reason = fmt::format("max_steps = {} loading steps reached", o.max_steps);
  }
  if (obs.on_record) obs.on_record(sim, st, p);
  if (!st.stop_reason.empty()) {
    st.phase = TestPhase::Done;
    auto& top = sim.plane_walls()[st.top_platen];
    auto& bottom = sim.plane_walls()[st.bottom_platen];
    top.velocity.setZero();
    bottom.velocity.setZero();
    return false;
  }
  return true;
}

void run_compression_test(engine::Simulation& sim, CompressionTestState& st,
                          const CompressionTestOptions& o, const CompressionTestObserver& obs) {
  while (advance_compression_test(sim, st, o, obs)) {
  }
}

bool peak_reached(const CompressionTestState& st, const CompressionTestOptions& o) {
  if (st.curve.empty() || st.peak_index + 1 >= st.curve.size()) return false;
  const auto& peak = st.curve[st.peak_index];
  const auto& last = st.curve.back();
  if (last.deviator_stress_pa < o.stop_stress_fraction * peak.deviator_stress_pa) return true;
  return o.post_peak_axial_strain > 0 &&
         last.axial_strain - peak.axial_strain >= o.post_peak_axial_strain;
}

double mobilised_friction_angle_deg(const measure::CurvePoint& p) {
  if (!(p.confining_stress_pa > 0.0)) return std::nan("");
  const double ratio = p.axial_stress_pa / p.confining_stress_pa;
  return std::asin((ratio - 1.0) / (ratio + 1.0)) * 180.0 / kPi;
}

double inertial_number_at_peak(const CompressionTestState& st, double density_kg_m3) {
  if (st.curve.empty()) return 0.0;
  const auto& p = st.curve[st.peak_index];
  const double mean = measure::mean_stress_pa(p.axial_stress_pa, p.confining_stress_pa);
  if (!(mean > 0)) return 0.0;
  return measure::inertial_number(st.strain_rate_per_s, st.frame.mean_grain_diameter_m,
                                  density_kg_m3, mean);
}

}  // namespace arenite::lab_tests
