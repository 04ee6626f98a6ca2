// io/checkpoint.cpp — checkpoint encoding, verification and the run directory's
// checkpoint folder (see checkpoint.hpp for the promise, docs/checkpoints.md for the
// layout). All integers are little-endian, independent of the host.
#include "arenite/io/checkpoint.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "arenite/io/atomic_file.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/input_file.hpp"

namespace arenite::io {

namespace fs = std::filesystem;

namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[n] = c;
  }
  return table;
}
constexpr auto kCrcTable = make_crc_table();

// ---- layout ------------------------------------------------------------------------------
constexpr std::size_t kMagicSize = 13;
constexpr std::size_t kVersionOffset = kMagicSize;             // u32
constexpr std::size_t kFileSizeOffset = kVersionOffset + 4;    // u64
constexpr std::size_t kHeaderCrcOffset = kFileSizeOffset + 8;  // u32 over bytes [0, 25)
constexpr std::size_t kHeaderSize = kHeaderCrcOffset + 4;      // 29
constexpr std::size_t kSectionOverhead = 4 + 8 + 4;            // tag, length, CRC
constexpr std::size_t kTrailerSize = 4;                        // whole-file CRC
constexpr std::size_t kSectionCount = 4;
constexpr std::size_t kMinFileSize = kHeaderSize + kSectionCount * kSectionOverhead + kTrailerSize;

struct SectionInfo {
  std::string_view tag;   // 4 ASCII bytes in the file
  std::string_view name;  // the Checkpoint member, for messages
};
constexpr std::array<SectionInfo, kSectionCount> kSections{{
    {"CONF", "config_toml"},
    {"META", "run_metadata_json"},
    {"CTRL", "controller_state"},
    {"ENGN", "engine_state"},
}};

/// Fills a buffer sized up front (no reallocation while encoding).
class Writer {
 public:
  explicit Writer(std::size_t size) : out_(size) {}
  void bytes(const void* data, std::size_t size) {
    if (size != 0) std::memcpy(out_.data() + pos_, data, size);
    pos_ += size;
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_[pos_++] = static_cast<unsigned char>(v >> (8 * i));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out_[pos_++] = static_cast<unsigned char>(v >> (8 * i));
  }
  /// CRC-32 of the bytes written since offset `from`.
  std::uint32_t crc_since(std::size_t from) const { return crc32(out_.data() + from, pos_ - from); }
  void section(std::string_view tag, const void* data, std::size_t size) {
    const std::size_t start = pos_;
    bytes(tag.data(), tag.size());
    u64(static_cast<std::uint64_t>(size));
    bytes(data, size);
    u32(crc_since(start));
  }
  std::size_t pos() const { return pos_; }
  std::vector<unsigned char> take() && { return std::move(out_); }

 private:
  std::vector<unsigned char> out_;
  std::size_t pos_ = 0;
};

std::uint32_t get_u32(const unsigned char* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint64_t get_u64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

std::string understood_versions() {
  return kCheckpointFormatVersion == 1 ? std::string("version 1")
                                       : fmt::format("versions 1 to {}", kCheckpointFormatVersion);
}

/// Printable form of a 4-byte tag found in a file (non-printable bytes as \xNN).
std::string printable_tag(const unsigned char* p) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const unsigned char c = p[i];
    if (c >= 0x20 && c < 0x7f && c != '\\' && c != '"')
      s += static_cast<char>(c);
    else
      s += fmt::format("\\x{:02x}", c);
  }
  return s;
}

class Parser {
 public:
  Parser(const unsigned char* data, std::size_t size, std::string_view source)
      : p_(data), n_(size), source_(source) {}

  Checkpoint parse() {
    check_header();
    Checkpoint c;
    c.format_version = version_;
    std::size_t pos = kHeaderSize;
    for (std::size_t s = 0; s < kSectionCount; ++s) {
      const auto [begin, length] = section(s, pos);
      const unsigned char* b = p_ + begin;
      switch (s) {
        case 0:
          c.config_toml.assign(reinterpret_cast<const char*>(b), length);
          break;
        case 1:
          c.run_metadata_json.assign(reinterpret_cast<const char*>(b), length);
          break;
        case 2:
          c.controller_state.assign(b, b + length);
          break;
        default:
          c.engine_state.assign(b, b + length);
          break;
      }
    }
    const std::size_t end = n_ - kTrailerSize;
    if (pos != end)
      fail(
          fmt::format("trailing garbage: {} unexpected bytes after the last section, at offset "
                      "{} (the file is corrupt)",
                      end - pos, pos));
    const std::uint32_t stored = get_u32(p_ + end);
    const std::uint32_t computed = crc32(p_, end);
    if (stored != computed)
      fail(
          fmt::format("checksum mismatch in the whole-file checksum (at offset {}: stored "
                      "0x{:08x}, computed 0x{:08x}): the file is corrupt",
                      end, stored, computed));
    return c;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("checkpoint '{}': {}", source_, what));
  }
  [[noreturn]] void truncated(std::string_view at_least, std::uint64_t expected,
                              std::string_view basis) const {
    fail(fmt::format("truncated: expected {}{} bytes{}, found {} (the file was cut short)",
                     at_least, expected, basis, n_));
  }

  void check_header() {
    if (n_ == 0) fail("the file is empty: not an Arenite checkpoint");
    const std::size_t magic_seen = std::min(n_, kMagicSize);
    if (std::memcmp(p_, kCheckpointMagic.data(), magic_seen) != 0)
      fail(
          "not an Arenite checkpoint (it does not start with the magic bytes "
          "\"ARENITE-CKPT\\0\")");
    if (n_ < kFileSizeOffset) truncated("at least ", kHeaderSize, " for the header");
    version_ = get_u32(p_ + kVersionOffset);
    if (version_ == 0 || version_ > kCheckpointFormatVersion)
      fail(
          fmt::format("unknown checkpoint format version {} (this arenite {} understands {}); "
                      "{}",
                      version_, ARENITE_VERSION, understood_versions(),
                      version_ == 0 ? "the file is corrupt"
                                    : "it was written by a newer arenite, or is corrupt"));
    // everything after the version is laid out as that version says
    if (n_ < kHeaderSize) truncated("at least ", kHeaderSize, " for the header");
    const std::uint32_t stored = get_u32(p_ + kHeaderCrcOffset);
    const std::uint32_t computed = crc32(p_, kHeaderCrcOffset);
    if (stored != computed)
      fail(
          fmt::format("checksum mismatch in the header (bytes 0 to {}: stored 0x{:08x}, "
                      "computed 0x{:08x}): the file is corrupt",
                      kHeaderCrcOffset - 1, stored, computed));
    const std::uint64_t declared = get_u64(p_ + kFileSizeOffset);
    if (declared < kMinFileSize)
      fail(
          fmt::format("the header declares a size of {} bytes, less than the {} of the "
                      "smallest checkpoint: the file is corrupt",
                      declared, kMinFileSize));
    if (declared > n_) truncated("", declared, " (the size recorded in its header)");
    if (declared < n_)
      fail(
          fmt::format("trailing garbage: {} bytes after the end of the checkpoint (the header "
                      "declares {} bytes, the file has {})",
                      n_ - declared, declared, n_));
  }

  /// Verifies section s at pos and returns its payload's offset and length; advances pos.
  std::pair<std::size_t, std::size_t> section(std::size_t s, std::size_t& pos) const {
    const SectionInfo& info = kSections[s];
    const std::size_t end = n_ - kTrailerSize;  // n_ >= kMinFileSize here
    if (end - pos < kSectionOverhead)
      fail(
          fmt::format("section '{}' ({}) at offset {} extends beyond the file: {} bytes remain "
                      "before the final checksum, its tag, length and checksum need {}",
                      info.name, info.tag, pos, end - pos, kSectionOverhead));
    if (std::memcmp(p_ + pos, info.tag.data(), 4) != 0)
      fail(
          fmt::format("expected section '{}' (tag \"{}\") at offset {}, found tag \"{}\": the "
                      "file is corrupt",
                      info.name, info.tag, pos, printable_tag(p_ + pos)));
    const std::uint64_t length = get_u64(p_ + pos + 4);
    const std::size_t room = end - pos - kSectionOverhead;
    if (length > room)
      fail(
          fmt::format("section '{}' at offset {} has a length field of {} bytes, beyond the "
                      "file: only {} bytes remain (the length is corrupt or the file was cut)",
                      info.name, pos, length, room));
    const std::size_t len = static_cast<std::size_t>(length);
    const std::size_t crc_at = pos + 12 + len;
    const std::uint32_t stored = get_u32(p_ + crc_at);
    const std::uint32_t computed = crc32(p_ + pos, 12 + len);
    if (stored != computed)
      fail(
          fmt::format("checksum mismatch in section '{}' (offset {}, {} bytes: stored "
                      "0x{:08x}, computed 0x{:08x}): the file is corrupt",
                      info.name, pos, len, stored, computed));
    const std::size_t begin = pos + 12;
    pos = crc_at + 4;
    return {begin, len};
  }

  const unsigned char* p_;
  std::size_t n_;
  std::string_view source_;
  std::uint32_t version_ = 0;
};

/// "ckpt-<digits>.arck.tmp.<pid digits>" → pid; false otherwise.
bool stray_temp_pid(const std::string& name, long* pid) {
  const std::string marker = std::string(kCheckpointExtension) + ".tmp.";
  const auto at = name.find(marker);
  if (at == std::string::npos) return false;
  std::uint64_t step = 0;
  if (!checkpoint_step(name.substr(0, at + kCheckpointExtension.size()), &step)) return false;
  const std::string digits = name.substr(at + marker.size());
  if (digits.empty()) return false;
  const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), *pid);
  return r.ec == std::errc() && r.ptr == digits.data() + digits.size();
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = previous ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = kCrcTable[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<unsigned char> encode_checkpoint(const Checkpoint& c) {
  if (c.format_version != kCheckpointFormatVersion)
    throw std::invalid_argument(fmt::format(
        "encode_checkpoint: format_version {} requested, this build writes only version {}",
        c.format_version, kCheckpointFormatVersion));
  const std::size_t total = kMinFileSize + c.config_toml.size() + c.run_metadata_json.size() +
                            c.controller_state.size() + c.engine_state.size();
  Writer w(total);
  w.bytes(kCheckpointMagic.data(), kCheckpointMagic.size());
  w.u32(kCheckpointFormatVersion);
  w.u64(static_cast<std::uint64_t>(total));
  w.u32(w.crc_since(0));
  w.section(kSections[0].tag, c.config_toml.data(), c.config_toml.size());
  w.section(kSections[1].tag, c.run_metadata_json.data(), c.run_metadata_json.size());
  w.section(kSections[2].tag, c.controller_state.data(), c.controller_state.size());
  w.section(kSections[3].tag, c.engine_state.data(), c.engine_state.size());
  w.u32(w.crc_since(0));
  if (w.pos() != total) throw std::logic_error("encode_checkpoint: size bookkeeping is wrong");
  return std::move(w).take();
}

void write_checkpoint(const fs::path& file, const Checkpoint& checkpoint) {
  const auto bytes = encode_checkpoint(checkpoint);
  if (file.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (ec)
      throw std::runtime_error(fmt::format("cannot create the checkpoint folder '{}': {}",
                                           file.parent_path().string(), ec.message()));
  }
  write_file_atomic(file,
                    std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Checkpoint parse_checkpoint(const unsigned char* data, std::size_t size,
                            std::string_view source_name) {
  if (data == nullptr && size != 0)
    throw std::invalid_argument("parse_checkpoint: null data with a non-zero size");
  static const unsigned char kNothing = 0;
  return Parser(data != nullptr ? data : &kNothing, size, source_name).parse();
}

Checkpoint read_checkpoint(const fs::path& file) {
  // a regular file only: a device would be read without end, a FIFO block
  if (const std::string why = input_file_problem(file, kMaxBinaryBytes); !why.empty())
    throw InputError(
        why == "is a directory, not a file"
            ? fmt::format("checkpoint '{}': {}", file.string(), why)
            : fmt::format("checkpoint '{}': cannot open it: it {}", file.string(), why));
  std::string bytes;  // one read of the whole file (engine states run to 100s of MB)
  try {
    bytes = read_input_file(file, "checkpoint", kMaxBinaryBytes);
  } catch (const InputError& e) {
    throw InputError(fmt::format("checkpoint '{}': read error ({})", file.string(), e.what()));
  }
  return parse_checkpoint(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                          file.string());
}

fs::path checkpoint_path(const fs::path& run_dir, std::uint64_t step) {
  return run_dir / "checkpoints" / fmt::format("ckpt-{}{}", step, kCheckpointExtension);
}

bool checkpoint_step(const fs::path& file, std::uint64_t* step) {
  const std::string name = file.filename().string();
  constexpr std::string_view prefix = "ckpt-";
  if (name.size() <= prefix.size() + kCheckpointExtension.size()) return false;
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  if (name.compare(name.size() - kCheckpointExtension.size(), kCheckpointExtension.size(),
                   kCheckpointExtension) != 0)
    return false;
  const char* first = name.data() + prefix.size();
  const char* last = name.data() + name.size() - kCheckpointExtension.size();
  if (!std::all_of(first, last, [](char ch) { return ch >= '0' && ch <= '9'; })) return false;
  std::uint64_t value = 0;
  const auto r = std::from_chars(first, last, value);
  if (r.ec != std::errc() || r.ptr != last) return false;
  if (step != nullptr) *step = value;
  return true;
}

std::vector<fs::path> list_checkpoints(const fs::path& run_dir) {
  const fs::path folder = run_dir / "checkpoints";
  std::vector<std::pair<std::uint64_t, fs::path>> found;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return {};
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    std::uint64_t step = 0;
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;
    if (checkpoint_step(it->path(), &step)) found.emplace_back(step, it->path());
  }
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot list the checkpoint folder '{}': {}", folder.string(), ec.message()));
  // ckpt-12 and ckpt-012 are the same step; order by step, then by name, to be deterministic
  std::sort(found.begin(), found.end());
  std::vector<fs::path> out;
  out.reserve(found.size());
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

fs::path latest_valid_checkpoint(const fs::path& run_dir, std::string* why_others_rejected) {
  const auto all = list_checkpoints(run_dir);
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    try {
      (void)read_checkpoint(*it);
      return *it;
    } catch (const InputError& e) {
      if (why_others_rejected != nullptr) {
        *why_others_rejected += e.what();
        *why_others_rejected += '\n';
      }
    }
  }
  return {};
}

void prune_checkpoints(const fs::path& run_dir, std::size_t keep_last_n) {
  if (keep_last_n == 0)
    throw std::invalid_argument("prune_checkpoints: keep_last_n must be at least 1");
  const auto all = list_checkpoints(run_dir);
  std::vector<bool> keep(all.size(), false);
  const std::size_t first_kept = all.size() > keep_last_n ? all.size() - keep_last_n : 0;
  for (std::size_t i = first_kept; i < all.size(); ++i) keep[i] = true;
  for (std::size_t i = all.size(); i-- > 0;) {  // the newest valid one survives in any case
    try {
      (void)read_checkpoint(all[i]);
      keep[i] = true;
      break;
    } catch (const InputError&) {
    }
  }
  for (std::size_t i = 0; i < all.size(); ++i) {
    std::error_code ec;
    if (!keep[i]) fs::remove(all[i], ec);
    if (ec)
      throw std::runtime_error(
          fmt::format("cannot remove the old checkpoint '{}': {}", all[i].string(), ec.message()));
  }
  const fs::path folder = run_dir / "checkpoints";
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return;
  std::vector<fs::path> stray;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    long pid = 0;
    std::error_code type_ec;
    if (it->is_regular_file(type_ec) && stray_temp_pid(it->path().filename().string(), &pid) &&
        pid != static_cast<long>(::getpid()))
      stray.push_back(it->path());
  }
  for (const auto& s : stray) {
    std::error_code rm_ec;
    fs::remove(s, rm_ec);  // best effort: a leftover temp file is harmless
  }
}

}  // namespace arenite::io
