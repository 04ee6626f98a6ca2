// commands/lab.cpp — `arenite lab LAB.toml --out DIR [--set section.key=value ...]`
// (commands.hpp).
//
// Promise: reads and validates the lab-data file and every CSV it names, runs every
// reduction, and only then writes DIR/lab-summary.json, DIR/lab-report.md (with PNG plots),
// DIR/psa-steps.csv and DIR/material.toml (ready for `arenite run`). Any bad input is an
// InputError (exit code 2) raised before DIR is created, so nothing is left behind.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "arenite/commands/commands.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/output_dir.hpp"
#include "arenite/lab/lab_config.hpp"
#include "arenite/lab/lab_reduction.hpp"
#include "arenite/lab/lab_report.hpp"

namespace arenite::commands {

nlohmann::json lab(const LabRequest& o) {
  namespace fs = std::filesystem;
  io::check_output_dir(o.out_dir, "--out");  // before any work
  // Everything is read, validated and reduced in memory first ...
  const lab::LabInput input = lab::read_lab_input(o.lab_file, o.overrides);
  const lab::LabResults results = lab::reduce_lab(input);
  // ... and only then written.
  lab::write_lab_outputs(results, o.out_dir);
  std::cout << fmt::format(
      "arenite lab: wrote {}/{{lab-summary.json, lab-report.md, "
      "material.toml}}; material stiffness ratio K = {:.3f} ({})\n",
      o.out_dir, results.stiffness_ratio.value, results.stiffness_ratio.description);
  for (const auto& n : results.notes) std::cout << "note: " << n << '\n';
  std::cout.flush();
  std::ifstream in(fs::path(o.out_dir) / "lab-summary.json");
  return nlohmann::json::parse(in);
}

}  // namespace arenite::commands
