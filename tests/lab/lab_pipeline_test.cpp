// tests/lab/lab_pipeline_test.cpp — LAB.toml → reductions → outputs, on the worked example
// (examples/lab): the paper's numbers come out, material.toml loads back through
// material_schema(), and malformed input is refused naming file, row and column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "arenite/io/config.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab/lab_config.hpp"
#include "arenite/lab/lab_reduction.hpp"
#include "arenite/lab/lab_report.hpp"
#include "arenite/model/material.hpp"

namespace arenite::lab {
namespace {

namespace fs = std::filesystem;

const fs::path kExample = fs::path(ARENITE_TEST_DATA_DIR) / ".." / "examples" / "lab";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p);
  out << s;
}

/// A scratch copy of the example directory, removed afterwards.
class ScratchExample {
 public:
  ScratchExample() {
    dir_ = fs::temp_directory_path() /
           ("arenite-lab-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const char* f : {"lab.toml", "psa_load_steps.csv", "ucs_curve.csv"}) {
      fs::copy_file(kExample / f, dir_ / f);
    }
  }
  ~ScratchExample() { fs::remove_all(dir_); }
  const fs::path& dir() const { return dir_; }
  fs::path lab() const { return dir_ / "lab.toml"; }
  void replace(const std::string& file, const std::string& from, const std::string& to) const {
    std::string s = slurp(dir_ / file);
    const auto at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    spit(dir_ / file, s);
  }

 private:
  fs::path dir_;
};

std::string input_error(const fs::path& lab) {
  try {
    (void)reduce_lab(read_lab_input(lab));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LabPipeline, ExampleGivesThePapersNumbers) {
  const LabResults r = reduce_lab(read_lab_input(kExample / "lab.toml"));
  ASSERT_TRUE(r.petrophysics && r.ultrasound && r.photo_stress && r.mohr_coulomb);
  EXPECT_NEAR(r.petrophysics->porosity.mean, 0.22, 0.005);
  EXPECT_NEAR(r.petrophysics->dry_density_kg_m3.mean, 2135.0, 10.0);
  ASSERT_TRUE(r.ultrasound->micromechanical_stiffness_ratio);
  EXPECT_NEAR(r.ultrasound->micromechanical_stiffness_ratio->mean, 2.5, 0.05);
  EXPECT_NEAR(r.ultrasound->micromechanical_stiffness_ratio->sd, 0.18, 0.05);
  EXPECT_EQ(r.stiffness_ratio.source, StiffnessRatioSource::UltrasoundMicromechanical);
  EXPECT_DOUBLE_EQ(r.material.stiffness_ratio, r.ultrasound->micromechanical_stiffness_ratio->mean);
  const auto& p = *r.photo_stress;
  // The synthetic PSA data were made from k1 = 6, k2 = 2.4 MN/m: each within its own CI.
  EXPECT_LE(std::fabs(p.k1_fit.slope - 6e6), p.k1_fit.slope_ci95_half);
  EXPECT_LE(std::fabs(p.k2_fit.slope - 2.4e6), p.k2_fit.slope_ci95_half);
  EXPECT_LE(p.k0.ci95_low, 2.5);
  EXPECT_GE(p.k0.ci95_high, 2.5);
  EXPECT_GT(p.k1_fit.r_squared, 0.95);
  EXPECT_GT(p.k2_fit.r_squared, 0.95);
  ASSERT_TRUE(r.k_agreement);
  EXPECT_TRUE(r.k_agreement->agree);
  ASSERT_EQ(r.compression_tests.size(), 1u);
  EXPECT_NEAR(r.compression_tests[0].peak_axial_stress_pa, 125e6, 1e6);
  EXPECT_NEAR(r.material.youngs_modulus_pa, 18.6e9, 0.4e9);
  EXPECT_NEAR(r.material.poisson_ratio, 0.25, 0.02);
  EXPECT_LT(r.compression_tests[0].secant_youngs_modulus_pa,
            r.compression_tests[0].tangent_youngs_modulus_pa);
  ASSERT_TRUE(r.compression_tests[0].volumetric_reversal_stress_pa);
  EXPECT_TRUE(r.mohr_coulomb->valid);
  EXPECT_EQ(r.mohr_coulomb->n, 5u);
  EXPECT_NEAR(r.material.friction_coefficient, 0.6, 0.05);
  // Provenance for every key of the material schema.
  for (const auto& key : model::material_schema().keys) {
    ASSERT_TRUE(r.material_provenance.count(key.name)) << key.name;
    EXPECT_FALSE(r.material_provenance.at(key.name).empty()) << key.name;
  }
  EXPECT_EQ(r.material_provenance.at("stiffness_ratio").rfind("measured: 2.", 0), 0u)
      << r.material_provenance.at("stiffness_ratio");
  EXPECT_NE(r.material_provenance.at("stiffness_ratio").find("n=5"), std::string::npos);
  EXPECT_EQ(r.material_provenance.at("bond_normal_strength_mean_mpa"), "default (Table 1)");
}

TEST(LabPipeline, SourceChoiceIsHonoured) {
  const LabResults psa =
      reduce_lab(read_lab_input(kExample / "lab.toml", {"lab.stiffness_ratio_source=psa"}));
  EXPECT_DOUBLE_EQ(psa.material.stiffness_ratio, psa.photo_stress->k0.value);
  const LabResults vel = reduce_lab(read_lab_input(
      kExample / "lab.toml", {"lab.stiffness_ratio_source=ultrasound_velocity_ratio"}));
  EXPECT_DOUBLE_EQ(vel.material.stiffness_ratio, vel.ultrasound->velocity_ratio_stiffness.mean);
  const LabResults def =
      reduce_lab(read_lab_input(kExample / "lab.toml", {"lab.stiffness_ratio_source=default"}));
  EXPECT_DOUBLE_EQ(def.material.stiffness_ratio, 2.5);
  EXPECT_EQ(def.material_provenance.at("stiffness_ratio"), "default (Table 1)");
}

TEST(LabPipeline, OutputsAndMaterialLoadBack) {
  ScratchExample ex;
  const LabResults r = reduce_lab(read_lab_input(ex.lab()));
  const fs::path out = ex.dir() / "out";
  write_lab_outputs(r, out);
  for (const char* f : {"lab-summary.json", "lab-report.md", "material.toml", "psa-steps.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  // No staging directory left behind.
  for (const auto& e : fs::directory_iterator(ex.dir())) {
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos);
  }
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "lab-summary.json"));
  for (const char* k : {"k1_mn_per_m", "k2_mn_per_m", "k0", "k0_ci95"}) {
    EXPECT_TRUE(j["psa"].contains(k)) << k;
  }
  EXPECT_NEAR(j["psa"]["k1_mn_per_m"].get<double>(), r.photo_stress->k1_fit.slope * 1e-6, 1e-12);
  EXPECT_EQ(j["psa"]["k0_ci95"].size(), 2u);
  EXPECT_NEAR(j["ultrasound"]["stiffness_ratio"].get<double>(), r.material.stiffness_ratio, 1e-12);
  EXPECT_GT(j["ultrasound"]["dynamic_youngs_modulus_gpa"].get<double>(), 10.0);
  EXPECT_GT(j["ultrasound"]["dynamic_poisson_ratio"].get<double>(), 0.0);
  EXPECT_NEAR(j["petrophysics"]["porosity"].get<double>(), r.petrophysics->porosity.mean, 1e-15);

  // material.toml goes back through the material schema unchanged.
  io::Schema schema;
  schema.sections.push_back(model::material_schema());
  const io::Config cfg = io::Config::load(out / "material.toml", schema);
  const model::Material m = model::material_from_config(cfg.section("material"));
  EXPECT_EQ(m.name, r.material.name);
  EXPECT_DOUBLE_EQ(m.stiffness_ratio, r.material.stiffness_ratio);
  EXPECT_DOUBLE_EQ(m.porosity, r.material.porosity);
  EXPECT_NEAR(m.grain_density_kg_m3, r.material.grain_density_kg_m3, 1e-9);
  EXPECT_NEAR(m.youngs_modulus_pa, r.material.youngs_modulus_pa, 1e-3);
  EXPECT_NEAR(m.friction_coefficient, r.material.friction_coefficient, 1e-15);
  const std::string toml = slurp(out / "material.toml");
  EXPECT_NE(toml.find("stiffness_ratio = "), std::string::npos);
  EXPECT_NE(toml.find("# measured: 2."), std::string::npos);
  EXPECT_NE(toml.find("ultrasound"), std::string::npos);
  EXPECT_NE(toml.find("# default (Table 1)"), std::string::npos);

  // A run config points at it with `[material] file = ...` (the includable section), the
  // way `arenite run` reads a material file; its values come through unchanged.
  spit(ex.dir() / "run.toml", "[material]\nfile = \"out/material.toml\"\n");
  const io::Config run = io::Config::load(ex.dir() / "run.toml", schema);
  const model::Material mr = model::material_from_config(run.section("material"));
  EXPECT_DOUBLE_EQ(mr.stiffness_ratio, r.material.stiffness_ratio);
  EXPECT_DOUBLE_EQ(mr.porosity, r.material.porosity);
  EXPECT_NE(run.section("material").origin("stiffness_ratio").find("out/material.toml:"),
            std::string::npos)
      << run.section("material").origin("stiffness_ratio");

  // Writing again into the existing directory replaces the files.
  write_lab_outputs(r, out);
  EXPECT_TRUE(fs::is_regular_file(out / "material.toml"));
}

TEST(LabPipelineErrors, MissingColumnNamesFileAndColumn) {
  ScratchExample ex;
  ex.replace("psa_load_steps.csv", "retardation_par_nm", "retardation_parallel_nm");
  const std::string e = input_error(ex.lab());
  EXPECT_NE(e.find("psa_load_steps.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("retardation_par_nm"), std::string::npos) << e;
}

TEST(LabPipelineErrors, NonNumericCellNamesRowAndColumn) {
  ScratchExample ex;
  ex.replace("psa_load_steps.csv", "3,0.15,14.80", "3,0.15,14.8O");  // letter O
  const std::string e = input_error(ex.lab());
  EXPECT_NE(e.find("psa_load_steps.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("row 7"), std::string::npos) << e;  // 3 comment lines + header + 3rd step
  EXPECT_NE(e.find("retardation_perp_nm"), std::string::npos) << e;
}

TEST(LabPipelineErrors, RowWithDifferentFieldCount) {
  ScratchExample ex;
  ex.replace("ucs_curve.csv", "2.049,0.0002021,-0.0000281", "2.049,0.0002021");
  const std::string e = input_error(ex.lab());
  EXPECT_NE(e.find("ucs_curve.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("row 6"), std::string::npos) << e;
  EXPECT_NE(e.find("lateral_strain"), std::string::npos) << e;
}

TEST(LabPipelineErrors, NegativeTransitTimeNamesTheKeyAndLine) {
  ScratchExample ex;
  ex.replace("lab.toml", "p_transit_time_us = 27.50", "p_transit_time_us = -27.50");
  const std::string e = input_error(ex.lab());
  EXPECT_NE(e.find("lab.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("p_transit_time_us"), std::string::npos) << e;
}

TEST(LabPipelineErrors, FewerThanThreeLoadSteps) {
  ScratchExample ex;
  ex.replace("lab.toml", "fit_load_fraction_max = 0.5", "fit_load_fraction_max = 0.1");
  const std::string e = input_error(ex.lab());
  EXPECT_NE(e.find("psa_load_steps.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 3"), std::string::npos) << e;
  // A file with only two steps is refused by the CSV reader itself.
  std::string csv = slurp(ex.dir() / "psa_load_steps.csv");
  csv = csv.substr(0, csv.find("\n3,0.15"));
  spit(ex.dir() / "psa_load_steps.csv", csv + "\n");
  ex.replace("lab.toml", "fit_load_fraction_max = 0.1", "fit_load_fraction_max = 0.5");
  const std::string e2 = input_error(ex.lab());
  EXPECT_NE(e2.find("psa_load_steps.csv"), std::string::npos) << e2;
  EXPECT_NE(e2.find("at least 3"), std::string::npos) << e2;
}

TEST(LabPipelineErrors, NegativeRetardationNamesRowAndColumn) {
  ScratchExample ex;
  ex.replace("psa_load_steps.csv", "5,0.25,24.73,14.77", "5,0.25,24.73,-14.77");
  const std::string e = input_error(ex.lab());
  EXPECT_NE(e.find("row 9"), std::string::npos) << e;
  EXPECT_NE(e.find("retardation_par_nm"), std::string::npos) << e;
}

TEST(LabPipelineErrors, MissingCsvAndInconsistentSamples) {
  ScratchExample ex;
  ex.replace("lab.toml", "csv = \"ucs_curve.csv\"", "csv = \"no_such_curve.csv\"");
  EXPECT_NE(input_error(ex.lab()).find("no_such_curve.csv"), std::string::npos);
  ScratchExample ex2;
  ex2.replace("lab.toml", "saturated_mass_g = 239.74", "saturated_mass_g = 200.0");
  const std::string e = input_error(ex2.lab());
  EXPECT_NE(e.find("lab.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("saturated mass"), std::string::npos) << e;
  ScratchExample ex3;
  ex3.replace("lab.toml", "p_transit_time_us = 28.36\ns_transit_time_us = 43.64",
              "p_transit_time_us = 43.64\ns_transit_time_us = 28.36");
  EXPECT_NE(input_error(ex3.lab()).find("swapped"), std::string::npos);
}

TEST(LabPipelineErrors, UnknownKeyIsReportedWithItsLine) {
  ScratchExample ex;
  ex.replace("lab.toml", "coating_thickness_um = 300.0", "coating_thickness_mm = 0.3");
  const std::string e = input_error(ex.lab());
  EXPECT_NE(e.find("lab.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("coating_thickness_mm"), std::string::npos) << e;
}

TEST(LabDocs, EveryLabTomlKeyIsDocumented) {
  const std::string doc = slurp(fs::path(ARENITE_TEST_DATA_DIR) / ".." / "docs" / "lab.md");
  ASSERT_FALSE(doc.empty());
  for (const auto& section : lab_schema().sections) {
    EXPECT_NE(doc.find(section.name), std::string::npos) << section.name;
    for (const auto& key : section.keys) {
      EXPECT_NE(doc.find("`" + key.name + "`"), std::string::npos)
          << section.name << "." << key.name;
    }
  }
}

}  // namespace
}  // namespace arenite::lab
