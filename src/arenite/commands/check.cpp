// commands/check.cpp — `arenite check CONFIG.toml [--kind KIND] [--set k=v ...] [--print]`:
// validates a configuration exactly as the command that reads it would, without running
// anything or writing any file. The kind is told by the file's sections ([calibration] →
// `arenite calibrate`, [test] → `arenite run`, [lab]/[photo_stress]/[ultrasound]/… →
// `arenite lab`, [sample] without [test] → `arenite sample`, only [material] → a material
// file) or given with --kind run|sample|lab|material|calibrate. Exit 0 and a one-line
// description when valid (--print adds the effective configuration as TOML); exit 2 with
// every problem (file:line:col, allowed values) otherwise.
#include <fmt/format.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "arenite/calibrate/calibration.hpp"
#include "arenite/commands/commands.hpp"
#include "arenite/commands/config_kind.hpp"
#include "arenite/commands/sample_inputs.hpp"
#include "arenite/io/config.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/input_file.hpp"
#include "arenite/lab/lab_config.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/sample_config.hpp"

namespace arenite::commands {
namespace {
namespace fs = std::filesystem;

}  // namespace

CheckResult check(const CheckRequest& o) {
  const fs::path file = o.config;
  if (const std::string why = io::input_file_problem(file, io::kMaxConfigBytes); !why.empty())
    throw InputError(fmt::format("{}: {}", file.string(), why));
  const std::string kind = o.kind == "auto" ? config_kind(file) : o.kind;
  std::string description, effective;
  if (kind == "run") {
    const auto in = lab_tests::parse_run_config(file, o.overrides);
    description = fmt::format(
        "an `arenite run` configuration: {}, {} grains ({}), material \"{}\"",
        in.lab_test->describe(), in.sample_grains,
        !in.specimen_dir.empty() ? "saved specimen " + in.specimen_dir
        : in.sample_packing == "lattice"
            ? std::string("lattice development specimen")
            : fmt::format("random clumped packing, porosity {:g}, coordination {:g}",
                          in.builder.target_porosity, in.builder.target_coordination_number),
        in.material.name);
    effective = in.config_toml;
  } else if (kind == "sample") {
    const auto in = read_sample_inputs(file, o.overrides);
    const auto& so = in.options;
    description = fmt::format(
        "an `arenite sample` configuration: {} grains in a {}, porosity {:.3f}, coordination "
        "{:.2f}",
        so.grains, so.geometry->describe(), so.target_porosity, so.target_coordination_number);
    effective = in.config.to_toml();
  } else if (kind == "lab") {
    const auto in = lab::read_lab_input(file, o.overrides);
    (void)in;
    description = "an `arenite lab` configuration (every CSV it names was read and checked too)";
    effective = io::Config::load(file, lab::lab_schema(), o.overrides).to_toml();
  } else if (kind == "calibrate") {
    const auto in = calibrate::read_calibration(file, o.overrides);
    description = fmt::format(
        "an `arenite calibrate` configuration: {} free parameters, {} targets, {} lab tests, "
        "at most {} simulations on {} grains",
        in.parameters.size(), in.targets.size(), in.tests.size(), in.max_simulations, in.grains);
    effective = io::Config::load(file, calibrate::calibration_schema(), o.overrides).to_toml();
  } else if (kind == "material") {
    io::Schema schema;
    schema.sections.push_back(model::material_schema());
    const io::Config cfg = io::Config::load(file, schema, o.overrides);
    const model::Material material = material_of(cfg, file);
    description = fmt::format("a material file: \"{}\", K = {:g}, porosity {:g}", material.name,
                              material.stiffness_ratio, material.porosity);
    effective = cfg.to_toml();
  } else {
    throw InputError(fmt::format(
        "--kind {}: unknown kind, allowed: auto, run, sample, lab, material, calibrate", kind));
  }
  fmt::print("{}: valid — {}\n", file.string(), description);
  if (o.print)
    fmt::print("# effective configuration (defaults filled in, overrides applied)\n{}", effective);
  std::fflush(stdout);
  return {kind, description, effective};
}

}  // namespace arenite::commands
