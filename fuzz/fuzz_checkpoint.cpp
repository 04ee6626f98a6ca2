// fuzz/fuzz_checkpoint.cpp — libFuzzer target for parse_checkpoint.
//
// Each input is parsed twice: as given, and as a copy whose declared size and checksums
// are recomputed wherever its structure allows (so mutations reach the length, tag and
// trailing-byte checks behind the CRCs instead of dying at the first checksum). Allowed
// outcomes: a checkpoint, or InputError. An accepted checkpoint must be of the current
// format version, its section sizes must add up to the input's size, and encoding it must
// give back exactly the input bytes (the format is canonical).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "arenite/io/checkpoint.hpp"
#include "arenite/io/errors.hpp"

namespace {

using Bytes = std::vector<unsigned char>;

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_checkpoint: %s\n", what);
  std::abort();
}

std::uint64_t le64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
void set32(unsigned char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
void set64(unsigned char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}

/// Layout of docs/checkpoints.md, version 1: header 29 bytes, sections of 16 + length,
/// final CRC of 4. Tags and lengths are left as they are.
void reseal(Bytes& b) {
  const std::size_t n = b.size();
  if (n < 29) return;
  set64(b.data() + 17, n);
  set32(b.data() + 25, arenite::io::crc32(b.data(), 25));
  if (n < 33) return;
  const std::size_t end = n - 4;
  std::size_t pos = 29;
  for (int s = 0; s < 4; ++s) {
    if (end - pos < 16) break;
    const std::uint64_t len = le64(b.data() + pos + 4);
    if (len > end - pos - 16) break;
    const std::size_t l = static_cast<std::size_t>(len);
    set32(b.data() + pos + 12 + l, arenite::io::crc32(b.data() + pos, 12 + l));
    pos += 16 + l;
  }
  set32(b.data() + end, arenite::io::crc32(b.data(), end));
}

void check(const unsigned char* data, std::size_t size) {
  try {
    const auto c = arenite::io::parse_checkpoint(data, size, "fuzz.arck");
    if (c.format_version != arenite::io::kCheckpointFormatVersion)
      finding("accepted a checkpoint of another format version");
    const std::size_t payload = c.config_toml.size() + c.run_metadata_json.size() +
                                c.controller_state.size() + c.engine_state.size();
    if (payload + 97 != size) finding("section sizes do not add up to the input size");
    const Bytes again = arenite::io::encode_checkpoint(c);
    if (again.size() != size || (size != 0 && std::memcmp(again.data(), data, size) != 0))
      finding("encode(parse(x)) differs from x");
  } catch (const arenite::InputError&) {
    // expected for bad input
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check(data, size);
  Bytes sealed(data, data + size);
  reseal(sealed);
  check(sealed.data(), sealed.size());
  return 0;
}
