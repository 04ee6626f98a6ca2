// io/input_file.hpp — every input file is a regular file of a plausible size, checked before
// it is read.
//
// Promise: input_file_problem(path, max_bytes) returns "" for a regular file (symlinks
// followed) of at most max_bytes, else what is wrong in the user's words ("does not exist",
// "is a directory, not a file", "is not a regular file (a device, FIFO or socket)", "is
// 2.0 GB, more than the 16 MB an input of this kind may be"). read_input_file reads such a
// file whole, or throws InputError naming it: a device (/dev/zero) is never read without
// end and a FIFO never blocks (it is opened non-blocking and refused by its type).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace arenite::io {

/// Size caps per kind of input (far above any real one; they stop a wrong path early).
inline constexpr std::uintmax_t kMaxConfigBytes = std::uintmax_t{16} << 20;  ///< TOML
inline constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{512} << 20;    ///< CSV data
inline constexpr std::uintmax_t kMaxBinaryBytes = std::uintmax_t{64}
                                                  << 30;  ///< specimen, checkpoint

std::string input_file_problem(const std::filesystem::path& path, std::uintmax_t max_bytes);

/// The whole file; InputError "PATH: WHAT PROBLEM" when input_file_problem finds one or
/// the read fails. `what` names the kind ("config file", "CSV file", "specimen file").
std::string read_input_file(const std::filesystem::path& path, const std::string& what,
                            std::uintmax_t max_bytes);

}  // namespace arenite::io
