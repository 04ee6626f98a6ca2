// tests/io/config_test.cpp — Config validation: every bad-input kind gives one message line
// with file, line, column and the allowed range; good paths keep values, defaults, origins,
// includes, repeated sections and a TOML round trip.
#include "arenite/io/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace arenite::io {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

Schema test_schema() {
  Schema s;
  s.sections.push_back(
      SectionSpec{.name = "material",
                  .keys =
                      {
                          KeySpec{.name = "name",
                                  .type = ValueType::String,
                                  .default_value = std::string("Niger Delta sandstone"),
                                  .description = "material name"},
                          KeySpec{.name = "porosity",
                                  .type = ValueType::Float,
                                  .required = true,
                                  .min = 0.0,
                                  .max = 1.0,
                                  .max_exclusive = true,
                                  .description = "porosity, fraction"},
                          KeySpec{.name = "friction_coefficient",
                                  .default_value = 0.6,
                                  .min = 0.0,
                                  .description = "Coulomb friction mu"},
                          KeySpec{.name = "stiffness_ratio",
                                  .default_value = 2.5,
                                  .min = 0.0,
                                  .min_exclusive = true,
                                  .description = "K = kn/ks"},
                          KeySpec{.name = "bond_normal_strength_mean_mpa",
                                  .default_value = 120.0,
                                  .min = 0.0,
                                  .min_exclusive = true,
                                  .description = "mean bond normal strength, MPa"},
                      },
                  .required = true,
                  .includable = true,
                  .description = "grain and cement parameters"});
  s.sections.push_back(SectionSpec{.name = "sample",
                                   .keys =
                                       {
                                           KeySpec{.name = "grains",
                                                   .type = ValueType::Integer,
                                                   .required = true,
                                                   .min = 1.0,
                                                   .description = "number of grains"},
                                           KeySpec{.name = "seed",
                                                   .type = ValueType::Integer,
                                                   .default_value = std::int64_t{42},
                                                   .min = 0.0,
                                                   .description = "random seed"},
                                           KeySpec{.name = "shape",
                                                   .type = ValueType::String,
                                                   .default_value = std::string("cylinder"),
                                                   .allowed = {"cylinder", "block"},
                                                   .description = "specimen shape"},
                                           KeySpec{.name = "diameter_mm",
                                                   .default_value = 38.0,
                                                   .min = 0.0,
                                                   .max = 1000.0,
                                                   .min_exclusive = true,
                                                   .description = "specimen diameter, mm"},
                                       },
                                   .required = true,
                                   .description = "specimen"});
  s.sections.push_back(
      SectionSpec{.name = "sample.clump_mix",
                  .keys =
                      {
                          KeySpec{.name = "fractions",
                                  .type = ValueType::FloatArray,
                                  .default_value = std::vector<double>{1.0},
                                  .min = 0.0,
                                  .max = 1.0,
                                  .description = "fraction of each clump shape"},
                          KeySpec{.name = "shapes",
                                  .type = ValueType::StringArray,
                                  .default_value = std::vector<std::string>{"sphere"},
                                  .allowed = {"sphere", "pair", "triplet"},
                                  .description = "clump shapes"},
                      },
                  .description = "clump shape mix"});
  s.sections.push_back(SectionSpec{.name = "test",
                                   .keys =
                                       {
                                           KeySpec{.name = "kind",
                                                   .type = ValueType::String,
                                                   .required = true,
                                                   .allowed = {"ucs", "triaxial", "vnotch"},
                                                   .description = "lab test"},
                                           KeySpec{.name = "confining_pressures_mpa",
                                                   .type = ValueType::FloatArray,
                                                   .default_value = std::vector<double>{},
                                                   .min = 0.0,
                                                   .description = "confining pressures, MPa"},
                                           KeySpec{.name = "verbose",
                                                   .type = ValueType::Boolean,
                                                   .default_value = false,
                                                   .description = "print progress"},
                                       },
                                   .required = true,
                                   .description = "the virtual lab test"});
  s.sections.push_back(SectionSpec{.name = "ultrasound.sample",
                                   .keys =
                                       {
                                           KeySpec{.name = "length_mm",
                                                   .required = true,
                                                   .min = 0.0,
                                                   .min_exclusive = true,
                                                   .description = "core length, mm"},
                                           KeySpec{.name = "tp_us",
                                                   .required = true,
                                                   .min = 0.0,
                                                   .min_exclusive = true,
                                                   .description = "P-wave travel time, us"},
                                       },
                                   .repeated = true,
                                   .description = "one ultrasound measurement"});
  s.sections.push_back(SectionSpec{.name = "output",
                                   .keys = {KeySpec{.name = "dir",
                                                    .type = ValueType::String,
                                                    .default_value = std::string("results"),
                                                    .description = "output directory"}},
                                   .description = "where results go"});
  return s;
}

constexpr const char* kGood = R"([material]
porosity = 0.22

[sample]
grains = 500

[test]
kind = "ucs"
)";

/// A fresh scratch directory per test, removed afterwards.
class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / fmt_name(std::string("arenite_config_") + info->name() +
                                                "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string fmt_name(std::string s) {
    for (char& c : s)
      if (c == '/') c = '_';
    return s;
  }

  fs::path write(const std::string& rel, const std::string& text) {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }

  /// The issues of an input that must fail validation.
  std::vector<std::string> errors(std::string_view text,
                                  const std::vector<std::string>& overrides = {}) {
    try {
      Config::parse(text, "run.toml", schema_, overrides, dir_);
    } catch (const ConfigError& e) {
      std::vector<std::string> lines;
      for (const auto& i : e.issues()) lines.push_back(i.to_string());
      // The exception text is exactly those lines.
      std::string joined;
      for (const auto& l : lines) joined += (joined.empty() ? "" : "\n") + l;
      EXPECT_EQ(joined, e.what());
      return lines;
    }
    ADD_FAILURE() << "expected a ConfigError for:\n" << text;
    return {};
  }

  /// The single issue of an input with exactly one problem.
  std::string one_error(std::string_view text, const std::vector<std::string>& overrides = {}) {
    auto e = errors(text, overrides);
    EXPECT_EQ(e.size(), 1u) << ::testing::PrintToString(e);
    return e.empty() ? std::string() : e.front();
  }

  Schema schema_ = test_schema();
  fs::path dir_;
};

// ---- good paths ----------------------------------------------------------------------

TEST_F(ConfigTest, GoodFileGivesValuesAndDefaults) {
  const Config c = Config::parse(kGood, "run.toml", schema_);
  EXPECT_DOUBLE_EQ(c.get_float("material.porosity"), 0.22);
  EXPECT_EQ(c.get_int("sample.grains"), 500);
  EXPECT_EQ(c.get_string("test.kind"), "ucs");
  // defaults
  const ConfigSection& m = c.section("material");
  EXPECT_DOUBLE_EQ(m.get_float("friction_coefficient"), 0.6);
  EXPECT_EQ(m.get_string("name"), "Niger Delta sandstone");
  EXPECT_EQ(c.get_int("sample.seed"), 42);
  EXPECT_EQ(c.get_string("sample.shape"), "cylinder");
  EXPECT_FALSE(c.get_bool("test.verbose"));
  EXPECT_TRUE(c.section("test").get_float_array("confining_pressures_mpa").empty());
  EXPECT_EQ(c.section("material").name(), "material");
}

TEST_F(ConfigTest, GivenAndOriginTellFileValuesFromDefaults) {
  const Config c = Config::parse(kGood, "run.toml", schema_);
  const ConfigSection& m = c.section("material");
  EXPECT_TRUE(m.given("porosity"));
  EXPECT_TRUE(m.has("porosity"));
  EXPECT_EQ(m.origin("porosity"), "run.toml:2:12");
  EXPECT_FALSE(m.given("friction_coefficient"));
  EXPECT_TRUE(m.has("friction_coefficient"));
  EXPECT_EQ(m.origin("friction_coefficient"), "default");
  EXPECT_FALSE(m.has("no_such_key"));
  EXPECT_THROW(m.get_float("no_such_key"), std::out_of_range);
  EXPECT_THROW(m.get_int("porosity"), std::invalid_argument);  // a float, not an integer
}

TEST_F(ConfigTest, IntegerIsAcceptedForFloatKeys) {
  const Config c = Config::parse(
      "[material]\nporosity = 0\nfriction_coefficient = 1\n"
      "[sample]\ngrains = 3\ndiameter_mm = 50\n[test]\nkind = \"ucs\"\n",
      "run.toml", schema_);
  EXPECT_DOUBLE_EQ(c.get_float("material.porosity"), 0.0);
  EXPECT_DOUBLE_EQ(c.get_float("material.friction_coefficient"), 1.0);
  EXPECT_DOUBLE_EQ(c.get_float("sample.diameter_mm"), 50.0);
}

TEST_F(ConfigTest, OptionalSectionsAndSubsections) {
  Config c = Config::parse(kGood, "run.toml", schema_);
  EXPECT_FALSE(c.has_section("output"));
  EXPECT_THROW(c.section("output"), std::out_of_range);
  EXPECT_THROW(c.section("nonexistent"), std::out_of_range);
  EXPECT_TRUE(c.sections("ultrasound.sample").empty());

  c = Config::parse(std::string(kGood) +
                        "[sample.clump_mix]\nfractions = [0.5, 0.5]\nshapes = [\"pair\", "
                        "\"triplet\"]\n[output]\n",
                    "run.toml", schema_);
  ASSERT_TRUE(c.has_section("sample.clump_mix"));
  EXPECT_EQ(c.section("sample.clump_mix").get_float_array("fractions"),
            (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(c.section("sample.clump_mix").get_string_array("shapes"),
            (std::vector<std::string>{"pair", "triplet"}));
  EXPECT_EQ(c.get_string("output.dir"), "results");  // present but empty: defaults
}

TEST_F(ConfigTest, RepeatedSectionsKeepFileOrder) {
  const Config c = Config::parse(std::string(kGood) +
                                     "[[ultrasound.sample]]\nlength_mm = 50\ntp_us = 20.5\n"
                                     "[[ultrasound.sample]]\nlength_mm = 60\ntp_us = 24\n",
                                 "run.toml", schema_);
  const auto& entries = c.sections("ultrasound.sample");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_DOUBLE_EQ(entries[0].get_float("length_mm"), 50.0);
  EXPECT_DOUBLE_EQ(entries[1].get_float("length_mm"), 60.0);
  EXPECT_DOUBLE_EQ(entries[1].get_float("tp_us"), 24.0);
  EXPECT_EQ(entries[1].origin("tp_us"), "run.toml:14:9");
  EXPECT_THROW(c.section("ultrasound.sample"), std::out_of_range);
  EXPECT_THROW(c.sections("material"), std::out_of_range);
}

TEST_F(ConfigTest, OverridesApplyWithTomlSyntaxAndBareWords) {
  const Config c = Config::parse(kGood, "run.toml", schema_,
                                 {"material.porosity=0.3", "test.kind=triaxial",
                                  "test.confining_pressures_mpa=[5, 10, 15, 20]",
                                  "test.verbose=true", "output.dir = \"out dir\""});
  EXPECT_DOUBLE_EQ(c.get_float("material.porosity"), 0.3);
  EXPECT_EQ(c.section("material").origin("porosity"), "--set");
  EXPECT_TRUE(c.section("material").given("porosity"));
  EXPECT_EQ(c.get_string("test.kind"), "triaxial");
  EXPECT_EQ(c.section("test").get_float_array("confining_pressures_mpa"),
            (std::vector<double>{5, 10, 15, 20}));
  EXPECT_TRUE(c.get_bool("test.verbose"));
  EXPECT_EQ(c.get_string("output.dir"), "out dir");
}

TEST_F(ConfigTest, IncludeReadsOtherFileAndOwnKeysOverride) {
  write("materials/berea.toml",
        "# Berea\n[material]\nname = \"Berea\"\nporosity = 0.19\nfriction_coefficient = 0.5\n");
  const fs::path run = write("runs/run.toml",
                             "[material]\nfile = \"../materials/berea.toml\"\n"
                             "friction_coefficient = 0.7\n[sample]\ngrains = 10\n"
                             "[test]\nkind = \"ucs\"\n");
  const Config c = Config::load(run, schema_);
  const ConfigSection& m = c.section("material");
  EXPECT_EQ(m.get_string("name"), "Berea");
  EXPECT_DOUBLE_EQ(m.get_float("porosity"), 0.19);
  EXPECT_DOUBLE_EQ(m.get_float("friction_coefficient"), 0.7);
  EXPECT_THAT(m.origin("porosity"), HasSubstr("materials/berea.toml:4:12"));
  EXPECT_EQ(m.origin("friction_coefficient"), run.string() + ":3:24");
  EXPECT_FALSE(m.has("file"));
  EXPECT_EQ(c.source_file(), run);
}

TEST_F(ConfigTest, ToTomlRoundTripsThroughLoad) {
  write("mat.toml", "[material]\nporosity = 0.123456789012345\nname = 'quote \" and \\\\'\n");
  const fs::path run = write("run.toml",
                             "[material]\nfile = \"mat.toml\"\nstiffness_ratio = 1\n"
                             "[sample]\ngrains = 7\nseed = 9\n[sample.clump_mix]\n"
                             "fractions = [0.25, 0.75]\nshapes = ['pair', 'triplet']\n"
                             "[test]\nkind = 'triaxial'\nconfining_pressures_mpa = [5, 1e1]\n"
                             "[[ultrasound.sample]]\nlength_mm = 1e-3\ntp_us = 3.3\n"
                             "[[ultrasound.sample]]\nlength_mm = 2\ntp_us = 4\n");
  const Config c = Config::load(run, schema_, {"sample.diameter_mm=0.1"});
  const std::string text = c.to_toml();
  const fs::path again = write("elsewhere/again.toml", text);
  const Config d = Config::load(again, schema_);
  EXPECT_EQ(c.to_json(), d.to_json()) << text;
  EXPECT_EQ(d.section("material").get_string("name"), "quote \" and \\\\");  // literal string
  EXPECT_DOUBLE_EQ(d.get_float("material.porosity"), 0.123456789012345);
  EXPECT_EQ(d.sections("ultrasound.sample").size(), 2u);
  EXPECT_THAT(text, Not(HasSubstr("file =")));
}

TEST_F(ConfigTest, ToTomlQuotesAnyString) {
  // Found by fuzz_toml_config: a value holding ''' and newlines was written as a broken
  // multi-line literal string.
  const std::string tricky = "a'''b\n''')x \"q\" \\ \t \xc3\xa9 '''";
  Config c = Config::parse(kGood, "run.toml", schema_);
  c = Config::parse(std::string(kGood) +
                        "[output]\ndir = " + "\"a'''b\\n''')x \\\"q\\\" \\\\ \\t \xc3\xa9 '''\"\n",
                    "run.toml", schema_);
  ASSERT_EQ(c.get_string("output.dir"), tricky);
  const Config d = Config::parse(c.to_toml(), "again.toml", schema_);
  EXPECT_EQ(d.get_string("output.dir"), tricky);
  EXPECT_EQ(c.to_json(), d.to_json());
}

TEST_F(ConfigTest, ToJsonNestsSectionsAndCanCarryOrigins) {
  const Config c = Config::parse(std::string(kGood) +
                                     "[[ultrasound.sample]]\nlength_mm = 5\n"
                                     "tp_us = 1\n",
                                 "run.toml", schema_);
  const nlohmann::json j = c.to_json();
  EXPECT_DOUBLE_EQ(j["material"]["porosity"].get<double>(), 0.22);
  EXPECT_EQ(j["sample"]["grains"].get<int>(), 500);
  EXPECT_EQ(j["ultrasound"]["sample"].size(), 1u);
  const nlohmann::json o = c.to_json(true);
  EXPECT_EQ(o["material"]["porosity"]["origin"], "run.toml:2:12");
  EXPECT_EQ(o["material"]["friction_coefficient"]["origin"], "default");
  EXPECT_DOUBLE_EQ(o["material"]["friction_coefficient"]["value"].get<double>(), 0.6);
}

TEST(ConfigHelpers, DidYouMean) {
  const std::vector<std::string> keys = {"porosity", "friction_coefficient", "grains",
                                         "bond_normal_strength_mean_mpa"};
  EXPECT_EQ(did_you_mean("porosty", keys), "porosity");
  EXPECT_EQ(did_you_mean("Porosity", keys), "porosity");
  EXPECT_EQ(did_you_mean("friction_coeficient", keys), "friction_coefficient");
  EXPECT_EQ(did_you_mean("grian", keys), "grains");
  EXPECT_EQ(did_you_mean("bond_normal_strength_mean", keys), "bond_normal_strength_mean_mpa");
  EXPECT_EQ(did_you_mean("temperature", keys), "");
  EXPECT_EQ(did_you_mean("x", keys), "");
  EXPECT_EQ(did_you_mean("porosity", {}), "");
}

TEST(ConfigHelpers, DescribeAllowed) {
  EXPECT_EQ(describe_allowed(KeySpec{.name = "p", .min = 0.0, .max = 1.0, .max_exclusive = true}),
            "0 <= value < 1");
  EXPECT_EQ(describe_allowed(KeySpec{.name = "k", .min = 0.0, .min_exclusive = true}), "value > 0");
  EXPECT_EQ(describe_allowed(KeySpec{.name = "k", .max = 5.5}), "value <= 5.5");
  EXPECT_EQ(describe_allowed(KeySpec{.name = "n", .type = ValueType::Integer, .min = 1.0}),
            "integer, value >= 1");
  EXPECT_EQ(describe_allowed(
                KeySpec{.name = "kind", .type = ValueType::String, .allowed = {"ucs", "triaxial"}}),
            "one of: ucs, triaxial");
  EXPECT_EQ(describe_allowed(KeySpec{.name = "b", .type = ValueType::Boolean}), "true or false");
}

TEST(ConfigHelpers, SchemaMarkdownListsEveryKey) {
  const Schema s = test_schema();
  const std::string md = schema_to_markdown(s);
  EXPECT_THAT(md, HasSubstr("### [material]"));
  EXPECT_THAT(md, HasSubstr("### [[ultrasound.sample]]"));
  EXPECT_THAT(md,
              HasSubstr("| `porosity` | float | yes | — | 0 <= value < 1 | porosity, fraction |"));
  EXPECT_THAT(md, HasSubstr("| `seed` | integer | no | `42` |"));
  for (const auto& sec : s.sections)
    for (const auto& k : sec.keys) EXPECT_THAT(md, HasSubstr("`" + k.name + "`"));
}

TEST(ConfigHelpers, SchemaAddMergesSections) {
  Schema a;
  a.sections.push_back(SectionSpec{.name = "material", .keys = {KeySpec{.name = "porosity"}}});
  Schema b;
  b.sections.push_back(SectionSpec{.name = "material", .keys = {KeySpec{.name = "density"}}});
  b.sections.push_back(SectionSpec{.name = "test", .keys = {KeySpec{.name = "kind"}}});
  a.add(b);
  ASSERT_EQ(a.sections.size(), 2u);
  ASSERT_NE(a.find_section("material"), nullptr);
  EXPECT_EQ(a.find_section("material")->keys.size(), 2u);
  EXPECT_NE(a.find_section("test"), nullptr);
  EXPECT_EQ(a.find_section("nope"), nullptr);
  Schema clash;
  clash.sections.push_back(SectionSpec{
      .name = "material", .keys = {KeySpec{.name = "porosity", .type = ValueType::String}}});
  EXPECT_THROW(a.add(clash), std::invalid_argument);
}

// ---- bad inputs: one problem each ------------------------------------------------------

TEST_F(ConfigTest, UnknownKeyWithSuggestion) {
  EXPECT_EQ(one_error("[material]\nporosity = 0.2\nporosty = 0.2\n[sample]\ngrains = 1\n"
                      "[test]\nkind = 'ucs'\n"),
            "run.toml:3:1: material.porosty: unknown key 'porosty' in [material] "
            "(did you mean 'porosity'?)");
}

TEST_F(ConfigTest, UnknownKeyWithoutSuggestionListsAllowedKeys) {
  EXPECT_EQ(one_error(std::string(kGood) + "[output]\ncolour = 'red'\n"),
            "run.toml:10:1: output.colour: unknown key 'colour' in [output] (allowed keys: dir)");
}

TEST_F(ConfigTest, UnknownSectionWithSuggestion) {
  EXPECT_EQ(one_error(std::string(kGood) + "\n[outptu]\ndir = 'x'\n"),
            "run.toml:10:1: outptu: unknown section [outptu] (did you mean [output]?)");
}

TEST_F(ConfigTest, UnknownSubsection) {
  EXPECT_THAT(one_error(std::string(kGood) + "[sample.clumpmix]\nfractions = [1]\n"),
              AllOf(HasSubstr("run.toml:9:1: sample.clumpmix: unknown section [sample.clumpmix]"),
                    HasSubstr("did you mean [sample.clump_mix]?")));
}

TEST_F(ConfigTest, WrongTypeForFloat) {
  EXPECT_EQ(
      one_error("[material]\nporosity = \"high\"\n[sample]\ngrains = 1\n[test]\nkind='ucs'\n"),
      "run.toml:2:12: material.porosity: expected a float (an integer is accepted), got "
      "string \"high\" (allowed: 0 <= value < 1)");
}

TEST_F(ConfigTest, FloatGivenForIntegerKey) {
  EXPECT_EQ(one_error("[material]\nporosity = 0.2\n[sample]\ngrains = 500.5\n[test]\nkind='ucs'\n"),
            "run.toml:4:10: sample.grains: expected an integer, got float 500.5 "
            "(allowed: integer, value >= 1)");
}

TEST_F(ConfigTest, WrongTypeForBoolean) {
  EXPECT_EQ(one_error(std::string(kGood) + "verbose = \"yes\"\n"),
            "run.toml:9:11: test.verbose: expected a boolean (true or false), got string \"yes\"");
}

TEST_F(ConfigTest, MissingRequiredKey) {
  EXPECT_EQ(one_error("[material]\nname = 'x'\n[sample]\ngrains = 1\n[test]\nkind='ucs'\n"),
            "run.toml:1:1: material.porosity: missing required key — porosity, fraction "
            "(allowed: 0 <= value < 1)");
}

TEST_F(ConfigTest, MissingRequiredSection) {
  EXPECT_EQ(one_error("[material]\nporosity = 0.2\n[sample]\ngrains = 1\n"),
            "run.toml: test: missing required section [test] — the virtual lab test");
}

TEST_F(ConfigTest, EmptyFileNamesEveryRequiredSection) {
  const auto e = errors("");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_THAT(e[0], HasSubstr("missing required section [material]"));
  EXPECT_THAT(e[1], HasSubstr("missing required section [sample]"));
  EXPECT_THAT(e[2], HasSubstr("missing required section [test]"));
}

TEST_F(ConfigTest, BelowMinimumIsReported) {
  EXPECT_EQ(one_error("[material]\nporosity = 0.2\nfriction_coefficient = -0.1\n[sample]\n"
                      "grains = 1\n[test]\nkind='ucs'\n"),
            "run.toml:3:24: material.friction_coefficient: -0.1 is too small "
            "(allowed: value >= 0)");
}

TEST_F(ConfigTest, AboveMaximum) {
  EXPECT_EQ(one_error("[material]\nporosity = 1.5\n[sample]\ngrains = 1\n[test]\nkind='ucs'\n"),
            "run.toml:2:12: material.porosity: 1.5 is too large (allowed: 0 <= value < 1)");
}

TEST_F(ConfigTest, ExclusiveBounds) {
  EXPECT_EQ(one_error("[material]\nporosity = 1.0\n[sample]\ngrains = 1\n[test]\nkind='ucs'\n"),
            "run.toml:2:12: material.porosity: 1 is too large (allowed: 0 <= value < 1)");
  EXPECT_EQ(one_error("[material]\nporosity = 0.0\nstiffness_ratio = 0\n[sample]\ngrains = 1\n"
                      "[test]\nkind='ucs'\n"),
            "run.toml:3:19: material.stiffness_ratio: 0 is too small (allowed: value > 0)");
  // The inclusive end of the same range is accepted.
  EXPECT_NO_THROW(
      Config::parse("[material]\nporosity = 0.0\n[sample]\ngrains = 1\n[test]\n"
                    "kind='ucs'\n",
                    "run.toml", schema_));
}

TEST_F(ConfigTest, ZeroGrainsIsOutOfRange) {
  EXPECT_EQ(one_error("[material]\nporosity = 0.2\n[sample]\ngrains = 0\n[test]\nkind='ucs'\n"),
            "run.toml:4:10: sample.grains: 0 is too small (allowed: integer, value >= 1)");
}

TEST_F(ConfigTest, NanIsNotAFiniteNumber) {
  EXPECT_THAT(one_error("[material]\nporosity = nan\n[sample]\ngrains = 1\n[test]\nkind='ucs'\n"),
              HasSubstr("run.toml:2:12: material.porosity: nan is not a finite number"));
}

TEST_F(ConfigTest, StringNotAmongAllowedValues) {
  EXPECT_EQ(one_error("[material]\nporosity = 0.2\n[sample]\ngrains = 1\n[test]\nkind = 'ucss'\n"),
            "run.toml:6:8: test.kind: \"ucss\" is not an allowed value, did you mean \"ucs\"? "
            "(allowed: one of: ucs, triaxial, vnotch)");
}

TEST_F(ConfigTest, ArrayElementOutOfRange) {
  EXPECT_EQ(one_error(std::string(kGood) + "confining_pressures_mpa = [5, -10, 15]\n"),
            "run.toml:9:31: test.confining_pressures_mpa[1]: -10 is too small "
            "(allowed: array of floats, each value >= 0)");
}

TEST_F(ConfigTest, ArrayElementOfWrongType) {
  EXPECT_EQ(one_error(std::string(kGood) + "confining_pressures_mpa = [5, 'ten']\n"),
            "run.toml:9:31: test.confining_pressures_mpa[1]: element 1: expected a float, got "
            "string \"ten\" (allowed: array of floats, each value >= 0)");
}

TEST_F(ConfigTest, StringArrayElementNotAllowed) {
  EXPECT_THAT(one_error(std::string(kGood) + "[sample.clump_mix]\nshapes = ['pair', 'quad']\n"),
              HasSubstr("run.toml:10:19: sample.clump_mix.shapes[1]: \"quad\" is not an allowed "
                        "value (allowed: one of: sphere, pair, triplet)"));
}

TEST_F(ConfigTest, MalformedTomlGivesLineAndColumn) {
  EXPECT_THAT(one_error("[material]\nporosity = 0.2\n[sample]\ngrains = \n[test]\nkind='ucs'\n"),
              HasSubstr("run.toml:4:10: TOML syntax error:"));
  EXPECT_THAT(one_error("[material\nporosity = 0.2\n"), HasSubstr("run.toml:1:"));
}

TEST_F(ConfigTest, MalformedTableHeadersAreSyntaxErrors) {
  // Found by fuzz_toml_config: headers whose first character cannot start a key trip a
  // precondition inside toml++ 3.3 (marzer/tomlplusplus#294); they must come out as plain
  // syntax errors at the header.
  for (const std::string text : {"[=]\n", "[[=\n", "[[[1]]]\n", "[&\n", "[ @]\n", "[{]\n",
                                 "a = [1, }\n", "a = [}\n", "a = 2000-01-01 0 =l\n"}) {
    EXPECT_THAT(one_error(text), HasSubstr("run.toml:1:")) << text;
    EXPECT_THAT(one_error(text), HasSubstr("TOML syntax error")) << text;
  }
  // The fuzzer's crash input: a header of NUL bytes.
  static const char raw[] =
      "[\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0mfile.\0\0`\x80\0\x01"
      "a \npoerial]\npo]\n\0\0\0]porosit";
  EXPECT_THAT(one_error(std::string_view(raw, sizeof raw - 1)),
              HasSubstr("run.toml:1:2: TOML syntax error"));
}

TEST_F(ConfigTest, NonAsciiOutsideStringsIsASyntaxError) {
  // Found by fuzz_toml_config: toml++ 3.3 has undefined behaviour when it classifies some
  // non-ASCII characters as whitespace (marzer/tomlplusplus#295); such characters outside
  // strings and comments are invalid TOML and are reported before toml++ sees them.
  EXPECT_EQ(one_error("[material]\nporosity = 0.2 \xc2\xb5\n"),
            "run.toml:2:16: TOML syntax error: character '\xc2\xb5' (U+00B5) is not allowed "
            "outside a string or comment");
  EXPECT_EQ(one_error("[material]\nporclump_= \xd0\x87.5\n"),
            "run.toml:2:12: TOML syntax error: character '\xd0\x87' (U+0407) is not allowed "
            "outside a string or comment");
  EXPECT_EQ(one_error("a = 1\n\xcc\xaa"),
            "run.toml:2:1: TOML syntax error: character '\xcc\xaa' (U+032A) is not allowed "
            "outside a string or comment");
  EXPECT_EQ(one_error("x = \xff\n"), "run.toml:1:5: TOML syntax error: invalid UTF-8 byte 0xFF");
  // Found by fuzz_toml_config: quotes inside a bare value do not open a string for toml++.
  EXPECT_EQ(one_error("2y = 0'''a[pu\xef\xbb\x87"),
            "run.toml:1:14: TOML syntax error: character '\xef\xbb\x87' (U+FEC7) is not allowed "
            "outside a string or comment");
  EXPECT_THAT(one_error("a = x\"\xc3\xa9\"\n"),
              HasSubstr("run.toml:1:7: TOML syntax error: character"));
}

TEST_F(ConfigTest, RawControlCharactersAreSyntaxErrors) {
  EXPECT_EQ(one_error("[material]\nname = \"a\x01"
                      "b\"\n"),
            "run.toml:2:10: TOML syntax error: control character U+0001 is not allowed (inside a "
            "string write it as an escape)");
  EXPECT_EQ(one_error("# comment \x7f\n"),
            "run.toml:1:11: TOML syntax error: control character U+007F is not allowed (inside a "
            "string write it as an escape)");
  EXPECT_THAT(one_error("a = 1\rb = 2\n"), HasSubstr("run.toml:1:6: TOML syntax error: control "
                                                     "character U+000D"));
  EXPECT_THAT(one_error("s = \"caf\xc3\"\n"),
              HasSubstr("run.toml:1:9: TOML syntax error: invalid UTF-8 byte 0xC3"));
}

TEST_F(ConfigTest, NonAsciiInsideStringsAndCommentsIsFine) {
  const Config c = Config::parse(
      "\xef\xbb\xbf# Gr\xc3\xa8s \xc2\xb5m \xd0\x87\n[material]  # \xc2\xa7\n"
      "name = \"Gr\xc3\xa8s \\\" \xc2\xb5\"\nporosity = 0.2\n"
      "[sample]\ngrains = 1\n[test]\nkind = 'ucs'\n",
      "run.toml", schema_);
  EXPECT_EQ(c.get_string("material.name"), "Gr\xc3\xa8s \" \xc2\xb5");
}

TEST_F(ConfigTest, NonAsciiInEveryStringKindKeepsValueAndPositions) {
  // Literal and multi-line strings with backslashes, quotes and non-ASCII text; the key
  // after the strings on the same line keeps its exact column.
  const std::string text =
      "material = { name = 'C:\\Gr\xc3\xa8s \"q\"', porosity = 0.2 }\n"
      "[sample]\ngrains = 1\n"
      "[test]\nkind = 'ucs'\n"
      "[sample.clump_mix]\ntags = ['''\n\xc2\xb5m ''x'' \"\"\" \\''''', "
      "\"\"\"\xce\xbb\\n\"\"\"\"]\n";
  Schema schema = schema_;
  schema.sections[2].keys.push_back(KeySpec{.name = "tags", .type = ValueType::StringArray});
  const Config c = Config::parse(text, "run.toml", schema);
  EXPECT_EQ(c.get_string("material.name"), "C:\\Gr\xc3\xa8s \"q\"");
  EXPECT_EQ(c.section("material").origin("porosity"), "run.toml:1:47");
  EXPECT_EQ(c.section("sample.clump_mix").get_string_array("tags"),
            (std::vector<std::string>{"\xc2\xb5m ''x'' \"\"\" \\''", "\xce\xbb\n\""}));
}

TEST_F(ConfigTest, SyntaxErrorAfterNonAsciiStringHasTheTextColumn) {
  EXPECT_THAT(one_error("[material]\nname = \"Gr\xc3\xa8s\" oops\n"),
              HasSubstr("run.toml:2:15: TOML syntax error:"));
  EXPECT_THAT(one_error("[material]\nname = 'Gr\xc3\xa8s' = 2\n"),
              HasSubstr("run.toml:2:15: TOML syntax error:"));
}

TEST_F(ConfigTest, NonAsciiAfterLineEndingBackslashKeepsItsMeaning) {
  // The case of marzer/tomlplusplus#190: a multi-line basic string whose continued line
  // starts with a non-ASCII character. It is valid TOML and must parse unchanged.
  const Config c = Config::parse(
      "[material]\nname = \"\"\"\\\n   \xc3\x89"
      "chantillon \\\r\n\n \xf0\x9f\xaa\xa8 \"\"\"\n"
      "porosity = 0.2\n[sample]\ngrains = 1\n[test]\nkind = 'ucs'\n",
      "run.toml", schema_);
  EXPECT_EQ(c.get_string("material.name"),
            "\xc3\x89"
            "chantillon \xf0\x9f\xaa\xa8 ");
  EXPECT_EQ(c.section("material").origin("porosity"), "run.toml:6:12");  // lines kept
}

TEST_F(ConfigTest, SetValueMustBeUtf8) {
  EXPECT_EQ(one_error(kGood, {"material.name=caf\xe9"}),
            "--set material.name=caf\xe9: not valid UTF-8 text");
  EXPECT_EQ(one_error(kGood, {"material.name=\xed\xa0\x80"}),  // an encoded surrogate
            "--set material.name=\xed\xa0\x80: not valid UTF-8 text");
  // Found by fuzz_toml_config: a non-ASCII bare word reached toml++ (marzer/tomlplusplus#295).
  EXPECT_EQ(one_error(kGood, {"material.friction_coefficient=\xcb\x9biaterod = \"cs\""}),
            "--set material.friction_coefficient=\xcb\x9biaterod = \"cs\": expected a float (an "
            "integer is accepted), got string \"\xcb\x9biaterod = \"cs\"\" (allowed: value >= 0)");
  const Config c = Config::parse(kGood, "run.toml", schema_, {"material.name=Grès des Vosges"});
  EXPECT_EQ(c.get_string("material.name"), "Grès des Vosges");
  EXPECT_NO_THROW((void)c.to_json().dump());
}

TEST_F(ConfigTest, DuplicateKeyIsASyntaxError) {
  EXPECT_THAT(one_error("[material]\nporosity = 0.2\nporosity = 0.3\n[sample]\ngrains = 1\n"
                        "[test]\nkind='ucs'\n"),
              AllOf(HasSubstr("run.toml:3:"), HasSubstr("porosity")));
}

TEST_F(ConfigTest, DuplicateSectionIsASyntaxError) {
  EXPECT_THAT(one_error(std::string(kGood) + "[test]\nverbose = true\n"),
              AllOf(HasSubstr("run.toml:9:"), HasSubstr("test")));
}

TEST_F(ConfigTest, RepeatedSectionWrittenAsPlainTable) {
  EXPECT_THAT(one_error(std::string(kGood) + "[ultrasound.sample]\nlength_mm = 1\ntp_us = 1\n"),
              HasSubstr("run.toml:9:1: ultrasound.sample: [[ultrasound.sample]] is a repeated "
                        "section"));
}

TEST_F(ConfigTest, PlainSectionWrittenAsArrayOfTables) {
  EXPECT_THAT(one_error(std::string(kGood) + "[[output]]\ndir = 'a'\n"),
              HasSubstr("output: [output] is not a repeated section: write [output], not "
                        "[[output]]"));
}

TEST_F(ConfigTest, SectionGivenAsValue) {
  EXPECT_THAT(one_error(std::string("output = 5\n") + kGood),
              HasSubstr("run.toml:1:10: output: expected the table [output], got integer 5"));
}

TEST_F(ConfigTest, KeyOutsideAnySection) {
  EXPECT_EQ(one_error(std::string("porosity = 0.2\n") + kGood),
            "run.toml:1:1: porosity: unknown key 'porosity' outside any section (every key "
            "belongs in a [section])");
}

TEST_F(ConfigTest, UnknownKeyInRepeatedEntry) {
  // The typo is reported, and so is the required key it was meant to be.
  const auto e = errors(std::string(kGood) +
                        "[[ultrasound.sample]]\nlength_mm = 1\ntp_us = 1\n"
                        "[[ultrasound.sample]]\nlenght_mm = 1\ntp_us = 1\n");
  ASSERT_EQ(e.size(), 2u) << ::testing::PrintToString(e);
  EXPECT_THAT(e[0], HasSubstr("run.toml:12:1: ultrasound.sample.length_mm: missing required key"));
  EXPECT_EQ(e[1],
            "run.toml:13:1: ultrasound.sample.lenght_mm: unknown key 'lenght_mm' in "
            "[ultrasound.sample] (did you mean 'length_mm'?)");
}

TEST_F(ConfigTest, MissingKeyInRepeatedEntryPointsAtThatEntry) {
  EXPECT_EQ(one_error(std::string(kGood) + "[[ultrasound.sample]]\nlength_mm = 1\ntp_us = 1\n"
                                           "[[ultrasound.sample]]\nlength_mm = 1\n"),
            "run.toml:12:1: ultrasound.sample.tp_us: missing required key — P-wave travel time, "
            "us (allowed: value > 0)");
}

// ---- overrides -----------------------------------------------------------------------------

TEST_F(ConfigTest, SetUnknownKey) {
  EXPECT_EQ(one_error(kGood, {"material.porosty=0.1"}),
            "--set material.porosty=0.1: unknown key 'porosty' in [material] (did you mean "
            "'porosity'?)");
}

TEST_F(ConfigTest, SetBadType) {
  EXPECT_EQ(one_error(kGood, {"sample.grains=many"}),
            "--set sample.grains=many: expected an integer, got string \"many\" "
            "(allowed: integer, value >= 1)");
}

TEST_F(ConfigTest, SetOutOfRange) {
  EXPECT_EQ(one_error(kGood, {"material.porosity=1.2"}),
            "--set material.porosity=1.2: 1.2 is too large (allowed: 0 <= value < 1)");
}

TEST_F(ConfigTest, SetUnknownSection) {
  EXPECT_EQ(one_error(kGood, {"materail.porosity=0.1"}),
            "--set materail.porosity=0.1: unknown section [materail] (did you mean [material]?)");
}

TEST_F(ConfigTest, SetWithoutEqualsOrSection) {
  EXPECT_THAT(one_error(kGood, {"material.porosity"}),
              HasSubstr("--set material.porosity: expected section.key=value"));
  EXPECT_THAT(one_error(kGood, {"porosity=0.1"}),
              HasSubstr("--set porosity=0.1: expected section.key=value"));
}

TEST_F(ConfigTest, SetIntoRepeatedSectionIsRefused) {
  EXPECT_THAT(one_error(kGood, {"ultrasound.sample.tp_us=3"}), HasSubstr("is a repeated section"));
}

TEST_F(ConfigTest, SetArrayElementOutOfRange) {
  EXPECT_EQ(one_error(kGood, {"test.confining_pressures_mpa=[5,-1]"}),
            "--set test.confining_pressures_mpa=[5,-1]: -1 is too small (allowed: array of "
            "floats, each value >= 0)");
}

TEST_F(ConfigTest, SetCannotInjectExtraTomlKeys) {
  EXPECT_THAT(one_error(kGood, {"sample.grains=5\nseed = -1"}),
              HasSubstr("expected an integer, got string"));
}

TEST_F(ConfigTest, SetSuppliesMissingRequiredKey) {
  const Config c = Config::parse("[material]\n[sample]\ngrains = 1\n[test]\nkind='ucs'\n",
                                 "run.toml", schema_, {"material.porosity=0.25"});
  EXPECT_DOUBLE_EQ(c.get_float("material.porosity"), 0.25);
}

// ---- includes ------------------------------------------------------------------------------

TEST_F(ConfigTest, IncludedFileMissing) {
  EXPECT_EQ(one_error("[material]\nfile = \"nope.toml\"\n[sample]\ngrains = 1\n[test]\n"
                      "kind='ucs'\n"),
            "run.toml:2:8: material.file: included file '" + (dir_ / "nope.toml").string() +
                "' does not exist");
}

TEST_F(ConfigTest, IncludedPathThatIsNotARegularFile) {
  fs::create_directories(dir_ / "adir");
  EXPECT_EQ(one_error("[material]\nfile = \"adir\"\n[sample]\ngrains = 1\n[test]\nkind='ucs'\n"),
            "run.toml:2:8: material.file: included file '" + (dir_ / "adir").string() +
                "' is not a regular file");
  EXPECT_EQ(one_error("[material]\nfile = \"/dev/zero\"\n[sample]\ngrains = 1\n[test]\n"
                      "kind='ucs'\n"),
            "run.toml:2:8: material.file: included file '/dev/zero' is not a regular file");
}

TEST_F(ConfigTest, IncludeFileKeyOfWrongType) {
  EXPECT_THAT(one_error("[material]\nfile = 3\nporosity = 0.2\n[sample]\ngrains = 1\n[test]\n"
                        "kind='ucs'\n"),
              HasSubstr("run.toml:2:8: material.file: expected the path of a TOML file to "
                        "include, got integer 3"));
}

TEST_F(ConfigTest, ErrorInsideIncludedFileNamesThatFile) {
  const fs::path mat = write("mat.toml", "[material]\nporosity = 2\nfricton_coefficient = 1\n");
  const auto e = errors(
      "[material]\nfile = \"mat.toml\"\n[sample]\ngrains = 1\n[test]\n"
      "kind='ucs'\n");
  ASSERT_EQ(e.size(), 2u) << ::testing::PrintToString(e);
  EXPECT_EQ(e[0],
            mat.string() + ":2:12: material.porosity: 2 is too large (allowed: 0 <= value < 1)");
  EXPECT_EQ(e[1], mat.string() +
                      ":3:1: material.fricton_coefficient: unknown key "
                      "'fricton_coefficient' in [material] (did you mean "
                      "'friction_coefficient'?)");
}

TEST_F(ConfigTest, SyntaxErrorInsideIncludedFileNamesThatFile) {
  const fs::path mat = write("mat.toml", "\n\n[material]\nporosity = = 2\n");
  EXPECT_THAT(one_error("[material]\nfile = \"mat.toml\"\n[sample]\ngrains = 1\n[test]\n"
                        "kind='ucs'\n"),
              HasSubstr(mat.string() + ":4:"));
}

TEST_F(ConfigTest, IncludedFileWithoutTheSection) {
  write("mat.toml", "[materials]\nporosity = 0.2\n");
  EXPECT_THAT(one_error("[material]\nfile = \"mat.toml\"\n[sample]\ngrains = 1\n[test]\n"
                        "kind='ucs'\n"),
              HasSubstr("run.toml:2:8: material.file: included file '" +
                        (dir_ / "mat.toml").string() + "' has no [material] table"));
}

TEST_F(ConfigTest, IncludeCycleIsReported) {
  write("a.toml", "[material]\nfile = 'b.toml'\nporosity = 0.1\n");
  write("b.toml", "[material]\nfile = 'a.toml'\n");
  const fs::path run = write("run.toml",
                             "[material]\nfile = 'a.toml'\n[sample]\ngrains = 1\n"
                             "[test]\nkind='ucs'\n");
  try {
    Config::load(run, schema_);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.issues().size(), 1u) << e.what();
    EXPECT_THAT(e.what(), HasSubstr("b.toml:2:8: material.file: include cycle"));
  }
}

TEST_F(ConfigTest, IncludeBackToTheMainTextIsACycle) {
  write("run.toml", "");  // the main text below stands for this file
  write("mat.toml", "[material]\nfile = 'run.toml'\n");
  EXPECT_THAT(one_error("[material]\nfile = 'mat.toml'\nporosity = 0.1\n[sample]\ngrains = 1\n"
                        "[test]\nkind='ucs'\n"),
              HasSubstr("mat.toml:2:8: material.file: include cycle"));
}

TEST_F(ConfigTest, ConfigPathThatIsADirectory) {
  try {
    Config::load(dir_, schema_);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), dir_.string() + ": is a directory, not a config file");
  }
}

TEST_F(ConfigTest, MissingConfigFile) {
  try {
    Config::load(dir_ / "absent.toml", schema_);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("absent.toml: config file does not exist"));
  }
}

// ---- many problems at once --------------------------------------------------------------

TEST_F(ConfigTest, SeveralErrorsReportedTogetherInFileOrder) {
  const std::string text =
      "[material]\n"                          // 1
      "porosity = 1.22\n"                     // 2  above max
      "friction_coeficient = 0.6\n"           // 3  unknown key
      "\n"                                    // 4
      "[sample]\n"                            // 5
      "grains = -5\n"                         // 6  below min
      "shape = 'sphere'\n"                    // 7  not allowed
      "\n"                                    // 8
      "[test]\n"                              // 9  kind missing
      "confining_pressures_mpa = [5, 'x']\n"  // 10 element type
      "[sampel]\n";                           // 11 unknown section
  const auto e = errors(text, {"material.stiffness_ratio=-1", "test.kind=ucs"});
  ASSERT_EQ(e.size(), 7u) << ::testing::PrintToString(e);
  EXPECT_THAT(e[0], HasSubstr("run.toml:2:12: material.porosity: 1.22 is too large"));
  EXPECT_THAT(e[1], HasSubstr("run.toml:3:1: material.friction_coeficient: unknown key"));
  EXPECT_THAT(e[2], HasSubstr("run.toml:6:10: sample.grains: -5 is too small"));
  EXPECT_THAT(e[3], HasSubstr("run.toml:7:9: sample.shape: \"sphere\" is not an allowed value"));
  EXPECT_THAT(e[4], HasSubstr("run.toml:10:31: test.confining_pressures_mpa[1]"));
  EXPECT_THAT(e[5], HasSubstr("run.toml:11:1: sampel: unknown section [sampel]"));
  EXPECT_THAT(e[6], HasSubstr("--set material.stiffness_ratio=-1: -1 is too small"));
}

TEST_F(ConfigTest, ErrorIsAnInputError) {
  try {
    Config::parse("[material]\n", "run.toml", schema_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("run.toml"));
  }
}

}  // namespace
}  // namespace arenite::io

namespace arenite::io {
namespace {

// Fuzz finding: a backslash before a non-ASCII character is no TOML escape; it must be a
// syntax error at its own position, not turned into a valid escaped backslash.
TEST(ConfigNonAscii, BackslashBeforeNonAsciiIsASyntaxError) {
  Schema schema;
  schema.sections.push_back(SectionSpec{
      .name = "material", .keys = {KeySpec{.name = "name", .type = ValueType::String}}});
  for (const std::string& text : {std::string("[material]\nname = \"Gr\\\xc3\xa8s\"\n"),
                                  std::string("[material]\nname = \"\"\"Gr\\\xc3\xa8s\"\"\"\n")}) {
    try {
      Config::parse(text, "run.toml", schema);
      FAIL() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("run.toml:2:"));
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("invalid escape sequence"));
    }
  }
  // and an accented name is read back unchanged
  const Config ok =
      Config::parse("[material]\nname = \"Gr\xc3\xa8s des Vosges\"\n", "run.toml", schema);
  EXPECT_EQ(ok.get_string("material.name"), "Gr\xc3\xa8s des Vosges");
}

}  // namespace
}  // namespace arenite::io
