// io/checkpoint.hpp — the checkpoint file: a versioned, checksummed container for
// everything a resumed run needs (effective config, run metadata, lab-test controller
// state, engine state). The byte layout is documented in docs/checkpoints.md.
//
// Promise: write_checkpoint replaces the file atomically (temp + fsync + rename), so a
// killed writer leaves the old complete file or the new complete one. read_checkpoint and
// parse_checkpoint return only a checkpoint whose every section checksum, length and the
// whole-file checksum agree, or throw InputError naming the file and what is wrong: not a
// checkpoint (bad magic), unknown/newer format version (with the versions understood),
// truncated (bytes expected and found), a section's length beyond the file, a checksum
// mismatch (which section), trailing garbage. They never read out of bounds and never
// allocate more than the input's own size, whatever the length fields say. encode ∘ parse
// is the identity on valid files (the format is canonical).
// The directory helpers work on RUNDIR/checkpoints/ckpt-<step>.arck.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace arenite::io {

/// The format version this build writes. It reads versions 1..kCheckpointFormatVersion.
inline constexpr std::uint32_t kCheckpointFormatVersion = 1;
/// The first 13 bytes of every checkpoint: "ARENITE-CKPT" and a NUL.
inline constexpr std::string_view kCheckpointMagic{"ARENITE-CKPT\0", 13};
/// File name extension of checkpoints in RUNDIR/checkpoints/.
inline constexpr std::string_view kCheckpointExtension = ".arck";

struct Checkpoint {
  std::uint32_t format_version = kCheckpointFormatVersion;
  std::string config_toml;        ///< the effective config, so a resume needs no other file
  std::string run_metadata_json;  ///< command, threads, seed, step, time, wall time, version
  std::vector<unsigned char> controller_state;  ///< opaque bytes of the lab-test controller
  std::vector<unsigned char> engine_state;      ///< engine::Simulation::serialize()
  bool operator==(const Checkpoint&) const = default;
};

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, the zlib/PNG one). Pass the
/// previous value to continue a running checksum; crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous = 0);

/// The file's bytes. Throws std::invalid_argument if format_version is not
/// kCheckpointFormatVersion (older layouts are read, never written).
std::vector<unsigned char> encode_checkpoint(const Checkpoint& checkpoint);
/// Writes encode_checkpoint(checkpoint) atomically, creating the parent directory if
/// needed. Throws std::runtime_error on an I/O failure (the old file is then untouched).
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& checkpoint);

/// Reads and verifies a checkpoint file; InputError (naming the file) if it is missing,
/// unreadable or invalid in any way listed above.
Checkpoint read_checkpoint(const std::filesystem::path& file);
/// Same, from bytes in memory (source_name stands in for the file in messages).
Checkpoint parse_checkpoint(const unsigned char* data, std::size_t size,
                            std::string_view source_name);

/// RUNDIR/checkpoints/ckpt-<step>.arck.
std::filesystem::path checkpoint_path(const std::filesystem::path& run_dir, std::uint64_t step);
/// The step of a checkpoint file name "ckpt-<decimal step>.arck"; false for any other name
/// (temporary files "ckpt-<step>.arck.tmp.<pid>" included).
bool checkpoint_step(const std::filesystem::path& file, std::uint64_t* step);
/// The checkpoint files in RUNDIR/checkpoints/ (regular files named as above), sorted by
/// increasing step; empty if the folder does not exist. Nothing is read or verified.
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& run_dir);
/// The checkpoint with the highest step that reads back valid, or an empty path if there
/// is none. For every newer one that was skipped, appends "FILE: reason\n" to
/// why_others_rejected (if given). Stray temporary files of killed writers are ignored.
std::filesystem::path latest_valid_checkpoint(const std::filesystem::path& run_dir,
                                              std::string* why_others_rejected = nullptr);
/// Deletes all but the keep_last_n newest checkpoints, except that the newest valid one is
/// always kept (so a corrupt newest file never costs the last good state), and removes
/// temporary files left by killed writers (other processes). keep_last_n must be >= 1
/// (std::invalid_argument otherwise).
void prune_checkpoints(const std::filesystem::path& run_dir, std::size_t keep_last_n);

}  // namespace arenite::io
