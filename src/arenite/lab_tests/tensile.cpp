// lab_tests/tensile.cpp — see tensile.hpp.
#include "arenite/lab_tests/tensile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "arenite/io/errors.hpp"
#include "arenite/lab_tests/lattice_block.hpp"
#include "arenite/lab_tests/lattice_cylinder.hpp"
#include "arenite/lab_tests/ucs_triaxial.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/measure/strain_gauges.hpp"
#include "arenite/report/gnuplot.hpp"
#include "arenite/report/lab_test_plots.hpp"
#include "arenite/sample/geometry.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;

enum class TensileKind : std::uint8_t { Brazilian = 0, DirectTension = 1 };

const char* to_string(TensileKind k) {
  return k == TensileKind::Brazilian ? "brazilian" : "direct_tension";
}

struct TensileOptions {
  TensileKind kind = TensileKind::Brazilian;
  double strain_rate_per_s = 0.0;  ///< 0 = automatic
  double max_inertial_number = 2e-4;
  double wave_transits_to_peak = 50.0;
  double stop_stress_fraction = 0.7;
  double peak_guard_fraction = 0.05;
  double max_strain = 0.03;
  double post_peak_strain = 0.01;
  double record_every_strain = 2e-5;
  std::uint64_t max_steps = 0;
  double platen_friction_coefficient = 0.0;
  double grip_layer_diameters = 2.0;
  double centre_radius_fraction = 0.25;
  bool curved_jaws = false;  ///< brazilian: ISRM curved jaws (radius 1.5 R) instead of flat platens
};

/// The ISRM (1978) curved jaws: arc radius 1.5 × the specimen radius.
constexpr double kJawRadiusOverDiscRadius = 1.5;

/// The curve's columns (one row per record).
enum Column : std::size_t {
  kTime,
  kStep,
  kDisplacement,
  kStrain,
  kLoad,
  kStress,
  kCracksTensile,
  kCracksShear,
  kKinetic,
  kColumns
};
const std::vector<std::string>& tensile_columns() {
  static const std::vector<std::string> c = {"time_s",         "step",         "displacement_m",
                                             "loading_strain", "load_n",       "tensile_stress_mpa",
                                             "cracks_tensile", "cracks_shear", "kinetic_energy_j"};
  return c;
}

/// The centre sample of one record: load, the mean Love–Weber stress of the central grains
/// (tension positive here) and the elastic solution averaged over the same grains.
enum Centre : std::size_t { kCLoad, kCGrains, kCxx, kCzz, kCxxElastic, kCzzElastic, kCentre };

struct TensileState {
  // the specimen frame: loaded length (D or L), the section factor (σt = load · factor),
  // the centre (x0, z0), mean grain diameter, porosity, disc thickness
  double axis_x_m = 0.0, axis_y_m = 0.0, centre_z_m = 0.0;
  double length_m = 0.0, radius_m = 0.0, thickness_m = 0.0;
  double stress_per_load = 0.0;  ///< 1/m²: σt = load × this
  double mean_grain_diameter_m = 0.0, porosity = 0.0;
  std::uint64_t bottom = 0, top = 0;  ///< platen wall indices (brazilian)
  std::uint64_t gripped_bottom = 0, gripped_top = 0;
  double grip_speed_m_s = 0.0, strain_rate_per_s = 0.0;
  double rate_inertial_limit_per_s = 0.0, rate_wave_limit_per_s = 0.0;
  std::uint64_t steps_per_record = 1, record_steps_done = 0;
  std::uint64_t loading_start_step = 0;
  double loading_start_time_s = 0.0;
  std::vector<Vec3> reference_positions_by_id;
  std::vector<std::vector<double>> curve;
  std::vector<std::vector<double>> centre;
  std::uint64_t peak_index = 0;
  double peak_stress_pa = 0.0;
  bool stop_rule_armed = false, done = false;
  std::string stop_reason;

  template <class Ar>
  void archive(Ar& ar) {
    for (double* v : {&axis_x_m, &axis_y_m, &centre_z_m, &length_m, &radius_m, &thickness_m,
                      &stress_per_load, &mean_grain_diameter_m, &porosity})
      ar(*v);
    ar(bottom);
    ar(top);
    ar(gripped_bottom);
    ar(gripped_top);
    for (double* v :
         {&grip_speed_m_s, &strain_rate_per_s, &rate_inertial_limit_per_s, &rate_wave_limit_per_s})
      ar(*v);
    ar(steps_per_record);
    ar(record_steps_done);
    ar(loading_start_step);
    ar(loading_start_time_s);
    ar(reference_positions_by_id);
    ar(curve);
    ar(centre);
    ar(peak_index);
    ar(peak_stress_pa);
    ar(stop_rule_armed);
    ar(done);
    ar(stop_reason);
  }
};

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 90) return fmt::format("{:.0f} s", s);
  if (s < 5400) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

class TensileLabTest final : public LabTest {
 public:
  TensileLabTest(const TensileOptions& o, const RunInputs& in,
                 const sample::BrazilianDiscDimensions& disc)
      : o_(o), material_(in.material), disc_(disc) {}

  std::unique_ptr<LabTest> clone() const override {
    return std::make_unique<TensileLabTest>(*this);
  }
  std::string_view type() const override { return to_string(o_.kind); }
  std::string describe() const override {
    return o_.kind == TensileKind::Brazilian
               ? fmt::format("brazilian disc test ({:g} x {:g} mm disc, {})",
                             disc_.diameter_m * 1e3, disc_.thickness_m * 1e3,
                             o_.curved_jaws ? "ISRM curved jaws of radius 1.5 R" : "flat platens")
               : fmt::format("direct tension test (end layers of {:g} grain diameters gripped)",
                             o_.grip_layer_diameters);
  }

  sample::Specimen make_specimen(const RunInputs& in) const override {
    if (o_.kind == TensileKind::DirectTension) return make_cylinder_specimen(in);
    if (!in.specimen_dir.empty()) {
      auto s = sample::load_specimen(in.specimen_dir);
      if (!s.geometry || s.geometry->kind() != "brazilian")
        throw InputError(fmt::format(
            "specimen '{}' is a {}, but test.type = \"brazilian\" needs a disc specimen (arenite "
            "sample with sample.geometry = \"brazilian\")",
            in.specimen_dir,
            s.geometry ? s.geometry->describe() : std::string("specimen without geometry")));
      return s;
    }
    auto geometry = std::make_shared<sample::BrazilianDisc>(disc_);
    if (in.sample_packing == "random") {
      sample::SampleOptions o = in.builder;
      o.geometry = geometry;
      return build_random_specimen(o, in.material);
    }
    LatticeSpecimenOptions lo;
    lo.grains = in.sample_grains;
    lo.radius_ratio = in.material.radius_ratio;
    lo.coordination_number = std::min(12.0, in.material.coordination_number);
    lo.seed = in.sample_seed;
    return make_lattice_specimen(geometry, lo, in.material);
  }

  void start(engine::Simulation& sim, const SpecimenFacts& specimen, RecordSink& sink) override {
    if (sim.grain_count() == 0) throw std::invalid_argument("tensile test: no grains");
    auto& s = s_;
    s.porosity = specimen.porosity;
    // the frame from the grains: centre, extents, mean grain diameter
    const auto& gp = sim.grain_positions();
    for (const auto& p : gp) {
      s.axis_x_m += p.x();
      s.axis_y_m += p.y();
    }
    s.axis_x_m /= static_cast<double>(gp.size());
    s.axis_y_m /= static_cast<double>(gp.size());
    double zmin = 1e300, zmax = -1e300, rmax = 0.0, ymin = 1e300, ymax = -1e300;
    const auto& sp = sim.sphere_positions();
    const auto& sr = sim.sphere_radii();
    for (std::size_t i = 0; i < sp.size(); ++i) {
      zmin = std::min(zmin, sp[i].z() - sr[i]);
      zmax = std::max(zmax, sp[i].z() + sr[i]);
      ymin = std::min(ymin, sp[i].y() - sr[i]);
      ymax = std::max(ymax, sp[i].y() + sr[i]);
      rmax = std::max(rmax, std::hypot(sp[i].x() - s.axis_x_m, sp[i].y() - s.axis_y_m) + sr[i]);
    }
    const double rho = sim.material().grain_density_kg_m3;
    double dsum = 0.0;
    for (const double m : sim.grain_masses()) dsum += 2.0 * std::cbrt(3.0 * m / (4.0 * kPi * rho));
    s.mean_grain_diameter_m = dsum / static_cast<double>(sim.grain_count());
    s.centre_z_m = 0.5 * (zmin + zmax);
    s.length_m = zmax - zmin;
    if (o_.kind == TensileKind::Brazilian) {
      // the nominal disc when the specimen has one (ISRM: D and t of the specimen)
      const auto* disc = dynamic_cast<const sample::BrazilianDisc*>(specimen.geometry);
      const double d = disc ? disc->dimensions().diameter_m : s.length_m;
      s.thickness_m = disc ? disc->dimensions().thickness_m : ymax - ymin;
      s.radius_m = 0.5 * d;
      s.stress_per_load = 2.0 / (kPi * d * s.thickness_m);
      if (o_.curved_jaws) {
        // two cylinders of radius 1.5 R about axes parallel to the disc's (y), each touching
        // the outermost sphere at its end of the loaded diameter: the jaw's arc is the part
        // of the cylinder near that end (the rest of the circle stays clear of the disc, whose
        // far points lie within 0.5 R of the axis); a jaw closes by shrinking its radius
        const double rj = kJawRadiusOverDiscRadius * s.radius_m;
        for (const bool upper : {false, true}) {
          model::CylinderWall jaw;
          jaw.name = upper ? "top_jaw" : "bottom_jaw";
          jaw.axis = Vec3::UnitY();
          // (the axial position only places the drawn jaw: it spans the disc's thickness)
          jaw.axis_point =
              Vec3(s.axis_x_m, s.axis_y_m - 0.5 * s.thickness_m, upper ? zmax - rj : zmin + rj);
          jaw.height_m = s.thickness_m;
          jaw.friction_coefficient = o_.platen_friction_coefficient;
          double reach = rj;
          for (std::size_t i = 0; i < sp.size(); ++i)
            reach = std::max(
                reach,
                std::hypot(sp[i].x() - jaw.axis_point.x(), sp[i].z() - jaw.axis_point.z()) + sr[i]);
          jaw.radius_m = reach;
          (upper ? s.top : s.bottom) = sim.add_cylinder_wall(jaw);
        }
      } else {
        model::PlaneWall bottom, top;
        bottom.name = "bottom_platen";
        bottom.point = Vec3(s.axis_x_m, s.axis_y_m, zmin);
        bottom.normal = Vec3::UnitZ();
        bottom.friction_coefficient = o_.platen_friction_coefficient;
        top.name = "top_platen";
        top.point = Vec3(s.axis_x_m, s.axis_y_m, zmax);
        top.normal = -Vec3::UnitZ();
        top.friction_coefficient = o_.platen_friction_coefficient;
        s.bottom = sim.add_plane_wall(bottom);
        s.top = sim.add_plane_wall(top);
      }
    } else {
      const auto* cyl = dynamic_cast<const sample::CylinderSpecimen*>(specimen.geometry);
      s.radius_m = cyl ? cyl->radius_m() : rmax;
      s.thickness_m = 2.0 * s.radius_m;
      s.stress_per_load = 1.0 / (kPi * s.radius_m * s.radius_m);
      // the grips: the grains within grip_layer_diameters of either end
      const double layer = o_.grip_layer_diameters * s.mean_grain_diameter_m;
      for (std::size_t g = 0; g < sim.grain_count(); ++g) {
        const double z = gp[g].z();
        if (z < zmin + layer) {
          sim.set_grain_fixed(g, true);
          ++s.gripped_bottom;
        } else if (z > zmax - layer) {
          sim.set_grain_fixed(g, true);
          ++s.gripped_top;
        }
      }
      if (s.gripped_bottom == 0 || s.gripped_top == 0 ||
          s.gripped_bottom + s.gripped_top >= sim.grain_count())
        throw InputError(fmt::format(
            "direct tension: test.grip_layer_diameters = {:g} grips {} + {} of {} grains; "
            "both grips need grains and some must stay free",
            o_.grip_layer_diameters, s.gripped_bottom, s.gripped_top, sim.grain_count()));
    }
    sim.step();  // fixes the time step (grains at rest)
    // the rate, as the compression tests choose it (compression.hpp)
    const auto& m = sim.material();
    const double p_ref = m.bond_normal_strength_mean_pa / 3.0;
    s.rate_inertial_limit_per_s = measure::strain_rate_for_inertial_number(
        o_.max_inertial_number, s.mean_grain_diameter_m, m.grain_density_kg_m3, p_ref);
    const double wave_speed = std::sqrt(m.youngs_modulus_pa / m.bulk_density_kg_m3);
    const double strain_ref = m.bond_normal_strength_mean_pa / m.youngs_modulus_pa;
    s.rate_wave_limit_per_s = strain_ref / (o_.wave_transits_to_peak * s.length_m / wave_speed);
    s.strain_rate_per_s = o_.strain_rate_per_s > 0
                              ? o_.strain_rate_per_s
                              : std::min(s.rate_inertial_limit_per_s, s.rate_wave_limit_per_s);
    const double steps_per_record =
        std::ceil(o_.record_every_strain / (s.strain_rate_per_s * sim.timestep()));
    if (!(steps_per_record <= 1e12))
      throw InputError(fmt::format(
          "the loading would take {:.3g} steps per curve record (rate {:.3g} /s, time step "
          "{:.3g} s): no run can finish that; raise the rate or the record interval",
          steps_per_record, s.strain_rate_per_s, sim.timestep()));
    s.steps_per_record = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(steps_per_record));
    s.grip_speed_m_s = s.strain_rate_per_s * s.length_m;
    if (o_.kind == TensileKind::Brazilian && o_.curved_jaws) {
      sim.cylinder_walls()[s.top].radial_velocity_m_s = -0.5 * s.grip_speed_m_s;
      sim.cylinder_walls()[s.bottom].radial_velocity_m_s = -0.5 * s.grip_speed_m_s;
    } else if (o_.kind == TensileKind::Brazilian) {
      sim.plane_walls()[s.top].velocity = Vec3(0, 0, -0.5 * s.grip_speed_m_s);
      sim.plane_walls()[s.bottom].velocity = Vec3(0, 0, 0.5 * s.grip_speed_m_s);
    } else {
      for (std::size_t g = 0; g < sim.grain_count(); ++g) {
        if (!sim.grain_fixed_flags()[g]) continue;
        const double sign = sim.grain_positions()[g].z() > s.centre_z_m ? 1.0 : -1.0;
        sim.set_grain_velocity(g, Vec3(0, 0, sign * 0.5 * s.grip_speed_m_s));
      }
    }
    s.loading_start_step = sim.steps();
    s.loading_start_time_s = sim.time();
    s.reference_positions_by_id = measure::positions_by_id(sim);
    record(sim, sink);
  }

  bool advance(engine::Simulation& sim, std::uint64_t step_budget, RecordSink& sink) override {
    auto& s = s_;
    if (s.done) return false;
    const std::uint64_t loaded = sim.steps() - s.loading_start_step;
    std::uint64_t todo = s.steps_per_record - std::min(s.record_steps_done, s.steps_per_record);
    if (o_.max_steps > 0 && loaded + todo >= o_.max_steps)
      todo = o_.max_steps > loaded ? o_.max_steps - loaded : 0;
    const std::uint64_t now = std::min(todo, std::max<std::uint64_t>(step_budget, 1));
    sim.run(now);
    s.record_steps_done += now;
    if (now < todo) return true;
    s.record_steps_done = 0;
    record(sim, sink);
    const auto& row = s.curve.back();
    const double stress = row[kStress] * 1e6;
    if (stress > o_.peak_guard_fraction * sim.material().bond_normal_strength_mean_pa)
      s.stop_rule_armed = true;
    const double peak_strain = s.curve[s.peak_index][kStrain];
    if (s.stop_rule_armed && stress < o_.stop_stress_fraction * s.peak_stress_pa)
      s.stop_reason =
          fmt::format("tensile stress fell to {:.0f} % of its peak", 100 * o_.stop_stress_fraction);
    else if (row[kStrain] >= o_.max_strain)
      s.stop_reason = fmt::format("loading strain reached max_axial_strain = {}", o_.max_strain);
    else if (s.stop_rule_armed && o_.post_peak_strain > 0 &&
             row[kStrain] - peak_strain >= o_.post_peak_strain)
      s.stop_reason = fmt::format("loading strain {:.4f} past the peak (post_peak_axial_strain)",
                                  o_.post_peak_strain);
    else if (o_.max_steps > 0 && sim.steps() - s.loading_start_step >= o_.max_steps)
      s.stop_reason = fmt::format("max_steps = {} loading steps reached", o_.max_steps);
    if (s.stop_reason.empty()) return true;
    s.done = true;
    if (o_.kind == TensileKind::Brazilian && o_.curved_jaws) {
      sim.cylinder_walls()[s.top].radial_velocity_m_s = 0.0;
      sim.cylinder_walls()[s.bottom].radial_velocity_m_s = 0.0;
    } else if (o_.kind == TensileKind::Brazilian) {
      sim.plane_walls()[s.top].velocity.setZero();
      sim.plane_walls()[s.bottom].velocity.setZero();
    } else {
      for (std::size_t g = 0; g < sim.grain_count(); ++g)
        if (sim.grain_fixed_flags()[g]) sim.set_grain_velocity(g, Vec3::Zero());
    }
    return false;
  }

  void archive(io::ArchiveWriter& ar) override { s_.archive(ar); }
  void archive(io::ArchiveReader& ar) override {
    s_.archive(ar);
    const std::string& what = ar.what();
    if (s_.curve.empty() || s_.peak_index >= s_.curve.size() || s_.steps_per_record == 0)
      throw InputError(fmt::format("{} is inconsistent: curve bookkeeping", what));
    for (const auto& r : s_.curve)
      if (r.size() != kColumns)
        throw InputError(fmt::format("{} is inconsistent: a curve row", what));
    for (const auto& r : s_.centre)
      if (r.size() != kCentre)
        throw InputError(fmt::format("{} is inconsistent: a centre sample", what));
  }
  void check_resumed(const engine::Simulation& sim, const std::string& source) const override {
    if (o_.kind == TensileKind::Brazilian &&
        std::max(s_.top, s_.bottom) >=
            (o_.curved_jaws ? sim.cylinder_walls().size() : sim.plane_walls().size()))
      throw InputError(
          fmt::format("{}: the lab-test state names walls the engine state does not have", source));
    if (o_.kind == TensileKind::DirectTension) {
      std::uint64_t fixed = 0;
      for (const auto f : sim.grain_fixed_flags()) fixed += f ? 1 : 0;
      if (fixed != s_.gripped_bottom + s_.gripped_top)
        throw InputError(
            fmt::format("{}: the lab-test state grips {} grains, the engine state has {} fixed",
                        source, s_.gripped_bottom + s_.gripped_top, fixed));
    }
  }

  std::vector<std::string> curve_columns() const override { return tensile_columns(); }
  std::vector<std::vector<double>> curve_rows() const override { return s_.curve; }
  std::string progress(const engine::Simulation& sim, double steps_per_s) const override {
    const auto& row = s_.curve.back();
    // a peak near σ̄c/(4E) of loading strain, then a little post-peak
    const double strain_ref =
        0.25 * material_.bond_normal_strength_mean_pa / material_.youngs_modulus_pa;
    const double end = std::max(1.5 * strain_ref, 1.2 * row[kStrain]);
    const double strain_per_s =
        steps_per_s > 0 ? steps_per_s * s_.strain_rate_per_s * sim.timestep() : 0.0;
    const double left = strain_per_s > 0 ? std::max(0.0, end - row[kStrain]) / strain_per_s : -1.0;
    return fmt::format(
        "strain {:.4f} %  load {:.4g} kN  tensile stress {:.2f} MPa (peak {:.2f})  cracks "
        "{:.0f}T/{:.0f}S  {:.3g} steps/s  ~{} left",
        100 * row[kStrain], row[kLoad] * 1e-3, row[kStress], s_.peak_stress_pa * 1e-6,
        row[kCracksTensile], row[kCracksShear], steps_per_s, format_duration(left));
  }
  double loading_start_time_s() const override { return s_.loading_start_time_s; }
  double expected_loading_steps(const engine::Simulation& sim) const override {
    const double strain_ref =
        0.25 * material_.bond_normal_strength_mean_pa / material_.youngs_modulus_pa;
    return 1.5 * strain_ref / (s_.strain_rate_per_s * sim.timestep());
  }
  const std::vector<Vec3>& reference_positions_by_id() const override {
    return s_.reference_positions_by_id;
  }
  double wall_half_size_m() const override { return 1.2 * s_.radius_m; }

  LabTestReport summarize(const engine::Simulation& sim, const SummaryInputs& si) override;

 private:
  /// The load now: the platens' mean force (brazilian) or the grips' mean pull.
  double load_n(const engine::Simulation& sim) const {
    // the jaws: the load along the loaded diameter (z), not the radial sum
    if (o_.kind == TensileKind::Brazilian && o_.curved_jaws)
      return 0.5 * (sim.cylinder_wall_force(s_.top).z() - sim.cylinder_wall_force(s_.bottom).z());
    if (o_.kind == TensileKind::Brazilian)
      return 0.5 * (sim.plane_walls()[s_.top].normal_force() +
                    sim.plane_walls()[s_.bottom].normal_force());
    double top = 0.0, bottom = 0.0;
    const auto& f = sim.grain_forces();
    const auto& fixed = sim.grain_fixed_flags();
    for (std::size_t g = 0; g < sim.grain_count(); ++g) {
      if (!fixed[g]) continue;
      if (sim.grain_positions()[g].z() > s_.centre_z_m)
        top -= f[g].z();  // the specimen pulls the top grip down
      else
        bottom += f[g].z();
    }
    return 0.5 * (top + bottom);
  }
  /// The grips' or platens' approach/separation since loading began.
  double displacement_m(const engine::Simulation& sim) const {
    return s_.grip_speed_m_s * (sim.time() - s_.loading_start_time_s);
  }

  void record(const engine::Simulation& sim, RecordSink& sink) {
    auto& s = s_;
    const double load = load_n(sim);
    const double stress = load * s.stress_per_load;
    const double u = displacement_m(sim);
    s.curve.push_back(
        {sim.time() - s.loading_start_time_s, static_cast<double>(sim.steps()), u, u / s.length_m,
         load, stress * 1e-6, static_cast<double>(sim.cracks_of_mode(engine::CrackMode::Tensile)),
         static_cast<double>(sim.cracks_of_mode(engine::CrackMode::Shear)), sim.kinetic_energy()});
    if (s.curve.size() == 1 || stress > s.peak_stress_pa) {
      s.peak_stress_pa = stress;
      s.peak_index = s.curve.size() - 1;
      if (o_.kind == TensileKind::Brazilian && load > 0) sample_centre(sim, load);
    }
    sink.record(sim, s.curve.back(), u / s.length_m);
  }

  /// The centre check's sample at this load (tensile.hpp).
  void sample_centre(const engine::Simulation& sim, double load) {
    auto& s = s_;
    const double rc = std::max(o_.centre_radius_fraction * s.radius_m, 1e-300);
    const auto stresses = measure::grain_stresses(sim, s.porosity);
    double sxx = 0, szz = 0, exx = 0, ezz = 0;
    std::size_t n = 0;
    const double d = 2.0 * s.radius_m;
    for (std::size_t g = 0; g < sim.grain_count(); ++g) {
      const Vec3& p = sim.grain_positions()[g];
      const double x = p.x() - s.axis_x_m, z = p.z() - s.centre_z_m;
      if (x * x + z * z > rc * rc) continue;
      // Love–Weber is compression positive; the elastic solution tension positive
      sxx -= stresses[g](0, 0);
      szz -= stresses[g](2, 2);
      const auto e = diametral_disc_stress(load, d, s.thickness_m, x, z);
      exx += e.xx;
      ezz += e.zz;
      ++n;
    }
    if (n == 0) return;
    const double k = 1.0 / static_cast<double>(n);
    s.centre.push_back({load, static_cast<double>(n), sxx * k, szz * k, exx * k, ezz * k});
  }

  TensileOptions o_;
  model::Material material_;
  sample::BrazilianDiscDimensions disc_;
  TensileState s_;
};

LabTestReport TensileLabTest::summarize(const engine::Simulation& sim, const SummaryInputs& si) {
  const auto& s = s_;
  const auto& peak = s.curve[s.peak_index];
  const auto& last = s.curve.back();
  const bool brazilian = o_.kind == TensileKind::Brazilian;
  std::vector<std::string> notes;
  nlohmann::json results;
  const bool peak_reached =
      s.peak_index + 1 < s.curve.size() &&
      (last[kStress] < o_.stop_stress_fraction * peak[kStress] ||
       (o_.post_peak_strain > 0 && last[kStrain] - peak[kStrain] >= o_.post_peak_strain));
  results["tensile_strength_mpa"] = peak[kStress];
  results["peak_load_n"] = peak[kLoad];
  results["strain_at_peak"] = peak[kStrain];
  results["displacement_at_peak_m"] = peak[kDisplacement];
  results["peak_reached"] = peak_reached;
  results["stop_reason"] = s.stop_reason;
  if (!peak_reached)
    notes.push_back(fmt::format(
        "no peak: the stress was still rising when the run stopped ({}); the strength is the "
        "last recorded stress, a lower bound",
        s.stop_reason));
  const auto count = [](double v) { return static_cast<std::uint64_t>(v); };
  results["cracks_tensile"] = count(last[kCracksTensile]);
  results["cracks_shear"] = count(last[kCracksShear]);
  results["cracks_total"] = count(last[kCracksTensile] + last[kCracksShear]);
  results["cracks_tensile_at_peak"] = count(peak[kCracksTensile]);
  results["cracks_shear_at_peak"] = count(peak[kCracksShear]);
  // secant stiffness at half the peak: stress over strain
  for (const auto& r : s.curve) {
    if (r[kStress] >= 0.5 * peak[kStress] && r[kStrain] > 0) {
      results["secant_modulus_half_peak_gpa"] = r[kStress] * 1e-3 / r[kStrain];
      break;
    }
  }

  // where the cracks are: the loaded diameter's band (brazilian) or along the length
  std::vector<Vec3> cracks;
  for (const auto& c : sim.cracks())
    if (c.time_s >= s.loading_start_time_s) cracks.push_back(c.position);
  if (brazilian) {
    const double band = std::max(0.1 * 2.0 * s.radius_m, 2.0 * s.mean_grain_diameter_m);
    std::size_t in_band = 0, central = 0, upper = 0, lower = 0;
    for (const auto& p : cracks) {
      const double x = p.x() - s.axis_x_m, z = p.z() - s.centre_z_m;
      if (std::fabs(x) > band) continue;
      ++in_band;
      if (std::fabs(z) < s.radius_m / 3.0) ++central;
      if (z > s.radius_m / 3.0) ++upper;
      if (z < -s.radius_m / 3.0) ++lower;
    }
    const double fraction =
        cracks.empty() ? 0.0 : static_cast<double>(in_band) / static_cast<double>(cracks.size());
    // the first tenth of the cracks (at least 10): where the fracture began
    const std::size_t first =
        std::min(cracks.size(), std::max<std::size_t>(10, cracks.size() / 10));
    double first_x = 0, first_z = 0;
    for (std::size_t i = 0; i < first; ++i) {
      first_x += std::fabs(cracks[i].x() - s.axis_x_m);
      first_z += std::fabs(cracks[i].z() - s.centre_z_m);
    }
    if (first > 0) {
      first_x /= static_cast<double>(first) * s.radius_m;
      first_z /= static_cast<double>(first) * s.radius_m;
    }
    const bool diametral = fraction >= 0.5 && central > 0 && upper > 0 && lower > 0;
    results["central_diametral_crack"] = diametral;
    results["crack_pattern"] = {
        {"band_half_width_m", band},
        {"cracks", cracks.size()},
        {"in_band", in_band},
        {"in_band_fraction", fraction},
        {"in_band_fraction_if_uniform", 2.0 * band / (kPi * s.radius_m) * 2.0},
        {"in_band_central_third", central},
        {"in_band_upper_third", upper},
        {"in_band_lower_third", lower},
        {"first_cracks", first},
        {"first_cracks_mean_abs_x_over_r", first_x},
        {"first_cracks_mean_abs_z_over_r", first_z},
        {"rule",
         "central diametral crack: at least half the loading cracks within the band about the "
         "loaded diameter, with cracks of the band in its central third and in both outer "
         "thirds"}};
    // the centre check at the sample nearest half the peak load
    if (!s.centre.empty()) {
      std::size_t best = 0;
      for (std::size_t i = 0; i < s.centre.size(); ++i)
        if (std::fabs(s.centre[i][kCLoad] - 0.5 * peak[kLoad]) <
            std::fabs(s.centre[best][kCLoad] - 0.5 * peak[kLoad]))
          best = i;
      const auto& c = s.centre[best];
      const double p = c[kCLoad];
      const double unit = p / (kPi * 2.0 * s.radius_m * s.thickness_m);  // P/(πDt)
      results["centre_stress_check"] = {
          {"load_n", p},
          {"load_fraction_of_peak", p / peak[kLoad]},
          {"grains", c[kCGrains]},
          {"region_radius_m", o_.centre_radius_fraction * s.radius_m},
          {"horizontal_stress_mpa", c[kCxx] * 1e-6},
          {"vertical_stress_mpa", c[kCzz] * 1e-6},
          {"point_solution_horizontal_mpa", 2.0 * unit * 1e-6},
          {"point_solution_vertical_mpa", -6.0 * unit * 1e-6},
          {"averaged_solution_horizontal_mpa", c[kCxxElastic] * 1e-6},
          {"averaged_solution_vertical_mpa", c[kCzzElastic] * 1e-6},
          {"horizontal_over_2P_piDt", c[kCxx] / (2.0 * unit)},
          {"vertical_over_minus_6P_piDt", c[kCzz] / (-6.0 * unit)},
          {"horizontal_over_averaged_solution", c[kCxx] / c[kCxxElastic]},
          {"vertical_over_averaged_solution", c[kCzz] / c[kCzzElastic]},
          {"quantity",
           "mean Love-Weber stress (tension positive) of the grains within region_radius_m "
           "of the disc centre against the point-load disc solution at the centre (2P/(pi D "
           "t), -6P/(pi D t)) and averaged over the same grains"}};
    }
  } else {
    // direct tension: where along the length the cracks are (grips at both ends)
    std::size_t near_grips = 0;
    const double layer = (o_.grip_layer_diameters + 2.0) * s.mean_grain_diameter_m;
    for (const auto& p : cracks)
      if (std::fabs(p.z() - s.centre_z_m) > 0.5 * s.length_m - layer) ++near_grips;
    results["gripped_grains"] = {{"bottom", s.gripped_bottom}, {"top", s.gripped_top}};
    results["cracks_near_grips_fraction"] =
        cracks.empty() ? 0.0 : static_cast<double>(near_grips) / static_cast<double>(cracks.size());
    std::vector<double> z;
    for (const auto& p : cracks) z.push_back(p.z() - s.centre_z_m);
    if (!z.empty()) {
      std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
      results["cracks_median_height_from_centre_m"] = z[z.size() / 2];
    }
  }
  const double inertial =
      measure::inertial_number(s.strain_rate_per_s, s.mean_grain_diameter_m,
                               material_.grain_density_kg_m3, std::max(peak[kStress] * 1e6, 1.0));
  if (inertial > 1e-3)
    notes.push_back(
        fmt::format("inertial number at the peak {:.3g} exceeds 1e-3: not quasi-static", inertial));

  // plots
  std::vector<std::string> plots;
  if (si.plots) {
    try {
      if (!report::gnuplot_available())
        throw std::runtime_error("gnuplot with the pngcairo terminal was not found");
      std::vector<double> u, load, ct, cs, strain, stress;
      for (const auto& r : s.curve) {
        u.push_back(r[kDisplacement] * 1e3);
        load.push_back(r[kLoad] * 1e-3);
        ct.push_back(r[kCracksTensile]);
        cs.push_back(r[kCracksShear]);
        strain.push_back(100 * r[kStrain]);
        stress.push_back(r[kStress]);
      }
      const std::string what = brazilian ? "Brazilian disc" : "direct tension";
      const fs::path dir = si.out_dir / "plots";
      report::plot_curves(dir / "load_displacement.png", "Load - displacement (" + what + ")",
                          brazilian ? "platen approach (mm)" : "grip separation (mm)", "load (kN)",
                          {{"simulation", u, load, "lines lw 2"}});
      report::plot_curves(dir / "tensile_stress.png", "Tensile stress (" + what + ")",
                          "loading strain (%)", brazilian ? "2P/(pi D t) (MPa)" : "F/A (MPa)",
                          {{"simulation", strain, stress, "lines lw 2"}});
      report::plot_curves(
          dir / "cracks.png", "Micro-cracks (" + what + ")", "loading strain (%)", "cracks",
          {{"tensile", strain, ct, "lines lw 2"}, {"shear", strain, cs, "lines lw 2"}});
      plots = {"plots/load_displacement.png", "plots/tensile_stress.png", "plots/cracks.png"};
    } catch (const std::runtime_error& e) {
      notes.push_back(std::string("plots skipped: ") + e.what());
    }
  }

  LabTestReport r;
  r.test = {{"type", to_string(o_.kind)}, {"stop_stress_fraction", o_.stop_stress_fraction}};
  if (brazilian) {
    r.test["platens"] = o_.curved_jaws ? "curved_jaws" : "flat";
    if (o_.curved_jaws) r.test["jaw_radius_m"] = kJawRadiusOverDiscRadius * s.radius_m;
    r.test["platen_friction_coefficient"] = o_.platen_friction_coefficient;
  } else {
    r.test["grip_layer_diameters"] = o_.grip_layer_diameters;
  }
  r.results = results;
  r.headline = fmt::format("tensile strength {} MPa at loading strain {}, peak load {} N{}",
                           headline_number(results, "tensile_strength_mpa", "{:.2f}"),
                           headline_number(results, "strain_at_peak", "{:.5f}"),
                           headline_number(results, "peak_load_n", "{:.1f}"),
                           brazilian ? (results.value("central_diametral_crack", false)
                                            ? ", central diametral crack"
                                            : ", not a central diametral crack")
                                     : "");
  r.specimen = {{"mean_grain_diameter_m", s.mean_grain_diameter_m},
                {"loaded_length_m", s.length_m},
                {"diameter_m", 2.0 * s.radius_m}};
  if (brazilian) r.specimen["thickness_m"] = s.thickness_m;
  r.numerics = {{"loading_steps", sim.steps() - s.loading_start_step},
                {"axial_strain_rate_per_s", s.strain_rate_per_s},
                {"strain_rate_inertial_limit_per_s", s.rate_inertial_limit_per_s},
                {"strain_rate_wave_limit_per_s", s.rate_wave_limit_per_s},
                {"grip_speed_m_s", s.grip_speed_m_s},
                {"steps_per_record", s.steps_per_record},
                {"inertial_number", inertial}};
  r.notes = notes;
  r.plots = plots;
  return r;
}

io::KeySpec fkey(const char* name, double def, double lo, bool lo_ex, double hi, const char* desc) {
  return io::float_key(name, def, lo, lo_ex, hi, false, desc);
}

std::vector<io::KeySpec> tensile_keys() {
  const TensileOptions d;
  return {
      fkey("grip_layer_diameters", d.grip_layer_diameters, 0.0, true, 100.0,
           "direct_tension: the grains within this many mean grain diameters of either end "
           "are gripped (kinematic, their bonds never deform)"),
      fkey("centre_radius_fraction", d.centre_radius_fraction, 0.0, true, 1.0,
           "brazilian: the centre stress check averages the grains within this fraction of "
           "the disc radius from its centre"),
      io::string_key("platen_shape", "flat", {"flat", "curved_jaws"},
                     "brazilian: flat rigid platens, or the ISRM (1978) curved jaws of arc "
                     "radius 1.5 R"),
  };
}

std::unique_ptr<LabTest> parse_tensile(const io::Config& cfg, const RunInputs& in,
                                       TensileKind kind) {
  const auto& t = cfg.section("test");
  TensileOptions o;
  o.kind = kind;
  if (t.get_float("confining_pressure_mpa") != 0)
    throw InputError(fmt::format(
        "{}: test.confining_pressure_mpa = {} with test.type = \"{}\": the tensile tests have no "
        "confinement (set the pressure to 0)",
        t.origin("confining_pressure_mpa"), t.get_float("confining_pressure_mpa"),
        to_string(kind)));
  if (t.get_bool("skeleton"))
    throw InputError(fmt::format("{}: test.skeleton = true needs test.type = \"triaxial\"",
                                 t.origin("skeleton")));
  o.strain_rate_per_s = t.get_float("axial_strain_rate_per_s");
  if (o.strain_rate_per_s > 0 && o.strain_rate_per_s < 1e-6)
    throw InputError(fmt::format(
        "{}: test.axial_strain_rate_per_s = {:g} is out of range (allowed: 0 for the automatic "
        "rate, or 1e-06 to 1e4 /s)",
        t.origin("axial_strain_rate_per_s"), o.strain_rate_per_s));
  o.max_inertial_number = t.get_float("max_inertial_number");
  o.wave_transits_to_peak = t.get_float("wave_transits_to_peak");
  o.stop_stress_fraction = t.get_float("stop_stress_fraction");
  o.peak_guard_fraction = t.get_float("peak_guard_fraction");
  o.max_strain = t.get_float("max_axial_strain");
  o.post_peak_strain = t.get_float("post_peak_axial_strain");
  o.record_every_strain = t.get_float("record_every_axial_strain");
  o.max_steps = static_cast<std::uint64_t>(t.get_int("max_steps"));
  o.platen_friction_coefficient = t.get_float("platen_friction_coefficient");
  o.grip_layer_diameters = t.get_float("grip_layer_diameters");
  o.centre_radius_fraction = t.get_float("centre_radius_fraction");
  o.curved_jaws = t.get_string("platen_shape") == "curved_jaws";
  if (kind != TensileKind::Brazilian && t.given("platen_shape"))
    throw InputError(fmt::format(
        "{}: test.platen_shape = \"{}\" with test.type = \"{}\": the platen shape is the "
        "Brazilian test's (allowed with test.type = \"brazilian\")",
        t.origin("platen_shape"), t.get_string("platen_shape"), to_string(kind)));
  // the disc: sample.diameter_mm and thickness_mm (the builder's reading, sample_config.cpp)
  sample::BrazilianDiscDimensions disc;
  disc.diameter_m = in.sample_diameter_m;
  if (cfg.has_section("sample") && cfg.section("sample").has("thickness_mm"))
    disc.thickness_m = cfg.section("sample").get_float("thickness_mm") * 1e-3;
  return std::make_unique<TensileLabTest>(o, in, disc);
}

}  // namespace

DiscStress diametral_disc_stress(double load_n, double diameter_m, double thickness_m, double x_m,
                                 double z_m) {
  const double r = 0.5 * diameter_m;
  const double a = r - z_m, b = r + z_m;  // distances along z to the top and bottom loads
  const double r1 = x_m * x_m + a * a, r2 = x_m * x_m + b * b;
  const double r1_4 = r1 * r1, r2_4 = r2 * r2;
  const double k = 2.0 * load_n / (kPi * thickness_m);
  DiscStress s;
  s.xx = -k * (x_m * x_m * a / r1_4 + x_m * x_m * b / r2_4 - 1.0 / diameter_m);
  s.zz = -k * (a * a * a / r1_4 + b * b * b / r2_4 - 1.0 / diameter_m);
  s.xz = k * (x_m * a * a / r1_4 - x_m * b * b / r2_4);
  return s;
}

LabTestType brazilian_lab_test() {
  LabTestType row;
  row.type = "brazilian";
  row.description = "Brazilian disc: diametral compression between flat rigid platens";
  row.specimen_geometry = "brazilian";
  row.test_keys = tensile_keys;
  row.parse = [](const io::Config& cfg, const RunInputs& in) {
    return parse_tensile(cfg, in, TensileKind::Brazilian);
  };
  return row;
}

LabTestType direct_tension_lab_test() {
  LabTestType row;
  row.type = "direct_tension";
  row.description = "direct tension: the cylinder's end layers gripped and pulled apart";
  row.specimen_geometry = "cylinder";
  row.test_keys = tensile_keys;
  row.parse = [](const io::Config& cfg, const RunInputs& in) {
    return parse_tensile(cfg, in, TensileKind::DirectTension);
  };
  return row;
}

}  // namespace arenite::lab_tests
