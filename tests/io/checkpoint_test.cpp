// tests/io/checkpoint_test.cpp — the checkpoint container: CRC-32 against the standard
// check value, a bitwise round trip with the documented byte layout (also against a seed
// written by an independent implementation), every corruption refused with a message
// naming the file and what is wrong (every single-byte flip, every truncation, bad magic,
// future version, huge and wrong lengths, swapped sections, trailing garbage), the
// checkpoint folder (listing by step, latest valid skipping corrupt files and saying why,
// pruning) and atomicity under SIGKILL of the writer. The round trip of a real engine
// state is in tests/engine/checkpoint_file_test.cpp (test_io does not link the engine).
#include "arenite/io/checkpoint.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <thread>

#include "arenite/io/errors.hpp"

namespace arenite::io {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using Bytes = std::vector<unsigned char>;

// Layout constants as written in docs/checkpoints.md (deliberately not taken from the code).
constexpr std::size_t kHeader = 29, kOverhead = 16, kTrailer = 4;

Checkpoint sample_checkpoint() {
  Checkpoint c;
  c.config_toml = "[specimen]\nfile = \"s.arsp\"\n[test]\nkind = \"ucs\"\n";
  c.run_metadata_json = R"({"command":"run","threads":2,"seed":7,"step":1200,"time_s":1.5e-3})";
  for (int i = 0; i < 300; ++i) c.controller_state.push_back(static_cast<unsigned char>(i * 7));
  for (int i = 0; i < 1000; ++i) c.engine_state.push_back(static_cast<unsigned char>(i ^ (i >> 3)));
  c.config_toml.push_back('\0');  // sections are bytes, NULs included
  return c;
}

std::uint32_t le32(const Bytes& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}
std::uint64_t le64(const Bytes& b, std::size_t at) {
  return static_cast<std::uint64_t>(le32(b, at)) | static_cast<std::uint64_t>(le32(b, at + 4))
                                                       << 32;
}
void set32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}
void set64(Bytes& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}

/// Offsets of the four section starts (their tags) of a well-formed file.
std::vector<std::size_t> section_offsets(const Bytes& b) {
  std::vector<std::size_t> at;
  std::size_t pos = kHeader;
  for (int s = 0; s < 4; ++s) {
    at.push_back(pos);
    pos += kOverhead + static_cast<std::size_t>(le64(b, pos + 4));
  }
  return at;
}

/// Recomputes every checksum of a structurally well-formed file (declared size included),
/// so that a test can reach the checks behind them.
void reseal(Bytes& b) {
  set64(b, 17, b.size());
  set32(b, 25, crc32(b.data(), 25));
  for (std::size_t at : section_offsets(b)) {
    const std::size_t len = static_cast<std::size_t>(le64(b, at + 4));
    set32(b, at + 12 + len, crc32(b.data() + at, 12 + len));
  }
  set32(b, b.size() - 4, crc32(b.data(), b.size() - 4));
}

std::string refusal(const Bytes& b, std::string_view name = "run/ckpt.arck") {
  try {
    (void)parse_checkpoint(b.data(), b.size(), name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

class CheckpointDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("arenite_ckpt_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static Bytes slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void spit(const fs::path& p, const Bytes& b) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& p : list_checkpoints(dir_)) out.push_back(p.filename().string());
    return out;
  }
  Checkpoint at_step(std::uint64_t step) const {
    Checkpoint c = sample_checkpoint();
    c.run_metadata_json = "{\"step\":" + std::to_string(step) + "}";
    return c;
  }
  fs::path dir_;
};

// ---- CRC-32 ------------------------------------------------------------------------------

TEST(CheckpointCrc32, MatchesTheStandardCheckValueAndChains) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32(check.data(), check.size()), 0xCBF43926u);
  EXPECT_EQ(crc32(nullptr, 0), 0u);
  const std::string fox = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(crc32(fox.data(), fox.size()), 0x414FA339u);
  const std::uint32_t part = crc32(fox.data(), 10);
  EXPECT_EQ(crc32(fox.data() + 10, fox.size() - 10, part), 0x414FA339u);
}

// ---- round trip and layout ---------------------------------------------------------------

TEST(CheckpointFormat, RoundTripIsBitwiseAndCanonical) {
  const Checkpoint c = sample_checkpoint();
  const Bytes bytes = encode_checkpoint(c);
  const Checkpoint back = parse_checkpoint(bytes.data(), bytes.size(), "mem");
  EXPECT_EQ(back, c);
  EXPECT_EQ(back.format_version, kCheckpointFormatVersion);
  EXPECT_EQ(back.config_toml.size(), c.config_toml.size());  // the NUL survived
  EXPECT_EQ(encode_checkpoint(back), bytes);

  Checkpoint empty;
  const Bytes e = encode_checkpoint(empty);
  EXPECT_EQ(e.size(), kHeader + 4 * kOverhead + kTrailer);  // 97 bytes, the smallest file
  EXPECT_EQ(parse_checkpoint(e.data(), e.size(), "mem"), empty);
}

TEST(CheckpointFormat, BytesFollowTheDocumentedLayout) {
  const Checkpoint c = sample_checkpoint();
  const Bytes b = encode_checkpoint(c);
  ASSERT_EQ(b.size(), kHeader + 4 * kOverhead + kTrailer + c.config_toml.size() +
                          c.run_metadata_json.size() + c.controller_state.size() +
                          c.engine_state.size());
  EXPECT_EQ(std::memcmp(b.data(), "ARENITE-CKPT\0", 13), 0);
  EXPECT_EQ(le32(b, 13), 1u);
  EXPECT_EQ(le64(b, 17), b.size());
  EXPECT_EQ(le32(b, 25), crc32(b.data(), 25));
  const auto at = section_offsets(b);
  const char* tags[] = {"CONF", "META", "CTRL", "ENGN"};
  const std::size_t lengths[] = {c.config_toml.size(), c.run_metadata_json.size(),
                                 c.controller_state.size(), c.engine_state.size()};
  for (int s = 0; s < 4; ++s) {
    SCOPED_TRACE(tags[s]);
    EXPECT_EQ(std::memcmp(b.data() + at[s], tags[s], 4), 0);
    EXPECT_EQ(le64(b, at[s] + 4), lengths[s]);
    EXPECT_EQ(le32(b, at[s] + 12 + lengths[s]), crc32(b.data() + at[s], 12 + lengths[s]));
  }
  EXPECT_EQ(std::memcmp(b.data() + at[3] + 12, c.engine_state.data(), c.engine_state.size()), 0);
  EXPECT_EQ(at[3] + kOverhead + lengths[3], b.size() - kTrailer);
  EXPECT_EQ(le32(b, b.size() - 4), crc32(b.data(), b.size() - 4));
}

TEST(CheckpointFormat, ReadsTheSeedWrittenByAnIndependentImplementation) {
  // fuzz/corpus/checkpoint/valid-small.arck was written by a short Python script following
  // docs/checkpoints.md with zlib.crc32, not by this code.
  const fs::path seed = fs::path(ARENITE_SOURCE_DIR) / "fuzz/corpus/checkpoint/valid-small.arck";
  const Checkpoint c = read_checkpoint(seed);
  EXPECT_EQ(c.format_version, 1u);
  EXPECT_EQ(c.config_toml, "[test]\nkind = \"ucs\"\n");
  EXPECT_EQ(c.run_metadata_json, R"({"command":"run","step":100})");
  EXPECT_EQ(c.controller_state, (Bytes{1, 2, 3}));
  EXPECT_EQ(c.engine_state, (Bytes{0, 255, 0, 255}));
  std::ifstream in(seed, std::ios::binary);
  const Bytes file{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  EXPECT_EQ(encode_checkpoint(c), file);
}

TEST(CheckpointFormat, WritingAnOlderOrUnknownVersionIsAProgrammingError) {
  Checkpoint c = sample_checkpoint();
  c.format_version = 2;
  EXPECT_THROW(encode_checkpoint(c), std::invalid_argument);
  c.format_version = 0;
  EXPECT_THROW(encode_checkpoint(c), std::invalid_argument);
}

// ---- refusals ----------------------------------------------------------------------------

TEST(CheckpointRefusal, EverySingleByteFlipIsRefused) {
  Checkpoint c;
  c.config_toml = "a = 1\n";
  c.run_metadata_json = "{}";
  c.controller_state = {9, 8, 7};
  c.engine_state = {1, 2, 3, 4, 5, 6, 7, 8};
  const Bytes good = encode_checkpoint(c);
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (unsigned char mask : {0x01, 0x80, 0xff}) {
      Bytes bad = good;
      bad[i] ^= mask;
      const std::string why = refusal(bad);
      ASSERT_THAT(why, HasSubstr("checkpoint 'run/ckpt.arck': ")) << "byte " << i;
    }
  }
}

TEST(CheckpointRefusal, AFlippedByteNamesItsSection) {
  const Checkpoint c = sample_checkpoint();
  const Bytes good = encode_checkpoint(c);
  const auto at = section_offsets(good);
  const char* names[] = {"config_toml", "run_metadata_json", "controller_state", "engine_state"};
  for (int s = 0; s < 4; ++s) {
    SCOPED_TRACE(names[s]);
    for (std::size_t offset : {std::size_t{12}, std::size_t{13}, std::size_t{40}}) {
      Bytes bad = good;
      bad[at[s] + offset] ^= 0x20;  // a payload byte
      EXPECT_THAT(refusal(bad),
                  AllOf(HasSubstr("checksum mismatch in section '" + std::string(names[s]) + "'"),
                        HasSubstr("run/ckpt.arck")));
    }
    if (s < 3) {  // the last byte before the next section is this section's checksum
      Bytes bad_crc = good;
      bad_crc[at[s + 1] - 1] ^= 1;
      EXPECT_THAT(refusal(bad_crc),
                  HasSubstr("checksum mismatch in section '" + std::string(names[s]) + "'"));
    }
    Bytes bad_tag = good;
    bad_tag[at[s]] = 'X';
    EXPECT_THAT(refusal(bad_tag), AllOf(HasSubstr("expected section '" + std::string(names[s])),
                                        HasSubstr("found tag \"X")));
  }
  Bytes bad_engine_crc = good;
  bad_engine_crc[good.size() - kTrailer - 1] ^= 1;
  EXPECT_THAT(refusal(bad_engine_crc), HasSubstr("checksum mismatch in section 'engine_state'"));
  Bytes bad_trailer = good;
  bad_trailer.back() ^= 1;
  EXPECT_THAT(refusal(bad_trailer), HasSubstr("checksum mismatch in the whole-file checksum"));
  Bytes bad_size = good;
  bad_size[17] ^= 4;  // the declared size is covered by the header checksum
  EXPECT_THAT(refusal(bad_size), HasSubstr("checksum mismatch in the header"));
  Bytes bad_header_crc = good;
  bad_header_crc[26] ^= 1;
  EXPECT_THAT(refusal(bad_header_crc), HasSubstr("checksum mismatch in the header"));
}

TEST(CheckpointRefusal, TruncationAtAnyOffsetIsRefusedWithBothSizes) {
  const Bytes good = encode_checkpoint(sample_checkpoint());
  for (std::size_t n = 0; n < good.size(); ++n) {
    const Bytes cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    const std::string why = refusal(cut);
    if (n == 0) {
      EXPECT_THAT(why, HasSubstr("the file is empty"));
    } else if (n < kHeader) {
      ASSERT_THAT(why, AllOf(HasSubstr("truncated: expected at least 29 bytes"),
                             HasSubstr("found " + std::to_string(n))))
          << n;
    } else {
      ASSERT_THAT(why,
                  AllOf(HasSubstr("truncated: expected " + std::to_string(good.size()) + " bytes"),
                        HasSubstr("found " + std::to_string(n))))
          << n;
    }
  }
}

TEST(CheckpointRefusal, NotACheckpointSaysSo) {
  for (std::string text : {std::string("[test]\nkind = \"ucs\"\n"), std::string("B"),
                           std::string("ARENITE-CKPT!extra bytes here to be long enough..."),
                           std::string("\x89PNG\r\n\x1a\n0000000000000000000000000000000")}) {
    const Bytes b(text.begin(), text.end());
    EXPECT_THAT(refusal(b, "specimen.toml"),
                AllOf(HasSubstr("checkpoint 'specimen.toml': not an Arenite checkpoint"),
                      HasSubstr("ARENITE-CKPT")))
        << text;
  }
  Bytes good = encode_checkpoint(sample_checkpoint());
  good[0] = 'a';
  EXPECT_THAT(refusal(good), HasSubstr("not an Arenite checkpoint"));
  const Bytes prefix(good.begin() + 1, good.begin() + 5);  // "RENI": not the magic's prefix
  EXPECT_THAT(refusal(prefix), HasSubstr("not an Arenite checkpoint"));
}

TEST(CheckpointRefusal, FutureOrZeroVersionNamesTheVersionsUnderstood) {
  Bytes b = encode_checkpoint(sample_checkpoint());
  set32(b, 13, 2);
  reseal(b);  // a well-formed file of a newer arenite
  EXPECT_THAT(refusal(b), AllOf(HasSubstr("unknown checkpoint format version 2"),
                                HasSubstr("understands version 1"), HasSubstr("newer arenite")));
  set32(b, 13, 0xFFFFFFFFu);
  reseal(b);
  EXPECT_THAT(refusal(b), HasSubstr("unknown checkpoint format version 4294967295"));
  set32(b, 13, 0);
  reseal(b);
  EXPECT_THAT(refusal(b), HasSubstr("unknown checkpoint format version 0"));
  // a newer file is recognised as such even if its header is shorter than ours
  const Bytes short_newer(b.begin(), b.begin() + 17);
  Bytes sn = short_newer;
  set32(sn, 13, 3);
  EXPECT_THAT(refusal(sn), HasSubstr("unknown checkpoint format version 3"));
}

TEST(CheckpointRefusal, HugeOrWrongLengthFieldsAreRefusedBeforeAllocating) {
  const Bytes good = encode_checkpoint(sample_checkpoint());
  const auto at = section_offsets(good);
  const char* names[] = {"config_toml", "run_metadata_json", "controller_state", "engine_state"};
  for (int s = 0; s < 4; ++s) {
    SCOPED_TRACE(names[s]);
    for (std::uint64_t huge :
         {~std::uint64_t{0}, std::uint64_t{1} << 62, static_cast<std::uint64_t>(good.size())}) {
      Bytes bad = good;
      set64(bad, at[s] + 4, huge);
      set32(bad, bad.size() - 4, crc32(bad.data(), bad.size() - 4));
      EXPECT_THAT(refusal(bad),
                  AllOf(HasSubstr("section '" + std::string(names[s]) + "'"),
                        HasSubstr("length field of " + std::to_string(huge) + " bytes"),
                        HasSubstr("beyond the file")));
    }
    Bytes longer = good;  // one byte too long: it runs into the next section (or the end)
    set64(longer, at[s] + 4, le64(good, at[s] + 4) + 1);
    EXPECT_THAT(refusal(longer),
                HasSubstr(s < 3 ? "checksum mismatch in section '" + std::string(names[s]) + "'"
                                : std::string("section 'engine_state' at offset ") +
                                      std::to_string(at[3]) + " has a length field of 1001"));
  }
  Bytes huge_size = good;  // a declared file size of 2^64-1, resealed: "truncated"
  set64(huge_size, 17, ~std::uint64_t{0});
  set32(huge_size, 25, crc32(huge_size.data(), 25));
  EXPECT_THAT(refusal(huge_size),
              HasSubstr("truncated: expected 18446744073709551615 bytes (the size recorded"));
  Bytes tiny_size = good;
  set64(tiny_size, 17, 30);
  set32(tiny_size, 25, crc32(tiny_size.data(), 25));
  EXPECT_THAT(refusal(tiny_size), HasSubstr("less than the 97 of the smallest checkpoint"));
}

TEST(CheckpointRefusal, TrailingGarbageAndMisplacedSectionsAreRefused) {
  const Bytes good = encode_checkpoint(sample_checkpoint());
  Bytes appended = good;
  appended.insert(appended.end(), {'j', 'u', 'n', 'k'});
  EXPECT_THAT(refusal(appended),
              AllOf(HasSubstr("trailing garbage: 4 bytes after the end of the checkpoint"),
                    HasSubstr("declares " + std::to_string(good.size()))));
  // bytes between the last section and the final checksum, with every checksum resealed
  Bytes inner = good;
  inner.insert(inner.end() - 4, {0, 0, 0});
  reseal(inner);
  EXPECT_THAT(refusal(inner), HasSubstr("trailing garbage: 3 unexpected bytes after the last"));
  // sections in the wrong order (resealed): the tag check names what was expected
  Checkpoint c = sample_checkpoint();
  Bytes swapped = encode_checkpoint(c);
  std::memcpy(swapped.data() + kHeader, "META", 4);
  reseal(swapped);
  EXPECT_THAT(refusal(swapped),
              HasSubstr("expected section 'config_toml' (tag \"CONF\") at offset 29, found tag "
                        "\"META\""));
  // a section whose length is one short, resealed: the next tag is misplaced
  Bytes shorter = good;
  const auto at = section_offsets(good);
  set64(shorter, at[1] + 4, le64(good, at[1] + 4) - 1);
  const std::size_t len = static_cast<std::size_t>(le64(shorter, at[1] + 4));
  set32(shorter, at[1] + 12 + len, crc32(shorter.data() + at[1], 12 + len));
  EXPECT_THAT(refusal(shorter), HasSubstr("expected section 'controller_state' (tag \"CTRL\")"));
  // a file that ends inside the section headers although its declared size is consistent
  Checkpoint big;
  big.config_toml.assign(100, 'x');
  Bytes cut = encode_checkpoint(big);
  set64(cut, kHeader + 4, 100 + 3 * kOverhead - 8);  // CONF swallows all but 8 bytes
  const std::size_t l = static_cast<std::size_t>(le64(cut, kHeader + 4));
  set32(cut, kHeader + 12 + l, crc32(cut.data() + kHeader, 12 + l));
  EXPECT_THAT(refusal(cut), HasSubstr("section 'run_metadata_json' (META) at offset"));
}

// ---- files and the checkpoint folder -----------------------------------------------------

TEST_F(CheckpointDir, WriteThenReadIsBitwise) {
  const Checkpoint c = sample_checkpoint();
  const fs::path f = checkpoint_path(dir_, 1200);
  EXPECT_EQ(f, dir_ / "checkpoints" / "ckpt-1200.arck");
  write_checkpoint(f, c);  // creates the checkpoints/ folder
  EXPECT_EQ(slurp(f), encode_checkpoint(c));
  EXPECT_EQ(read_checkpoint(f), c);
  write_checkpoint(f, at_step(5));  // replaces
  EXPECT_EQ(read_checkpoint(f), at_step(5));
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-1200.arck"}));  // no temp file left
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "checkpoints"), fs::directory_iterator()),
            1);
}

TEST_F(CheckpointDir, ReadingAMissingOrDirectoryPathIsAnInputError) {
  try {
    (void)read_checkpoint(dir_ / "nope.arck");
    FAIL() << "accepted a missing file";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("nope.arck"), HasSubstr("cannot open")));
  }
  EXPECT_THROW((void)read_checkpoint(dir_), InputError);
}

TEST_F(CheckpointDir, ListsByNumericStepAndIgnoresOtherFiles) {
  EXPECT_TRUE(list_checkpoints(dir_).empty());  // no checkpoints/ folder yet
  EXPECT_TRUE(list_checkpoints(dir_ / "missing").empty());
  for (std::uint64_t s : {100u, 9u, 10u, 2000u})
    write_checkpoint(checkpoint_path(dir_, s), at_step(s));
  const fs::path folder = dir_ / "checkpoints";
  spit(folder / "ckpt-5000.arck.tmp.4242", encode_checkpoint(at_step(5000)));
  spit(folder / "ckpt-.arck", {});
  spit(folder / "ckpt-12a.arck", {});
  spit(folder / "ckpt-+7.arck", {});
  spit(folder / "notes.txt", {});
  spit(folder / "ckpt-99999999999999999999999.arck", {});  // beyond uint64
  fs::create_directories(folder / "ckpt-7000.arck");
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-9.arck", "ckpt-10.arck", "ckpt-100.arck",
                                               "ckpt-2000.arck"}));
  std::uint64_t step = 0;
  EXPECT_TRUE(checkpoint_step("x/ckpt-0.arck", &step));
  EXPECT_EQ(step, 0u);
  EXPECT_TRUE(checkpoint_step("ckpt-18446744073709551615.arck", &step));
  EXPECT_EQ(step, 18446744073709551615u);
  EXPECT_FALSE(checkpoint_step("ckpt-18446744073709551616.arck", &step));
  EXPECT_FALSE(checkpoint_step("ckpt-1.arck.tmp.12", &step));
  EXPECT_FALSE(checkpoint_step("ckpt-1.ARCK", &step));
}

TEST_F(CheckpointDir, LatestValidSkipsCorruptNewerFilesAndSaysWhy) {
  std::string why;
  EXPECT_EQ(latest_valid_checkpoint(dir_, &why), fs::path());
  EXPECT_EQ(why, "");
  for (std::uint64_t s : {10u, 20u, 30u, 40u})
    write_checkpoint(checkpoint_path(dir_, s), at_step(s));
  EXPECT_EQ(latest_valid_checkpoint(dir_, &why), checkpoint_path(dir_, 40));
  EXPECT_EQ(why, "");
  // 40 truncated by a full disk, 30 with a flipped bit in the engine state
  Bytes b40 = slurp(checkpoint_path(dir_, 40));
  b40.resize(b40.size() / 2);
  spit(checkpoint_path(dir_, 40), b40);
  Bytes b30 = slurp(checkpoint_path(dir_, 30));
  b30[b30.size() - 20] ^= 0x10;
  spit(checkpoint_path(dir_, 30), b30);
  // a killed writer's temp file of a later step is not a checkpoint
  spit(dir_ / "checkpoints" / "ckpt-50.arck.tmp.31337", encode_checkpoint(at_step(50)));
  const fs::path latest = latest_valid_checkpoint(dir_, &why);
  EXPECT_EQ(latest, checkpoint_path(dir_, 20));
  EXPECT_EQ(read_checkpoint(latest), at_step(20));
  EXPECT_THAT(why, AllOf(HasSubstr(checkpoint_path(dir_, 40).string() + "': truncated"),
                         HasSubstr(checkpoint_path(dir_, 30).string() +
                                   "': checksum mismatch in section 'engine_state'")));
  EXPECT_THAT(why, ::testing::Not(HasSubstr("ckpt-50")));
  EXPECT_EQ(std::count(why.begin(), why.end(), '\n'), 2);
  EXPECT_EQ(latest_valid_checkpoint(dir_), checkpoint_path(dir_, 20));  // why is optional
  // none valid: empty path, every file named
  spit(checkpoint_path(dir_, 20), {'x'});
  spit(checkpoint_path(dir_, 10), {});
  why.clear();
  EXPECT_EQ(latest_valid_checkpoint(dir_, &why), fs::path());
  EXPECT_EQ(std::count(why.begin(), why.end(), '\n'), 4);
  EXPECT_THAT(why, HasSubstr("ckpt-10.arck': the file is empty"));
}

TEST_F(CheckpointDir, PruneKeepsTheNewestAndTheNewestValidAndDropsStrayTemps) {
  for (std::uint64_t s = 1; s <= 6; ++s)
    write_checkpoint(checkpoint_path(dir_, s * 100), at_step(s));
  const fs::path folder = dir_ / "checkpoints";
  spit(folder / "ckpt-700.arck.tmp.999999999", {1, 2, 3});  // a dead writer's leftover
  const fs::path own_temp = folder / ("ckpt-800.arck.tmp." + std::to_string(::getpid()));
  spit(own_temp, {4});  // this process's write in progress is not touched
  spit(folder / "notes.txt", {5});
  EXPECT_THROW(prune_checkpoints(dir_, 0), std::invalid_argument);
  prune_checkpoints(dir_, 3);
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-400.arck", "ckpt-500.arck", "ckpt-600.arck"}));
  EXPECT_FALSE(fs::exists(folder / "ckpt-700.arck.tmp.999999999"));
  EXPECT_TRUE(fs::exists(own_temp));
  EXPECT_TRUE(fs::exists(folder / "notes.txt"));
  // the two newest are corrupt: keeping 2 must not lose the last good state
  spit(checkpoint_path(dir_, 500), {'b', 'a', 'd'});
  spit(checkpoint_path(dir_, 600), {});
  prune_checkpoints(dir_, 2);
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-400.arck", "ckpt-500.arck", "ckpt-600.arck"}));
  write_checkpoint(checkpoint_path(dir_, 700), at_step(7));
  prune_checkpoints(dir_, 1);
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-700.arck"}));
  prune_checkpoints(dir_ / "missing", 1);  // nothing to do
}

TEST_F(CheckpointDir, AKilledWriterLeavesTheOldOrTheNewFileNeverAPartialOne) {
  // Large states so that a write takes long enough to be killed in the middle of it.
  Checkpoint a = at_step(1), b = at_step(2);
  a.engine_state.assign(6u << 20, 0xAA);
  b.engine_state.assign(6u << 20, 0xBB);
  const fs::path f = checkpoint_path(dir_, 1);
  write_checkpoint(f, a);
  std::mt19937 rng(12345);
  constexpr int kRounds = 16;
  int saw_a = 0, saw_b = 0, killed_mid_write = 0;
  for (int round = 0; round < kRounds; ++round) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      for (int i = 0;; ++i) {
        try {
          write_checkpoint(f, i % 2 == 0 ? b : a);
        } catch (...) {
          ::_exit(3);
        }
      }
    }
    fs::path killed_temp = f;
    killed_temp += ".tmp." + std::to_string(pid);  // io/atomic_file's temporary name
    if (round % 2 == 0) {
      // even rounds: at a random moment (encoding, writing, renaming)
      std::this_thread::sleep_for(std::chrono::milliseconds(20 + rng() % 120));
    } else {
      // odd rounds: as soon as the writer's temporary file appears, i.e. mid-write
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      while (!fs::exists(killed_temp) && std::chrono::steady_clock::now() < give_up) {
      }
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 2000));
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer failed on its own";
    const Checkpoint got = read_checkpoint(f);  // never partial: this does not throw
    if (got == a) {
      ++saw_a;
    } else if (got == b) {
      ++saw_b;
    } else {
      FAIL() << "round " << round << ": the file is neither the old nor the new checkpoint";
    }
    if (fs::exists(killed_temp)) ++killed_mid_write;
    std::string why;
    EXPECT_EQ(latest_valid_checkpoint(dir_, &why), f);  // any temp file left is ignored
    EXPECT_EQ(why, "");
    EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-1.arck"}));
  }
  EXPECT_EQ(saw_a + saw_b, kRounds);
  // the kill landed inside the write itself (its temp file was left) at least once
  RecordProperty("killed_mid_write", killed_mid_write);
  EXPECT_GE(killed_mid_write, 1);
  prune_checkpoints(dir_, 1);  // removes the killed writers' temp files
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "checkpoints"), fs::directory_iterator()),
            1);
}

}  // namespace
}  // namespace arenite::io
