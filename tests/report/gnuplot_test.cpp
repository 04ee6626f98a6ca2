// tests/report/gnuplot_test.cpp — render_png draws a real PNG of the requested size through
// gnuplot, reports gnuplot's own error text, and never leaves a temp file or a torn PNG.
#include "arenite/report/gnuplot.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace arenite::report {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class GnuplotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(gnuplot_available()) << "gnuplot with pngcairo is required (gnuplot-nox)";
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("arenite_gnuplot_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::remove_all(dir_);
    EXPECT_EQ(own_scripts(), 0) << "a gnuplot script temp file was left behind";
  }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  /// Script temp files of this process in the system temp directory.
  static int own_scripts() {
    const std::string prefix = "arenite-gnuplot-" + std::to_string(::getpid()) + "-";
    int n = 0;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
      if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
    return n;
  }
  static std::uint32_t be32(const std::string& s, std::size_t at) {
    return (std::uint32_t(std::uint8_t(s[at])) << 24) |
           (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
  }

  static DataBlock sine() {
    DataBlock b{"curve", {{}, {}}};
    for (int i = 0; i <= 100; ++i) {
      b.columns[0].push_back(i * 0.1);
      b.columns[1].push_back(std::sin(i * 0.1));
    }
    return b;
  }

  fs::path dir_;
};

TEST_F(GnuplotTest, RendersRealPngOfRequestedSize) {
  const fs::path png = dir_ / "stress_strain.png";
  render_png(png, {sine()},
             "set xlabel \"axial strain\"\nset ylabel \"stress (MPa)\"\n"
             "plot $curve using 1:2 with lines title \"" +
                 gnuplot_quote("UCS \"K = 2.5\" \\ run") + "\"",
             " 640 , 480 ");
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(be32(bytes, 16), 640u);  // width
  EXPECT_EQ(be32(bytes, 20), 480u);  // height
  EXPECT_EQ(listing(), (std::vector<std::string>{"stress_strain.png"}));
}

TEST_F(GnuplotTest, SeveralBlocksAndMissingValues) {
  DataBlock a = sine();
  DataBlock b{"points", {{0, 1, 2, 3}, {0.5, NAN, INFINITY, 1.5}}};
  const fs::path png = dir_ / "two.png";
  render_png(png, {a, b}, "plot $curve w l, $points w p pt 7");
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
  const std::string bytes = slurp(png);
  EXPECT_EQ(be32(bytes, 16), 900u);  // default size
  EXPECT_EQ(be32(bytes, 20), 650u);
  EXPECT_EQ(listing(), (std::vector<std::string>{"two.png"}));
}

TEST_F(GnuplotTest, GnuplotErrorIsReportedAndOldPngKept) {
  const fs::path png = dir_ / "plot.png";
  render_png(png, {sine()}, "plot $curve w l");
  const std::string before = slurp(png);
  try {
    render_png(png, {sine()}, "plot $no_such_block using 1:2 with lines");
    FAIL() << "expected a runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("gnuplot failed"));
    EXPECT_THAT(e.what(), HasSubstr("no_such_block"));  // gnuplot's own message
  }
  EXPECT_EQ(slurp(png), before);
  EXPECT_EQ(listing(), (std::vector<std::string>{"plot.png"}));
}

TEST_F(GnuplotTest, SyntaxErrorInBodyNamesTheProblem) {
  try {
    render_png(dir_ / "bad.png", {}, "set xrange [0:1\nplot x");
    FAIL() << "expected a runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("line"));  // gnuplot points at the script line
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(GnuplotTest, UnwritableDirectoryFails) {
  EXPECT_THROW(render_png(dir_ / "missing" / "x.png", {}, "plot x"), std::runtime_error);
  EXPECT_TRUE(listing().empty());
}

TEST_F(GnuplotTest, BadArgumentsAreRefusedBeforeRunning) {
  EXPECT_THROW(render_png(dir_ / "a.png", {}, "plot x", "big"), std::invalid_argument);
  EXPECT_THROW(render_png(dir_ / "a.png", {}, "plot x", ",650"), std::invalid_argument);
  EXPECT_THROW(render_png(dir_ / "a.png", {}, "plot x", "900,650,3"), std::invalid_argument);
  EXPECT_THROW(render_png(dir_ / "a.png", {}, "plot x", "1234567,10"), std::invalid_argument);
  EXPECT_THROW(render_png(dir_ / "a.png", {}, "plot x", "900,650\nset output '/tmp/x'"),
               std::invalid_argument);
  EXPECT_THROW(render_png(dir_ / "a.png", {DataBlock{"bad name", {{1}}}}, "plot x"),
               std::invalid_argument);
  EXPECT_THROW(render_png(dir_ / "a.png", {DataBlock{"ragged", {{1, 2}, {1}}}}, "plot x"),
               std::invalid_argument);
  EXPECT_TRUE(listing().empty());
}

TEST_F(GnuplotTest, MissingGnuplotIsAClearError) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", (dir_ / "empty-path").c_str(), 1);
  try {
    render_png(dir_ / "a.png", {}, "plot x");
    ::setenv("PATH", saved.c_str(), 1);
    FAIL() << "expected a runtime_error";
  } catch (const std::runtime_error& e) {
    ::setenv("PATH", saved.c_str(), 1);
    EXPECT_THAT(e.what(), HasSubstr("cannot run gnuplot"));
  }
  EXPECT_TRUE(listing().empty());
}

TEST(GnuplotQuote, EscapesForDoubleQuotedStrings) {
  EXPECT_EQ(gnuplot_quote("plain"), "plain");
  EXPECT_EQ(gnuplot_quote("a\"b"), "a\\\"b");
  EXPECT_EQ(gnuplot_quote("C:\\dir"), "C:\\\\dir");
  EXPECT_EQ(gnuplot_quote("two\nlines"), "two\\nlines");
}

}  // namespace
}  // namespace arenite::report
