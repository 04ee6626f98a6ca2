// lab_tests/run_lab_test.cpp — see run_lab_test.hpp.
#include "arenite/lab_tests/run_lab_test.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>

#include "arenite/engine/engine_config.hpp"
#include "arenite/io/atomic_file.hpp"
#include "arenite/io/checkpoint.hpp"
#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/io/stop_signals.hpp"
#include "arenite/lab/isrm.hpp"
#include "arenite/lab_tests/lattice_cylinder.hpp"
#include "arenite/lab_tests/resource_guard.hpp"
#include "arenite/lab_tests/run_directory.hpp"
#include "arenite/lab_tests/vnotch_test.hpp"
#include "arenite/measure/failure_plane.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/report/gnuplot.hpp"
#include "arenite/report/lab_test_plots.hpp"
#include "arenite/report/vtk_writer.hpp"
#include "arenite/sample/builder.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// The slowest explicit loading rate: at 1e-6 /s a 1 % strain takes 1e4 s of simulated
/// time, some 1e12 steps of a sandstone's time step, already far beyond any run.
constexpr double kMinAxialStrainRatePerS = 1e-6;

/// The run schema's float keys: inclusive maximum.
io::KeySpec fkey(const char* name, double def, double lo, bool lo_ex, std::optional<double> hi,
                 const char* desc) {
  return io::float_key(name, def, lo, lo_ex, hi, false, desc);
}

}  // namespace

io::SectionSpec test_schema() {
  const CompressionTestOptions d;
  io::SectionSpec s;
  s.name = "test";
  s.required = true;
  s.description = "the virtual lab test (UCS or triaxial compression)";
  s.keys = {
      io::string_key("type", "ucs", {"ucs", "triaxial", "vnotch"},
                     "ucs: platens only; triaxial: consolidation to sigma3, then axial loading; "
                     "vnotch: V-notch line loading with photo-stress analysis"),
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
      io::string_key("specimen_dir", "", {},
                     "load this saved specimen (DIR/specimen.bin) instead of building one"),
      io::string_key("lab_curve", "", {},
                     "CSV (axial_stress_mpa, axial_strain, lateral_strain) to overlay and reduce"),
  };
  for (auto& k : vnotch_test_keys())
    s.keys.push_back(std::move(k));  // test.type = "vnotch" (vnotch_test.hpp)
  return s;
}

io::SectionSpec output_schema() {
  const OutputOptions d;
  io::SectionSpec s;
  s.name = "output";
  s.description = "what the run writes besides summary.json, curve.csv and cracks.csv";
  s.keys = {
      io::bool_key("vtk", d.vtk, "write ParaView files to DIR/vtk"),
      fkey("vtk_every_axial_strain", d.vtk_every_axial_strain, 0.0, true, 1.0,
           "a VTK frame every this much axial strain"),
      io::bool_key("plots", d.plots, "write PNG plots to DIR/plots (needs gnuplot)"),
      fkey("section_half_thickness_diameters", d.section_half_thickness_diameters, 0.0, true, 10.0,
           "mid-section slab half thickness, mean grain diameters"),
      io::string_key("progress", d.progress, {"auto", "on", "off"},
                     "progress line on stderr (auto: when stderr is a terminal, else every 30 s)"),
      io::bool_key("checkpoints", d.checkpoints,
                   "write checkpoints to DIR/checkpoints (arenite resume DIR continues a run)"),
      io::integer_key(
          "checkpoint_every_steps", static_cast<std::int64_t>(d.checkpoint_every_steps), 0, 1e15,
          "a checkpoint every this many engine steps (0 = about five during the expected loading)"),
      fkey("checkpoint_every_minutes", d.checkpoint_every_minutes, 0.0, false, 1e6,
           "also a checkpoint every this many minutes of wall time (0 = off)"),
      io::integer_key("checkpoints_kept", static_cast<std::int64_t>(d.checkpoints_kept), 1, 1e6,
                      "keep the newest N checkpoints"),
  };
  return s;
}

namespace {

/// The run's own [sample] keys: packing, grains, the cylinder, the seed, the V-notch block.
std::vector<io::KeySpec> run_own_sample_keys() {
  std::vector<io::KeySpec> keys = {
      io::string_key("packing", "random", {"random", "lattice"},
                     "random: the specimen builder (docs/specimen.md: jammed clumps grown to the "
                     "target porosity and "
                     "coordination); lattice: the FCC development specimen (porosity about 0.50, "
                     "fast, for tests)"),
      io::integer_key("grains", 2000, 50, 1e8, "number of grains (about)"),
      fkey("diameter_mm", 38.0, 0.0, true, 1e4, "cylinder diameter, mm (paper: 38)"),
      fkey("height_mm", 90.0, 0.0, true, 1e4, "cylinder height, mm (paper: 90)"),
      io::integer_key("seed", 42, 0, 9e18, "random seed"),
  };
  for (auto& k : vnotch_sample_keys())
    keys.push_back(std::move(k));  // the V-notch block (vnotch_test.hpp)
  return keys;
}

/// The builder's structure keys (targets, tolerances, clump growth) as `arenite sample`
/// reads them, minus those the run has itself and minus the builder's geometry keys (the
/// test decides the shape): the keys that only the random packing uses.
std::vector<io::KeySpec> builder_only_sample_keys(const std::vector<io::KeySpec>& own) {
  static const std::array<std::string_view, 3> builder_geometry_keys{"geometry", "width_mm",
                                                                     "thickness_mm"};
  std::vector<io::KeySpec> keys;
  for (const auto& k : sample::sample_schema().keys) {
    if (std::none_of(own.begin(), own.end(),
                     [&](const io::KeySpec& x) { return x.name == k.name; }) &&
        std::find(builder_geometry_keys.begin(), builder_geometry_keys.end(), k.name) ==
            builder_geometry_keys.end())
      keys.push_back(k);
  }
  return keys;
}

}  // namespace

io::SectionSpec run_sample_schema() {
  io::SectionSpec s;
  s.name = "sample";
  s.description =
      "the specimen: the builder's random clumped packing (default) or the lattice development "
      "cylinder";
  s.keys = run_own_sample_keys();
  for (auto& k : builder_only_sample_keys(s.keys)) s.keys.push_back(std::move(k));
  return s;
}

io::Schema run_schema() {
  io::Schema schema;
  schema.sections.push_back(model::material_schema());
  schema.sections.push_back(run_sample_schema());
  schema.sections.push_back(sample::clump_mix_schema());
  schema.sections.push_back(engine::engine_schema());
  schema.sections.push_back(test_schema());
  schema.sections.push_back(output_schema());
  return schema;
}

namespace {
RunInputs inputs_from_config(const io::Config& cfg, const fs::path& file, const fs::path& base);
}  // namespace

RunInputs parse_run_config(const fs::path& file, const std::vector<std::string>& overrides) {
  const io::Config cfg = io::Config::load(file, run_schema(), overrides);
  return inputs_from_config(cfg, file, file.has_parent_path() ? file.parent_path() : fs::path("."));
}

RunInputs parse_run_config_text(const std::string& toml_text, const std::string& source_name,
                                const fs::path& config_file, const fs::path& base_dir,
                                const std::vector<std::string>& overrides) {
  const io::Config cfg =
      io::Config::parse(toml_text, source_name, run_schema(), overrides, base_dir);
  return inputs_from_config(cfg, config_file, base_dir);
}

namespace {
RunInputs inputs_from_config(const io::Config& cfg, const fs::path& file, const fs::path& base) {
  RunInputs in;
  in.config_file = file;
  in.config_base_dir = base;
  in.config_json = cfg.to_json(false);
  in.config_toml = cfg.to_toml();
  if (cfg.has_section("material"))
    in.material = model::material_from_config(cfg.section("material"));
  try {
    in.material.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: [material]: {}", file.string(), e.what()));
  }
  if (cfg.has_section("engine"))
    in.engine = engine::engine_options_from_config(cfg.section("engine"));
  const auto& t = cfg.section("test");
  auto& o = in.test;
  o.kind = t.get_string("type") == "triaxial" ? TestKind::Triaxial : TestKind::Ucs;
  if (t.get_string("type") == "vnotch")
    in.vnotch = std::make_shared<const VNotchInputs>(parse_vnotch_inputs(cfg, file));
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
                    file.string()));
  }
  in.specimen_dir = t.get_string("specimen_dir");
  in.lab_curve = t.get_string("lab_curve");
  if (!in.lab_curve.empty() && fs::path(in.lab_curve).is_relative())
    in.lab_curve = (base / in.lab_curve).string();
  if (!in.specimen_dir.empty() && fs::path(in.specimen_dir).is_relative())
    in.specimen_dir = (base / in.specimen_dir).string();
  if (!in.lab_curve.empty()) {  // read now: a bad file is bad input, before any output
    const auto tab = io::read_numeric_csv(
        in.lab_curve, {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
    (void)tab;
  }
  if (cfg.has_section("output")) {
    const auto& out = cfg.section("output");
    in.output.vtk = out.get_bool("vtk");
    in.output.vtk_every_axial_strain = out.get_float("vtk_every_axial_strain");
    in.output.plots = out.get_bool("plots");
    in.output.section_half_thickness_diameters = out.get_float("section_half_thickness_diameters");
    in.output.progress = out.get_string("progress");
    in.output.checkpoints = out.get_bool("checkpoints");
    in.output.checkpoint_every_steps =
        static_cast<std::uint64_t>(out.get_int("checkpoint_every_steps"));
    in.output.checkpoint_every_minutes = out.get_float("checkpoint_every_minutes");
    in.output.checkpoints_kept = static_cast<std::size_t>(out.get_int("checkpoints_kept"));
  }
  in.sample_grains = 2000;
  if (cfg.has_section("sample")) {
    const auto& sm = cfg.section("sample");
    in.sample_grains = static_cast<std::size_t>(sm.get_int("grains"));
    in.sample_diameter_m = sm.get_float("diameter_mm") * 1e-3;
    in.sample_height_m = sm.get_float("height_mm") * 1e-3;
    in.sample_seed = static_cast<std::uint64_t>(sm.get_int("seed"));
    in.sample_packing = sm.get_string("packing");
    if (in.sample_packing == "lattice") {
      // the builder's keys would be ignored: refuse them when set to anything but their default
      // (a checkpoint's effective config lists every key with its value, defaults included)
      const auto differs_from_default = [&sm](const io::KeySpec& k) {
        if (!sm.given(k.name)) return false;
        if (const auto* d = std::get_if<double>(&k.default_value))
          return sm.get_float(k.name) != *d;
        if (const auto* i = std::get_if<std::int64_t>(&k.default_value))
          return sm.get_int(k.name) != *i;
        if (const auto* t = std::get_if<std::string>(&k.default_value))
          return sm.get_string(k.name) != *t;
        return true;  // no default: given means set
      };
      for (const auto& k : builder_only_sample_keys(run_own_sample_keys())) {
        if (differs_from_default(k))
          throw InputError(fmt::format(
              "{}: sample.{} applies to the builder's random packing only, but sample.packing = "
              "\"lattice\" (remove the key or set packing = \"random\")",
              sm.origin(k.name), k.name));
      }
      const auto& mix =
          cfg.has_section("sample.clump_mix") ? &cfg.section("sample.clump_mix") : nullptr;
      bool mix_set = false;
      for (const auto& t : sample::clump_mix_schema().keys)
        mix_set = mix_set || (mix && mix->get_float(t.name) != 0.0);
      if (mix_set)
        throw InputError(
            fmt::format("{}: [sample.clump_mix] applies to the builder's random packing only, but "
                        "sample.packing = \"lattice\"",
                        file.string()));
    } else {
      sample::read_structure_options(cfg, in.material, in.builder);
      in.builder.geometry = std::make_shared<sample::CylinderSpecimen>(
          sample::CylinderDimensions{in.sample_diameter_m, in.sample_height_m});
    }
  } else {
    in.builder.grains = in.sample_grains;
    in.builder.seed = in.sample_seed;
    in.builder.target_porosity = in.material.porosity;
    in.builder.target_coordination_number = in.material.coordination_number;
    in.builder.radius_ratio = in.material.radius_ratio;
  }
  return in;
}
}  // namespace

sample::Specimen build_random_specimen(const sample::SampleOptions& options,
                                       const model::Material& material) {
  fmt::print(
      stderr,
      "[sample] building {} grains ({}), porosity {:.3f}, coordination number {:.2f}, seed {}\n",
      options.grains, options.geometry->describe(), options.target_porosity,
      options.target_coordination_number, options.seed);
  std::fflush(stderr);
  auto spec = sample::build_specimen(options, material, [](const std::string& line) {
    fmt::print(stderr, "[sample] {}\n", line);
    std::fflush(stderr);
  });
  fmt::print(stderr,
             "[sample] built: {} grains, {} spheres, {} bonds, porosity {:.4f}, coordination "
             "number {:.3f} in {:.1f} s\n",
             spec.stats.grains, spec.stats.spheres, spec.stats.bonds, spec.stats.porosity,
             spec.stats.coordination_number, spec.stats.build_wall_s);
  return spec;
}

sample::Specimen make_specimen(const RunInputs& in) {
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
          to_string(in.test.kind)));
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

namespace {

std::array<double, 3> a3(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

struct VtkSeries {
  fs::path dir;
  VtkSeriesState& s;  ///< the series so far (checkpointed with the run)
};

void write_vtk_frame(VtkSeries& vs, const engine::Simulation& sim, const CompressionTestState& st,
                     const std::vector<Vec3>& ref_by_id) {
  const double t = sim.time();
  const std::string tag = fmt::format("{:04d}", vs.s.frame++);
  // grains (one point per sphere)
  {
    report::VtkMesh m;
    const auto stress = measure::grain_stresses(sim, st.frame.porosity);
    report::VtkArray radius{"radius_m", 1, {}, false}, gid{"grain_id", 1, {}, true},
        vel{"velocity_m_s", 3, {}, false}, disp{"displacement_m", 3, {}, false},
        sig{"stress_pa", 9, {}, false}, svm{"deviator_stress_pa", 1, {}, false};
    for (std::size_t s = 0; s < sim.sphere_count(); ++s) {
      const std::uint32_t g = sim.sphere_grains()[s];
      m.points.push_back(a3(sim.sphere_positions()[s]));
      radius.values.push_back(sim.sphere_radii()[s]);
      gid.values.push_back(sim.grain_ids()[g]);
      const Vec3 v = sim.grain_velocities()[g];
      const Vec3 u = sim.grain_positions()[g] - ref_by_id[sim.grain_ids()[g]];
      for (int k = 0; k < 3; ++k) {
        vel.values.push_back(v[k]);
        disp.values.push_back(u[k]);
      }
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) sig.values.push_back(stress[g](r, c));
      Eigen::SelfAdjointEigenSolver<Mat3> es(stress[g]);
      svm.values.push_back(es.eigenvalues()(2) - es.eigenvalues()(0));
    }
    m.point_data = {radius, gid, vel, disp, sig, svm};
    report::write_vtu(vs.dir / ("grains_" + tag + ".vtu"), m);
    vs.s.grains.push_back({t, 0, "grains_" + tag + ".vtu"});
  }
  // bonds
  {
    report::VtkMesh m;
    m.cell_kind = report::VtkCellKind::Line;
    for (const auto& p : sim.sphere_positions()) m.points.push_back(a3(p));
    report::VtkArray intact{"intact", 1, {}, true}, ts{"tensile_stress_pa", 1, {}, false},
        ss{"shear_stress_pa", 1, {}, false};
    for (std::size_t b = 0; b < sim.bond_count(); ++b) {
      const auto v = sim.bond(b);
      m.cells.push_back({static_cast<long>(v.sphere_a), static_cast<long>(v.sphere_b)});
      intact.values.push_back(v.intact ? 1 : 0);
      ts.values.push_back(v.intact ? v.tensile_stress_pa : 0.0);
      ss.values.push_back(v.intact ? v.shear_stress_pa : 0.0);
    }
    m.cell_data = {intact, ts, ss};
    report::write_vtu(vs.dir / ("bonds_" + tag + ".vtu"), m);
    vs.s.bonds.push_back({t, 0, "bonds_" + tag + ".vtu"});
  }
  // cracks so far
  {
    report::VtkMesh m;
    report::VtkArray mode{"mode_shear", 1, {}, true}, time{"time_s", 1, {}, false},
        nrm{"normal", 3, {}, false}, rad{"radius_m", 1, {}, false};
    for (const auto& c : sim.cracks()) {
      m.points.push_back(a3(c.position));
      mode.values.push_back(c.mode == engine::CrackMode::Shear ? 1 : 0);
      time.values.push_back(c.time_s);
      rad.values.push_back(c.radius_m);
      for (int k = 0; k < 3; ++k) nrm.values.push_back(c.normal[k]);
    }
    m.point_data = {mode, time, nrm, rad};
    report::write_vtu(vs.dir / ("cracks_" + tag + ".vtu"), m);
    vs.s.cracks.push_back({t, 0, "cracks_" + tag + ".vtu"});
  }
  // walls: the platens as squares, the cylinder (if any) as a ring of quads
  {
    report::VtkMesh m;
    m.cell_kind = report::VtkCellKind::Quad;
    report::VtkArray force{"normal_force_n", 1, {}, false};
    const double h = 1.2 * st.frame.radius_m;
    for (const auto& p : sim.plane_walls()) {
      const long base = static_cast<long>(m.points.size());
      const Vec3 c = p.point;
      for (const auto& [dx, dy] : {std::pair{-h, -h}, {h, -h}, {h, h}, {-h, h}})
        m.points.push_back({c.x() + dx, c.y() + dy, c.z()});
      m.cells.push_back({base, base + 1, base + 2, base + 3});
      force.values.push_back(p.normal_force());
    }
    for (const auto& cw : sim.cylinder_walls()) {
      constexpr int n = 32;
      const long base = static_cast<long>(m.points.size());
      for (int i = 0; i < n; ++i) {
        const double a = 2 * 3.14159265358979323846 * i / n;
        const Vec3 p = cw.axis_point + cw.radius_m * Vec3(std::cos(a), std::sin(a), 0);
        m.points.push_back(a3(p));
        m.points.push_back(a3(p + cw.height_m * cw.axis));
      }
      for (int i = 0; i < n; ++i) {
        const long a = base + 2 * i, b = base + 2 * ((i + 1) % n);
        m.cells.push_back({a, b, b + 1, a + 1});
        force.values.push_back(cw.pressure());
      }
    }
    m.cell_data = {force};
    report::write_vtu(vs.dir / ("walls_" + tag + ".vtu"), m);
    vs.s.walls.push_back({t, 0, "walls_" + tag + ".vtu"});
  }
  report::write_pvd(vs.dir / "grains.pvd", vs.s.grains);
  report::write_pvd(vs.dir / "bonds.pvd", vs.s.bonds);
  report::write_pvd(vs.dir / "cracks.pvd", vs.s.cracks);
  report::write_pvd(vs.dir / "walls.pvd", vs.s.walls);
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

}  // namespace

namespace {

/// The process-local side of a run: where it writes, how it reports progress, and the
/// checkpoints. Everything the results depend on lives in the Simulation and RunLoopState.
nlohmann::json drive_and_report(const RunInputs& in, const RunOptions& ro, engine::Simulation& sim,
                                RunLoopState& rs, std::optional<std::uint64_t> resumed_from_step,
                                Clock::time_point wall0) {
  const int threads = std::max(1, ro.threads);
  const bool resuming = resumed_from_step.has_value();
  fs::create_directories(ro.out_dir);
  const fs::path vtk_dir = ro.out_dir / "vtk", plot_dir = ro.out_dir / "plots";
  if (in.output.vtk) fs::create_directories(vtk_dir);
  if (in.output.plots) fs::create_directories(plot_dir);
  if (resuming) {  // the checkpoint holds every curve point: curve.csv is rebuilt from it when
                   // it is missing, short or different (a deleted file gave a curve without
                   // its first rows and a summary that did not match it)
    std::vector<std::vector<double>> rows;
    rows.reserve(rs.test.curve.size());
    for (const auto& p : rs.test.curve) rows.push_back(measure::curve_row(p));
    const std::string problem =
        io::AppendingCsv::restore(ro.out_dir / "curve.csv", measure::curve_columns(), rows);
    if (!problem.empty())
      std::fprintf(stderr, "arenite resume: curve.csv rebuilt from the checkpoint (%s)\n",
                   problem.c_str());
  }
  io::AppendingCsv curve_csv(ro.out_dir / "curve.csv", measure::curve_columns(), resuming,
                             rs.test.curve.size());

  const bool tty = isatty(fileno(stderr)) != 0;
  const bool progress = in.output.progress == "on" || (in.output.progress == "auto");
  const double progress_every_s = tty ? 1.0 : 30.0;
  const std::string label = ro.label.empty() ? std::string(to_string(in.test.kind)) : ro.label;

  VtkSeries vtk{vtk_dir, rs.vtk};
  const double strain_ref =
      in.material.bond_normal_strength_mean_pa / in.material.youngs_modulus_pa;
  auto last_print = Clock::now();
  std::uint64_t last_steps = sim.steps();
  auto last_steps_time = Clock::now();
  double steps_per_s = 0.0;

  auto print_progress = [&](const engine::Simulation& s, const CompressionTestState& st,
                            bool force) {
    if (!progress) return;
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last_print).count() < progress_every_s)
      return;
    const double dt_wall = std::chrono::duration<double>(now - last_steps_time).count();
    if (dt_wall > 0) steps_per_s = static_cast<double>(s.steps() - last_steps) / dt_wall;
    last_steps = s.steps();
    last_steps_time = now;
    last_print = now;
    std::string line;
    if (st.phase == TestPhase::Consolidation) {
      line = fmt::format(
          "[{}] consolidating to {:.1f} MPa: platen {:.2f} MPa, {} steps, {:.3g} steps/s", label,
          in.test.confining_pressure_pa * 1e-6,
          s.plane_walls()[st.top_platen].normal_force() / st.frame.area_m2 * 1e-6,
          st.consolidation_steps, steps_per_s);
    } else {
      const auto& p = st.curve.back();
      // Time left: an estimate (before the peak: a peak near 1.6 σ̄c/E or 1.3 × the strain
      // so far, then the post-peak strain) and, while the stress still rises, the bound
      // set by max_axial_strain (a hardening triaxial runs to it).
      const double peak_strain = st.curve[st.peak_index].axial_strain;
      const bool past_peak = st.stop_rule_armed && p.deviator_stress_pa < st.peak_deviator_pa;
      const double post = in.test.post_peak_axial_strain;
      const double expected_peak_strain =
          past_peak ? peak_strain : std::max(1.6 * strain_ref, 1.3 * p.axial_strain);
      const double end_strain =
          std::min(in.test.max_axial_strain,
                   expected_peak_strain + (post > 0 ? post : 0.3 * expected_peak_strain));
      const double strain_per_s =
          steps_per_s > 0 ? steps_per_s * st.strain_rate_per_s * s.timestep() : 0.0;
      auto time_to = [&](double strain) {
        return strain_per_s > 0 ? std::max(0.0, strain - p.axial_strain) / strain_per_s : -1.0;
      };
      std::string left = "~" + format_duration(time_to(end_strain)) + " left";
      if (!past_peak && in.test.max_axial_strain > 1.2 * end_strain)
        left += " (at most " + format_duration(time_to(in.test.max_axial_strain)) + ")";
      line = fmt::format(
          "[{}] strain {:.3f} %  stress {:.1f} MPa (peak {:.1f})  cracks {}T/{}S  {:.3g} steps/s  "
          "{}",
          label, 100 * p.axial_strain, p.axial_stress_pa * 1e-6,
          (st.peak_deviator_pa + p.confining_stress_pa) * 1e-6, p.cracks_tensile, p.cracks_shear,
          steps_per_s, left);
    }
    std::fprintf(stderr, tty ? "\r%-110s" : "%s\n", line.c_str());
    std::fflush(stderr);
  };

  auto on_record = [&](const engine::Simulation& s, const CompressionTestState& st,
                       const measure::CurvePoint& p) {
    curve_csv.append(measure::curve_row(p));
    if (st.curve.size() - 1 == st.peak_index) {  // new maximum: a candidate stage snapshot
      if (rs.snapshot_counter++ % rs.snapshot_stride == 0) {
        rs.snapshots.push_back(measure::capture_section(
            s, rs.reference_positions_by_id, st.frame.axis_y_m,
            in.output.section_half_thickness_diameters * st.frame.mean_grain_diameter_m));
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
    if (in.output.vtk && p.axial_strain >= rs.next_vtk_axial_strain) {
      write_vtk_frame(vtk, s, st, rs.reference_positions_by_id);
      rs.next_vtk_axial_strain = p.axial_strain + in.output.vtk_every_axial_strain;
    }
    print_progress(s, st, false);
  };
  CompressionTestObserver obs;
  obs.on_consolidation_chunk = [&](const engine::Simulation& s, const CompressionTestState& st) {
    print_progress(s, st, false);
  };
  obs.on_loading_start = [&](const engine::Simulation& s, const CompressionTestState&) {
    rs.reference_positions_by_id = measure::positions_by_id(s);
  };
  obs.on_record = on_record;

  if (!resuming) {
    rs.test = start_compression_test(sim, in.test, rs.specimen_porosity);
    if (rs.test.phase == TestPhase::Loading) {  // UCS: loading began inside start
      rs.reference_positions_by_id = measure::positions_by_id(sim);
      on_record(sim, rs.test, rs.test.curve.front());
    }
    rs.steps_at_test_start = sim.steps();
    rs.checkpoint_interval_steps = in.output.checkpoint_every_steps;
    if (rs.checkpoint_interval_steps == 0) {  // auto: about five during the expected loading
      const double expected_steps = 1.6 * strain_ref / (rs.test.strain_rate_per_s * sim.timestep());
      rs.checkpoint_interval_steps =
          static_cast<std::uint64_t>(std::clamp(expected_steps / 5.0, 1000.0, 1e9));
    }
    rs.next_checkpoint_step = sim.steps() + rs.checkpoint_interval_steps;
  }
  auto& st = rs.test;

  // checkpoints: every checkpoint_interval_steps engine steps (a fixed schedule, part of the
  // state), every checkpoint_every_minutes of wall time, on SIGINT/SIGTERM and at the end
  fs::path last_checkpoint;
  auto last_checkpoint_time = Clock::now();
  auto save_checkpoint = [&]() {
    if (!in.output.checkpoints) return;
    io::Checkpoint c;
    c.config_toml = in.config_toml;
    c.run_metadata_json = nlohmann::json{
        {"command", "run"},
        {"arenite_version", ARENITE_VERSION},
        {"config_file", in.config_file.string()},
        {"config_base_dir", in.config_base_dir.string()},
        {"label", ro.label},
        {"threads", threads},
        {"step", sim.steps()},
        {"time_s", sim.time()},
        {"phase", static_cast<int>(st.phase)},
        {"curve_points",
         st.curve.size()}}.dump();
    c.controller_state = encode_run_state(rs);
    c.engine_state = sim.serialize();
    const fs::path file = io::checkpoint_path(ro.out_dir, sim.steps());
    io::write_checkpoint(file, c);
    io::prune_checkpoints(ro.out_dir, in.output.checkpoints_kept);
    last_checkpoint = file;
    last_checkpoint_time = Clock::now();
  };
  const auto loop_start = Clock::now();
  const std::uint64_t steps_at_entry = sim.steps();
  {
    io::StopSignalGuard stop_guard;
    try {
      // The loop hands control back at least every ~0.2 s of wall time (the step budget
      // follows the measured speed), so SIGINT/SIGTERM and the timed checkpoint act within
      // about a second even when one record interval takes minutes (slow rates, large
      // specimens). The budget changes where the loop pauses, never the steps or records.
      std::uint64_t budget = 16;
      auto advance = [&] {
        const std::uint64_t s0 = sim.steps();
        const auto t0 = Clock::now();
        // and never past the next scheduled checkpoint: it is written at its step exactly
        const std::uint64_t to_checkpoint =
            rs.next_checkpoint_step > s0 ? rs.next_checkpoint_step - s0 : 1;
        const std::uint64_t allowed = std::min(budget, to_checkpoint);
        const bool more = advance_compression_test(sim, st, in.test, obs, allowed);
        const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
        const auto done = static_cast<double>(sim.steps() - s0);
        if (done >= static_cast<double>(allowed) && dt < 0.05)
          budget = std::min<std::uint64_t>(budget * 2, std::uint64_t{1} << 40);
        else if (dt > 0.4)
          budget = std::max<std::uint64_t>(1, budget / 2);
        return more;
      };
      while (advance()) {
        if (const int sig = io::pending_stop_signal(); sig != 0) {
          io::clear_stop_signal();
          save_checkpoint();
          throw InterruptedError(
              sig, in.output.checkpoints
                       ? fmt::format("interrupted by {} at step {}; state saved in {}.\n  Continue "
                                     "with: arenite resume {}",
                                     sig == SIGINT ? "SIGINT" : "SIGTERM", sim.steps(),
                                     last_checkpoint.string(), ro.out_dir.string())
                       : fmt::format("interrupted by {} at step {} (checkpoints are off: "
                                     "output.checkpoints = false)",
                                     sig == SIGINT ? "SIGINT" : "SIGTERM", sim.steps()));
        }
        bool due = false;
        if (sim.steps() >= rs.next_checkpoint_step) {
          due = true;
          while (rs.next_checkpoint_step <= sim.steps())
            rs.next_checkpoint_step += rs.checkpoint_interval_steps;
        }
        if (in.output.checkpoint_every_minutes > 0 &&
            std::chrono::duration<double>(Clock::now() - last_checkpoint_time).count() >=
                60.0 * in.output.checkpoint_every_minutes)
          due = true;
        if (due) save_checkpoint();
      }
    } catch (const InstabilityError& e) {
      throw InstabilityError(fmt::format(
          "{}\n  last good checkpoint: {}; outputs so far in {}", e.what(),
          last_checkpoint.empty() ? std::string("none written yet") : last_checkpoint.string(),
          ro.out_dir.string()));
    }
  }
  const double loop_s = std::chrono::duration<double>(Clock::now() - loop_start).count();
  print_progress(sim, st, true);
  if (progress && tty) std::fprintf(stderr, "\n");
  save_checkpoint();  // the final state: `arenite resume` on a finished run rewrites its outputs
  if (in.output.vtk) write_vtk_frame(vtk, sim, st, rs.reference_positions_by_id);
  const auto& snapshots = rs.snapshots;

  // cracks.csv
  {
    std::vector<std::vector<double>> cols(13);
    for (const auto& c : sim.cracks()) {
      const double row[13] = {c.time_s - st.loading_start_time_s,
                              static_cast<double>(c.step),
                              c.position.x(),
                              c.position.y(),
                              c.position.z(),
                              c.normal.x(),
                              c.normal.y(),
                              c.normal.z(),
                              c.mode == engine::CrackMode::Shear ? 1.0 : 0.0,
                              c.tensile_stress_pa * 1e-6,
                              c.shear_stress_pa * 1e-6,
                              c.radius_m,
                              c.time_s >= st.loading_start_time_s ? 1.0 : 0.0};
      for (int k = 0; k < 13; ++k) cols[static_cast<std::size_t>(k)].push_back(row[k]);
    }
    io::write_file_atomic(
        ro.out_dir / "cracks.csv",
        io::format_csv(
            {"time_s", "step", "x_m", "y_m", "z_m", "normal_x", "normal_y", "normal_z",
             "mode_shear", "tensile_stress_mpa", "shear_stress_mpa", "radius_m", "during_loading"},
            cols));
  }

  // reduction
  nlohmann::json notes = nlohmann::json::array();
  nlohmann::json results;
  lab::IsrmResult isrm;
  bool reduced = false;
  try {
    isrm = measure::reduce_curve(
        st.curve, in.test.kind == TestKind::Ucs ? 0.0 : in.test.confining_pressure_pa);
    reduced = true;
    results = isrm_json(isrm);
  } catch (const std::invalid_argument& e) {
    notes.push_back(std::string("ISRM reduction refused the simulated curve: ") + e.what());
    results["peak_axial_stress_mpa"] = nullptr;
  }
  results["confining_pressure_mpa"] = in.test.confining_pressure_pa * 1e-6;
  results["stop_reason"] = st.stop_reason;
  results["peak_reached"] = peak_reached(st, in.test);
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
  const double inertial_peak = inertial_number_at_peak(st, in.material.grain_density_kg_m3);
  if (inertial_peak > 1e-3)
    notes.push_back(fmt::format("inertial number at the peak {:.3g} exceeds 1e-3: not quasi-static",
                                inertial_peak));
  if (in.test.kind == TestKind::Triaxial) {
    // φ = asin((σ1/σ3 − 1)/(σ1/σ3 + 1)) at the peak and at the end of the run
    const double at_peak = mobilised_friction_angle_deg(st.curve[st.peak_index]);
    const double at_end = mobilised_friction_angle_deg(st.curve.back());
    results["mobilised_friction_angle_peak_deg"] = at_peak;
    results["mobilised_friction_angle_end_deg"] = at_end;
    if (in.test.skeleton) {
      results["skeleton"] = {
          {"bonds_removed", st.bonds_removed},
          {"friction_angle_peak_deg", at_peak},
          {"friction_angle_end_deg", at_end},
          {"axial_strain_at_peak", st.curve[st.peak_index].axial_strain},
          {"peak_reached", peak_reached(st, in.test)},
          {"softening", at_end < at_peak},
          {"quantity",
           "mobilised friction angle of the uncemented grains, asin((s1/s3 - 1)/(s1/s3 + 1)), "
           "at the peak deviator stress and at the last record"}};
    }
  }
  if (in.test.kind == TestKind::Triaxial && !st.consolidation_converged) {
    notes.push_back(
        "consolidation reached max_consolidation_steps before the stresses settled within "
        "tolerance");
  }

  // lab curve overlay
  std::optional<io::CsvTable> lab_tab;
  if (!in.lab_curve.empty()) {
    lab_tab = io::read_numeric_csv(in.lab_curve,
                                   {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
    try {
      lab::IsrmOptions lo;
      lo.confining_pressure_pa =
          in.test.kind == TestKind::Ucs ? 0.0 : in.test.confining_pressure_pa;
      const auto lr = lab::reduce_compression_curve(
          scaled(lab_tab->column("axial_stress_mpa"), 1e6), lab_tab->column("axial_strain"),
          lab_tab->column("lateral_strain"), lo);
      results["lab_curve"] = isrm_json(lr);
      results["lab_curve"]["file"] = in.lab_curve;
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{}: {}", in.lab_curve, e.what()));
    }
  }

  // plots
  nlohmann::json plots = nlohmann::json::array();
  if (in.output.plots) {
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
          in.test.kind == TestKind::Ucs
              ? "UCS"
              : fmt::format("triaxial, sigma3 = {:g} MPa", in.test.confining_pressure_pa * 1e-6);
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
          lq[i] = ls[i] - in.test.confining_pressure_pa * 1e-6;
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

  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  const std::uint64_t steps = sim.steps();
  const auto& eo = sim.options();
  nlohmann::json summary;
  summary["arenite_version"] = ARENITE_VERSION;
  summary["test"] = {
      {"type", to_string(in.test.kind)},
      {"confinement", in.test.kind == TestKind::Ucs ? "none" : to_string(in.test.confinement)},
      {"confining_pressure_mpa", in.test.confining_pressure_pa * 1e-6},
      {"stop_stress_fraction", in.test.stop_stress_fraction}};
  summary["results"] = results;
  summary["specimen"] = {{"grains", sim.grain_count()},
                         {"spheres", sim.sphere_count()},
                         {"bonds", sim.bond_count()},
                         {"bonds_intact_at_end", sim.intact_bond_count()},
                         {"porosity", rs.specimen_porosity},
                         {"coordination_number", rs.specimen_coordination_number},
                         {"radius_ratio", rs.specimen_radius_ratio},
                         {"mean_grain_diameter_m", st.frame.mean_grain_diameter_m},
                         {"diameter_m", 2 * st.frame.radius_m},
                         {"height_m", st.frame.top_z_m - st.frame.bottom_z_m},
                         {"source", rs.specimen_source},
                         {"notes", rs.specimen_notes}};
  summary["numerics"] = {
      {"timestep_s", sim.timestep()},
      {"steps", steps},
      {"consolidation_steps", st.consolidation_steps},
      {"loading_steps", steps - st.loading_start_step},
      {"axial_strain_rate_per_s", st.strain_rate_per_s},
      {"strain_rate_inertial_limit_per_s", st.strain_rate_inertial_limit_per_s},
      {"strain_rate_wave_limit_per_s", st.strain_rate_wave_limit_per_s},
      {"platen_speed_m_s", st.platen_speed_m_s},
      {"inertial_number", inertial_peak},
      {"inertial_number_reference", st.inertial_number_reference},
      {"reference_pressure_mpa", st.reference_pressure_pa * 1e-6},
      {"density_scaling", eo.density_scaling},
      {"energy_closure_error",
       eo.track_energy ? nlohmann::json(sim.energy().closure_error()) : nlohmann::json()}};
  double load_1min = -1.0;  // the machine's load when the run ended: wall_s means little without it
  if (getloadavg(&load_1min, 1) != 1) load_1min = -1.0;
  summary["performance"] = {
      {"wall_s", wall_s},
      {"cpu_s", static_cast<double>(std::clock()) / CLOCKS_PER_SEC},  // this process, all threads
      {"load_average_1min_at_end", load_1min >= 0 ? nlohmann::json(load_1min) : nlohmann::json()},
      {"stepping_wall_s", loop_s},
      {"particle_steps_per_s", loop_s > 0 ? static_cast<double>(sim.grain_count()) *
                                                static_cast<double>(steps - steps_at_entry) / loop_s
                                          : 0.0},
      {"threads", threads},
      {"resumed_from_step",
       resumed_from_step ? nlohmann::json(*resumed_from_step) : nlohmann::json()},
      {"memory_bytes", sim.memory_bytes()}};
  summary["outputs"] = {{"curve", "curve.csv"},
                        {"cracks", "cracks.csv"},
                        {"plots", plots},
                        {"vtk", in.output.vtk ? nlohmann::json({"vtk/grains.pvd", "vtk/bonds.pvd",
                                                                "vtk/cracks.pvd", "vtk/walls.pvd"})
                                              : nlohmann::json::array()}};
  summary["notes"] = notes;
  summary["config"] = in.config_json;
  io::write_file_atomic(ro.out_dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

/// drive_and_report, with a failure of the machine (a full disk, a file too large, a
/// permission lost mid-run) told in the user's terms: what failed, the last good
/// checkpoint, and the command that continues the run once the cause is removed.
nlohmann::json drive_reporting_failures(const RunInputs& in, const RunOptions& ro,
                                        engine::Simulation& sim, RunLoopState& rs,
                                        std::optional<std::uint64_t> resumed_from_step,
                                        Clock::time_point wall0) {
  try {
    return drive_and_report(in, ro, sim, rs, resumed_from_step, wall0);
  } catch (const InputError&) {
    throw;
  } catch (const InstabilityError&) {
    throw;  // names its checkpoint already
  } catch (const InterruptedError&) {
    throw;
  } catch (const std::exception& e) {
    std::string why;
    fs::path last;
    try {
      last = io::latest_valid_checkpoint(ro.out_dir, &why);
    } catch (const std::exception&) {
    }
    throw std::runtime_error(
        last.empty() || !in.output.checkpoints
            ? fmt::format("{}\n  no checkpoint to continue from; outputs so far in {}", e.what(),
                          ro.out_dir.string())
            : fmt::format("{}\n  last good checkpoint: {}\n  Continue, once the cause is removed "
                          "(e.g. disk space freed), with: arenite resume {}",
                          e.what(), last.string(), ro.out_dir.string()));
  }
}

}  // namespace

nlohmann::json run_lab_test(const RunInputs& in, const RunOptions& ro) {
  io::check_output_dir(ro.out_dir, "--out");
  std::optional<io::DirectoryLock> lock;  // one process per run directory
  if (!ro.out_dir_locked) lock.emplace(ro.out_dir, "run");
  claim_run_directory(ro.out_dir, ro.overwrite);
  if (in.vnotch) return run_vnotch_test(in, *in.vnotch, ro);  // test.type = "vnotch"
  const auto wall0 = Clock::now();
  const int threads = std::max(1, ro.threads);
  omp_set_num_threads(threads);
  engine::EngineOptions eo = in.engine;
  eo.threads = threads;
  std::shared_ptr<const sample::Specimen> spec = ro.specimen;
  if (!spec && in.specimen_dir.empty()) {  // about to build one: will the run fit the machine?
    RunResourceInputs ri;
    ri.grains = in.sample_grains;
    ri.threads = threads;
    ri.checkpoints_kept = in.output.checkpoints ? in.output.checkpoints_kept : 0;
    ri.vtk = in.output.vtk;
    guard_resources(
        estimate_run_resources(ri), probe_machine(ro.out_dir), ro.force,
        fmt::format("arenite run: {} grains ({})", in.sample_grains, in.config_file.string()));
  }
  if (!spec) spec = std::make_shared<const sample::Specimen>(make_specimen(in));
  auto sim = spec->make_simulation(in.material, eo);
  RunLoopState rs;
  rs.specimen_porosity = spec->stats.porosity;
  rs.specimen_coordination_number = spec->stats.coordination_number;
  rs.specimen_radius_ratio = spec->stats.radius_ratio;
  rs.specimen_notes = spec->stats.notes;
  rs.specimen_source =
      in.specimen_dir.empty() ? (ro.specimen ? "provided" : "built") : in.specimen_dir;
  return drive_reporting_failures(in, ro, sim, rs, std::nullopt, wall0);
}

ResumePoint find_resume_point(const fs::path& run_dir) {
  if (!fs::is_directory(run_dir))
    throw InputError(
        fmt::format("'{}' is not a run directory (it does not exist)", run_dir.string()));
  std::string why;
  const fs::path file = io::latest_valid_checkpoint(run_dir, &why);
  if (file.empty()) {
    const auto all = io::list_checkpoints(run_dir);
    throw InputError(
        all.empty() ? fmt::format("no checkpoint in '{}' (a run writes them to DIR/checkpoints/; "
                                  "was it started with output.checkpoints = false?)",
                                  (run_dir / "checkpoints").string())
                    : fmt::format("no valid checkpoint in '{}':\n{}",
                                  (run_dir / "checkpoints").string(), why));
  }
  ResumePoint p;
  p.file = file;
  p.checkpoint = io::read_checkpoint(file);
  p.skipped = why;
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(p.checkpoint.run_metadata_json);
    p.base_dir = meta.at("config_base_dir").get<std::string>();
    p.config_file = meta.at("config_file").get<std::string>();
    p.threads = meta.at("threads").get<int>();
    p.label = meta.value("label", std::string());
    p.step = meta.at("step").get<std::uint64_t>();
    if (meta.at("command").get<std::string>() != "run")
      throw std::invalid_argument("not written by arenite run");
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: run metadata unusable: {}", file.string(), e.what()));
  }
  return p;
}

nlohmann::json resume_lab_test(const fs::path& run_dir, int threads) {
  const auto wall0 = Clock::now();
  if (!fs::is_directory(run_dir))
    throw InputError(
        fmt::format("'{}' is not a run directory (it does not exist)", run_dir.string()));
  const io::DirectoryLock lock(run_dir, "resume");  // one process per run directory
  const ResumePoint p = find_resume_point(run_dir);
  const std::string source = p.file.string();
  RunInputs in = parse_run_config_text(p.checkpoint.config_toml, source + " [config]",
                                       p.config_file, p.base_dir);
  RunLoopState rs = decode_run_state(p.checkpoint.controller_state, source);
  RunOptions ro;
  ro.out_dir = run_dir;
  ro.threads = threads > 0 ? threads : p.threads;
  ro.label = p.label;
  omp_set_num_threads(ro.threads);
  engine::EngineOptions eo = in.engine;
  eo.threads = ro.threads;
  engine::Simulation sim(in.material, eo);
  sim.deserialize(p.checkpoint.engine_state.data(), p.checkpoint.engine_state.size());
  if (rs.test.top_platen >= sim.plane_walls().size() ||
      rs.test.bottom_platen >= sim.plane_walls().size() ||
      (rs.test.has_cylinder && rs.test.cylinder >= sim.cylinder_walls().size())) {
    throw InputError(
        fmt::format("{}: the lab-test state names walls the engine state does not have", source));
  }
  if (!p.skipped.empty())
    std::fprintf(stderr, "arenite resume: skipped newer invalid checkpoints:\n%s",
                 p.skipped.c_str());
  std::fprintf(stderr, "arenite resume: continuing %s from step %llu (%s)\n",
               run_dir.string().c_str(), static_cast<unsigned long long>(sim.steps()),
               source.c_str());
  return drive_reporting_failures(in, ro, sim, rs, sim.steps(), wall0);
}

}  // namespace arenite::lab_tests
