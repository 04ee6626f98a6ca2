// lab_tests/run_driver.cpp — see run_driver.hpp.
#include "arenite/lab_tests/run_driver.hpp"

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

#include "arenite/io/atomic_file.hpp"
#include "arenite/io/binary_archive.hpp"
#include "arenite/io/checkpoint.hpp"
#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/io/stop_signals.hpp"
#include "arenite/lab_tests/resource_guard.hpp"
#include "arenite/lab_tests/run_directory.hpp"
#include "arenite/measure/fields.hpp"
#include "arenite/measure/localisation.hpp"
#include "arenite/report/vtk_writer.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::array<double, 3> a3(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

struct VtkSeries {
  fs::path dir;
  VtkSeriesState& s;  ///< the series so far (checkpointed with the run)
};

void write_vtk_frame(VtkSeries& vs, const engine::Simulation& sim, double porosity,
                     const std::vector<Vec3>& ref_by_id, double wall_half_size_m) {
  const double t = sim.time();
  const std::string tag = fmt::format("{:04d}", vs.s.frame++);
  // grains (one point per sphere)
  {
    report::VtkMesh m;
    const auto stress = measure::grain_stresses(sim, porosity);
    // D²min since the reference (docs/physics.md §15.1), −1 where a grain has too few
    // neighbours; the radius in mean volume-equivalent grain diameters, as the lab tests
    double dsum = 0.0;
    for (const double mass : sim.grain_masses())
      dsum += std::cbrt(6.0 * mass / (3.14159265358979323846 * sim.material().grain_density_kg_m3));
    measure::NonAffineOptions nao;
    nao.neighbour_radius_m = measure::kNeighbourRadiusGrainDiameters * dsum /
                             static_cast<double>(std::max<std::size_t>(1, sim.grain_count()));
    const auto d2 =
        nao.neighbour_radius_m > 0 && ref_by_id.size() == sim.grain_count()
            ? measure::non_affine_d2min(ref_by_id, measure::positions_by_id(sim), nao).d2min_m2
            : std::vector<double>(sim.grain_count(), -1.0);
    report::VtkArray radius{"radius_m", 1, {}, false}, gid{"grain_id", 1, {}, true},
        vel{"velocity_m_s", 3, {}, false}, disp{"displacement_m", 3, {}, false},
        sig{"stress_pa", 9, {}, false}, svm{"deviator_stress_pa", 1, {}, false},
        d2min{"d2min_m2", 1, {}, false};
    for (std::size_t s = 0; s < sim.sphere_count(); ++s) {
      const std::uint32_t g = sim.sphere_grains()[s];
      m.points.push_back(a3(sim.sphere_positions()[s]));
      radius.values.push_back(sim.sphere_radii()[s]);
      gid.values.push_back(sim.grain_ids()[g]);
      const Vec3 v = sim.grain_velocities()[g];
      const Vec3 u = sim.grain_positions()[g] - ref_by_id[sim.grain_ids()[g]];
      const double d2g = d2[sim.grain_ids()[g]];
      d2min.values.push_back(std::isfinite(d2g) ? d2g : -1.0);
      for (int k = 0; k < 3; ++k) {
        vel.values.push_back(v[k]);
        disp.values.push_back(u[k]);
      }
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) sig.values.push_back(stress[g](r, c));
      Eigen::SelfAdjointEigenSolver<Mat3> es(stress[g]);
      svm.values.push_back(es.eigenvalues()(2) - es.eigenvalues()(0));
    }
    m.point_data = {radius, gid, vel, disp, sig, svm, d2min};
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
    const double h = wall_half_size_m;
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
      // two unit vectors across the axis: x and y for an axis along z (the triaxial
      // membrane), z and axis × z otherwise (the Brazilian jaws, axis y)
      const bool along_z = std::fabs(cw.axis.z()) > 0.9;
      const Vec3 e1 = along_z ? Vec3(Vec3::UnitX()) : Vec3(Vec3::UnitZ());
      const Vec3 e2 = along_z ? Vec3(Vec3::UnitY()) : Vec3(cw.axis.cross(e1).normalized());
      for (int i = 0; i < n; ++i) {
        const double a = 2 * 3.14159265358979323846 * i / n;
        const Vec3 p = cw.axis_point + cw.radius_m * (std::cos(a) * e1 + std::sin(a) * e2);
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

/// cracks.csv: one row per micro-crack, times from the start of loading.
void write_cracks_csv(const fs::path& file, const engine::Simulation& sim,
                      double loading_start_time_s) {
  std::vector<std::vector<double>> cols(13);
  for (const auto& c : sim.cracks()) {
    const double row[13] = {c.time_s - loading_start_time_s,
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
                            c.time_s >= loading_start_time_s ? 1.0 : 0.0};
    for (int k = 0; k < 13; ++k) cols[static_cast<std::size_t>(k)].push_back(row[k]);
  }
  io::write_file_atomic(
      file, io::format_csv({"time_s", "step", "x_m", "y_m", "z_m", "normal_x", "normal_y",
                            "normal_z", "mode_shear", "tensile_stress_mpa", "shear_stress_mpa",
                            "radius_m", "during_loading"},
                           cols));
}

/// The driver's side of a record: the curve row, the VTK frame when due.
class DriverSink final : public RecordSink {
 public:
  DriverSink(io::AppendingCsv& curve, const RunInputs& in, RunState& rs, VtkSeries& vtk,
             const LabTest& test)
      : curve_(curve), in_(in), rs_(rs), vtk_(vtk), test_(test) {}
  void record(const engine::Simulation& sim, const std::vector<double>& row,
              double loading_measure) override {
    curve_.append(row);
    if (in_.output.vtk && loading_measure >= rs_.next_vtk_loading_measure) {
      write_vtk_frame(vtk_, sim, rs_.specimen_porosity, test_.reference_positions_by_id(),
                      test_.wall_half_size_m());
      rs_.next_vtk_loading_measure = loading_measure + in_.output.vtk_every_axial_strain;
    }
  }

 private:
  io::AppendingCsv& curve_;
  const RunInputs& in_;
  RunState& rs_;
  VtkSeries& vtk_;
  const LabTest& test_;
};

/// The process-local side of a run: where it writes, how it reports progress, and the
/// checkpoints. Everything the results depend on lives in the Simulation, the test and
/// RunState. `start_facts` is set for a new run (the test starts), null on resume.
nlohmann::json drive_and_report(const RunInputs& in, const RunOptions& ro, engine::Simulation& sim,
                                LabTest& test, RunState& rs, const SpecimenFacts* start_facts,
                                std::optional<std::uint64_t> resumed_from_step,
                                Clock::time_point wall0) {
  const int threads = std::max(1, ro.threads);
  const bool resuming = resumed_from_step.has_value();
  fs::create_directories(ro.out_dir);
  const fs::path vtk_dir = ro.out_dir / "vtk", plot_dir = ro.out_dir / "plots";
  if (in.output.vtk) fs::create_directories(vtk_dir);
  if (in.output.plots) fs::create_directories(plot_dir);
  const auto columns = test.curve_columns();
  std::size_t rows_so_far = 0;
  if (resuming) {  // the checkpoint holds every curve row: curve.csv is rebuilt from it when
                   // it is missing, short or different (a deleted file gave a curve without
                   // its first rows and a summary that did not match it)
    const auto rows = test.curve_rows();
    rows_so_far = rows.size();
    const std::string problem = io::AppendingCsv::restore(ro.out_dir / "curve.csv", columns, rows);
    if (!problem.empty())
      std::fprintf(stderr, "arenite resume: curve.csv rebuilt from the checkpoint (%s)\n",
                   problem.c_str());
  }
  io::AppendingCsv curve_csv(ro.out_dir / "curve.csv", columns, resuming, rows_so_far);

  const bool tty = isatty(fileno(stderr)) != 0;
  const bool progress = in.output.progress != "off";
  const double progress_every_s = tty ? 1.0 : 30.0;
  const std::string label = ro.label.empty() ? std::string(test.type()) : ro.label;

  VtkSeries vtk{vtk_dir, rs.vtk};
  DriverSink sink(curve_csv, in, rs, vtk, test);
  auto last_print = Clock::now();
  std::uint64_t last_steps = sim.steps();
  auto last_steps_time = Clock::now();
  double steps_per_s = 0.0;
  bool started = resuming;
  auto print_progress = [&](const engine::Simulation& s, bool force) {
    if (!progress || !started) return;
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last_print).count() < progress_every_s)
      return;
    const double dt_wall = std::chrono::duration<double>(now - last_steps_time).count();
    if (dt_wall > 0) steps_per_s = static_cast<double>(s.steps() - last_steps) / dt_wall;
    last_steps = s.steps();
    last_steps_time = now;
    last_print = now;
    const std::string line = fmt::format("[{}] {}", label, test.progress(s, steps_per_s));
    std::fprintf(stderr, tty ? "\r%-110s" : "%s\n", line.c_str());
    std::fflush(stderr);
  };

  if (!resuming) {
    test.start(sim, *start_facts, sink);
    started = true;
    rs.steps_at_test_start = sim.steps();
    rs.checkpoint_interval_steps = in.output.checkpoint_every_steps;
    if (rs.checkpoint_interval_steps == 0) {  // auto: about five during the expected loading
      const double expected_steps = test.expected_loading_steps(sim);
      rs.checkpoint_interval_steps =
          static_cast<std::uint64_t>(std::clamp(expected_steps / 5.0, 1000.0, 1e9));
    }
    rs.next_checkpoint_step = sim.steps() + rs.checkpoint_interval_steps;
  }

  // checkpoints: every checkpoint_interval_steps engine steps (a fixed schedule, part of the
  // state), every checkpoint_every_minutes of wall time, on SIGINT/SIGTERM and at the end
  fs::path last_checkpoint;
  auto last_checkpoint_time = Clock::now();
  auto save_checkpoint = [&]() {
    if (!in.output.checkpoints) return;
    io::Checkpoint c;
    c.config_toml = in.config_toml;
    c.run_metadata_json = nlohmann::json{{"command", "run"},
                                         {"arenite_version", ARENITE_VERSION},
                                         {"config_file", in.config_file.string()},
                                         {"config_base_dir", in.config_base_dir.string()},
                                         {"label", ro.label},
                                         {"threads", threads},
                                         {"step", sim.steps()},
                                         {"time_s", sim.time()},
                                         {"test_type", in.test_type},
                                         {"curve_points", test.curve_rows().size()}}
                              .dump();
    rs.test_state.clear();
    {
      io::ArchiveWriter w;
      test.archive(w);
      rs.test_state = std::move(w.bytes);
    }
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
        const bool more = test.advance(sim, allowed, sink);
        print_progress(sim, false);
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
  print_progress(sim, true);
  if (progress && tty) std::fprintf(stderr, "\n");
  save_checkpoint();  // the final state: `arenite resume` on a finished run rewrites its outputs
  if (in.output.vtk)
    write_vtk_frame(vtk, sim, rs.specimen_porosity, test.reference_positions_by_id(),
                    test.wall_half_size_m());
  write_cracks_csv(ro.out_dir / "cracks.csv", sim, test.loading_start_time_s());

  SummaryInputs si;
  si.out_dir = ro.out_dir;
  si.plots = in.output.plots;
  si.run = &in;
  const LabTestReport report = test.summarize(sim, si);

  const std::uint64_t steps = sim.steps();
  const auto& eo = sim.options();
  nlohmann::json summary;
  summary["arenite_version"] = ARENITE_VERSION;
  summary["test"] = report.test;
  summary["test"]["type"] = std::string(test.type());
  summary["results"] = report.results;
  summary["headline"] = report.headline;
  summary["specimen"] = {{"grains", sim.grain_count()},
                         {"spheres", sim.sphere_count()},
                         {"bonds", sim.bond_count()},
                         {"bonds_intact_at_end", sim.intact_bond_count()},
                         {"porosity", rs.specimen_porosity},
                         {"coordination_number", rs.specimen_coordination_number},
                         {"radius_ratio", rs.specimen_radius_ratio},
                         {"source", rs.specimen_source},
                         {"notes", rs.specimen_notes}};
  summary["specimen"].update(report.specimen);
  summary["numerics"] = {
      {"timestep_s", sim.timestep()},
      {"steps", steps},
      {"density_scaling", eo.density_scaling},
      {"energy_closure_error",
       eo.track_energy ? nlohmann::json(sim.energy().closure_error()) : nlohmann::json()}};
  summary["numerics"].update(report.numerics);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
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
      {"omp_wait_policy", std::getenv("OMP_WAIT_POLICY")
                              ? nlohmann::json(std::getenv("OMP_WAIT_POLICY"))
                              : nlohmann::json()},
      {"resumed_from_step",
       resumed_from_step ? nlohmann::json(*resumed_from_step) : nlohmann::json()},
      {"memory_bytes", sim.memory_bytes()}};
  summary["outputs"] = {{"curve", "curve.csv"},
                        {"cracks", "cracks.csv"},
                        {"plots", report.plots},
                        {"vtk", in.output.vtk ? nlohmann::json({"vtk/grains.pvd", "vtk/bonds.pvd",
                                                                "vtk/cracks.pvd", "vtk/walls.pvd"})
                                              : nlohmann::json::array()}};
  if (!report.files.empty()) summary["outputs"]["files"] = report.files;
  summary["notes"] = report.notes;
  summary["config"] = in.config_json;
  io::write_file_atomic(ro.out_dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

/// drive_and_report, with a failure of the machine (a full disk, a file too large, a
/// permission lost mid-run) told in the user's terms: what failed, the last good
/// checkpoint, and the command that continues the run once the cause is removed.
nlohmann::json drive_reporting_failures(const RunInputs& in, const RunOptions& ro,
                                        engine::Simulation& sim, LabTest& test, RunState& rs,
                                        const SpecimenFacts* start_facts,
                                        std::optional<std::uint64_t> resumed_from_step,
                                        Clock::time_point wall0) {
  try {
    return drive_and_report(in, ro, sim, test, rs, start_facts, resumed_from_step, wall0);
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
  auto test = in.lab_test->clone();
  RunState rs;
  rs.test_type = in.test_type;
  rs.specimen_porosity = spec->stats.porosity;
  rs.specimen_coordination_number = spec->stats.coordination_number;
  rs.specimen_radius_ratio = spec->stats.radius_ratio;
  rs.specimen_notes = spec->stats.notes;
  rs.specimen_source =
      in.specimen_dir.empty() ? (ro.specimen ? "provided" : "built") : in.specimen_dir;
  SpecimenFacts facts;
  facts.porosity = spec->stats.porosity;
  facts.coordination_number = spec->stats.coordination_number;
  facts.radius_ratio = spec->stats.radius_ratio;
  facts.geometry = spec->geometry.get();
  return drive_reporting_failures(in, ro, sim, *test, rs, &facts, std::nullopt, wall0);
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
  RunState rs = decode_run_state(p.checkpoint.controller_state, source);
  if (rs.test_type != in.test_type)
    throw InputError(
        fmt::format("{}: the lab-test state is of test.type \"{}\", the config says \"{}\"", source,
                    rs.test_type, in.test_type));
  auto test = in.lab_test->clone();
  {
    io::ArchiveReader r(rs.test_state.data(), rs.test_state.size(),
                        source + ": " + in.test_type + " test state");
    test->archive(r);
    if (!r.done())
      throw InputError(fmt::format("{}: {} test state has {} unexpected trailing bytes", source,
                                   in.test_type, rs.test_state.size() - r.offset()));
  }
  RunOptions ro;
  ro.out_dir = run_dir;
  ro.threads = threads > 0 ? threads : p.threads;
  ro.label = p.label;
  omp_set_num_threads(ro.threads);
  engine::EngineOptions eo = in.engine;
  eo.threads = ro.threads;
  engine::Simulation sim(in.material, eo);
  sim.deserialize(p.checkpoint.engine_state.data(), p.checkpoint.engine_state.size());
  test->check_resumed(sim, source);
  if (!p.skipped.empty())
    std::fprintf(stderr, "arenite resume: skipped newer invalid checkpoints:\n%s",
                 p.skipped.c_str());
  std::fprintf(stderr, "arenite resume: continuing %s from step %llu (%s)\n",
               run_dir.string().c_str(), static_cast<unsigned long long>(sim.steps()),
               source.c_str());
  return drive_reporting_failures(in, ro, sim, *test, rs, nullptr, sim.steps(), wall0);
}

}  // namespace arenite::lab_tests
