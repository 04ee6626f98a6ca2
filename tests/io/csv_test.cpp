// tests/io/csv_test.cpp — strict numeric CSV: good tables parse exactly, every bad table
// names the file, the 1-based row and the column (name and index).
#include "arenite/io/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "arenite/io/errors.hpp"

namespace arenite::io {
namespace {

using ::testing::HasSubstr;

/// The message of a CSV text that must be rejected.
std::string error_of(std::string_view text, const std::vector<std::string>& required = {},
                     std::size_t min_rows = 1) {
  try {
    parse_numeric_csv(text, "load.csv", required, min_rows);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return {};
}

TEST(Csv, ParsesHeaderAndColumns) {
  const CsvTable t = parse_numeric_csv("time_s, stress_mpa ,strain\n0,0,0\n1.5,-2e3,+0.25\n",
                                       "curve.csv", {"stress_mpa"});
  EXPECT_EQ(t.header, (std::vector<std::string>{"time_s", "stress_mpa", "strain"}));
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.column("time_s"), (std::vector<double>{0.0, 1.5}));
  EXPECT_EQ(t.column("stress_mpa"), (std::vector<double>{0.0, -2000.0}));
  EXPECT_EQ(t.column("strain"), (std::vector<double>{0.0, 0.25}));
  EXPECT_EQ(t.source_rows, (std::vector<int>{2, 3}));
  EXPECT_TRUE(t.has_column("strain"));
  EXPECT_FALSE(t.has_column("Strain"));
  EXPECT_EQ(t.file, std::filesystem::path("curve.csv"));
}

TEST(Csv, SkipsBlankLinesAndCommentsKeepingRowNumbers) {
  const CsvTable t = parse_numeric_csv(
      "# PSA load steps\n\nload_n,disp_um\n  # mid comment\n"
      "10,1\n\n   \n20,2\n",
      "psa.csv");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.source_rows, (std::vector<int>{5, 8}));
  EXPECT_EQ(t.column("disp_um"), (std::vector<double>{1, 2}));
}

TEST(Csv, AcceptsCrlfBomQuotedHeaderAndNoFinalNewline) {
  const CsvTable t =
      parse_numeric_csv("\xEF\xBB\xBF\"a\",\"b\"\r\n1,2\r\n3,4", "excel.csv", {"a", "b"});
  EXPECT_EQ(t.header, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(t.column("b"), (std::vector<double>{2, 4}));
}

TEST(Csv, ExtraColumnsAreKept) {
  const CsvTable t = parse_numeric_csv("x,y,extra\n1,2,3\n", "t.csv", {"x"});
  EXPECT_EQ(t.columns.size(), 3u);
  EXPECT_EQ(t.column("extra"), (std::vector<double>{3}));
}

TEST(Csv, FormatRoundTripsFullPrecision) {
  const std::vector<double> a = {0.1, 1.0 / 3.0, -1e-300, 6.02214076e23};
  const std::vector<double> b = {std::numeric_limits<double>::max(),
                                 std::numeric_limits<double>::denorm_min() * 4, 0.0, -0.5};
  const std::string text = format_csv({"a", "b"}, {a, b});
  EXPECT_EQ(text.substr(0, 4), "a,b\n");
  const CsvTable t = parse_numeric_csv(text, "round.csv");
  EXPECT_EQ(t.column("a"), a);
  EXPECT_EQ(t.column("b"), b);
  EXPECT_THROW(format_csv({"a"}, {a, b}), std::invalid_argument);
  EXPECT_THROW(format_csv({"a", "b"}, {a, {1.0}}), std::invalid_argument);
  EXPECT_THROW(format_csv({"a,b"}, {a}), std::invalid_argument);
}

TEST(Csv, ReadsFromFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("arenite_csv_test_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(path) << "u,v\n1,2\n3,oops\n";
  try {
    read_numeric_csv(path, {"u"});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path.string() + ": row 3, column 'v' (2): not a number: 'oops'");
  }
  std::ofstream(path) << "u,v\n1,2\n";
  EXPECT_EQ(read_numeric_csv(path).column("v"), (std::vector<double>{2}));
  std::filesystem::remove(path);
  EXPECT_THAT(
      [&] {
        try {
          read_numeric_csv(path);
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr(path.string() + ": cannot open the CSV file"));
}

// ---- bad inputs: each names file, row and column --------------------------------------

TEST(CsvBad, NonNumericCell) {
  EXPECT_EQ(error_of("a,b\n1,2\n3,abc\n"), "load.csv: row 3, column 'b' (2): not a number: 'abc'");
}

TEST(CsvBad, TrailingGarbageInNumber) {
  EXPECT_EQ(error_of("a,b\n1,2.5mm\n"), "load.csv: row 2, column 'b' (2): not a number: '2.5mm'");
}

TEST(CsvBad, EmptyCell) {
  EXPECT_EQ(error_of("a,b,c\n1,,3\n"), "load.csv: row 2, column 'b' (2): empty cell");
}

TEST(CsvBad, RowWithTooFewFields) {
  EXPECT_EQ(error_of("a,b,c\n1,2,3\n4,5\n"),
            "load.csv: row 3: 2 fields but the header has 3: column 'c' (3) is missing");
}

TEST(CsvBad, RowWithTooManyFields) {
  EXPECT_EQ(error_of("a,b\n1,2\n\n4,5,6\n"),
            "load.csv: row 4: 3 fields but the header has 2: extra field at column 3");
}

TEST(CsvBad, NanAndInfinityAreNonFinite) {
  EXPECT_EQ(error_of("a,b\nnan,1\n"), "load.csv: row 2, column 'a' (1): non-finite value 'nan'");
  EXPECT_EQ(error_of("a,b\n1,-inf\n"), "load.csv: row 2, column 'b' (2): non-finite value '-inf'");
  EXPECT_EQ(error_of("a,b\n1,Infinity\n"),
            "load.csv: row 2, column 'b' (2): non-finite value 'Infinity'");
}

TEST(CsvBad, NumberBeyondDoubleRange) {
  EXPECT_EQ(error_of("a\n1e999\n"),
            "load.csv: row 2, column 'a' (1): number out of the range of a double: '1e999'");
}

TEST(CsvBad, DoubleSign) {
  EXPECT_EQ(error_of("a\n+-1\n"), "load.csv: row 2, column 'a' (1): not a number: '+-1'");
  EXPECT_EQ(error_of("a\n++1\n"), "load.csv: row 2, column 'a' (1): not a number: '++1'");
}

TEST(CsvBad, MissingRequiredColumn) {
  EXPECT_EQ(error_of("# comment\nload_n,disp\n1,2\n", {"load_n", "disp_um"}),
            "load.csv: row 2: missing required column 'disp_um' (columns: 'load_n', 'disp')");
}

TEST(CsvBad, EmptyFile) {
  EXPECT_EQ(error_of(""), "load.csv: empty file: no header row");
  EXPECT_EQ(error_of("# only a comment\n\n"), "load.csv: empty file: no header row");
}

TEST(CsvBad, TooFewRows) {
  EXPECT_EQ(error_of("a,b\n1,2\n", {}, 3),
            "load.csv: 1 data row after the header (row 1), at least 3 required");
  EXPECT_EQ(error_of("a,b\n"),
            "load.csv: 0 data rows after the header (row 1), at least 1 required");
}

TEST(CsvBad, EmptyAndDuplicateColumnNames) {
  EXPECT_EQ(error_of("a,,c\n1,2,3\n"),
            "load.csv: row 1, column 2: empty column name in the header");
  EXPECT_EQ(error_of("a,b,a\n1,2,3\n"), "load.csv: row 1, column 'a' (3): duplicate column name");
}

TEST(CsvBad, ControlCharacterInColumnName) {
  // Found by fuzz_csv: a lone CR inside a header name (old Mac line ends) made a table
  // whose header format_csv could not write back.
  EXPECT_EQ(error_of("time_s,stress\r_mpa\n1,2\n"),
            "load.csv: row 1, column 'stress\\x0d_mpa' (2): control character in the column name");
  EXPECT_EQ(error_of(std::string("a,b\0c\n1,2\n", 10)),
            "load.csv: row 1, column 'b\\x00c' (2): control character in the column name");
}

TEST(CsvBad, FuzzCrashInputIsRejectedCleanly) {
  // fuzz_csv crash-efcef345761a4bcca1728e8af3888892b19e4891 (without its mode byte).
  static const char raw[] =
      "time\xa3q,stress\xef\xbb\xbf_mpa,st12.2\xc5\xd3\xcf\xd1\xcf\0\0\0\0\0\0\0\r\xcf\xce\xf5"
      "1,24.5,2e-\x0c\0\0\0\n";
  const std::string input(raw, sizeof raw - 1);
  ASSERT_EQ(input.size(), 58u);
  EXPECT_THAT(error_of(input), HasSubstr("control character in the column name"));
}

TEST(CsvBad, ControlCharactersAreShownEscaped) {
  EXPECT_EQ(error_of(std::string("a\n1\x01\n", 5)),
            "load.csv: row 2, column 'a' (1): not a number: '1\\x01'");
}

TEST(CsvBad, SeveralProblemsReportedTogether) {
  const std::string msg = error_of("x,y\n1,2\n3,?\n4\n,5\n");
  EXPECT_EQ(msg,
            "load.csv: row 3, column 'y' (2): not a number: '?'\n"
            "load.csv: row 4: 1 fields but the header has 2: column 'y' (2) is missing\n"
            "load.csv: row 5, column 'x' (1): empty cell");
}

TEST(CsvBad, ManyProblemsAreCapped) {
  std::string text = "a\n";
  for (int i = 0; i < 100; ++i) text += "bad\n";
  const std::string msg = error_of(text);
  EXPECT_THAT(msg, HasSubstr("load.csv: row 2, column 'a' (1): not a number: 'bad'"));
  EXPECT_THAT(msg, HasSubstr("... and 80 more problems"));
}

TEST(CsvBad, UnknownColumnLookupNamesAvailableColumns) {
  const CsvTable t = parse_numeric_csv("a,b\n1,2\n", "load.csv");
  try {
    t.column("c");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "load.csv: no column 'c' (columns: 'a', 'b')");
  }
}

}  // namespace
}  // namespace arenite::io
