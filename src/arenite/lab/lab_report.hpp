// lab/lab_report.hpp — the outputs of `arenite lab`: lab-summary.json, lab-report.md with
// PNG plots (gnuplot), psa-steps.csv, and material.toml (written with
// model::material_to_toml, each value's provenance in its comment).
//
// Promise: write_lab_outputs builds every file in a hidden staging directory next to
// `out_dir` (each file written atomically), then moves the finished set into place (one
// rename when `out_dir` does not exist yet), so a reader never sees a half-written set and
// a failure leaves no partial `out_dir`. A plot that gnuplot cannot render is not an error:
// the report says which plot is missing and why. The JSON keys carry their units in their
// names (…_mpa, …_gpa, …_mn_per_m, …_kg_m3, …_m_s); a value that does not exist (e.g. a
// stiffness ratio that cannot be inverted) is null, never a made-up number.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arenite/lab/lab_reduction.hpp"

namespace arenite::lab {

nlohmann::json lab_summary_json(const LabResults& results);

/// material.toml text: a header comment, then model::material_to_toml with provenance.
std::string lab_material_toml(const LabResults& results);

/// The per-step PSA quantities (input and derived) as CSV text; empty without PSA data.
std::string psa_steps_csv(const LabResults& results);

struct PlotFile {
  std::string file;  ///< name inside the output directory
  std::string title;
  std::optional<std::string> error;  ///< why it was not rendered
};

/// Renders the plots into `dir` (which must exist).
std::vector<PlotFile> render_lab_plots(const LabResults& results, const std::filesystem::path& dir);

std::string lab_report_markdown(const LabResults& results, const std::vector<PlotFile>& plots);

/// Writes lab-summary.json, lab-report.md, material.toml, psa-steps.csv and the PNGs.
/// Throws std::runtime_error on an I/O failure (after removing the staging directory) and
/// InputError when `out_dir` exists and is not a directory.
void write_lab_outputs(const LabResults& results, const std::filesystem::path& out_dir);

}  // namespace arenite::lab
