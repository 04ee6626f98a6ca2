// tests/io/atomic_file_test.cpp — atomic outputs are complete or absent (also when the
// writer is SIGKILLed), temp files never linger, appended CSV rows are flushed whole and a
// resumed series is cut back to the checkpoint's row count.
#include "arenite/io/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "arenite/io/csv.hpp"

namespace arenite::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("arenite_atomic_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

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

  fs::path dir_;
};

TEST_F(AtomicFileTest, WriteFileAtomicCreatesAndReplaces) {
  const fs::path f = dir_ / "summary.json";
  write_file_atomic(f, "{\"a\": 1}\n");
  EXPECT_EQ(slurp(f), "{\"a\": 1}\n");
  write_file_atomic(f, std::string("second\0version", 14));
  EXPECT_EQ(slurp(f), std::string("second\0version", 14));
  EXPECT_EQ(listing(), (std::vector<std::string>{"summary.json"}));
}

TEST_F(AtomicFileTest, WriteIntoMissingDirectoryThrowsAndLeavesNothing) {
  EXPECT_THROW(write_file_atomic(dir_ / "no" / "such" / "f.txt", "x"), std::runtime_error);
  EXPECT_TRUE(listing().empty());
}

TEST_F(AtomicFileTest, AtomicFileIsInvisibleUntilCommit) {
  const fs::path f = dir_ / "curve.csv";
  write_file_atomic(f, "old\n");
  {
    AtomicFile out(f);
    EXPECT_EQ(out.temp_path().parent_path(), dir_);
    EXPECT_EQ(out.temp_path().filename().string(), "curve.csv.tmp." + std::to_string(::getpid()));
    out.stream() << "new content\n";
    out.stream().flush();
    EXPECT_TRUE(fs::exists(out.temp_path()));
    EXPECT_EQ(slurp(f), "old\n");  // the reader still sees the complete old file
    out.commit();
    EXPECT_FALSE(fs::exists(out.temp_path()));
    EXPECT_THROW(out.commit(), std::logic_error);
  }
  EXPECT_EQ(slurp(f), "new content\n");
  EXPECT_EQ(listing(), (std::vector<std::string>{"curve.csv"}));
}

TEST_F(AtomicFileTest, AbandonedAtomicFileRemovesItsTemp) {
  const fs::path f = dir_ / "plot.png";
  write_file_atomic(f, "previous");
  fs::path temp;
  {
    AtomicFile out(f, true);
    temp = out.temp_path();
    out.stream() << "half-writ";
    EXPECT_TRUE(fs::exists(temp));
  }  // destroyed without commit, e.g. by an exception
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(slurp(f), "previous");
  EXPECT_EQ(listing(), (std::vector<std::string>{"plot.png"}));
}

TEST_F(AtomicFileTest, BinaryModeKeepsBytes) {
  const fs::path f = dir_ / "ckpt.bin";
  const std::string bytes("\x00\x01\r\n\xff\n", 6);
  AtomicFile out(f, true);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
  EXPECT_EQ(slurp(f), bytes);
}

TEST_F(AtomicFileTest, AtomicFileInMissingDirectoryThrows) {
  EXPECT_THROW(AtomicFile(dir_ / "missing" / "x.txt"), std::runtime_error);
}

TEST_F(AtomicFileTest, KilledWriterLeavesCompleteFileOrNone) {
  // A child rewrites a 2 MB file in a loop and is SIGKILLed at a random moment: the
  // target is then either absent or one complete version, never a torn one.
  const fs::path f = dir_ / "big.dat";
  const std::size_t size = 2u << 20;
  for (int trial = 0; trial < 4; ++trial) {
    fs::remove(f);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        for (char v = 'a';; v = v == 'z' ? 'a' : static_cast<char>(v + 1)) {
          std::string content(size, v);
          content.back() = '\n';
          write_file_atomic(f, content);
        }
      } catch (...) {
      }
      ::_exit(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20 + 37 * trial));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    if (fs::exists(f)) {
      const std::string got = slurp(f);
      ASSERT_EQ(got.size(), size);
      EXPECT_EQ(got.find_first_not_of(got.front()), size - 1);
      EXPECT_EQ(got.back(), '\n');
    }
    // (the killed child's temp file may remain: it is named for the dead pid)
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path() != f) fs::remove(e.path());
  }
}

// ---- AppendingCsv ------------------------------------------------------------------------

TEST_F(AtomicFileTest, AppendingCsvFlushesEveryRow) {
  const fs::path f = dir_ / "series.csv";
  AppendingCsv csv(f, {"step", "stress_pa"});
  EXPECT_EQ(slurp(f), "step,stress_pa\n");
  csv.append({1, 0.1});
  EXPECT_EQ(slurp(f), "step,stress_pa\n1,0.10000000000000001\n");  // visible before close
  csv.append({2, -3e6});
  EXPECT_EQ(csv.rows(), 2u);
  EXPECT_EQ(csv.path(), f);
  const CsvTable t = read_numeric_csv(f, {"step", "stress_pa"});
  EXPECT_EQ(t.column("stress_pa"), (std::vector<double>{0.1, -3e6}));
  EXPECT_THROW(csv.append({1, 2, 3}), std::invalid_argument);
  EXPECT_EQ(csv.rows(), 2u);
}

TEST_F(AtomicFileTest, AppendingCsvTruncatesAnExistingFileWhenNotResuming) {
  const fs::path f = dir_ / "series.csv";
  write_file_atomic(f, "old,header\n1,2\n");
  AppendingCsv csv(f, {"a"});
  EXPECT_EQ(slurp(f), "a\n");
  EXPECT_EQ(csv.rows(), 0u);
}

TEST_F(AtomicFileTest, ResumeKeepsCheckpointRowsAndDropsPartialLine) {
  const fs::path f = dir_ / "series.csv";
  {
    AppendingCsv csv(f, {"t", "x"});
    for (int i = 0; i < 5; ++i) csv.append({double(i), double(i * i)});
  }
  {
    std::ofstream(f, std::ios::app) << "5,2";  // a row torn by a kill
  }
  AppendingCsv csv(f, {"t", "x"}, true, 3);
  EXPECT_EQ(csv.rows(), 3u);
  EXPECT_EQ(slurp(f), "t,x\n0,0\n1,1\n2,4\n");
  csv.append({3, 9.5});
  EXPECT_EQ(csv.rows(), 4u);
  const CsvTable t = read_numeric_csv(f);
  EXPECT_EQ(t.column("x"), (std::vector<double>{0, 1, 4, 9.5}));
}

TEST_F(AtomicFileTest, ResumeWithAllCompleteRowsDropsOnlyTheTornLine) {
  const fs::path f = dir_ / "series.csv";
  write_file_atomic(f, "a,b\n1,2\n3,4\n5,");
  AppendingCsv csv(f, {"a", "b"}, true, 2);
  EXPECT_EQ(slurp(f), "a,b\n1,2\n3,4\n");
  EXPECT_EQ(csv.rows(), 2u);
}

TEST_F(AtomicFileTest, ResumeRefusesMissingRowsOrAnotherHeader) {
  const fs::path f = dir_ / "series.csv";
  write_file_atomic(f, "a,b\n1,2\n");
  try {
    AppendingCsv csv(f, {"a", "b"}, true, 5);
    FAIL() << "expected a runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("it has 1 complete data rows, the checkpoint expects 5"));
  }
  EXPECT_THROW(AppendingCsv(f, {"a", "c"}, true, 1), std::runtime_error);
  EXPECT_EQ(slurp(f), "a,b\n1,2\n");  // refused resumes leave the file alone
}

TEST_F(AtomicFileTest, ResumeWithoutAFileStartsFresh) {
  const fs::path f = dir_ / "new.csv";
  AppendingCsv csv(f, {"a"}, true, 0);
  EXPECT_EQ(slurp(f), "a\n");
  write_file_atomic(f, "a,");  // killed while writing the header
  AppendingCsv again(f, {"a", "b"}, true, 0);
  EXPECT_EQ(slurp(f), "a,b\n");
}

TEST_F(AtomicFileTest, HeaderNamesWithSeparatorsAreRefused) {
  EXPECT_THROW(AppendingCsv(dir_ / "x.csv", {"a,b"}), std::invalid_argument);
}

}  // namespace
}  // namespace arenite::io
