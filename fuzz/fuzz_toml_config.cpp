// fuzz/fuzz_toml_config.cpp — libFuzzer target for Config::parse.
//
// Feeds arbitrary bytes as a run config against a representative schema (required and
// optional sections, a dotted subsection, a repeated section, an includable section with
// include files in a scratch directory, every value type, ranges and enums). Lines that
// start with "#set " are also passed as --set overrides (they stay TOML comments).
// Allowed outcomes: a Config, or ConfigError (an InputError). On success the effective
// configuration must round-trip: to_toml() parses again to the same to_json(). Anything
// else — another exception, a crash, a leak, UB — is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "arenite/io/config.hpp"

namespace {

namespace fs = std::filesystem;
using namespace arenite::io;

Schema make_schema() {
  Schema s;
  s.sections.push_back(SectionSpec{
      .name = "material",
      .keys =
          {KeySpec{.name = "name", .type = ValueType::String, .default_value = std::string("x")},
           KeySpec{
               .name = "porosity", .required = true, .min = 0.0, .max = 1.0, .max_exclusive = true},
           KeySpec{.name = "friction_coefficient", .default_value = 0.6, .min = 0.0},
           KeySpec{
               .name = "stiffness_ratio", .default_value = 2.5, .min = 0.0, .min_exclusive = true},
           KeySpec{.name = "bond_normal_strength_mean_mpa",
                   .default_value = 120.0,
                   .min = 0.0,
                   .max = 1e4}},
      .required = true,
      .includable = true});
  s.sections.push_back(SectionSpec{
      .name = "sample",
      .keys = {KeySpec{.name = "grains", .type = ValueType::Integer, .required = true, .min = 1.0},
               KeySpec{
                   .name = "seed", .type = ValueType::Integer, .default_value = std::int64_t{1}},
               KeySpec{.name = "shape",
                       .type = ValueType::String,
                       .default_value = std::string("cylinder"),
                       .allowed = {"cylinder", "block"}},
               KeySpec{.name = "dense", .type = ValueType::Boolean, .default_value = true}},
      .required = true});
  s.sections.push_back(SectionSpec{
      .name = "sample.clump_mix",
      .keys = {KeySpec{.name = "fractions", .type = ValueType::FloatArray, .min = 0.0, .max = 1.0},
               KeySpec{.name = "shapes",
                       .type = ValueType::StringArray,
                       .allowed = {"sphere", "pair", "triplet"}},
               KeySpec{.name = "tags", .type = ValueType::StringArray}},
      .includable = true});
  s.sections.push_back(SectionSpec{.name = "test",
                                   .keys = {KeySpec{.name = "kind",
                                                    .type = ValueType::String,
                                                    .required = true,
                                                    .allowed = {"ucs", "triaxial", "vnotch"}},
                                            KeySpec{.name = "confining_pressures_mpa",
                                                    .type = ValueType::FloatArray,
                                                    .default_value = std::vector<double>{},
                                                    .min = 0.0}}});
  s.sections.push_back(SectionSpec{
      .name = "ultrasound.sample",
      .keys = {KeySpec{.name = "length_mm", .required = true, .min = 0.0, .min_exclusive = true},
               KeySpec{.name = "tp_us", .min = 0.0, .min_exclusive = true}},
      .repeated = true});
  s.sections.push_back(
      SectionSpec{.name = "output", .keys = {KeySpec{.name = "dir", .type = ValueType::String}}});
  return s;
}

/// A scratch directory with files the corpus includes ("mat.toml", "bad.toml", ...).
struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() / ("arenite-fuzz-config-" + std::to_string(::getpid()));
    fs::create_directories(dir / "sub");
    std::ofstream(dir / "mat.toml") << "[material]\nporosity = 0.2\nname = \"m\"\n";
    std::ofstream(dir / "bad.toml") << "[material]\nporosity = 2\nporosty = [\n";
    std::ofstream(dir / "loop.toml") << "[material]\nfile = \"loop.toml\"\n";
    std::ofstream(dir / "sub" / "mix.toml")
        << "[sample.clump_mix]\nfile = \"../mat.toml\"\nfractions = [0.5, 0.5]\n";
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const Schema& schema() {
  static const Schema s = make_schema();
  return s;
}

const Scratch& scratch() {
  static const Scratch s;
  return s;
}

std::vector<std::string> overrides_in(std::string_view text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size() && out.size() < 8) {
    const auto nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == text.npos ? text.npos : nl - pos);
    if (line.substr(0, 5) == "#set ") out.emplace_back(line.substr(5));
    if (nl == text.npos) break;
    pos = nl + 1;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)schema();
  (void)scratch();
  (void)schema_to_markdown(schema());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto overrides = overrides_in(text);
  try {
    const Config c = Config::parse(text, "fuzz.toml", schema(), overrides, scratch().dir);
    const nlohmann::json j = c.to_json(true);
    const std::string toml = c.to_toml();
    Config again = [&] {
      try {
        return Config::parse(toml, "again.toml", schema());
      } catch (const ConfigError& e) {
        std::fprintf(stderr, "to_toml output does not load again:\n%s\n---\n%s\n", toml.c_str(),
                     e.what());
        std::abort();
      }
    }();
    if (again.to_json() != c.to_json()) {
      std::fprintf(stderr, "to_toml round trip changed the config:\n%s\n%s\n%s\n", toml.c_str(),
                   c.to_json().dump().c_str(), again.to_json().dump().c_str());
      std::abort();
    }
    (void)j.dump();
  } catch (const ConfigError& e) {
    if (e.issues().empty()) {
      std::fprintf(stderr, "ConfigError without issues\n");
      std::abort();
    }
  }
  return 0;
}
