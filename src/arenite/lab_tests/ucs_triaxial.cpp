// lab_tests/ucs_triaxial.cpp — see ucs_triaxial.hpp.
#include "arenite/lab_tests/ucs_triaxial.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab/isrm.hpp"
#include "arenite/lab_tests/lattice_cylinder.hpp"
#include "arenite/measure/failure_plane.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/measure/localisation.hpp"
#include "arenite/report/gnuplot.hpp"
#include "arenite/report/lab_test_plots.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;

namespace {

/// The slowest explicit loading rate: at 1e-6 /s a 1 % strain takes 1e4 s of simulated
/// time, some 1e12 steps of a sandstone's time step, already far beyond any run.
constexpr double kMinAxialStrainRatePerS = 1e-6;

/// The run schema's float keys: inclusive maximum.
io::KeySpec fkey(const char* name, double def, double lo, bool lo_ex, std::optional<double> hi,
                 const char* desc) {
  return io::float_key(name, def, lo, lo_ex, hi, false, desc);
}

std::vector<io::KeySpec> compression_keys() {
  const CompressionTestOptions d;
  return {
      fkey("confining_pressure_mpa", 0.0, 0.0, false, 1000.0,
           "sigma3, MPa (0 for UCS, > 0 for triaxial)"),
      io::string_key("confinement", "membrane", {"membrane", "servo_cylinder"},
                     "how sigma3 is applied in a triaxial test"),
      fkey("axial_strain_rate_per_s", 0.0, 0.0, false, 1e4,
           "numerical axial strain rate, 1/s (0 = automatic)"),
      fkey("max_inertial_number", d.max_inertial_number, 0.0, true, 1e-2,
           "automatic rate: I = rate*d*sqrt(rho/p_ref) at most this"),
      fkey("wave_transits_to_peak", d.wave_transits_to_peak, 1.0, false, 1e6,
           "automatic rate: elastic-wave transits of the height to reach sigma_c/E"),
      fkey("stop_stress_fraction", d.stop_stress_fraction, 0.0, true, 1.0,
           "stop when the (deviator) stress falls to this fraction of the peak"),
      fkey("peak_guard_fraction", d.peak_guard_fraction, 0.0, false, 1.0,
           "stress-drop rule armed once the peak exceeds this fraction of the mean bond strength"),
      fkey("max_axial_strain", d.max_axial_strain, 0.0, true, 0.5, "stop at this axial strain"),
      fkey("post_peak_axial_strain", d.post_peak_axial_strain, 0.0, false, 0.5,
           "stop this far in axial strain past the peak (0 = off)"),
      fkey("record_every_axial_strain", d.record_every_axial_strain, 0.0, true, 0.01,
           "curve.csv row every this much axial strain"),
      io::integer_key("max_steps", 0, 0, 1e15, "cap on loading steps (0 = none)"),
      fkey(
          "consolidation_tolerance", d.consolidation_tolerance, 0.0, true, 0.5,
          "consolidation done when platen and lateral stresses are within this fraction of sigma3"),
      io::integer_key("max_consolidation_steps",
                      static_cast<std::int64_t>(d.max_consolidation_steps), 200, 1e12,
                      "consolidation step cap"),
      io::integer_key("membrane_update_steps", d.membrane_update_steps, 1, 1e6,
                      "membrane forces recomputed every N steps"),
      fkey("membrane_cell_diameters", d.membrane_cell_diameters, 0.0, true, 20.0,
           "membrane cell size in mean grain diameters"),
      fkey("platen_friction_coefficient", d.platen_friction_coefficient, 0.0, false, 10.0,
           "grain-platen friction"),
      fkey("gauge_half_height_fraction", d.gauge_half_height_fraction, 0.0, true, 0.5,
           "lateral gauge band: +/- this fraction of the height about mid-height"),
      io::bool_key("skeleton", d.skeleton,
                   "triaxial: the uncemented-skeleton check (consolidate, remove every bond, "
                   "consolidate again, load; reports the mobilised friction angle)"),
  };
}

static_assert(sizeof(SpecimenFrame) == 8 * sizeof(double),
              "SpecimenFrame changed: update run_state.cpp");
static_assert(sizeof(MembraneState) == 9 * 8, "MembraneState changed: update run_state.cpp");
static_assert(sizeof(measure::CurvePoint) == 11 * 8, "CurvePoint changed: update run_state.cpp");

template <class Ar>
void visit(Ar& ar, SpecimenFrame& f) {
  ar(f.axis_x_m);
  ar(f.axis_y_m);
  ar(f.radius_m);
  ar(f.bottom_z_m);
  ar(f.top_z_m);
  ar(f.area_m2);
  ar(f.mean_grain_diameter_m);
  ar(f.porosity);
}
template <class Ar>
void visit(Ar& ar, MembraneState& m) {
  ar(m.pressure_pa);
  ar(m.cell_size_m);
  ar(m.axis_x);
  ar(m.axis_y);
  ar(m.updates);
  ar(m.loaded_grains);
  ar(m.total_radial_force_n);
  ar(m.lateral_area_m2);
  ar(m.outer_radius_m);
}
template <class Ar>
void visit(Ar& ar, measure::CurvePoint& p) {
  ar(p.time_s);
  ar(p.step);
  ar(p.axial_strain);
  ar(p.lateral_strain);
  ar(p.volumetric_strain);
  ar(p.axial_stress_pa);
  ar(p.confining_stress_pa);
  ar(p.deviator_stress_pa);
  ar(p.cracks_tensile);
  ar(p.cracks_shear);
  ar(p.kinetic_energy_j);
}
template <class Ar>
void visit(Ar& ar, CompressionTestState& s) {
  ar(s.phase);
  visit(ar, s.frame);
  ar(s.top_platen);
  ar(s.bottom_platen);
  ar(s.has_cylinder);
  ar(s.cylinder);
  visit(ar, s.membrane);
  s.gauge.archive(ar);
  ar(s.strain_rate_per_s);
  ar(s.strain_rate_inertial_limit_per_s);
  ar(s.strain_rate_wave_limit_per_s);
  ar(s.reference_pressure_pa);
  ar(s.inertial_number_reference);
  ar(s.platen_speed_m_s);
  ar(s.steps_per_record);
  ar(s.record_steps_done);
  ar(s.consolidation_steps);
  ar(s.consolidation_converged);
  ar(s.bonds_removed);
  ar(s.gap_at_loading_start_m);
  ar(s.loading_start_step);
  ar(s.loading_start_time_s);
  io::visit_vector(ar, s.curve, sizeof(measure::CurvePoint),
                   [&](measure::CurvePoint& p) { visit(ar, p); });
  ar(s.peak_index);
  ar(s.peak_deviator_pa);
  ar(s.stop_rule_armed);
  ar(s.stop_reason);
}
template <class Ar>
void visit(Ar& ar, measure::SectionSnapshot& s) {
  ar(s.label);
  ar(s.time_s);
  ar(s.axial_strain);
  ar(s.axial_stress_pa);
  ar(s.x_m);
  ar(s.z_m);
  ar(s.vx_m_s);
  ar(s.vz_m_s);
  ar(s.speed_m_s);
  ar(s.ux_m);
  ar(s.uz_m);
  ar(s.displacement_m);
}

/// Everything the compression test evolves: the controller state and the section
/// snapshots the plots draw.
struct CompressionRunState {
  CompressionTestState test;
  std::vector<Vec3> reference_positions_by_id;      ///< at the start of axial loading
  std::vector<measure::SectionSnapshot> snapshots;  ///< at new stress maxima, thinned
  std::vector<std::uint64_t> snapshot_curve_index;
  std::uint64_t snapshot_stride = 1, snapshot_counter = 0;
};

template <class Ar>
void visit(Ar& ar, CompressionRunState& r) {
  visit(ar, r.test);
  ar(r.reference_positions_by_id);
  io::visit_vector(ar, r.snapshots, 12 * 8, [&](auto& s) { visit(ar, s); });
  ar(r.snapshot_curve_index);
  ar(r.snapshot_stride);
  ar(r.snapshot_counter);
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 90) return fmt::format("{:.0f} s", s);
  if (s < 5400) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

nlohmann::json isrm_json(const lab::IsrmResult& r) {
  nlohmann::json j = {{"peak_axial_stress_mpa", r.peak_axial_stress_pa * 1e-6},
                      {"peak_deviator_stress_mpa", r.peak_deviator_stress_pa * 1e-6},
                      {"axial_strain_at_peak", r.axial_strain_at_peak},
                      {"lateral_strain_at_peak", r.lateral_strain_at_peak},
                      {"youngs_modulus_gpa", r.tangent_youngs_modulus_pa * 1e-9},
                      {"secant_youngs_modulus_gpa", r.secant_youngs_modulus_pa * 1e-9},
                      {"poisson_ratio", r.poisson_ratio},
                      {"max_volumetric_strain", r.max_volumetric_strain}};
  j["volumetric_reversal_stress_mpa"] =
      r.volumetric_reversal_stress_pa ? nlohmann::json(*r.volumetric_reversal_stress_pa * 1e-6)
                                      : nlohmann::json();
  j["volumetric_reversal_axial_strain"] = r.volumetric_reversal_axial_strain
                                              ? nlohmann::json(*r.volumetric_reversal_axial_strain)
                                              : nlohmann::json();
  j["post_peak_drop_fraction"] =
      r.post_peak_drop_fraction ? nlohmann::json(*r.post_peak_drop_fraction) : nlohmann::json();
  return j;
}

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> o(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) o[i] = v[i] * f;
  return o;
}

/// The failure plane from strain localisation (measure/localisation.hpp): D²min of the grain
/// centres between the start of axial loading and the end of the run, the band of large
/// D²min, its plane and the failure mode. Writes results.failure_plane_localisation_angle_deg,
/// results.failure_plane_localisation and results.failure_mode.
void add_localisation(const engine::Simulation& sim, const std::vector<Vec3>& reference_by_id,
                      double mean_grain_diameter_m, nlohmann::json& results) {
  measure::LocalisationOptions lo;
  lo.non_affine.neighbour_radius_m =
      measure::kNeighbourRadiusGrainDiameters * mean_grain_diameter_m;
  const auto current = measure::positions_by_id(sim);
  nlohmann::json j = {
      {"quantity",
       "non-affine squared displacement D2min (Falk & Langer 1998) of the grain centres from "
       "the start of axial loading to the end of the run; localised: ln(D2min per neighbour) above "
       "its median + 3 x 1.4826 MAD; band: RANSAC + IRLS plane through the localised grains "
       "(inlier "
       "distance the neighbour "
       "radius), enrichment = its share of the localised grains / its share of all grains"},
      {"neighbour_radius_m", lo.non_affine.neighbour_radius_m}};
  if (reference_by_id.size() != current.size() || !(lo.non_affine.neighbour_radius_m > 0)) {
    j["valid"] = false;
    j["note"] = fmt::format("no reference configuration ({} reference, {} current grains)",
                            reference_by_id.size(), current.size());
    results["failure_plane_localisation_angle_deg"] = nullptr;
    results["failure_plane_localisation"] = j;
    results["failure_mode"] = "none";
    return;
  }
  const auto L = measure::localise(reference_by_id, current, lo);
  auto band_json = [](const measure::Band& b) {
    const auto& p = b.plane;
    return nlohmann::json{{"valid", b.valid},
                          {"angle_deg", b.valid ? nlohmann::json(b.dip_deg) : nlohmann::json()},
                          {"dip_direction_deg", b.dip_direction_deg},
                          {"grains", b.grains},
                          {"share_of_localised", b.share},
                          {"share_of_specimen", b.specimen_share},
                          {"enrichment", b.enrichment},
                          {"thickness_m", b.thickness_m},
                          {"normal", {p.normal.x(), p.normal.y(), p.normal.z()}},
                          {"point_m", {p.point.x(), p.point.y(), p.point.z()}}};
  };
  j["valid"] = L.valid;
  j["banded"] = L.banded;
  j["note"] = L.note;
  j["grains"] = current.size();
  j["grains_measured"] = L.field.measured;
  j["grains_localised"] = L.localised.size();
  j["band_grains"] = L.band.grains;
  j["band_thickness_m"] = L.band.thickness_m;
  j["d2min_per_neighbour_median_m2"] = L.median_m2;
  j["d2min_per_neighbour_ln_mad"] = L.mad_ln;
  j["d2min_per_neighbour_threshold_m2"] = L.threshold_m2;
  j["band"] = band_json(L.band);
  j["second_band"] = band_json(L.second_band);
  j["mode_reason"] = L.mode_reason;
  // the angle only of a band that holds its grains (not of a diffuse cloud's best slab)
  results["failure_plane_localisation_angle_deg"] =
      L.valid && L.banded ? nlohmann::json(L.band.dip_deg) : nlohmann::json();
  results["failure_plane_localisation"] = j;
  results["failure_mode"] = L.failure_mode;
}

class CompressionLabTest final : public LabTest {
 public:
  CompressionLabTest(const CompressionTestOptions& o, const RunInputs& in)
      : o_(o),
        material_(in.material),
        lab_curve_(in.lab_curve),
        section_half_thickness_diameters_(in.output.section_half_thickness_diameters) {}

  std::unique_ptr<LabTest> clone() const override {
    return std::make_unique<CompressionLabTest>(*this);
  }
  std::string_view type() const override { return to_string(o_.kind); }
  std::string describe() const override {
    return o_.kind == TestKind::Ucs
               ? std::string("ucs test")
               : fmt::format("triaxial test at {:g} MPa", o_.confining_pressure_pa * 1e-6);
  }
  const CompressionTestOptions& options() const { return o_; }

  sample::Specimen make_specimen(const RunInputs& in) const override {
    return make_cylinder_specimen(in);
  }

  void start(engine::Simulation& sim, const SpecimenFacts& specimen, RecordSink& sink) override {
    rs_.test = start_compression_test(sim, o_, specimen.porosity);
    if (rs_.test.phase == TestPhase::Loading) {  // UCS: loading began inside start
      rs_.reference_positions_by_id = measure::positions_by_id(sim);
      on_record(sim, rs_.test.curve.front(), sink);
    }
  }

  bool advance(engine::Simulation& sim, std::uint64_t step_budget, RecordSink& sink) override {
    CompressionTestObserver obs;
    obs.on_loading_start = [&](const engine::Simulation& s, const CompressionTestState&) {
      rs_.reference_positions_by_id = measure::positions_by_id(s);
    };
    obs.on_record = [&](const engine::Simulation& s, const CompressionTestState&,
                        const measure::CurvePoint& p) { on_record(s, p, sink); };
    return advance_compression_test(sim, rs_.test, o_, obs, step_budget);
  }

  void archive(io::ArchiveWriter& ar) override { visit(ar, rs_); }
  void archive(io::ArchiveReader& ar) override {
    visit(ar, rs_);
    const std::string& what = ar.what();
    const auto& t = rs_.test;
    if (static_cast<unsigned>(t.phase) > static_cast<unsigned>(TestPhase::Done))
      throw InputError(
          fmt::format("{} is inconsistent: test phase {}", what, static_cast<unsigned>(t.phase)));
    if (t.curve.empty() && t.phase != TestPhase::Consolidation)
      throw InputError(fmt::format("{} is inconsistent: loading phase without curve points", what));
    if (!t.curve.empty() && t.peak_index >= t.curve.size())
      throw InputError(fmt::format("{} is inconsistent: peak index {} beyond {} curve points", what,
                                   t.peak_index, t.curve.size()));
    if (rs_.snapshot_curve_index.size() != rs_.snapshots.size() || rs_.snapshot_stride == 0)
      throw InputError(fmt::format("{} is inconsistent: snapshot bookkeeping", what));
  }
  void check_resumed(const engine::Simulation& sim, const std::string& source) const override {
    const auto& t = rs_.test;
    if (t.top_platen >= sim.plane_walls().size() || t.bottom_platen >= sim.plane_walls().size() ||
        (t.has_cylinder && t.cylinder >= sim.cylinder_walls().size()))
      throw InputError(
          fmt::format("{}: the lab-test state names walls the engine state does not have", source));
  }

  std::vector<std::string> curve_columns() const override { return measure::curve_columns(); }
  std::vector<std::vector<double>> curve_rows() const override {
    std::vector<std::vector<double>> rows;
    rows.reserve(rs_.test.curve.size());
    for (const auto& p : rs_.test.curve) rows.push_back(measure::curve_row(p));
    return rows;
  }
  std::string progress(const engine::Simulation& sim, double steps_per_s) const override {
    const auto& st = rs_.test;
    const double strain_ref = material_.bond_normal_strength_mean_pa / material_.youngs_modulus_pa;
    std::string line;
    if (st.phase == TestPhase::Consolidation) {
      line = fmt::format("consolidating to {:.1f} MPa: platen {:.2f} MPa, {} steps, {:.3g} steps/s",
                         o_.confining_pressure_pa * 1e-6,
                         sim.plane_walls()[st.top_platen].normal_force() / st.frame.area_m2 * 1e-6,
                         st.consolidation_steps, steps_per_s);
    } else {
      const auto& p = st.curve.back();
      // Time left: an estimate (before the peak: a peak near 1.6 σ̄c/E or 1.3 × the strain
      // so far, then the post-peak strain) and, while the stress still rises, the bound
      // set by max_axial_strain (a hardening triaxial runs to it).
      const double peak_strain = st.curve[st.peak_index].axial_strain;
      const bool past_peak = st.stop_rule_armed && p.deviator_stress_pa < st.peak_deviator_pa;
      const double post = o_.post_peak_axial_strain;
      const double expected_peak_strain =
          past_peak ? peak_strain : std::max(1.6 * strain_ref, 1.3 * p.axial_strain);
      const double end_strain =
          std::min(o_.max_axial_strain,
                   expected_peak_strain + (post > 0 ? post : 0.3 * expected_peak_strain));
      const double strain_per_s =
          steps_per_s > 0 ? steps_per_s * st.strain_rate_per_s * sim.timestep() : 0.0;
      auto time_to = [&](double strain) {
        return strain_per_s > 0 ? std::max(0.0, strain - p.axial_strain) / strain_per_s : -1.0;
      };
      std::string left = "~" + format_duration(time_to(end_strain)) + " left";
      if (!past_peak && o_.max_axial_strain > 1.2 * end_strain)
        left += " (at most " + format_duration(time_to(o_.max_axial_strain)) + ")";
      line = fmt::format(
          "strain {:.3f} %  stress {:.1f} MPa (peak {:.1f})  cracks {}T/{}S  {:.3g} steps/s  "
          "{}",
          100 * p.axial_strain, p.axial_stress_pa * 1e-6,
          (st.peak_deviator_pa + p.confining_stress_pa) * 1e-6, p.cracks_tensile, p.cracks_shear,
          steps_per_s, left);
    }
    return line;
  }
  double loading_start_time_s() const override { return rs_.test.loading_start_time_s; }
  double expected_loading_steps(const engine::Simulation& sim) const override {
    // a peak near 1.6 σ̄c/E of axial strain
    const double strain_ref = material_.bond_normal_strength_mean_pa / material_.youngs_modulus_pa;
    return 1.6 * strain_ref / (rs_.test.strain_rate_per_s * sim.timestep());
  }
  const std::vector<Vec3>& reference_positions_by_id() const override {
    return rs_.reference_positions_by_id;
  }
  double wall_half_size_m() const override { return 1.2 * rs_.test.frame.radius_m; }

  LabTestReport summarize(const engine::Simulation& sim, const SummaryInputs& si) override;

 private:
  void on_record(const engine::Simulation& s, const measure::CurvePoint& p, RecordSink& sink) {
    const auto& st = rs_.test;
    auto& rs = rs_;
    if (st.curve.size() - 1 == st.peak_index) {  // new maximum: a candidate stage snapshot
      if (rs.snapshot_counter++ % rs.snapshot_stride == 0) {
        rs.snapshots.push_back(measure::capture_section(
            s, rs.reference_positions_by_id, st.frame.axis_y_m,
            section_half_thickness_diameters_ * st.frame.mean_grain_diameter_m));
        rs.snapshots.back().axial_strain = p.axial_strain;
        rs.snapshots.back().axial_stress_pa = p.axial_stress_pa;
        rs.snapshot_curve_index.push_back(st.curve.size() - 1);
        if (rs.snapshots.size() > 64) {  // thin: keep every other (always the first)
          std::vector<measure::SectionSnapshot> keep;
          std::vector<std::uint64_t> keep_i;
          for (std::size_t i = 0; i < rs.snapshots.size(); i += 2) {
            keep.push_back(std::move(rs.snapshots[i]));
            keep_i.push_back(rs.snapshot_curve_index[i]);
          }
          rs.snapshots = std::move(keep);
          rs.snapshot_curve_index = std::move(keep_i);
          rs.snapshot_stride *= 2;
        }
      }
    }
    sink.record(s, measure::curve_row(p), p.axial_strain);
  }

  CompressionTestOptions o_;
  model::Material material_;
  std::string lab_curve_;
  double section_half_thickness_diameters_ = 0.5;
  CompressionRunState rs_;
};

LabTestReport CompressionLabTest::summarize(const engine::Simulation& sim,
                                            const SummaryInputs& si) {
  const auto& st = rs_.test;
  const auto& snapshots = rs_.snapshots;
  const fs::path plot_dir = si.out_dir / "plots";
  // reduction
  nlohmann::json notes = nlohmann::json::array();
  nlohmann::json results;
  lab::IsrmResult isrm;
  bool reduced = false;
  try {
    isrm =
        measure::reduce_curve(st.curve, o_.kind == TestKind::Ucs ? 0.0 : o_.confining_pressure_pa);
    reduced = true;
    results = isrm_json(isrm);
  } catch (const std::invalid_argument& e) {
    notes.push_back(std::string("ISRM reduction refused the simulated curve: ") + e.what());
    results["peak_axial_stress_mpa"] = nullptr;
  }
  results["confining_pressure_mpa"] = o_.confining_pressure_pa * 1e-6;
  results["stop_reason"] = st.stop_reason;
  results["peak_reached"] = peak_reached(st, o_);
  if (!results["peak_reached"].get<bool>())
    notes.push_back(fmt::format(
        "no peak: the stress was still rising when the run stopped ({}); the peak values are "
        "the last recorded ones, a lower bound of the strength, not a strength",
        st.stop_reason));
  const auto& last = st.curve.back();
  results["cracks_tensile"] = last.cracks_tensile;
  results["cracks_shear"] = last.cracks_shear;
  results["cracks_total"] = last.cracks_tensile + last.cracks_shear;
  results["final_axial_strain"] = last.axial_strain;
  // failure plane: post-peak cracks (else the last 30 % of the loading cracks)
  {
    const double t_peak = st.loading_start_time_s + st.curve[st.peak_index].time_s;
    std::vector<Vec3> post, loading;
    for (const auto& c : sim.cracks()) {
      if (c.time_s >= st.loading_start_time_s) loading.push_back(c.position);
      if (c.time_s > t_peak) post.push_back(c.position);
    }
    std::string used = "post-peak cracks";
    if (post.size() < 10) {
      post.assign(loading.begin() + static_cast<std::ptrdiff_t>(loading.size() * 7 / 10),
                  loading.end());
      used = "last 30 % of the cracks (fewer than 10 after the peak)";
    }
    measure::PlaneFitOptions po;
    po.inlier_distance_m = 2.0 * st.frame.mean_grain_diameter_m;
    const auto plane = measure::fit_failure_plane(post, po);
    results["failure_plane_angle_deg"] =
        plane.valid ? nlohmann::json(plane.angle_to_horizontal_deg) : nlohmann::json();
    results["failure_plane"] = {{"valid", plane.valid},
                                {"cracks_used", used},
                                {"points", plane.points},
                                {"inliers", plane.inliers},
                                {"normal", {plane.normal.x(), plane.normal.y(), plane.normal.z()}},
                                {"point_m", {plane.point.x(), plane.point.y(), plane.point.z()}},
                                {"rms_distance_m", plane.rms_distance_m},
                                {"note", plane.note}};
  }
  add_localisation(sim, rs_.reference_positions_by_id, st.frame.mean_grain_diameter_m, results);
  const double inertial_peak = inertial_number_at_peak(st, material_.grain_density_kg_m3);
  if (inertial_peak > 1e-3)
    notes.push_back(fmt::format("inertial number at the peak {:.3g} exceeds 1e-3: not quasi-static",
                                inertial_peak));
  if (o_.kind == TestKind::Triaxial) {
    // φ = asin((σ1/σ3 − 1)/(σ1/σ3 + 1)) at the peak and at the end of the run
    const double at_peak = mobilised_friction_angle_deg(st.curve[st.peak_index]);
    const double at_end = mobilised_friction_angle_deg(st.curve.back());
    results["mobilised_friction_angle_peak_deg"] = at_peak;
    results["mobilised_friction_angle_end_deg"] = at_end;
    if (o_.skeleton) {
      results["skeleton"] = {
          {"bonds_removed", st.bonds_removed},
          {"friction_angle_peak_deg", at_peak},
          {"friction_angle_end_deg", at_end},
          {"axial_strain_at_peak", st.curve[st.peak_index].axial_strain},
          {"peak_reached", peak_reached(st, o_)},
          {"softening", at_end < at_peak},
          {"quantity",
           "mobilised friction angle of the uncemented grains, asin((s1/s3 - 1)/(s1/s3 + 1)), "
           "at the peak deviator stress and at the last record"}};
    }
  }
  if (o_.kind == TestKind::Triaxial && !st.consolidation_converged) {
    notes.push_back(
        "consolidation reached max_consolidation_steps before the stresses settled within "
        "tolerance");
  }

  // lab curve overlay
  std::optional<io::CsvTable> lab_tab;
  if (!lab_curve_.empty()) {
    lab_tab =
        io::read_numeric_csv(lab_curve_, {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
    try {
      lab::IsrmOptions lo;
      lo.confining_pressure_pa = o_.kind == TestKind::Ucs ? 0.0 : o_.confining_pressure_pa;
      const auto lr = lab::reduce_compression_curve(
          scaled(lab_tab->column("axial_stress_mpa"), 1e6), lab_tab->column("axial_strain"),
          lab_tab->column("lateral_strain"), lo);
      results["lab_curve"] = isrm_json(lr);
      results["lab_curve"]["file"] = lab_curve_;
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{}: {}", lab_curve_, e.what()));
    }
  }

  // plots
  nlohmann::json plots = nlohmann::json::array();
  if (si.plots) {
    try {
      if (!report::gnuplot_available())
        throw std::runtime_error("gnuplot with the pngcairo terminal was not found");
      std::vector<double> ea, el, ev, s1, q, ct, cs;
      for (const auto& p : st.curve) {
        ea.push_back(100 * p.axial_strain);
        el.push_back(100 * p.lateral_strain);
        ev.push_back(100 * p.volumetric_strain);
        s1.push_back(p.axial_stress_pa * 1e-6);
        q.push_back(p.deviator_stress_pa * 1e-6);
        ct.push_back(static_cast<double>(p.cracks_tensile));
        cs.push_back(static_cast<double>(p.cracks_shear));
      }
      const std::string what =
          o_.kind == TestKind::Ucs
              ? "UCS"
              : fmt::format("triaxial, sigma3 = {:g} MPa", o_.confining_pressure_pa * 1e-6);
      std::vector<report::CurveSeries> ss{{"simulation", ea, s1, "lines lw 2"}};
      std::vector<report::CurveSeries> sv{
          {"axial (sim.)", ea, s1, "lines lw 2 lc rgb '#1f77b4'"},
          {"lateral (sim.)", el, s1, "lines lw 2 lc rgb '#2ca02c'"},
          {"volumetric (sim.)", ev, s1, "lines lw 2 lc rgb '#d62728'"}};
      std::vector<report::CurveSeries> sq{{"simulation", ea, q, "lines lw 2"}};
      if (lab_tab) {
        const auto lea = scaled(lab_tab->column("axial_strain"), 100),
                   lel = scaled(lab_tab->column("lateral_strain"), 100);
        std::vector<double> lev(lea.size()), lq(lea.size());
        const auto& ls = lab_tab->column("axial_stress_mpa");
        for (std::size_t i = 0; i < lea.size(); ++i) {
          lev[i] = lea[i] + 2 * lel[i];
          lq[i] = ls[i] - o_.confining_pressure_pa * 1e-6;
        }
        ss.push_back({"lab", lea, ls, "lines lw 2 dt 2 lc rgb 'black'"});
        sv.push_back({"axial (lab)", lea, ls, "lines lw 2 dt 2 lc rgb '#1f77b4'"});
        sv.push_back({"lateral (lab)", lel, ls, "lines lw 2 dt 2 lc rgb '#2ca02c'"});
        sv.push_back({"volumetric (lab)", lev, ls, "lines lw 2 dt 2 lc rgb '#d62728'"});
        sq.push_back({"lab", lea, lq, "lines lw 2 dt 2 lc rgb 'black'"});
      }
      report::plot_curves(plot_dir / "stress_strain.png",
                          "Axial stress - axial strain (" + what + ")", "axial strain (%)",
                          "axial stress (MPa)", ss);
      report::plot_curves(plot_dir / "strains_vs_stress.png",
                          "Axial, lateral and volumetric strain (" + what + ")", "strain (%)",
                          "axial stress (MPa)", sv);
      report::plot_curves(plot_dir / "deviator.png", "Deviator stress (" + what + ")",
                          "axial strain (%)", "deviator stress q = sigma1 - sigma3 (MPa)", sq);
      report::plot_curves(plot_dir / "cracks.png", "Micro-cracks (" + what + ")",
                          "axial strain (%)", "cracks",
                          {{"tensile", ea, ct, "lines lw 2"}, {"shear", ea, cs, "lines lw 2"}});
      plots.push_back("plots/stress_strain.png");
      plots.push_back("plots/strains_vs_stress.png");
      plots.push_back("plots/deviator.png");
      plots.push_back("plots/cracks.png");
      if (!snapshots.empty() && reduced) {
        // stages: initial, 50 % and 90 % of the peak (pre-peak), verge of failure (the peak)
        auto nearest = [&](double frac) {
          std::size_t best = 0;
          for (std::size_t i = 0; i < snapshots.size(); ++i) {
            if (std::fabs(snapshots[i].axial_stress_pa - frac * isrm.peak_axial_stress_pa) <
                std::fabs(snapshots[best].axial_stress_pa - frac * isrm.peak_axial_stress_pa))
              best = i;
          }
          return best;
        };
        const std::size_t idx[4] = {0, nearest(0.5), nearest(0.9), snapshots.size() - 1};
        const char* names[4] = {"(i) initial", "(ii) intermediate", "(iii) intermediate",
                                "(iv) verge of failure"};
        std::vector<report::ArrowField> vf, df;
        for (int k = 0; k < 4; ++k) {
          const auto& s = snapshots[idx[k]];
          const std::string t = fmt::format("{} {:.2f} MPa", names[k], s.axial_stress_pa * 1e-6);
          vf.push_back(
              {t, scaled(s.x_m, 1e3), scaled(s.z_m, 1e3), s.vx_m_s, s.vz_m_s, s.speed_m_s, "m/s"});
          df.push_back(
              {t, scaled(s.x_m, 1e3), scaled(s.z_m, 1e3), s.ux_m, s.uz_m, s.displacement_m, "m"});
        }
        const double arrow = 1.5 * st.frame.mean_grain_diameter_m * 1e3;
        report::plot_arrow_fields(plot_dir / "velocity_section.png",
                                  "Grain velocity, vertical mid-section (" + what + ")", vf, arrow);
        report::plot_arrow_fields(
            plot_dir / "displacement_section.png",
            "Grain displacement since loading began, vertical mid-section (" + what + ")", df,
            arrow);
        plots.push_back("plots/velocity_section.png");
        plots.push_back("plots/displacement_section.png");
        nlohmann::json stages = nlohmann::json::array();
        for (int k = 0; k < 4; ++k) {
          const auto& s = snapshots[idx[k]];
          stages.push_back({{"stage", names[k]},
                            {"axial_stress_mpa", s.axial_stress_pa * 1e-6},
                            {"axial_strain", s.axial_strain},
                            {"grains", s.size()},
                            {"max_speed_m_s", s.max_speed_m_s()},
                            {"max_displacement_m", s.max_displacement_m()}});
        }
        results["section_stages"] = stages;
      }
    } catch (const std::runtime_error& e) {
      notes.push_back(std::string("plots skipped: ") + e.what());
    }
  }

  LabTestReport report;
  report.test = {{"type", to_string(o_.kind)},
                 {"confinement", o_.kind == TestKind::Ucs ? "none" : to_string(o_.confinement)},
                 {"confining_pressure_mpa", o_.confining_pressure_pa * 1e-6},
                 {"stop_stress_fraction", o_.stop_stress_fraction}};
  report.results = results;
  report.headline = fmt::format(
      "peak axial stress {} MPa, deviator {} MPa at axial strain {}, E {} GPa, nu {}, failure "
      "plane {} deg (cracks), {} deg (localisation), failure mode {}",
      headline_number(results, "peak_axial_stress_mpa", "{:.2f}"),
      headline_number(results, "peak_deviator_stress_mpa", "{:.2f}"),
      headline_number(results, "axial_strain_at_peak", "{:.5f}"),
      headline_number(results, "youngs_modulus_gpa", "{:.2f}"),
      headline_number(results, "poisson_ratio", "{:.3f}"),
      headline_number(results, "failure_plane_angle_deg", "{:.1f}"),
      headline_number(results, "failure_plane_localisation_angle_deg", "{:.1f}"),
      results["failure_mode"].get<std::string>());
  report.specimen = {{"mean_grain_diameter_m", st.frame.mean_grain_diameter_m},
                     {"diameter_m", 2 * st.frame.radius_m},
                     {"height_m", st.frame.top_z_m - st.frame.bottom_z_m}};
  report.numerics = {{"consolidation_steps", st.consolidation_steps},
                     {"loading_steps", sim.steps() - st.loading_start_step},
                     {"axial_strain_rate_per_s", st.strain_rate_per_s},
                     {"strain_rate_inertial_limit_per_s", st.strain_rate_inertial_limit_per_s},
                     {"strain_rate_wave_limit_per_s", st.strain_rate_wave_limit_per_s},
                     {"platen_speed_m_s", st.platen_speed_m_s},
                     {"inertial_number", inertial_peak},
                     {"inertial_number_reference", st.inertial_number_reference},
                     {"reference_pressure_mpa", st.reference_pressure_pa * 1e-6}};
  for (const auto& n : notes) report.notes.push_back(n.get<std::string>());
  for (const auto& p : plots) report.plots.push_back(p.get<std::string>());
  return report;
}

std::unique_ptr<LabTest> parse_compression(const io::Config& cfg, const RunInputs& in,
                                           TestKind kind) {
  const auto& t = cfg.section("test");
  CompressionTestOptions o;
  o.kind = kind;
  o.confining_pressure_pa = t.get_float("confining_pressure_mpa") * 1e6;
  if (o.kind == TestKind::Ucs && o.confining_pressure_pa != 0) {
    throw InputError(
        fmt::format("{}: test.confining_pressure_mpa = {} with test.type = \"ucs\": a UCS test has "
                    "no confinement (set type = \"triaxial\" or the pressure to 0)",
                    t.origin("confining_pressure_mpa"), o.confining_pressure_pa * 1e-6));
  }
  if (o.kind == TestKind::Triaxial && !(o.confining_pressure_pa > 0)) {
    throw InputError(fmt::format(
        "{}: test.type = \"triaxial\" needs test.confining_pressure_mpa > 0", t.origin("type")));
  }
  o.confinement = t.get_string("confinement") == "membrane" ? Confinement::Membrane
                                                            : Confinement::ServoCylinder;
  o.axial_strain_rate_per_s = t.get_float("axial_strain_rate_per_s");
  if (o.axial_strain_rate_per_s > 0 && o.axial_strain_rate_per_s < kMinAxialStrainRatePerS) {
    throw InputError(fmt::format(
        "{}: test.axial_strain_rate_per_s = {:g} is out of range (allowed: 0 for the automatic "
        "rate, or {:g} to 1e4 /s; slower would take more steps than a run can finish)",
        t.origin("axial_strain_rate_per_s"), o.axial_strain_rate_per_s, kMinAxialStrainRatePerS));
  }
  o.max_inertial_number = t.get_float("max_inertial_number");
  o.wave_transits_to_peak = t.get_float("wave_transits_to_peak");
  o.stop_stress_fraction = t.get_float("stop_stress_fraction");
  o.peak_guard_fraction = t.get_float("peak_guard_fraction");
  o.max_axial_strain = t.get_float("max_axial_strain");
  o.post_peak_axial_strain = t.get_float("post_peak_axial_strain");
  o.record_every_axial_strain = t.get_float("record_every_axial_strain");
  o.max_steps = static_cast<std::uint64_t>(t.get_int("max_steps"));
  o.consolidation_tolerance = t.get_float("consolidation_tolerance");
  o.max_consolidation_steps = static_cast<std::uint64_t>(t.get_int("max_consolidation_steps"));
  o.membrane_update_steps = static_cast<int>(t.get_int("membrane_update_steps"));
  o.membrane_cell_diameters = t.get_float("membrane_cell_diameters");
  o.platen_friction_coefficient = t.get_float("platen_friction_coefficient");
  o.gauge_half_height_fraction = t.get_float("gauge_half_height_fraction");
  o.skeleton = t.get_bool("skeleton");
  if (o.skeleton && o.kind != TestKind::Triaxial) {
    throw InputError(
        fmt::format("{}: test.skeleton = true needs test.type = \"triaxial\" (the "
                    "skeleton is loaded under confinement)",
                    in.config_file.string()));
  }
  return std::make_unique<CompressionLabTest>(o, in);
}

}  // namespace

LabTestType ucs_lab_test() {
  LabTestType row;
  row.type = "ucs";
  row.description = "unconfined compression between rigid platens";
  row.specimen_geometry = "cylinder";
  row.test_keys = compression_keys;
  row.parse = [](const io::Config& cfg, const RunInputs& in) {
    return parse_compression(cfg, in, TestKind::Ucs);
  };
  return row;
}

LabTestType triaxial_lab_test() {
  LabTestType row;
  row.type = "triaxial";
  row.description = "consolidation to sigma3, then axial loading";
  row.specimen_geometry = "cylinder";
  row.test_keys = compression_keys;
  row.parse = [](const io::Config& cfg, const RunInputs& in) {
    return parse_compression(cfg, in, TestKind::Triaxial);
  };
  return row;
}

const CompressionTestOptions& compression_options(const RunInputs& in) {
  const auto* c = dynamic_cast<const CompressionLabTest*>(in.lab_test.get());
  if (!c)
    throw InputError(fmt::format("{}: test.type = \"{}\": a ucs or triaxial test is needed here",
                                 in.config_file.string(), in.test_type));
  return c->options();
}

sample::Specimen make_cylinder_specimen(const RunInputs& in) {
  if (!in.specimen_dir.empty()) {
    auto s = sample::load_specimen(in.specimen_dir);
    // the compression tests load a cylinder between platens: a block or a disc would run
    // and report a "UCS" of a shape the test does not measure
    if (!s.geometry || s.geometry->kind() != "cylinder")
      throw InputError(fmt::format(
          "specimen '{}' is a {}, but test.type = \"{}\" needs a cylinder specimen (arenite "
          "sample with sample.geometry = \"cylinder\")",
          in.specimen_dir,
          s.geometry ? s.geometry->describe() : std::string("specimen without geometry"),
          in.test_type));
    return s;
  }
  if (in.sample_packing == "random") return build_random_specimen(in.builder, in.material);
  LatticeCylinderOptions lo;
  lo.grains = in.sample_grains;
  lo.diameter_m = in.sample_diameter_m;
  lo.height_m = in.sample_height_m;
  lo.radius_ratio = in.material.radius_ratio;
  lo.coordination_number = std::min(12.0, in.material.coordination_number);
  lo.seed = in.sample_seed;
  auto s = make_lattice_cylinder(lo, in.material);
  // the lattice holds the FCC sites that fit the cylinder: say so when that is not what was
  // asked (150 asked gave 78 without a word)
  const double asked = static_cast<double>(in.sample_grains);
  if (std::fabs(static_cast<double>(s.stats.grains) - asked) > 0.1 * asked) {
    const std::string note = fmt::format(
        "sample.grains = {} asked; the lattice cylinder holds {} (the FCC sites that fit a "
        "{:g} x {:g} mm cylinder at that spacing)",
        in.sample_grains, s.stats.grains, in.sample_diameter_m * 1e3, in.sample_height_m * 1e3);
    s.stats.notes.push_back(note);
    fmt::print(stderr, "arenite run: note: {}\n", note);
  }
  return s;
}

}  // namespace arenite::lab_tests
