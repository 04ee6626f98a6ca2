// lab_tests/vnotch_test.cpp — see vnotch_test.hpp.
#include "arenite/lab_tests/vnotch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "arenite/io/atomic_file.hpp"
#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab/photo_stress.hpp"
#include "arenite/lab_tests/lattice_block.hpp"
#include "arenite/lab_tests/ucs_triaxial.hpp"
#include "arenite/measure/contact_stiffness.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/measure/photo_stress_field.hpp"
#include "arenite/measure/strain_gauges.hpp"
#include "arenite/report/gnuplot.hpp"
#include "arenite/report/lab_test_plots.hpp"
#include "arenite/report/psa_maps.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One captured stage of the front face (at a new load maximum).
struct FaceStage {
  double load_n = 0.0, displacement_m = 0.0, time_s = 0.0;
  std::uint64_t step = 0;
  std::size_t cracks = 0;
  std::vector<measure::FaceSample> samples;  ///< face grains, in face-id order
  std::vector<double> ux_m, uz_m;            ///< their displacement since loading began
};

template <class Ar>
void visit(Ar& ar, measure::FaceSample& f) {
  ar(f.x_m);
  ar(f.z_m);
  ar(f.volume_m3);
  ar(f.sxx_pa);
  ar(f.szz_pa);
  ar(f.sxz_pa);
}
static_assert(sizeof(measure::FaceSample) == 6 * 8, "FaceSample changed: update vnotch.cpp");

template <class Ar>
void visit(Ar& ar, FaceStage& s) {
  ar(s.load_n);
  ar(s.displacement_m);
  ar(s.time_s);
  ar(s.step);
  std::uint64_t cracks = s.cracks;
  ar(cracks);
  s.cracks = static_cast<std::size_t>(cracks);
  io::visit_vector(ar, s.samples, sizeof(measure::FaceSample),
                   [&](measure::FaceSample& f) { visit(ar, f); });
  ar(s.ux_m);
  ar(s.uz_m);
}

struct Fields {
  measure::PlaneStressField stress;
  measure::CoatingField coating;
};

/// The load-step columns of one reading of the PSA at its two points.
struct StepColumns {
  std::vector<std::size_t> stage;
  std::vector<double> frac, load, dret_perp, dret_par, u_perp, u_par, c_perp, c_par, th_perp,
      th_par, ux_perp, uz_perp, ux_par, uz_par;
};

/// At one point: the contact-level truth (kernel-weighted over the truth grains' medians),
/// the smoothed stress and the fitted strain.
struct PointTruth {
  std::size_t pairs = 0;
  double k = kNaN, kn = kNaN, ks = kNaN;
  double sxx = kNaN, szz = kNaN, sxz = kNaN;
  measure::LocalStrain strain;
};

struct Reading {
  std::string component, displacement;
  measure::PointsOfInterest poi;
  Vec3 e_perp = Vec3::UnitZ(), e_par = Vec3::UnitX();
  StepColumns cols;
  PointTruth perp, par;
};

std::string pct_tag(double f) {
  return fmt::format("P{:03d}", static_cast<int>(std::lround(100 * f)));
}

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> o(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) o[i] = v[i] * f;
  return o;
}

}  // namespace

std::vector<io::KeySpec> vnotch_test_keys() {
  const VNotchTestOptions d;
  io::KeySpec maps;
  maps.name = "map_load_fractions";
  maps.type = io::ValueType::FloatArray;
  maps.default_value = d.map_load_fractions;
  maps.min = 0.0;
  maps.min_exclusive = true;
  maps.max = 1.0;
  maps.description = "vnotch: load fractions P/Pu at which the coating maps are drawn";
  return {
      io::float_key("indenter_speed_mm_s", 0.0, 0.0, false, 1e6, false,
                    "vnotch: indenter speed, mm/s (0 = automatic)"),
      io::float_key(
          "indenter_width_diameters", d.indenter_width_diameters, 0.0, true, 50.0, false,
          "vnotch: indenter width (bottom grains within +/- width/2 of x = 0), mean grain "
          "diameters"),
      io::float_key("stop_load_fraction", d.stop_load_fraction, 0.0, true, 1.0, true,
                    "vnotch: stop when the load has fallen to this fraction of its peak"),
      io::float_key(
          "load_guard_fraction", d.peak_guard_fraction, 0.0, false, 1.0, false,
          "vnotch: the stop rule arms once the peak load exceeds this fraction of sigma_c*t*d"),
      io::float_key("max_indenter_displacement_mm", 0.0, 0.0, false, 1e4, false,
                    "vnotch: stop at this indenter displacement, mm (0 = 5 % of the block height)"),
      io::integer_key("records_to_peak", d.records_to_peak, 20, 1e6,
                      "vnotch: curve rows over the displacement sigma_c/E*H"),
      maps,
      io::integer_key("psa_steps", d.psa_steps, 3, 1000,
                      "vnotch: load steps written to psa/psa_load_steps.csv"),
      io::float_key("psa_max_load_fraction", d.psa_max_load_fraction, 0.0, true, 1.0, false,
                    "vnotch: the PSA load steps are equally spaced in P/Pu up to this"),
      io::string_key(
          "poi_component", d.poi_component, {"gamma0", "gamma45", "orthogonal"},
          "vnotch: which grey-field component the points of interest maximise (+) and minimise "
          "(-): gamma0 = e_zz - e_xx "
          "(the paper's vertical/horizontal), gamma45 = shear strain e_xz, orthogonal = gamma0 "
          "with the parallel point the most negative e_zz - e_xx within three search radii"),
      io::string_key(
          "loading", d.loading, {"shoulder_platen", "edge_supports"},
          "vnotch: the reaction of the line load: shoulder_platen (a rigid platen on both top "
          "shoulders) or edge_supports (the block held by its own top-layer grains within one "
          "indenter width of the two outer edges: three-point bending, notch on the tension "
          "side)"),
      io::string_key("psa_displacement", d.psa_displacement, {"absolute", "relative"},
                     "vnotch: the grain displacement of the PSA load steps: absolute (the "
                     "kernel-mean grain displacement along the point's principal direction) or "
                     "relative (the strain along it times the mean grain diameter: contiguous "
                     "grains)"),
      io::float_key("poi_reference_load_fraction", d.poi_reference_load_fraction, 0.0, true, 1.0,
                    false, "vnotch: P/Pu of the map on which the points of interest are located"),
      io::float_key(
          "poi_search_radius_mm", 1e3 * d.poi_search_radius_m, 0.0, true, 1e4, false,
          "vnotch: points of interest are searched within this distance of the notch tip, mm"),
      io::float_key("coating_thickness_um", 1e6 * d.coating_thickness_m, 0.0, true, 1e5, false,
                    "vnotch: birefringent coating thickness t, um (paper: 300)"),
      io::float_key("coating_thickness_sd_um", 1e6 * d.coating_thickness_sd_m, 0.0, false, 1e5,
                    false, "vnotch: coating thickness SD, um (paper: 20), for lab.toml"),
      io::float_key("strain_optic_coefficient", d.strain_optic_coefficient, 0.0, true, 10.0, false,
                    "vnotch: strain-optic coefficient f of the coating (paper: 0.06)"),
      io::float_key("grid_spacing_mm", 0.0, 0.0, false, 100.0, false,
                    "vnotch: map grid spacing, mm (0 = a quarter grain diameter)"),
      io::float_key("smoothing_width_diameters", d.smoothing_width_diameters, 0.0, true, 20.0,
                    false, "vnotch: Gaussian kernel SD, mean grain diameters"),
      io::float_key(
          "surface_layer_diameters", d.surface_layer_diameters, 0.0, true, 100.0, false,
          "vnotch: grains with centres this deep below the front face form the surface layer, "
          "mean grain diameters"),
  };
}

VNotchInputs parse_vnotch_inputs(const io::Config& cfg, const fs::path& file) {
  VNotchInputs v;
  const auto& t = cfg.section("test");
  auto& o = v.test;
  o.indenter_speed_m_s = t.get_float("indenter_speed_mm_s") * 1e-3;
  o.wave_transits_to_peak = t.get_float("wave_transits_to_peak");
  o.indenter_width_diameters = t.get_float("indenter_width_diameters");
  o.stop_load_fraction = t.get_float("stop_load_fraction");
  o.peak_guard_fraction = t.get_float("load_guard_fraction");
  o.max_displacement_m = t.get_float("max_indenter_displacement_mm") * 1e-3;
  o.max_steps = static_cast<std::uint64_t>(t.get_int("max_steps"));
  o.records_to_peak = static_cast<int>(t.get_int("records_to_peak"));
  o.platen_friction_coefficient = t.get_float("platen_friction_coefficient");
  o.map_load_fractions = t.get_float_array("map_load_fractions");
  o.psa_steps = static_cast<int>(t.get_int("psa_steps"));
  o.psa_max_load_fraction = t.get_float("psa_max_load_fraction");
  o.poi_reference_load_fraction = t.get_float("poi_reference_load_fraction");
  o.poi_component = t.get_string("poi_component");
  o.psa_displacement = t.get_string("psa_displacement");
  o.loading = t.get_string("loading");
  o.poi_search_radius_m = t.get_float("poi_search_radius_mm") * 1e-3;
  o.coating_thickness_m = t.get_float("coating_thickness_um") * 1e-6;
  o.coating_thickness_sd_m = t.get_float("coating_thickness_sd_um") * 1e-6;
  o.strain_optic_coefficient = t.get_float("strain_optic_coefficient");
  o.grid_spacing_m = t.get_float("grid_spacing_mm") * 1e-3;
  o.smoothing_width_diameters = t.get_float("smoothing_width_diameters");
  o.surface_layer_diameters = t.get_float("surface_layer_diameters");
  if (o.map_load_fractions.empty()) {
    throw InputError(
        fmt::format("{}: test.map_load_fractions must list at least one load fraction in (0, 1]",
                    t.origin("map_load_fractions")));
  }
  if (cfg.has_section("sample")) {
    const auto& s = cfg.section("sample");
    v.block.width_m = s.get_float("width_mm") * 1e-3;
    v.block.height_m = s.get_float("block_height_mm") * 1e-3;
    if (s.has("thickness_mm")) v.block.thickness_m = s.get_float("thickness_mm") * 1e-3;
    v.block.notch_angle_deg = s.get_float("notch_angle_deg");
    v.block.notch_depth_m = s.get_float("notch_depth_mm") * 1e-3;
    try {
      const sample::VNotchBlock check(v.block);
      (void)check;
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format(
          "{}: [sample] (width_mm, block_height_mm, thickness_mm, notch_angle_deg, "
          "notch_depth_mm): {}",
          s.origin("notch_depth_mm") == "default" ? file.string() : s.origin("notch_depth_mm"),
          e.what()));
    }
  }
  return v;
}

sample::Specimen make_vnotch_specimen(const RunInputs& in, const VNotchInputs& v) {
  if (!in.specimen_dir.empty()) {
    auto s = sample::load_specimen(in.specimen_dir);
    if (!s.geometry || s.geometry->kind() != "vnotch") {
      throw InputError(
          fmt::format("specimen '{}' is a {}, but test.type = \"vnotch\" needs a vnotch specimen "
                      "(arenite sample with sample.geometry = \"vnotch\")",
                      in.specimen_dir,
                      s.geometry ? s.geometry->kind() : std::string("specimen without geometry")));
    }
    return s;
  }
  if (in.sample_packing == "random") {
    sample::SampleOptions o = in.builder;
    o.geometry = std::make_shared<sample::VNotchBlock>(v.block);
    return build_random_specimen(o, in.material);
  }
  LatticeSpecimenOptions lo;
  lo.grains = in.sample_grains;
  lo.radius_ratio = in.material.radius_ratio;
  lo.coordination_number = std::min(12.0, in.material.coordination_number);
  lo.seed = in.sample_seed;
  return make_lattice_specimen(std::make_shared<sample::VNotchBlock>(v.block), lo, in.material);
}

namespace {

/// Everything the V-notch test evolves (and what start() measured on the specimen).
struct VNotchState {
  sample::VNotchBlockDimensions block;  ///< of the specimen loaded
  double porosity = 0.0, coordination_number = 0.0;
  double d = 0.0, dmin = 0.0, dmax = 0.0;  ///< grain diameters: mean, min, max
  double zmin = 0.0, zmax = 0.0, height = 0.0;
  std::vector<std::uint32_t> indenter_ids, face_ids;  ///< stable grain ids
  std::uint64_t top_wall = 0;
  double speed = 0.0, max_disp = 0.0, guard_n = 0.0, ramp_s = 0.0, t0 = 0.0;
  std::uint64_t steps_per_record = 1, step0 = 0;
  std::vector<Vec3> ref_by_id;             ///< at the start of loading
  std::vector<std::vector<double>> curve;  ///< curve.csv rows
  std::vector<FaceStage> stages;           ///< the face at each new load maximum
  double peak = 0.0;
  std::uint64_t peak_row = 0;
  bool armed = false;
  std::string stop_reason;
  std::uint64_t record_steps_done = 0;  ///< steps of the current record interval already run
  bool ramp_interval = false;           ///< the current record interval is in the speed ramp
  // the contact-level truth (issue 21): face-layer grains near the notch tip
  std::vector<std::uint32_t> truth_ids;  ///< stable ids, sorted
  std::vector<Quat> spin_by_id;          ///< integrated orientations of single-sphere grains
  measure::PairSnapshot truth_s0;        ///< their sphere pairs at the start of loading
  /// per stage (parallel to `stages`), per truth grain: pairs, median kn/ks, kn, ks (N/m)
  std::vector<std::vector<double>> truth_by_stage;
  std::vector<std::uint32_t> support_ids;  ///< loading = edge_supports: the support grains
};

template <class Ar>
void visit(Ar& ar, measure::PairForce& p) {
  ar(p.grain_a);
  ar(p.sphere_a);
  ar(p.grain_b);
  ar(p.sphere_b);
  ar(p.point);
  ar(p.normal);
  ar(p.force_on_a);
  ar(p.bonded);
  ar(p.sliding);
}

template <class Ar>
void visit(Ar& ar, VNotchState& s) {
  ar(s.block.width_m);
  ar(s.block.height_m);
  ar(s.block.thickness_m);
  ar(s.block.notch_angle_deg);
  ar(s.block.notch_depth_m);
  ar(s.porosity);
  ar(s.coordination_number);
  ar(s.d);
  ar(s.dmin);
  ar(s.dmax);
  ar(s.zmin);
  ar(s.zmax);
  ar(s.height);
  ar(s.indenter_ids);
  ar(s.face_ids);
  ar(s.top_wall);
  ar(s.speed);
  ar(s.max_disp);
  ar(s.guard_n);
  ar(s.ramp_s);
  ar(s.t0);
  ar(s.steps_per_record);
  ar(s.step0);
  ar(s.ref_by_id);
  ar(s.curve);
  io::visit_vector(ar, s.stages, 8 * 8, [&](auto& st) { visit(ar, st); });
  ar(s.peak);
  ar(s.peak_row);
  ar(s.armed);
  ar(s.stop_reason);
  ar(s.record_steps_done);
  ar(s.ramp_interval);
  ar(s.truth_ids);
  ar(s.spin_by_id);
  io::visit_vector(ar, s.truth_s0.pairs, 4 * 4 + 9 * 8 + 2,
                   [&](measure::PairForce& p) { visit(ar, p); });
  ar(s.truth_s0.position_by_id);
  ar(s.truth_s0.orientation_by_id);
  ar(s.truth_by_stage);
  ar(s.support_ids);
}

const std::vector<std::string>& vnotch_curve_columns() {
  static const std::vector<std::string> c = {"time_s",
                                             "step",
                                             "indenter_displacement_m",
                                             "load_n",
                                             "indenter_load_n",
                                             "platen_reaction_n",
                                             "cracks_tensile",
                                             "cracks_shear",
                                             "kinetic_energy_j"};
  return c;
}

class VNotchLabTest final : public LabTest {
 public:
  VNotchLabTest(const VNotchInputs& v, const RunInputs& in) : v_(v), m_(in.material) {}
  std::unique_ptr<LabTest> clone() const override { return std::make_unique<VNotchLabTest>(*this); }
  std::string_view type() const override { return "vnotch"; }
  std::string describe() const override { return "vnotch test"; }
  const VNotchInputs& inputs() const { return v_; }

  sample::Specimen make_specimen(const RunInputs& in) const override {
    return make_vnotch_specimen(in, v_);
  }
  void start(engine::Simulation& sim, const SpecimenFacts& specimen, RecordSink& sink) override;
  bool advance(engine::Simulation& sim, std::uint64_t step_budget, RecordSink& sink) override;
  void archive(io::ArchiveWriter& ar) override { visit(ar, s_); }
  void archive(io::ArchiveReader& ar) override {
    visit(ar, s_);
    truth_flags_.clear();
    spin_flags_.clear();
    if (s_.indenter_ids.empty() || s_.steps_per_record == 0 ||
        s_.record_steps_done >= s_.steps_per_record || s_.curve.empty() ||
        s_.peak_row >= s_.curve.size() || s_.truth_by_stage.size() != s_.stages.size())
      throw InputError(
          fmt::format("{} is inconsistent: indenter, record or peak bookkeeping", ar.what()));
    for (const auto& r : s_.curve)
      if (r.size() != vnotch_curve_columns().size())
        throw InputError(
            fmt::format("{} is inconsistent: a curve row of {} values", ar.what(), r.size()));
    try {
      const sample::VNotchBlock check(s_.block);
      (void)check;
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{} is inconsistent: block {}", ar.what(), e.what()));
    }
  }
  void check_resumed(const engine::Simulation& sim, const std::string& source) const override {
    bool ok = (s_.top_wall < sim.plane_walls().size() || !s_.support_ids.empty()) &&
              s_.ref_by_id.size() >= sim.grain_count();
    for (const auto id : s_.support_ids) ok = ok && id < s_.ref_by_id.size();
    for (const auto id : s_.indenter_ids) ok = ok && id < s_.ref_by_id.size();
    for (const auto id : s_.face_ids) ok = ok && id < s_.ref_by_id.size();
    if (!ok)
      throw InputError(fmt::format(
          "{}: the V-notch state names walls or grains the engine state does not have", source));
  }
  std::vector<std::string> curve_columns() const override { return vnotch_curve_columns(); }
  std::vector<std::vector<double>> curve_rows() const override { return s_.curve; }
  std::string progress(const engine::Simulation& sim, double steps_per_s) const override {
    const auto& r = s_.curve.back();
    return fmt::format(
        "displacement {:.4f} mm  load {:.3f} kN (peak {:.3f})  cracks {:.0f}T/{:.0f}S  {} steps  "
        "{:.3g} steps/s",
        r[2] * 1e3, r[3] * 1e-3, s_.peak * 1e-3, r[6], r[7], sim.steps() - s_.step0, steps_per_s);
  }
  double loading_start_time_s() const override { return s_.t0; }
  double expected_loading_steps(const engine::Simulation&) const override {
    // a peak near records_to_peak records, then the softening
    return 1.6 * static_cast<double>(v_.test.records_to_peak) *
           static_cast<double>(s_.steps_per_record);
  }
  const std::vector<Vec3>& reference_positions_by_id() const override { return s_.ref_by_id; }
  double wall_half_size_m() const override {
    return 0.6 * std::max(s_.block.width_m, s_.block.thickness_m);
  }
  LabTestReport summarize(const engine::Simulation& sim, const SummaryInputs& si) override;

 private:
  void set_indenter_speed(engine::Simulation& sim, double v_m_s) const {
    for (std::size_t g = 0; g < sim.grain_count(); ++g) {
      if (std::binary_search(s_.indenter_ids.begin(), s_.indenter_ids.end(), sim.grain_ids()[g]))
        sim.set_grain_velocity(g, Vec3(0, 0, v_m_s));
    }
  }
  void record(const engine::Simulation& sim, RecordSink& sink);
  /// Steps one at a time, integrating the spins of the truth grains (contact_stiffness.hpp).
  void run_tracked(engine::Simulation& sim, std::uint64_t n) {
    const auto& flags = spin_flags();
    for (std::uint64_t i = 0; i < n; ++i) {
      sim.step();
      measure::advance_orientations(sim, s_.spin_by_id, flags);
    }
  }
  const std::vector<std::uint8_t>& truth_flags() {
    if (truth_flags_.empty() && !s_.truth_ids.empty()) {
      truth_flags_.assign(s_.truth_ids.back() + 1, 0);
      for (const auto id : s_.truth_ids) truth_flags_[id] = 1;
    }
    return truth_flags_;
  }
  /// The grains whose spins are integrated: the truth grains and their partners at s0.
  const std::vector<std::uint8_t>& spin_flags() {
    if (spin_flags_.empty() && !s_.truth_ids.empty()) {
      spin_flags_ = truth_flags();
      for (const auto& p : s_.truth_s0.pairs)
        for (const auto id : {p.grain_a, p.grain_b}) {
          if (id >= spin_flags_.size()) spin_flags_.resize(id + 1, 0);
          spin_flags_[id] = 1;
        }
    }
    return spin_flags_;
  }
  /// Per truth grain: pairs, median kn/ks, median kn, median ks since the start of loading.
  std::vector<double> truth_now(const engine::Simulation& sim);

  VNotchInputs v_;
  model::Material m_;
  VNotchState s_;
  std::vector<std::uint8_t> truth_flags_;  ///< by id: the truth grains (from s_.truth_ids)
  std::vector<std::uint8_t> spin_flags_;   ///< by id: the grains whose spins are integrated
};

std::vector<double> VNotchLabTest::truth_now(const engine::Simulation& sim) {
  const auto s1 = measure::capture_pairs(sim, truth_flags(), s_.spin_by_id);
  const auto ps = measure::pair_stiffnesses(s_.truth_s0, s1);
  const std::size_t nt = s_.truth_ids.size();
  std::vector<std::vector<double>> kr(nt), kn(nt), ks(nt);
  auto add = [&](std::uint32_t id, const measure::PairStiffness& p) {
    const auto it = std::lower_bound(s_.truth_ids.begin(), s_.truth_ids.end(), id);
    if (it == s_.truth_ids.end() || *it != id) return;
    const auto t = static_cast<std::size_t>(it - s_.truth_ids.begin());
    kr[t].push_back(p.kn / p.ks);
    kn[t].push_back(p.kn);
    ks[t].push_back(p.ks);
  };
  for (const auto& p : ps) {
    add(p.grain_a, p);
    add(p.grain_b, p);
  }
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return kNaN;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  };
  std::vector<double> out;
  out.reserve(4 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    out.push_back(static_cast<double>(kr[t].size()));
    out.push_back(median(kr[t]));
    out.push_back(median(kn[t]));
    out.push_back(median(ks[t]));
  }
  return out;
}

void VNotchLabTest::start(engine::Simulation& sim, const SpecimenFacts& specimen,
                          RecordSink& sink) {
  const auto* block = dynamic_cast<const sample::VNotchBlock*>(specimen.geometry);
  if (!block)
    throw InputError(
        "test.type = \"vnotch\" needs a vnotch specimen (arenite sample with sample.geometry = "
        "\"vnotch\")");
  const auto dims = block->dimensions();
  const auto& o = v_.test;
  const auto& m = m_;
  s_ = VNotchState{};
  truth_flags_.clear();
  spin_flags_.clear();
  s_.block = dims;
  s_.porosity = specimen.porosity;
  s_.coordination_number = specimen.coordination_number;

  // ---- frame: grain size, extents, face ------------------------------------------------
  const std::size_t ng = sim.grain_count();
  double dsum = 0.0, zmin = 1e300, zmax = -1e300, yface = 1e300, dmin = 1e300, dmax = 0.0;
  for (std::size_t g = 0; g < ng; ++g) {
    const double dg =
        2.0 * std::cbrt(3.0 * sim.grain_masses()[g] / (4.0 * kPi * m.grain_density_kg_m3));
    dsum += dg;
    dmin = std::min(dmin, dg);
    dmax = std::max(dmax, dg);
  }
  const double d = dsum / static_cast<double>(ng);
  for (std::size_t s = 0; s < sim.sphere_count(); ++s) {
    const auto& p = sim.sphere_positions()[s];
    const double r = sim.sphere_radii()[s];
    zmin = std::min(zmin, p.z() - r);
    zmax = std::max(zmax, p.z() + r);
    yface = std::min(yface, p.y() - r);
  }
  const double height = zmax - zmin;
  // indenter: bottom grains within ±width/2 of x = 0 (stable ids)
  std::vector<std::uint32_t> indenter_ids;
  for (std::size_t g = 0; g < ng; ++g) {
    double bottom = 1e300;
    for (std::uint32_t s = sim.grain_first_sphere(g);
         s < sim.grain_first_sphere(g) + sim.grain_sphere_count(g); ++s)
      bottom = std::min(bottom, sim.sphere_positions()[s].z() - sim.sphere_radii()[s]);
    if (bottom <= zmin + 0.5 * d &&
        std::fabs(sim.grain_positions()[g].x()) <= 0.5 * o.indenter_width_diameters * d)
      indenter_ids.push_back(sim.grain_ids()[g]);
  }
  std::sort(indenter_ids.begin(), indenter_ids.end());
  if (indenter_ids.empty()) {
    throw InputError(fmt::format(
        "vnotch: no bottom grain lies within the indenter width {} grain diameters of x = 0; "
        "increase test.indenter_width_diameters",
        o.indenter_width_diameters));
  }
  const auto face_idx = measure::face_layer_grains(sim, yface, +1, o.surface_layer_diameters * d);
  if (face_idx.size() < 10)
    throw InputError(
        "vnotch: fewer than 10 grains in the front-face layer; increase "
        "test.surface_layer_diameters");
  std::vector<std::uint32_t> face_ids;
  for (const auto g : face_idx) face_ids.push_back(sim.grain_ids()[g]);

  model::PlaneWall top;
  top.name = "shoulder_platen";
  top.point = Vec3(0, 0, zmax);
  top.normal = -Vec3::UnitZ();
  top.friction_coefficient = o.platen_friction_coefficient;
  std::size_t top_wall = std::numeric_limits<std::size_t>::max();
  std::vector<std::uint32_t> support_ids;
  if (o.loading == "edge_supports") {
    // the block's own top-layer grains within one indenter width of each outer edge, held
    for (std::size_t g = 0; g < ng; ++g) {
      double top_z = -1e300;
      for (std::uint32_t s = sim.grain_first_sphere(g);
           s < sim.grain_first_sphere(g) + sim.grain_sphere_count(g); ++s)
        top_z = std::max(top_z, sim.sphere_positions()[s].z() + sim.sphere_radii()[s]);
      if (top_z >= zmax - 0.5 * d && std::fabs(sim.grain_positions()[g].x()) >=
                                         0.5 * dims.width_m - o.indenter_width_diameters * d)
        support_ids.push_back(sim.grain_ids()[g]);
    }
    std::sort(support_ids.begin(), support_ids.end());
    if (support_ids.empty())
      throw InputError(
          "vnotch: loading = edge_supports found no top grain near the outer edges; increase "
          "test.indenter_width_diameters");
  } else {
    top_wall = sim.add_plane_wall(top);
  }
  for (std::size_t g = 0; g < ng; ++g) {
    if (std::binary_search(indenter_ids.begin(), indenter_ids.end(), sim.grain_ids()[g]) ||
        std::binary_search(support_ids.begin(), support_ids.end(), sim.grain_ids()[g]))
      sim.set_grain_fixed(g, true);
  }
  sim.step();  // fixes the time step (at rest)
  {
    // the truth grains: face-layer grains within reach of every point-of-interest reading
    // (the widest searches 3 radii from the tip) and its kernel
    const double tip_z = dims.height_m - dims.notch_depth_m;
    const double reach = 3.0 * o.poi_search_radius_m + 3.0 * o.smoothing_width_diameters * d + d;
    for (const auto g : face_idx) {
      const Vec3& x = sim.grain_positions()[g];
      if (std::hypot(x.x(), x.z() - tip_z) <= reach) s_.truth_ids.push_back(sim.grain_ids()[g]);
    }
    std::sort(s_.truth_ids.begin(), s_.truth_ids.end());
    truth_flags_.clear();
    spin_flags_.clear();
    s_.truth_s0 = measure::capture_pairs(sim, truth_flags());
  }
  const double wave_speed = std::sqrt(m.youngs_modulus_pa / m.bulk_density_kg_m3);
  const double strain_ref = m.bond_normal_strength_mean_pa / m.youngs_modulus_pa;
  const double speed = o.indenter_speed_m_s > 0 ? o.indenter_speed_m_s
                                                : strain_ref * wave_speed / o.wave_transits_to_peak;
  s_.steps_per_record = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(
             std::ceil(strain_ref * height / o.records_to_peak / (speed * sim.timestep()))));
  s_.max_disp = o.max_displacement_m > 0 ? o.max_displacement_m : 0.05 * height;
  s_.guard_n = o.peak_guard_fraction * m.bond_normal_strength_mean_pa * dims.thickness_m * d;
  // the indenter speed ramps up linearly over ramp_s (ten elastic-wave transits of the
  // height), so that seating the block against the platen does not send a load spike
  s_.ramp_s = 10.0 * height / wave_speed;
  s_.t0 = sim.time();
  s_.step0 = sim.steps();
  s_.ref_by_id = measure::positions_by_id(sim);
  s_.d = d;
  s_.dmin = dmin;
  s_.dmax = dmax;
  s_.zmin = zmin;
  s_.zmax = zmax;
  s_.height = height;
  s_.indenter_ids = std::move(indenter_ids);
  s_.face_ids = std::move(face_ids);
  s_.top_wall = top_wall;
  s_.support_ids = std::move(support_ids);
  s_.speed = speed;
  record(sim, sink);
}

void VNotchLabTest::record(const engine::Simulation& sim, RecordSink& sink) {
  const auto& o = v_.test;
  const std::size_t ng = sim.grain_count();
  std::vector<std::size_t> order(s_.ref_by_id.size());
  for (std::size_t g = 0; g < ng; ++g) order[sim.grain_ids()[g]] = g;
  double load_indenter = 0.0;
  for (const auto id : s_.indenter_ids) load_indenter -= sim.grain_forces()[order[id]].z();
  const double disp =
      sim.grain_positions()[order[s_.indenter_ids[0]]].z() - s_.ref_by_id[s_.indenter_ids[0]].z();
  double react = 0.0;
  if (s_.support_ids.empty()) {
    react = sim.plane_walls()[s_.top_wall].normal_force();
  } else {
    for (const auto id : s_.support_ids) react += sim.grain_forces()[order[id]].z();
  }
  // P: mean of the indenter load and the platen reaction (equal in equilibrium; the mean
  // cancels the block's momentum change to first order)
  const double load = 0.5 * (load_indenter + react);
  const auto ct = sim.cracks_of_mode(engine::CrackMode::Tensile),
             cs = sim.cracks_of_mode(engine::CrackMode::Shear);
  s_.curve.push_back({sim.time() - s_.t0, static_cast<double>(sim.steps()), disp, load,
                      load_indenter, react, static_cast<double>(ct), static_cast<double>(cs),
                      sim.kinetic_energy()});
  if (load > s_.peak) {
    s_.peak = load;
    s_.peak_row = s_.curve.size() - 1;
    // capture the front face at the new load maximum
    FaceStage st;
    st.load_n = load;
    st.displacement_m = disp;
    st.time_s = sim.time();
    st.step = sim.steps();
    st.cracks = sim.cracks().size();
    const auto stress = measure::grain_stresses(sim, s_.porosity);
    std::vector<std::size_t> idx;
    for (const auto id : s_.face_ids) idx.push_back(order[id]);
    st.samples = measure::face_samples(sim, stress, idx, s_.porosity);
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const Vec3 u = sim.grain_positions()[idx[k]] - s_.ref_by_id[s_.face_ids[k]];
      st.ux_m.push_back(u.x());
      st.uz_m.push_back(u.z());
    }
    s_.stages.push_back(std::move(st));
    s_.truth_by_stage.push_back(truth_now(sim));
  }
  if (s_.peak > s_.guard_n && ct + cs > 0 && sim.time() - s_.t0 > s_.ramp_s)
    s_.armed = true;  // a failure breaks bonds
  if (s_.armed && load < o.stop_load_fraction * s_.peak) {
    s_.stop_reason = fmt::format("load fell to {:.0f} % of its peak", 100 * o.stop_load_fraction);
  } else if (disp >= s_.max_disp) {
    s_.stop_reason = fmt::format("indenter displacement reached {:.4g} mm", s_.max_disp * 1e3);
  } else if (o.max_steps > 0 && sim.steps() - s_.step0 >= o.max_steps) {
    s_.stop_reason = fmt::format("max_steps = {} loading steps reached", o.max_steps);
  }
  sink.record(sim, s_.curve.back(), disp / s_.height);
}

bool VNotchLabTest::advance(engine::Simulation& sim, std::uint64_t step_budget, RecordSink& sink) {
  if (!s_.stop_reason.empty()) return false;
  const std::uint64_t spr = s_.steps_per_record;
  if (s_.record_steps_done == 0) s_.ramp_interval = sim.time() - s_.t0 < s_.ramp_s;
  std::uint64_t left = step_budget;
  while (s_.record_steps_done < spr && left > 0) {
    const std::uint64_t done = s_.record_steps_done;
    std::uint64_t n = 0;
    if (s_.ramp_interval) {
      // chunks of 10 steps from the start of the interval, the speed set at each chunk's
      // start (a budget that ends inside a chunk continues it at the same speed)
      const std::uint64_t chunk_start = done - done % 10;
      const std::uint64_t chunk = std::min<std::uint64_t>(10, spr - chunk_start);
      if (done == chunk_start)
        set_indenter_speed(
            sim, s_.speed * std::min(1.0, (sim.time() - s_.t0 +
                                           0.5 * static_cast<double>(chunk) * sim.timestep()) /
                                              s_.ramp_s));
      n = std::min(chunk_start + chunk - done, left);
    } else {
      if (done == 0) set_indenter_speed(sim, s_.speed);
      n = std::min(spr - done, left);
    }
    run_tracked(sim, n);
    s_.record_steps_done += n;
    left -= n;
  }
  if (s_.record_steps_done < spr) return true;
  s_.record_steps_done = 0;
  record(sim, sink);
  return s_.stop_reason.empty();
}

LabTestReport VNotchLabTest::summarize(const engine::Simulation& sim, const SummaryInputs& si) {
  const auto& o = v_.test;
  const auto& m = m_;
  const sample::VNotchBlock block_geometry(s_.block);
  const auto* block = &block_geometry;
  const auto dims = block->dimensions();
  const double d = s_.d, dmin = s_.dmin, dmax = s_.dmax, zmin = s_.zmin, height = s_.height;
  const double porosity = s_.porosity, peak = s_.peak, speed = s_.speed;
  const std::size_t peak_row = s_.peak_row;
  const std::string& stop_reason = s_.stop_reason;
  const auto& stages = s_.stages;
  const auto& face_ids = s_.face_ids;
  const auto& ref_by_id = s_.ref_by_id;
  std::vector<double> c_disp, c_load, c_react, c_ct, c_cs;
  for (const auto& r : s_.curve) {
    c_disp.push_back(r[2]);
    c_load.push_back(r[3]);
    c_react.push_back(r[5]);
    c_ct.push_back(r[6]);
    c_cs.push_back(r[7]);
  }
  fs::create_directories(si.out_dir / "psa" / "maps");
  fs::create_directories(si.out_dir / "psa" / "grids");
  nlohmann::json notes = nlohmann::json::array();
  notes.push_back(
      "the indenter is the specimen's own bottom-layer grains moved kinematically (bonded to the "
      "block): a "
      "rigid, glued line load, not a frictional roller");
  std::vector<double> crack_x, crack_z;
  for (const auto& c : sim.cracks()) {
    crack_x.push_back(c.position.x());
    crack_z.push_back(c.position.z());
  }

  // ---- photo-stress analysis -----------------------------------------------------------
  const double pu = peak;
  const double spacing = o.grid_spacing_m > 0 ? o.grid_spacing_m : 0.25 * d;
  const auto grid = measure::make_face_grid(
      -0.5 * dims.width_m, 0.5 * dims.width_m, 0.0, dims.height_m, spacing,
      [&](double x, double z) { return block->contains(Eigen::Vector3d(x, 0.0, z)); });
  measure::CoatingParameters cp;
  cp.thickness_m = o.coating_thickness_m;
  cp.strain_optic_coefficient = o.strain_optic_coefficient;
  cp.youngs_modulus_pa = m.youngs_modulus_pa;
  cp.poisson_ratio = m.poisson_ratio;
  const double kernel = o.smoothing_width_diameters * d;
  auto fields_of = [&](const FaceStage& st) {
    Fields f;
    f.stress = measure::smooth_face_stress(st.samples, grid, kernel);
    f.coating = measure::simulate_coating(f.stress, cp);
    return f;
  };
  auto nearest_stage = [&](double fraction) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < stages.size(); ++i)
      if (std::fabs(stages[i].load_n - fraction * pu) <
          std::fabs(stages[best].load_n - fraction * pu))
        best = i;
    return best;
  };
  const double tip_z = dims.height_m - dims.notch_depth_m;
  nlohmann::json psa = nlohmann::json::object();
  nlohmann::json results;
  std::vector<std::string> outputs;
  const bool have_stages = !stages.empty() && pu > 0;
  measure::PointsOfInterest poi;
  Vec3 e_perp = Vec3::UnitZ(), e_par = Vec3::UnitX();
  std::vector<double> xs_mm, zs_mm;
  for (std::size_t i = 0; i < grid.nx; ++i) xs_mm.push_back(grid.x(i) * 1e3);
  for (std::size_t j = 0; j < grid.nz; ++j) zs_mm.push_back(grid.z(j) * 1e3);
  // notch outline (the face profile, closed)
  const double b = block->notch_mouth_half_width_m(), w2 = 0.5 * dims.width_m, hh = dims.height_m;
  report::MapOverlay outline{
      "specimen outline and notch",
      {-w2 * 1e3, w2 * 1e3, w2 * 1e3, b * 1e3, 0.0, -b * 1e3, -w2 * 1e3, -w2 * 1e3},
      {0.0, 0.0, hh * 1e3, hh * 1e3, tip_z * 1e3, hh * 1e3, hh * 1e3, 0.0},
      "lines lw 2 lc rgb 'black'"};
  const double iw = 0.5 * o.indenter_width_diameters * d * 1e3;
  report::MapOverlay indenter{"indenter", {-iw, iw}, {0.0, 0.0}, "lines lw 6 lc rgb '#404040'"};
  // crack path (all cracks of the test) and the ridge
  const double path_zlo = zmin + 2.0 * d, path_zhi = tip_z;
  const auto path = measure::crack_path(crack_x, crack_z, path_zlo, path_zhi, d, 1);
  report::MapOverlay path_ov{
      "crack path (end of test)", {}, {}, "linespoints lw 2 dt 2 pt 6 ps 0.6 lc rgb '#00a0ff'"};
  for (const auto& p : path) {
    path_ov.x_mm.push_back(p[0] * 1e3);
    path_ov.z_mm.push_back(p[1] * 1e3);
  }
  nlohmann::json plots = nlohmann::json::array();
  bool gnuplot_ok = si.plots && report::gnuplot_available();
  if (si.plots && !gnuplot_ok)
    notes.push_back("plots skipped: gnuplot with the pngcairo terminal was not found");
  auto draw = [&](const std::string& rel, report::FaceMap map, std::vector<report::MapOverlay> ov) {
    if (!gnuplot_ok) return;
    map.x_mm = xs_mm;
    map.z_mm = zs_mm;
    try {
      report::plot_face_map(si.out_dir / rel, map, ov);
      plots.push_back(rel);
    } catch (const std::exception& e) {
      notes.push_back(fmt::format("map {} skipped: {}", rel, e.what()));
    }
  };
  auto write_grid = [&](const std::string& rel, const Fields& f) {
    std::vector<std::vector<double>> cols(15);
    const auto& c = f.coating;
    for (std::size_t j = 0; j < grid.nz; ++j)
      for (std::size_t i = 0; i < grid.nx; ++i) {
        const auto k = grid.index(i, j);
        if (!grid.inside[k]) continue;
        const double row[15] = {grid.x(i) * 1e3,
                                grid.z(j) * 1e3,
                                f.stress.sxx_pa[k] * 1e-6,
                                f.stress.szz_pa[k] * 1e-6,
                                f.stress.sxz_pa[k] * 1e-6,
                                c.exx[k],
                                c.ezz[k],
                                c.gxz[k],
                                c.e1[k],
                                c.e2[k],
                                c.theta1_deg[k],
                                c.retardation_m[k] * 1e9,
                                c.max_shear_strain[k],
                                c.gamma0[k],
                                c.gamma45[k]};
        for (int q = 0; q < 15; ++q) cols[static_cast<std::size_t>(q)].push_back(row[q]);
      }
    io::write_file_atomic(
        si.out_dir / rel,
        io::format_csv({"x_mm", "z_mm", "sigma_xx_mpa", "sigma_zz_mpa", "sigma_xz_mpa", "strain_xx",
                        "strain_zz", "shear_strain_xz", "strain_1", "strain_2", "theta1_deg",
                        "retardation_nm", "max_shear_strain", "gamma0", "gamma45"},
                       cols));
    outputs.push_back(rel);
  };
  auto to_scaled = [](const std::vector<double>& v, double f) { return scaled(v, f); };
  auto poi_overlays = [&]() {
    std::vector<report::MapOverlay> ov;
    if (poi.valid) {
      ov.push_back({"perpendicular point",
                    {poi.perp_x_m * 1e3},
                    {poi.perp_z_m * 1e3},
                    "points pt 9 ps 2.2 lc rgb '#00ff00'"});
      ov.push_back({"parallel point",
                    {poi.par_x_m * 1e3},
                    {poi.par_z_m * 1e3},
                    "points pt 5 ps 2 lc rgb '#00ffff'"});
    }
    return ov;
  };
  auto cracks_until = [&](double time_s) {
    report::MapOverlay ov{"cracks so far", {}, {}, "points pt 7 ps 0.35 lc rgb '#303030'"};
    for (const auto& c : sim.cracks()) {
      if (c.time_s > time_s) break;
      ov.x_mm.push_back(c.position.x() * 1e3);
      ov.z_mm.push_back(c.position.z() * 1e3);
    }
    return ov;
  };
  auto maps_for = [&](const FaceStage& st, const Fields& f, const std::string& tag,
                      const std::string& stage_title) {
    std::vector<report::MapOverlay> ov{outline, indenter, cracks_until(st.time_s), path_ov};
    for (auto& p : poi_overlays()) ov.push_back(p);
    report::FaceMap ret{"Simulated retardation delta = 2 t f (e1 - e2), " + stage_title,
                        "retardation (nm)",
                        {},
                        {},
                        to_scaled(f.coating.retardation_m, 1e9),
                        report::MapPalette::Isochromatic,
                        std::nullopt,
                        std::nullopt};
    draw("psa/maps/retardation_" + tag + ".png", ret, ov);
    report::FaceMap gm{"Maximum shear strain e1 - e2, " + stage_title,
                       "max shear strain (microstrain)",
                       {},
                       {},
                       to_scaled(f.coating.max_shear_strain, 1e6),
                       report::MapPalette::Sequential,
                       0.0,
                       std::nullopt};
    draw("psa/maps/max_shear_" + tag + ".png", gm, ov);
    report::FaceMap g0{
        "gamma0 = e_zz - e_xx (red: vertical dominates, perp; blue: horizontal, par), " +
            stage_title,
        "gamma0 (microstrain)",
        {},
        {},
        to_scaled(f.coating.gamma0, 1e6),
        report::MapPalette::Diverging,
        std::nullopt,
        std::nullopt};
    draw("psa/maps/gamma0_" + tag + ".png", g0, ov);
  };

  std::vector<Reading> readings;
  std::vector<double> st_frac, st_load, st_dret_perp, st_dret_par, st_u_perp, st_u_par, st_c_perp,
      st_c_par, st_th_perp, st_th_par, st_ux_perp, st_uz_perp, st_ux_par, st_uz_par;
  if (have_stages) {
    // points of interest on the reference map
    const auto& ref_stage = stages[nearest_stage(o.poi_reference_load_fraction)];
    const auto ref_fields = fields_of(ref_stage);
    // the points of one reading: gamma0 (today's: the largest and smallest εzz − εxx within
    // the search radius), gamma45 (of γxz), orthogonal (Fig. 4 read as a pair of orthogonal
    // principal directions: ⊥ as gamma0, ∥ the most negative εzz − εxx — horizontal
    // dominant — within three search radii; invalid when there is none)
    auto locate = [&](const std::string& component, measure::PointsOfInterest& p, Vec3& ep,
                      Vec3& eq) {
      // nodes closer than half a grain diameter to an edge of the face are not eligible
      // (the smoothed field there rests on a cut kernel)
      measure::CoatingField eligible = ref_fields.coating;
      if (component == "gamma45") eligible.gamma0 = eligible.gamma45;  // the ±45° shear lobes
      for (std::size_t j = 0; j < grid.nz; ++j)
        for (std::size_t i = 0; i < grid.nx; ++i)
          if (block->signed_distance(Eigen::Vector3d(grid.x(i), 0.0, grid.z(j))) > -0.5 * d)
            eligible.gamma0[grid.index(i, j)] = kNaN;
      p = measure::find_points_of_interest(grid, eligible, 0.0, tip_z, o.poi_search_radius_m);
      if (component == "orthogonal" && p.valid) {
        const auto wide = measure::find_points_of_interest(grid, eligible, 0.0, tip_z,
                                                           3.0 * o.poi_search_radius_m);
        p.par_node = wide.par_node;
        p.par_x_m = wide.par_x_m;
        p.par_z_m = wide.par_z_m;
        p.par_gamma0 = wide.par_gamma0;
        if (!(p.par_gamma0 < 0)) p.valid = false;
      }
      ep = Vec3::UnitZ();
      eq = Vec3::UnitX();
      if (p.valid) {
        const double th_perp = ref_fields.coating.theta1_deg[p.perp_node] * kPi / 180.0;
        const double th_par = ref_fields.coating.theta1_deg[p.par_node] * kPi / 180.0;
        ep = Vec3(std::cos(th_perp), 0.0, std::sin(th_perp));
        eq = Vec3(std::cos(th_par), 0.0, std::sin(th_par));
      }
    };
    locate(o.poi_component, poi, e_perp, e_par);
    if (poi.valid) {
      if (o.poi_component == "gamma0" && !(poi.par_gamma0 < 0)) {
        notes.push_back(
            fmt::format("no negative gamma0 (horizontal-dominant) region within {:.1f} mm of the "
                        "notch tip: the "
                        "parallel point is the least vertical-dominant node (gamma0 = {:.3g})",
                        o.poi_search_radius_m * 1e3, poi.par_gamma0));
      }
    } else if (o.poi_component == "orthogonal") {
      notes.push_back(fmt::format(
          "poi_component = orthogonal: no negative gamma0 (horizontal-dominant) node within "
          "{:.1f} mm of the notch tip: no points of interest",
          3e3 * o.poi_search_radius_m));
    } else {
      notes.push_back(
          "no grid node within poi_search_radius_mm of the notch tip: no points of interest");
    }
    // load steps of one reading at its points
    std::map<std::size_t, Fields> field_cache;
    auto stage_fields = [&](std::size_t si) -> const Fields& {
      auto it = field_cache.find(si);
      if (it == field_cache.end()) it = field_cache.emplace(si, fields_of(stages[si])).first;
      return it->second;
    };
    auto steps_for = [&](const measure::PointsOfInterest& p, const Vec3& ep, const Vec3& eq,
                         const std::string& displacement, StepColumns& c) {
      std::vector<std::size_t> used;
      for (int k = 1; k <= o.psa_steps && p.valid; ++k) {
        const double target = o.psa_max_load_fraction * k / o.psa_steps;
        const std::size_t si = nearest_stage(target);
        if (std::find(used.begin(), used.end(), si) != used.end()) continue;
        used.push_back(si);
        const auto& st = stages[si];
        const auto& f = stage_fields(si);
        auto at = [&](const std::vector<double>& fld, bool perp) {
          return measure::sample_grid(grid, fld, perp ? p.perp_x_m : p.par_x_m,
                                      perp ? p.perp_z_m : p.par_z_m);
        };
        auto disp_at = [&](double px, double pz, double& ux, double& uz) {
          double sw = 0.0, sx = 0.0, sz = 0.0;
          for (std::size_t q = 0; q < face_ids.size(); ++q) {
            const Vec3& r0 = ref_by_id[face_ids[q]];
            const double r2 = (r0.x() - px) * (r0.x() - px) + (r0.z() - pz) * (r0.z() - pz);
            if (r2 > 9 * kernel * kernel) continue;
            const double w = std::exp(-0.5 * r2 / (kernel * kernel));
            sw += w;
            sx += w * st.ux_m[q];
            sz += w * st.uz_m[q];
          }
          ux = sw > 0 ? sx / sw : kNaN;
          uz = sw > 0 ? sz / sw : kNaN;
        };
        // the relative displacement of contiguous grains: the strain along the direction
        // (fitted to the face grains' displacements, the same kernel) times the grain size
        auto relative_at = [&](double px, double pz, const Vec3& e) {
          std::vector<double> x0, z0;
          for (const auto id : face_ids) {
            x0.push_back(ref_by_id[id].x());
            z0.push_back(ref_by_id[id].z());
          }
          const auto e_loc = measure::local_strain(x0, z0, st.ux_m, st.uz_m, px, pz, kernel);
          if (!e_loc.valid) return kNaN;
          return d * (e_loc.exx * e.x() * e.x() + 2 * e_loc.exz * e.x() * e.z() +
                      e_loc.ezz * e.z() * e.z());
        };
        double uxp, uzp, uxq, uzq;
        disp_at(p.perp_x_m, p.perp_z_m, uxp, uzp);
        disp_at(p.par_x_m, p.par_z_m, uxq, uzq);
        c.stage.push_back(si);
        c.frac.push_back(st.load_n / pu);
        c.load.push_back(st.load_n);
        c.dret_perp.push_back(at(f.coating.retardation_m, true));
        c.dret_par.push_back(at(f.coating.retardation_m, false));
        c.c_perp.push_back(2 * cp.thickness_m * cp.strain_optic_coefficient *
                           std::fabs(at(f.coating.gamma0, true)));
        c.c_par.push_back(2 * cp.thickness_m * cp.strain_optic_coefficient *
                          std::fabs(at(f.coating.gamma0, false)));
        c.th_perp.push_back(at(f.coating.theta1_deg, true));
        c.th_par.push_back(at(f.coating.theta1_deg, false));
        c.ux_perp.push_back(uxp);
        c.uz_perp.push_back(uzp);
        c.ux_par.push_back(uxq);
        c.uz_par.push_back(uzq);
        if (displacement == "relative") {
          c.u_perp.push_back(relative_at(p.perp_x_m, p.perp_z_m, ep));
          c.u_par.push_back(relative_at(p.par_x_m, p.par_z_m, eq));
        } else {
          c.u_perp.push_back(uxp * ep.x() + uzp * ep.z());
          c.u_par.push_back(uxq * eq.x() + uzq * eq.z());
        }
      }
      // orient each displacement so that it grows with the load
      for (auto* u : {&c.u_perp, &c.u_par}) {
        if (!u->empty() && u->back() < 0)
          for (auto& x : *u) x = -x;
      }
    };
    {
      StepColumns c;
      steps_for(poi, e_perp, e_par, o.psa_displacement, c);
      st_frac = c.frac;
      st_load = c.load;
      st_dret_perp = c.dret_perp;
      st_dret_par = c.dret_par;
      st_u_perp = c.u_perp;
      st_u_par = c.u_par;
      st_c_perp = c.c_perp;
      st_c_par = c.c_par;
      st_th_perp = c.th_perp;
      st_th_par = c.th_par;
      st_ux_perp = c.ux_perp;
      st_uz_perp = c.uz_perp;
      st_ux_par = c.ux_par;
      st_uz_par = c.uz_par;
    }
    // every reading of the method on this one run (post-processing only)
    for (const std::string comp : {"gamma0", "gamma45", "orthogonal"}) {
      measure::PointsOfInterest p;
      Vec3 ep, eq;
      locate(comp, p, ep, eq);
      for (const std::string disp : {"absolute", "relative"}) {
        Reading r;
        r.component = comp;
        r.displacement = disp;
        r.poi = p;
        r.e_perp = ep;
        r.e_par = eq;
        steps_for(p, ep, eq, disp, r.cols);
        if (p.valid && !r.cols.stage.empty()) {
          // the truth, the local stress and the local strain at the two points, at the
          // reading's highest load step
          const std::size_t si = r.cols.stage.back();
          const auto& f = stage_fields(si);
          const auto& tr = s_.truth_by_stage[si];
          std::vector<double> x0, z0;
          for (const auto id : face_ids) {
            x0.push_back(ref_by_id[id].x());
            z0.push_back(ref_by_id[id].z());
          }
          for (int side = 0; side < 2; ++side) {
            const double px = side == 0 ? p.perp_x_m : p.par_x_m;
            const double pz = side == 0 ? p.perp_z_m : p.par_z_m;
            PointTruth& t = side == 0 ? r.perp : r.par;
            double sw = 0.0, sk = 0.0, skn = 0.0, sks = 0.0;
            for (std::size_t g = 0; g < s_.truth_ids.size(); ++g) {
              if (!(tr[4 * g] > 0)) continue;
              const Vec3& r0 = ref_by_id[s_.truth_ids[g]];
              const double r2 = (r0.x() - px) * (r0.x() - px) + (r0.z() - pz) * (r0.z() - pz);
              if (r2 > 9 * kernel * kernel) continue;
              const double w = std::exp(-0.5 * r2 / (kernel * kernel));
              sw += w;
              sk += w * tr[4 * g + 1];
              skn += w * tr[4 * g + 2];
              sks += w * tr[4 * g + 3];
              t.pairs += static_cast<std::size_t>(tr[4 * g]);
            }
            t.k = sw > 0 ? sk / sw : kNaN;
            t.kn = sw > 0 ? skn / sw : kNaN;
            t.ks = sw > 0 ? sks / sw : kNaN;
            t.sxx = measure::sample_grid(grid, f.stress.sxx_pa, px, pz);
            t.szz = measure::sample_grid(grid, f.stress.szz_pa, px, pz);
            t.sxz = measure::sample_grid(grid, f.stress.sxz_pa, px, pz);
            t.strain =
                measure::local_strain(x0, z0, stages[si].ux_m, stages[si].uz_m, px, pz, kernel);
          }
        }
        readings.push_back(std::move(r));
      }
    }
    // maps
    for (const double f : o.map_load_fractions) {
      const auto& st = stages[nearest_stage(f)];
      const auto fl = fields_of(st);
      const std::string tag = pct_tag(f);
      write_grid("psa/grids/field_" + tag + ".csv", fl);
      maps_for(st, fl, tag, fmt::format("P/Pu = {:.2f}", st.load_n / pu));
    }
    // verge of failure: the peak stage, ridge of maximum shear against the crack path
    const auto& fail = stages.back();
    const auto ff = fields_of(fail);
    write_grid("psa/grids/field_failure.csv", ff);
    maps_for(fail, ff, "failure", "verge of failure (P = Pu)");
    const auto ridge =
        measure::ridge_by_rows(grid, ff.coating.max_shear_strain, path_zlo, path_zhi);
    const double dist = measure::mean_distance_to_path(path, ridge);
    const double dist_back = measure::mean_distance_to_path(ridge, path);
    double abs_x = 0.0;
    for (const auto& p : path) abs_x += std::fabs(p[0]);
    psa["crack_path_vs_max_shear"] = {
        {"crack_path_points", path.size()},
        {"ridge_points", ridge.size()},
        {"z_range_mm", {path_zlo * 1e3, path_zhi * 1e3}},
        {"mean_distance_crack_to_ridge_diameters",
         std::isfinite(dist) ? nlohmann::json(dist / d) : nlohmann::json()},
        {"mean_distance_ridge_to_crack_diameters",
         std::isfinite(dist_back) ? nlohmann::json(dist_back / d) : nlohmann::json()},
        {"crack_path_mean_abs_x_diameters",
         path.empty() ? nlohmann::json() : nlohmann::json(abs_x / path.size() / d)},
        {"definition",
         "crack path: median x of all crack positions (front view, all y) per z bin of one grain "
         "diameter between 2 "
         "diameters above the base and the notch tip; ridge: x of the largest max-shear strain in "
         "each grid row of the "
         "verge-of-failure map over the same z range; distance: mean over crack-path points of the "
         "distance to the ridge "
         "polyline"}};
    {
      std::vector<std::vector<double>> cols(4);
      for (const auto& p : ridge) {
        cols[0].push_back(p[0] * 1e3);
        cols[1].push_back(p[1] * 1e3);
      }
      std::vector<std::vector<double>> pc(2);
      for (const auto& p : path) {
        pc[0].push_back(p[0] * 1e3);
        pc[1].push_back(p[1] * 1e3);
      }
      io::write_file_atomic(si.out_dir / "psa" / "max_shear_ridge.csv",
                            io::format_csv({"x_mm", "z_mm"}, {cols[0], cols[1]}));
      io::write_file_atomic(si.out_dir / "psa" / "crack_path.csv",
                            io::format_csv({"x_mm", "z_mm"}, pc));
      report::MapOverlay ridge_ov{"max-shear ridge (per row)", scaled(cols[0], 1.0),
                                  scaled(cols[1], 1.0), "lines lw 2 lc rgb '#ff00ff'"};
      std::vector<report::MapOverlay> ov{outline, indenter, cracks_until(1e300), path_ov, ridge_ov};
      report::FaceMap gm{
          "Fig. 8: maximum shear strain at the verge of failure, crack path and max-shear ridge",
          "max shear strain (microstrain)",
          {},
          {},
          scaled(ff.coating.max_shear_strain, 1e6),
          report::MapPalette::Isochromatic,
          0.0,
          std::nullopt};
      draw("psa/maps/crack_path_vs_max_shear.png", gm, ov);
    }
  } else {
    notes.push_back("the load never rose above zero: no photo-stress analysis");
  }

  // PSA CSV + lab.toml + in-run reduction
  nlohmann::json k0_json;
  if (!st_frac.empty()) {
    std::vector<double> stepno;
    for (std::size_t i = 0; i < st_frac.size(); ++i) stepno.push_back(static_cast<double>(i + 1));
    const std::string csv =
        "# Arenite V-notch simulation: simulated reflective photo-stress analysis "
        "(docs/vnotch.md).\n"
        "# retardation_*_nm: delta = 2 t f (e1 - e2) at the perpendicular / parallel point; "
        "displacement_*_um: grain\n"
        "# displacement at the point along its major principal direction (from the unloaded "
        "state).\n" +
        io::format_csv(
            {"step", "load_fraction", "load_n", "retardation_perp_nm", "retardation_par_nm",
             "displacement_perp_um", "displacement_par_um", "retardation_component_perp_nm",
             "retardation_component_par_nm", "theta1_perp_deg", "theta1_par_deg",
             "displacement_perp_x_um", "displacement_perp_z_um", "displacement_par_x_um",
             "displacement_par_z_um"},
            {stepno, st_frac, st_load, scaled(st_dret_perp, 1e9), scaled(st_dret_par, 1e9),
             scaled(st_u_perp, 1e6), scaled(st_u_par, 1e6), scaled(st_c_perp, 1e9),
             scaled(st_c_par, 1e9), st_th_perp, st_th_par, scaled(st_ux_perp, 1e6),
             scaled(st_uz_perp, 1e6), scaled(st_ux_par, 1e6), scaled(st_uz_par, 1e6)});
    io::write_file_atomic(si.out_dir / "psa" / "psa_load_steps.csv", csv);
    const double cn = std::min(14.0, s_.coordination_number);
    const std::string toml = fmt::format(
        "# Lab-data file written by `arenite run` (test.type = \"vnotch\") for the closed loop:\n"
        "#   arenite lab {}/psa/lab.toml --out DIR\n"
        "# The specimen's own E, nu (material), porosity, coordination number and grain size.\n"
        "[lab]\nname = \"Arenite V-notch simulation, K = {:.6g}\"\nstiffness_ratio_source = "
        "\"psa\"\n"
        "friction_from_mohr_coulomb = false\nmoduli_from_compression_test = false\n\n"
        "[grain]\ncoordination_number = {:.6g}\ngrain_diameter_min_um = "
        "{:.6g}\ngrain_diameter_max_um = {:.6g}\n\n"
        "[photo_stress]\ncsv = \"psa_load_steps.csv\"\ncoating_thickness_um = "
        "{:.6g}\ncoating_thickness_sd_um = {:.6g}\n"
        "strain_optic_coefficient = {:.6g}\nyoungs_modulus_gpa = {:.6g}\npoisson_ratio = "
        "{:.6g}\nporosity = {:.6g}\n"
        "coordination_number = {:.6g}\ngrain_diameter_um = {:.6g}\ngrain_area = "
        "\"sphere_surface\"\nfit_intercept = true\n"
        "fit_load_fraction_max = 1.0\n",
        si.out_dir.string(), m.stiffness_ratio, cn, dmin * 1e6, dmax * 1e6,
        o.coating_thickness_m * 1e6, o.coating_thickness_sd_m * 1e6, o.strain_optic_coefficient,
        m.youngs_modulus_pa * 1e-9, m.poisson_ratio, porosity, cn, d * 1e6);
    io::write_file_atomic(si.out_dir / "psa" / "lab.toml", toml);
    outputs.push_back("psa/psa_load_steps.csv");
    outputs.push_back("psa/lab.toml");
    lab::PhotoStressParameters pp;
    pp.coating_thickness_m = o.coating_thickness_m;
    pp.coating_thickness_sd_m = o.coating_thickness_sd_m;
    pp.strain_optic_coefficient = o.strain_optic_coefficient;
    pp.youngs_modulus_pa = m.youngs_modulus_pa;
    pp.poisson_ratio = m.poisson_ratio;
    pp.porosity = porosity;
    pp.coordination_number = cn;
    pp.grain_diameter_m = d;
    auto reduce_steps = [&](const std::vector<double>& frac, const std::vector<double>& rp,
                            const std::vector<double>& rq, const std::vector<double>& up,
                            const std::vector<double>& uq) -> nlohmann::json {
      lab::PhotoStressSteps steps{frac, rp, rq, up, uq};
      try {
        const auto r = lab::reduce_photo_stress(steps, pp);
        return {{"k1_mn_per_m", r.k1_fit.slope * 1e-6},
                {"k1_r_squared", r.k1_fit.r_squared},
                {"k2_mn_per_m", r.k2_fit.slope * 1e-6},
                {"k2_r_squared", r.k2_fit.r_squared},
                {"k0", r.k0.value},
                {"k0_standard_uncertainty", r.k0.standard_uncertainty},
                {"k0_ci95", {r.k0.ci95_low, r.k0.ci95_high}}};
      } catch (const std::invalid_argument& e) {
        return {{"k0", nullptr}, {"refused", e.what()}};
      }
    };
    auto reduce = [&](const std::vector<double>& rp, const std::vector<double>& rq) {
      return reduce_steps(st_frac, rp, rq, st_u_perp, st_u_par);
    };
    k0_json = reduce(st_dret_perp, st_dret_par);
    psa["k0_from_retardation_components"] = reduce(st_c_perp, st_c_par);
    // the readings of the method side by side with the contact-level truth at their points
    nlohmann::json rj = nlohmann::json::array();
    std::vector<std::vector<double>> rc(19);
    std::vector<std::string> rnames;
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    for (const auto& r : readings) {
      nlohmann::json k =
          r.poi.valid && r.cols.frac.size() >= 3
              ? reduce_steps(r.cols.frac, r.cols.dret_perp, r.cols.dret_par, r.cols.u_perp,
                             r.cols.u_par)
              : nlohmann::json({{"k0", nullptr}, {"refused", "no points of interest"}});
      auto point = [&](const PointTruth& t, double x, double z, const Vec3& e) {
        return nlohmann::json{
            {"mm", {x * 1e3, z * 1e3}},
            {"direction", {e.x(), e.z()}},
            {"contact_pairs", t.pairs},
            {"contact_stiffness_ratio", num(t.k)},
            {"contact_kn_mn_per_m", num(t.kn * 1e-6)},
            {"contact_ks_mn_per_m", num(t.ks * 1e-6)},
            {"stress_mpa", {num(t.sxx * 1e-6), num(t.szz * 1e-6), num(t.sxz * 1e-6)}},
            {"strain", t.strain.valid ? nlohmann::json({t.strain.exx, t.strain.ezz, t.strain.exz})
                                      : nlohmann::json()}};
      };
      rj.push_back({{"poi_component", r.component},
                    {"psa_displacement", r.displacement},
                    {"points_valid", r.poi.valid},
                    {"perp", point(r.perp, r.poi.perp_x_m, r.poi.perp_z_m, r.e_perp)},
                    {"par", point(r.par, r.poi.par_x_m, r.poi.par_z_m, r.e_par)},
                    {"reduction", k}});
      rnames.push_back(r.component + "/" + r.displacement);
      auto kv = [&](const char* key) {
        return k.contains(key) && k[key].is_number() ? k[key].get<double>() : kNaN;
      };
      const double ci_lo = k.contains("k0_ci95") ? k["k0_ci95"][0].get<double>() : kNaN;
      const double ci_hi = k.contains("k0_ci95") ? k["k0_ci95"][1].get<double>() : kNaN;
      const double row[19] = {static_cast<double>(rnames.size()),
                              r.poi.valid ? r.poi.perp_x_m * 1e3 : kNaN,
                              r.poi.valid ? r.poi.perp_z_m * 1e3 : kNaN,
                              r.poi.valid ? r.poi.par_x_m * 1e3 : kNaN,
                              r.poi.valid ? r.poi.par_z_m * 1e3 : kNaN,
                              kv("k1_mn_per_m"),
                              kv("k2_mn_per_m"),
                              kv("k0"),
                              ci_lo,
                              ci_hi,
                              kv("k1_r_squared"),
                              kv("k2_r_squared"),
                              r.perp.k,
                              r.par.k,
                              r.perp.kn * 1e-6,
                              r.perp.ks * 1e-6,
                              r.par.kn * 1e-6,
                              r.par.ks * 1e-6,
                              m.stiffness_ratio};
      for (int q = 0; q < 19; ++q) rc[static_cast<std::size_t>(q)].push_back(row[q]);
    }
    psa["k0_readings"] = rj;
    {
      std::string head =
          "# Arenite V-notch simulation: K0 of every reading of the PSA method beside the\n"
          "# contact-level stiffness ratio kn/ks measured at its points (docs/vnotch.md).\n# "
          "readings:";
      for (std::size_t i = 0; i < rnames.size(); ++i)
        head += fmt::format(" {}={}", i + 1, rnames[i]);
      head += "\n";
      io::write_file_atomic(
          si.out_dir / "psa" / "k0_readings.csv",
          head + io::format_csv(
                     {"reading", "perp_x_mm", "perp_z_mm", "par_x_mm", "par_z_mm", "k1_mn_per_m",
                      "k2_mn_per_m", "k0", "k0_ci95_low", "k0_ci95_high", "k1_r_squared",
                      "k2_r_squared", "contact_k_perp", "contact_k_par", "contact_kn_perp_mn_per_m",
                      "contact_ks_perp_mn_per_m", "contact_kn_par_mn_per_m",
                      "contact_ks_par_mn_per_m", "stiffness_ratio_input"},
                     rc));
      outputs.push_back("psa/k0_readings.csv");
    }
    for (const auto& r : readings)
      if (r.component == o.poi_component && r.displacement == o.psa_displacement)
        psa["contact_truth"] = {{"perp_contact_stiffness_ratio", num(r.perp.k)},
                                {"par_contact_stiffness_ratio", num(r.par.k)},
                                {"perp_contact_pairs", r.perp.pairs},
                                {"par_contact_pairs", r.par.pairs},
                                {"truth_grains", s_.truth_ids.size()},
                                {"definition",
                                 "per sphere pair of the face-layer grains near the notch tip: kn "
                                 "= normal force increment / normal relative displacement "
                                 "increment of the contact point, ks the same tangentially, both "
                                 "from the start of loading to the reading's highest PSA step; "
                                 "per grain the median over its pairs, at a point the kernel-"
                                 "weighted mean over the grains"}};
  }
  psa["k0"] = k0_json.is_null() ? nlohmann::json({{"k0", nullptr}}) : k0_json;
  psa["stiffness_ratio_input"] = m.stiffness_ratio;
  psa["points_of_interest"] = {
      {"valid", poi.valid},
      {"reference_load_fraction", o.poi_reference_load_fraction},
      {"component", o.poi_component},
      {"search_radius_mm", o.poi_search_radius_m * 1e3},
      {"perp_mm", {poi.perp_x_m * 1e3, poi.perp_z_m * 1e3}},
      {"par_mm", {poi.par_x_m * 1e3, poi.par_z_m * 1e3}},
      {"perp_gamma0", poi.valid ? nlohmann::json(poi.perp_gamma0) : nlohmann::json()},
      {"par_gamma0", poi.valid ? nlohmann::json(poi.par_gamma0) : nlohmann::json()},
      {"perp_direction", {e_perp.x(), e_perp.z()}},
      {"par_direction", {e_par.x(), e_par.z()}}};
  psa["load_steps"] = st_frac.size();
  psa["grid"] = {{"nx", grid.nx}, {"nz", grid.nz}, {"spacing_mm", spacing * 1e3}};
  psa["kernel_sd_mm"] = kernel * 1e3;
  psa["kernel_sd_diameters"] = o.smoothing_width_diameters;
  psa["surface_layer_grains"] = face_ids.size();
  psa["surface_layer_mm"] = o.surface_layer_diameters * d * 1e3;
  psa["coating"] = {{"thickness_um", o.coating_thickness_m * 1e6},
                    {"strain_optic_coefficient", o.strain_optic_coefficient},
                    {"youngs_modulus_gpa", m.youngs_modulus_pa * 1e-9},
                    {"poisson_ratio", m.poisson_ratio}};

  // load–displacement plots
  if (gnuplot_ok) {
    try {
      report::plot_curves(
          si.out_dir / "plots" / "load_displacement.png",
          "V-notch line loading: load - displacement", "indenter displacement (mm)", "load (kN)",
          {{"load P (mean of indenter and platen)", scaled(c_disp, 1e3), scaled(c_load, 1e-3),
            "lines lw 2"},
           {"platen reaction", scaled(c_disp, 1e3), scaled(c_react, 1e-3), "lines lw 1 dt 2"}});
      report::plot_curves(si.out_dir / "plots" / "cracks.png", "V-notch: micro-cracks",
                          "indenter displacement (mm)", "cracks",
                          {{"tensile", scaled(c_disp, 1e3), c_ct, "lines lw 2"},
                           {"shear", scaled(c_disp, 1e3), c_cs, "lines lw 2"}});
      plots.push_back("plots/load_displacement.png");
      plots.push_back("plots/cracks.png");
    } catch (const std::exception& e) {
      notes.push_back(std::string("plots skipped: ") + e.what());
    }
  }

  const std::uint64_t ct = sim.cracks_of_mode(engine::CrackMode::Tensile),
                      cs = sim.cracks_of_mode(engine::CrackMode::Shear);
  results["peak_load_n"] = pu;
  results["peak_load_kn"] = pu * 1e-3;
  results["peak_load_kn_per_m"] = pu / dims.thickness_m * 1e-3;
  results["displacement_at_peak_mm"] = c_disp.empty() ? 0.0 : c_disp[peak_row] * 1e3;
  results["final_displacement_mm"] = c_disp.empty() ? 0.0 : c_disp.back() * 1e3;
  results["stop_reason"] = stop_reason;
  results["cracks_tensile"] = ct;
  results["cracks_shear"] = cs;
  results["cracks_total"] = ct + cs;
  results["psa"] = psa;
  const double rate = speed / height;
  const double inertial = measure::inertial_number(rate, d, m.grain_density_kg_m3,
                                                   m.bond_normal_strength_mean_pa / 3.0);
  LabTestReport report;
  report.test = {
      {"type", "vnotch"},
      {"stop_load_fraction", o.stop_load_fraction},
      {"loading", o.loading == "edge_supports"
                      ? std::string("line load on the face opposite the notch (the bottom "
                                    "grains within the indenter width, moved at +z); the "
                                    "block held by its own top-layer grains within one "
                                    "indenter width of the two outer edges (glued, clamped "
                                    "supports): three-point bending, notch on the tension side")
                      : block->loading().description},
      {"loading_reading", o.loading},
      {"indenter_grains", s_.indenter_ids.size()},
      {"indenter_width_mm", o.indenter_width_diameters * d * 1e3}};
  report.results = results;
  report.headline = fmt::format(
      "peak load {} kN at indenter displacement {} mm; PSA K0 = {} (K = {}); crack path to "
      "max-shear ridge {} d",
      headline_number(results, "peak_load_kn", "{:.3f}"),
      headline_number(results, "displacement_at_peak_mm", "{:.4f}"),
      results["psa"].contains("k0") ? headline_number(results["psa"]["k0"], "k0", "{:.3f}")
                                    : std::string("n/a"),
      headline_number(results["psa"], "stiffness_ratio_input", "{:.3g}"),
      results["psa"].contains("crack_path_vs_max_shear")
          ? headline_number(results["psa"]["crack_path_vs_max_shear"],
                            "mean_distance_crack_to_ridge_diameters", "{:.2f}")
          : std::string("n/a"));
  report.specimen = {{"mean_grain_diameter_m", d},
                     {"geometry", block->describe()},
                     {"stiffness_ratio", m.stiffness_ratio}};
  report.numerics = {{"loading_steps", sim.steps() - s_.step0},
                     {"indenter_speed_m_s", speed},
                     {"axial_strain_rate_per_s", rate},
                     {"inertial_number", inertial},
                     {"steps_per_record", s_.steps_per_record}};
  for (const auto& n : notes) report.notes.push_back(n.get<std::string>());
  for (const auto& p : plots) report.plots.push_back(p.get<std::string>());
  report.files = outputs;
  return report;
}

std::unique_ptr<LabTest> parse_vnotch(const io::Config& cfg, const RunInputs& in) {
  return std::make_unique<VNotchLabTest>(parse_vnotch_inputs(cfg, in.config_file), in);
}

}  // namespace

LabTestType vnotch_lab_test() {
  LabTestType row;
  row.type = "vnotch";
  row.description = "V-notch line loading with photo-stress analysis";
  row.specimen_geometry = "vnotch";
  row.test_keys = vnotch_test_keys;
  row.parse = parse_vnotch;
  return row;
}

const VNotchInputs& vnotch_inputs(const RunInputs& in) {
  const auto* v = dynamic_cast<const VNotchLabTest*>(in.lab_test.get());
  if (!v)
    throw InputError(fmt::format("{}: test.type = \"{}\": a vnotch test is needed here",
                                 in.config_file.string(), in.test_type));
  return v->inputs();
}

}  // namespace arenite::lab_tests
