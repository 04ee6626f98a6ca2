// tests/lab/lab_cli_test.cpp — `arenite lab` end to end through the built binary: the worked
// example succeeds and its material.toml loads back; every kind of malformed input exits
// with code 2, names file/row/column on stderr, and leaves no output directory behind.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "arenite/io/config.hpp"
#include "arenite/model/material.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kExample = fs::path(ARENITE_TEST_DATA_DIR) / ".." / "examples" / "lab";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

class LabCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::is_regular_file(ARENITE_BINARY))
        << "build the `arenite` target first: " << ARENITE_BINARY;
    dir_ = fs::temp_directory_path() /
           (std::string("arenite-lab-cli-") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "data");
    for (const char* f : {"lab.toml", "psa_load_steps.csv", "ucs_curve.csv"}) {
      fs::copy_file(kExample / f, dir_ / "data" / f);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  void replace(const std::string& file, const std::string& from, const std::string& to) {
    const fs::path p = dir_ / "data" / file;
    std::string s = slurp(p);
    const auto at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    std::ofstream(p) << s;
  }

  CommandResult run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = fmt_cmd(args) + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  std::string fmt_cmd(const std::string& args) const {
    return std::string("'") + ARENITE_BINARY + "' lab '" + (dir_ / "data" / "lab.toml").string() +
           "' --out '" + out_dir().string() + "' " + args;
  }

  fs::path out_dir() const { return dir_ / "out"; }

  /// Exit 2, all `needles` in stderr, and nothing written.
  void expect_refused(const std::vector<std::string>& needles) {
    const CommandResult r = run("");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << n << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out_dir())) << "partial output left behind";
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().find("partial"), std::string::npos) << e.path();
    }
  }

  fs::path dir_;
};

TEST_F(LabCli, WorkedExampleWritesAllOutputsAndALoadableMaterial) {
  const CommandResult r = run("");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f :
       {"lab-summary.json", "lab-report.md", "material.toml", "psa-steps.csv", "psa_k1_fit.png",
        "psa_k2_fit.png", "psa_load_response.png", "compression_UCS-1.png", "mohr_coulomb.png"}) {
    EXPECT_TRUE(fs::is_regular_file(out_dir() / f)) << f;
  }
  const auto j = nlohmann::json::parse(slurp(out_dir() / "lab-summary.json"));
  EXPECT_NEAR(j["psa"]["k1_mn_per_m"].get<double>(), 6.0, 0.4);
  EXPECT_NEAR(j["psa"]["k2_mn_per_m"].get<double>(), 2.4, 0.15);
  EXPECT_NEAR(j["psa"]["k0"].get<double>(), 2.5, 0.1);
  EXPECT_LT(j["psa"]["k0_ci95"][0].get<double>(), 2.5);
  EXPECT_GT(j["psa"]["k0_ci95"][1].get<double>(), 2.5);
  EXPECT_NEAR(j["ultrasound"]["stiffness_ratio"].get<double>(), 2.5, 0.05);
  EXPECT_NEAR(j["petrophysics"]["porosity"].get<double>(), 0.22, 0.005);
  EXPECT_EQ(j["material"]["stiffness_ratio_source"], "ultrasound_micromechanical");
  // material.toml is a valid [material] file for the simulations.
  {
    arenite::io::Schema schema;
    schema.sections.push_back(arenite::model::material_schema());
    const auto cfg = arenite::io::Config::load(out_dir() / "material.toml", schema);
    const auto m = arenite::model::material_from_config(cfg.section("material"));
    EXPECT_NEAR(m.stiffness_ratio, j["material"]["stiffness_ratio"].get<double>(), 1e-12);
  }
  const std::string report = slurp(out_dir() / "lab-report.md");
  EXPECT_NE(report.find("![k_1 fit"), std::string::npos);
  EXPECT_NE(report.find("agree"), std::string::npos);
}

TEST_F(LabCli, RepeatedSetOverridesBeforeThePositional) {
  const std::string cmd = std::string("'") + ARENITE_BINARY +
                          "' lab --set lab.stiffness_ratio_source=psa --set "
                          "photo_stress.fit_intercept=false '" +
                          (dir_ / "data" / "lab.toml").string() + "' --out '" + out_dir().string() +
                          "' >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const auto j = nlohmann::json::parse(slurp(out_dir() / "lab-summary.json"));
  EXPECT_EQ(j["material"]["stiffness_ratio_source"], "psa");
  EXPECT_EQ(j["psa"]["k1_fit_n_m"]["with_intercept"], false);
  EXPECT_DOUBLE_EQ(j["material"]["stiffness_ratio"].get<double>(), j["psa"]["k0"].get<double>());
}

TEST_F(LabCli, MissingColumn) {
  replace("psa_load_steps.csv", "displacement_par_um", "displacement_parallel_um");
  expect_refused({"psa_load_steps.csv", "displacement_par_um"});
}

TEST_F(LabCli, NonNumericCell) {
  replace("ucs_curve.csv", "2.049,", "2.O49,");
  expect_refused({"ucs_curve.csv", "row 6", "axial_stress_mpa"});
}

TEST_F(LabCli, NegativeTransitTime) {
  replace("lab.toml", "s_transit_time_us = 42.99", "s_transit_time_us = -42.99");
  expect_refused({"lab.toml:", "s_transit_time_us"});
}

TEST_F(LabCli, FewerThanThreeLoadSteps) {
  std::string csv = slurp(dir_ / "data" / "psa_load_steps.csv");
  csv = csv.substr(0, csv.find("\n3,0.15")) + "\n";
  std::ofstream(dir_ / "data" / "psa_load_steps.csv") << csv;
  expect_refused({"psa_load_steps.csv", "at least 3"});
}

TEST_F(LabCli, RowWithDifferentNumberOfFields) {
  replace("psa_load_steps.csv", "4,0.20,19.21,12.15,", "4,0.20,19.21,12.15,0.1,");
  expect_refused({"psa_load_steps.csv", "row 8"});
}

TEST_F(LabCli, BadOverrideAndMissingFile) {
  {
    const CommandResult r = run("--set photo_stress.coating_thickness_um=-1");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("coating_thickness_um"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out_dir()));
  }
  fs::remove(dir_ / "data" / "ucs_curve.csv");
  expect_refused({"ucs_curve.csv"});
}

TEST_F(LabCli, OutputPathThatIsAFileIsRefused) {
  std::ofstream(out_dir()) << "not a directory";
  const CommandResult r = run("");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(slurp(out_dir()), "not a directory");
}

}  // namespace
