// commands/config_kind.hpp — which command a configuration file is for, from its tables.
//
// Promise: config_kind reads the file as every command does (a regular file under the
// config cap) and names its command from the table headers alone: "calibrate"
// ([calibration], [targets]), "run" ([test]), "lab" (the lab-data tables), "sample"
// ([sample]), "material"; InputError naming the file when none fits. The command's schema
// then validates the file properly.
#pragma once

#include <filesystem>
#include <string>

namespace arenite::commands {

std::string config_kind(const std::filesystem::path& file);

}  // namespace arenite::commands
