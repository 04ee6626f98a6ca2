// commands/sample.cpp — `arenite sample CONFIG.toml --out DIR [--set k=v ...] [--threads N]`:
// validates the whole configuration ([material], [sample], [sample.clump_mix], [engine];
// an `arenite run` configuration as `arenite run` does, and then its specimen is the one
// that run would build) before anything is created (exit 2 listing every problem), builds
// the specimen with a
// progress line every few seconds, checks its uncemented skeleton on a 400-grain proxy
// (lab_tests/skeleton_check.hpp; a warning above 45°; `--no-skeleton-check` skips it),
// saves DIR/specimen.bin and DIR/specimen.json, prints the report and where it went.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>

#include "arenite/commands/commands.hpp"
#include "arenite/commands/config_kind.hpp"
#include "arenite/commands/sample_inputs.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/lab_tests/lab_test.hpp"
#include "arenite/lab_tests/resource_guard.hpp"
#include "arenite/lab_tests/run_config.hpp"
#include "arenite/lab_tests/skeleton_check.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/builder.hpp"
#include "arenite/sample/sample_config.hpp"

namespace arenite::commands {

nlohmann::json sample(const SampleRequest& o) {
  io::check_output_dir(o.out_dir, "--out");  // before any work
  // An `arenite run` configuration ([test], [output]) builds the specimen that run would
  // use, validated as `arenite run` validates it; otherwise a sample configuration.
  bool run_config = false;
  try {
    run_config = config_kind(o.config) == "run";
  } catch (const InputError&) {  // no known table: the sample schema says what is missing
  }
  model::Material material;
  sample::SampleOptions so;
  std::function<sample::Specimen()> make_specimen;
  bool builder_cylinder = true;  // the builder's packing of the cylinder: a skeleton to check
  if (run_config) {
    auto in =
        std::make_shared<lab_tests::RunInputs>(lab_tests::parse_run_config(o.config, o.overrides));
    if (!in->specimen_dir.empty())
      throw InputError(fmt::format(
          "{}: this run loads the saved specimen {} (test.specimen_dir): there is nothing to "
          "build; remove specimen_dir to build the run's own specimen",
          o.config, in->specimen_dir));
    if (o.threads > 0) in->builder.threads = o.threads;
    material = in->material;
    so = in->builder;
    so.grains = in->sample_grains;
    const auto* row = lab_tests::find_lab_test(in->test_type);
    builder_cylinder =
        in->sample_packing == "random" && row && row->specimen_geometry == "cylinder";
    fmt::print("arenite sample: the specimen of the run {} ({}): {} grains, {}\n", o.config,
               in->lab_test->describe(), in->sample_grains,
               in->sample_packing == "random" ? "the builder's random packing"
                                              : "the lattice development specimen");
    make_specimen = [in] { return lab_tests::make_specimen(*in); };
  } else {
    auto inputs = read_sample_inputs(o.config, o.overrides);
    material = inputs.material;
    so = inputs.options;
    if (o.threads > 0) so.threads = o.threads;
    fmt::print(
        "arenite sample: {} grains in a {}, targets porosity {:.3f}, coordination {:.2f}, seed "
        "{}\n",
        so.grains, so.geometry->describe(), so.target_porosity, so.target_coordination_number,
        so.seed);
    make_specimen = [&] {
      return sample::build_specimen(so, material, [](const std::string& line) {
        fmt::print("{}\n", line);
        std::fflush(stdout);
      });
    };
  }
  if (o.threads > 0) omp_set_num_threads(o.threads);
  {  // will the build fit the machine? (before anything is written)
    lab_tests::RunResourceInputs ri;
    ri.grains = so.grains;
    ri.threads = std::max(1, so.threads);
    ri.checkpoints_kept = 0;
    ri.vtk = false;
    lab_tests::guard_resources(lab_tests::estimate_run_resources(ri),
                               lab_tests::probe_machine(o.out_dir), o.force,
                               fmt::format("arenite sample: {} grains ({})", so.grains, o.config),
                               std::numeric_limits<double>::infinity());
  }
  std::fflush(stdout);
  sample::Specimen sp = make_specimen();
  if (o.skeleton_check && !builder_cylinder) {
    fmt::print(
        "  skeleton    not checked: the check builds a proxy of the builder's packing of the "
        "cylinder, and this specimen is not one\n");
  }
  if (o.skeleton_check && builder_cylinder) {
    lab_tests::SkeletonCheckOptions ko;
    ko.threads = std::max(1, so.threads > 0 ? so.threads : omp_get_max_threads());
    fmt::print(
        "  skeleton    checking the grains without cement: a {}-grain proxy, sigma3 = {:g} MPa, "
        "bonds removed (--no-skeleton-check skips this)\n",
        ko.proxy_grains, ko.confining_pressure_pa * 1e-6);
    std::fflush(stdout);
    sp.stats.skeleton = lab_tests::check_skeleton(so, material, ko);
    const auto& k = sp.stats.skeleton;
    fmt::print(
        "  skeleton    mobilised friction angle {:.1f} deg at the peak (axial strain {:.2f} %), "
        "{:.1f} deg at the end{}\n",
        k.friction_angle_peak_deg, 100 * k.axial_strain_at_peak, k.friction_angle_end_deg,
        k.peak_reached ? "" : " (no peak: still rising at the strain limit)");
    if (k.friction_angle_peak_deg > lab_tests::kSkeletonWarningDeg) {
      fmt::print(stderr,
                 "arenite sample: warning: the uncemented skeleton of this specimen mobilises "
                 "{:.1f} deg (above {:g}; an uncemented sand mobilises 30-42 deg): its grains "
                 "interlock, and the strengths of tests on it include that (docs/lab-tests.md, "
                 "\"The uncemented skeleton\")\n",
                 k.friction_angle_peak_deg, lab_tests::kSkeletonWarningDeg);
    }
  }
  sample::save_specimen(sp, o.out_dir);
  fmt::print("{}", sample::specimen_report(sp));
  fmt::print("specimen written to {} (specimen.bin, specimen.json)\n",
             std::filesystem::path(o.out_dir).string());
  std::fflush(stdout);
  return sp.summary_json();
}

}  // namespace arenite::commands
