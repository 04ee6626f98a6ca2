// commands/sample_inputs.hpp — what `arenite sample` reads from its configuration, shared
// with `arenite check` so that both accept and refuse the same files.
//
// Promise: read_sample_inputs validates [material], [sample], [sample.clump_mix] and
// [engine] together (every problem at once, with file and line) and returns the material
// (Table 1 when the file has no [material]) and the builder's options; material_of names
// the file in a cross-field material error.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "arenite/io/config.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/sample_config.hpp"

namespace arenite::commands {

struct SampleInputs {
  io::Config config;
  model::Material material;
  sample::SampleOptions options;
};

/// The [material] of a loaded configuration, Table 1 when it has none; InputError naming
/// `file` when the values are impossible together.
model::Material material_of(const io::Config& config, const std::filesystem::path& file);

SampleInputs read_sample_inputs(const std::filesystem::path& file,
                                const std::vector<std::string>& overrides);

}  // namespace arenite::commands
