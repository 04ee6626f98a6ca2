// tests/lab_tests/lab_test_protocol_test.cpp — the checklist of docs/extending.md ("Adding a
// lab test") exercised once: a test-only lab test, "constant_force" (the top platen
// servo-controlled to a constant compressive force on a cylinder resting on a fixed bottom
// platen: a creep test without creep), registered from the test suite with
// ARENITE_LAB_TEST, parsed through the run schema, run by the generic driver (curve.csv,
// cracks.csv, summary.json, checkpoints) and resumed from a mid-run checkpoint bitwise.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "arenite/io/checkpoint.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab_tests/lab_test.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "arenite/lab_tests/ucs_triaxial.hpp"
#include "arenite/measure/fields.hpp"
#include "support/cli_scratch.hpp"

namespace fs = std::filesystem;
namespace al = arenite::lab_tests;
using arenite::Vec3;

namespace {

// ---- the lab test: options, state, protocol (a production test is the same file pair
// ---- under src/arenite/lab_tests/ plus one row in lab_test_registry.cpp)

struct ConstantForceOptions {
  double force_n = 200.0;
  int records = 20;
  std::uint64_t steps_per_record = 200;
};

struct ConstantForceState {
  std::uint64_t top = 0, bottom = 0;  ///< plane wall indices
  double height_m = 0.0, radius_m = 0.0, start_time_s = 0.0;
  std::vector<Vec3> reference_positions_by_id;
  std::vector<std::vector<double>> curve;
  std::uint64_t steps_done = 0;  ///< in the current record interval
  template <class Ar>
  void archive(Ar& ar) {
    ar(top);
    ar(bottom);
    ar(height_m);
    ar(radius_m);
    ar(start_time_s);
    ar(reference_positions_by_id);
    ar(curve);
    ar(steps_done);
  }
};

class ConstantForceTest final : public al::LabTest {
 public:
  explicit ConstantForceTest(const ConstantForceOptions& o) : o_(o) {}
  std::unique_ptr<al::LabTest> clone() const override {
    return std::make_unique<ConstantForceTest>(*this);
  }
  std::string_view type() const override { return "constant_force"; }
  std::string describe() const override {
    return "constant_force test at " + std::to_string(o_.force_n) + " N";
  }
  arenite::sample::Specimen make_specimen(const al::RunInputs& in) const override {
    return al::make_cylinder_specimen(in);
  }
  void start(arenite::engine::Simulation& sim, const al::SpecimenFacts&,
             al::RecordSink& sink) override {
    double zmin = 1e300, zmax = -1e300, rmax = 0.0;
    for (std::size_t s = 0; s < sim.sphere_count(); ++s) {
      const auto& p = sim.sphere_positions()[s];
      const double r = sim.sphere_radii()[s];
      zmin = std::min(zmin, p.z() - r);
      zmax = std::max(zmax, p.z() + r);
      rmax = std::max(rmax, std::hypot(p.x(), p.y()) + r);
    }
    arenite::model::PlaneWall bottom, top;
    bottom.name = "bottom_platen";
    bottom.point = Vec3(0, 0, zmin);
    bottom.normal = Vec3::UnitZ();
    top.name = "top_platen";
    top.point = Vec3(0, 0, zmax);
    top.normal = -Vec3::UnitZ();
    top.servo.enabled = true;
    top.servo.target = o_.force_n;
    s_.bottom = sim.add_plane_wall(bottom);
    s_.top = sim.add_plane_wall(top);
    s_.height_m = zmax - zmin;
    s_.radius_m = rmax;
    sim.step();  // fixes the time step
    s_.start_time_s = sim.time();
    s_.reference_positions_by_id = arenite::measure::positions_by_id(sim);
    record(sim, sink);
  }
  bool advance(arenite::engine::Simulation& sim, std::uint64_t budget,
               al::RecordSink& sink) override {
    const std::uint64_t n = std::min(budget, o_.steps_per_record - s_.steps_done);
    sim.run(n);
    s_.steps_done += n;
    if (s_.steps_done < o_.steps_per_record) return true;
    s_.steps_done = 0;
    record(sim, sink);
    return static_cast<int>(s_.curve.size()) <= o_.records;
  }
  void archive(arenite::io::ArchiveWriter& ar) override { s_.archive(ar); }
  void archive(arenite::io::ArchiveReader& ar) override {
    s_.archive(ar);
    if (s_.curve.empty() || s_.steps_done >= o_.steps_per_record)
      throw arenite::InputError(ar.what() + " is inconsistent");
  }
  void check_resumed(const arenite::engine::Simulation& sim,
                     const std::string& source) const override {
    if (std::max(s_.top, s_.bottom) >= sim.plane_walls().size())
      throw arenite::InputError(source + ": the platens are missing");
  }
  std::vector<std::string> curve_columns() const override {
    return {"time_s", "step", "platen_displacement_m", "platen_force_n", "cracks"};
  }
  std::vector<std::vector<double>> curve_rows() const override { return s_.curve; }
  std::string progress(const arenite::engine::Simulation&, double steps_per_s) const override {
    return "record " + std::to_string(s_.curve.size()) + ", " + std::to_string(steps_per_s) +
           " steps/s";
  }
  double loading_start_time_s() const override { return s_.start_time_s; }
  double expected_loading_steps(const arenite::engine::Simulation&) const override {
    return static_cast<double>(o_.records) * static_cast<double>(o_.steps_per_record);
  }
  const std::vector<Vec3>& reference_positions_by_id() const override {
    return s_.reference_positions_by_id;
  }
  double wall_half_size_m() const override { return 1.2 * s_.radius_m; }
  al::LabTestReport summarize(const arenite::engine::Simulation&,
                              const al::SummaryInputs&) override {
    al::LabTestReport r;
    r.test = {{"force_n", o_.force_n}};
    r.results = {{"final_platen_displacement_m", s_.curve.back()[2]},
                 {"final_platen_force_n", s_.curve.back()[3]},
                 {"records", s_.curve.size()}};
    r.numerics = {{"steps_per_record", o_.steps_per_record}};
    return r;
  }

 private:
  void record(const arenite::engine::Simulation& sim, al::RecordSink& sink) {
    const auto& top = sim.plane_walls()[s_.top];
    s_.curve.push_back({sim.time() - s_.start_time_s, static_cast<double>(sim.steps()),
                        -top.displacement.z(), top.normal_force(),
                        static_cast<double>(sim.cracks().size())});
    sink.record(sim, s_.curve.back(), -top.displacement.z() / s_.height_m);
  }

  ConstantForceOptions o_;
  ConstantForceState s_;
};

// ---- its registration row

al::LabTestType constant_force_row() {
  al::LabTestType row;
  row.type = "constant_force";
  row.description = "test-only: the top platen held at a constant force";
  row.test_keys = [] {
    return std::vector<arenite::io::KeySpec>{
        arenite::io::float_key("hold_force_n", 200.0, 0.0, true, 1e9, false,
                               "constant_force: the top platen's force, N"),
        arenite::io::integer_key("hold_records", 20, 1, 1e6, "constant_force: records"),
    };
  };
  row.parse = [](const arenite::io::Config& cfg,
                 const al::RunInputs&) -> std::unique_ptr<al::LabTest> {
    const auto& t = cfg.section("test");
    ConstantForceOptions o;
    o.force_n = t.get_float("hold_force_n");
    o.records = static_cast<int>(t.get_int("hold_records"));
    return std::make_unique<ConstantForceTest>(o);
  };
  return row;
}
ARENITE_LAB_TEST(constant_force_row);

// ---- its tests

fs::path scratch() {
  return arenite::testing_support::process_scratch_dir("arenite_protocol_tests_");
}

const char* kConfig = R"([sample]
packing = "lattice"
grains = 60
[test]
type = "constant_force"
hold_force_n = 50.0
hold_records = 12
[output]
vtk = true
vtk_every_axial_strain = 1e-6
plots = false
progress = "off"
checkpoint_every_steps = 600
checkpoints_kept = 50
)";

std::string text(const fs::path& p) {
  return arenite::testing_support::read_text(p);
}

}  // namespace

TEST(LabTestProtocol, ATestRegisteredFromOutsideIsInTheSchemaAndTheRegistry) {
  ASSERT_NE(al::find_lab_test("constant_force"), nullptr);
  for (const char* t : {"ucs", "triaxial", "vnotch"}) EXPECT_NE(al::find_lab_test(t), nullptr) << t;
  EXPECT_EQ(al::lab_test_types().front().type, "ucs");  // test.type's default
  const auto schema = al::test_schema();
  const auto type = std::find_if(schema.keys.begin(), schema.keys.end(),
                                 [](const auto& k) { return k.name == "type"; });
  ASSERT_NE(type, schema.keys.end());
  EXPECT_NE(std::find(type->allowed.begin(), type->allowed.end(), "constant_force"),
            type->allowed.end());
  // a second row with a taken word is refused
  EXPECT_THROW(al::register_lab_test(constant_force_row()), std::logic_error);
}

TEST(LabTestProtocol, TheGenericDriverRunsItAndResumesItBitwise) {
  const fs::path cfg = scratch() / "constant_force.toml";
  std::ofstream(cfg) << kConfig;
  const auto in = al::parse_run_config(cfg, {});
  EXPECT_EQ(in.lab_test->describe().rfind("constant_force test", 0), 0u);
  al::RunOptions ro;
  ro.out_dir = scratch() / "straight";
  const auto summary = al::run_lab_test(in, ro);
  EXPECT_EQ(summary["test"]["type"], "constant_force");
  EXPECT_EQ(summary["results"]["records"], 13);
  EXPECT_NEAR(summary["results"]["final_platen_force_n"].get<double>(), 50.0, 25.0);
  EXPECT_GT(summary["results"]["final_platen_displacement_m"].get<double>(), 0.0);
  for (const char* f : {"curve.csv", "cracks.csv", "summary.json", "vtk/grains.pvd"})
    EXPECT_TRUE(fs::exists(ro.out_dir / f)) << f;
  EXPECT_EQ(text(ro.out_dir / "curve.csv")
                .rfind("time_s,step,platen_displacement_m,platen_force_n,cracks\n", 0),
            0u);

  // the run stopped after its second checkpoint: later checkpoints and outputs gone
  const auto ckpts = arenite::io::list_checkpoints(ro.out_dir);  // by increasing step
  ASSERT_GE(ckpts.size(), 4u);
  const fs::path cut = scratch() / "resumed";
  fs::create_directories(cut / "checkpoints");
  fs::copy_file(ckpts[1], cut / "checkpoints" / ckpts[1].filename());
  fs::copy(ro.out_dir / "vtk", cut / "vtk");
  const auto resumed = al::resume_lab_test(cut, 1);

  auto a = summary, b = resumed;
  a.erase("performance");
  b.erase("performance");
  EXPECT_EQ(a, b);
  EXPECT_EQ(text(ro.out_dir / "curve.csv"), text(cut / "curve.csv"));
  EXPECT_EQ(text(ro.out_dir / "cracks.csv"), text(cut / "cracks.csv"));
  EXPECT_EQ(text(ro.out_dir / "vtk" / "grains.pvd"), text(cut / "vtk" / "grains.pvd"));
  EXPECT_EQ(text(ckpts.back()), text(cut / "checkpoints" / ckpts.back().filename()));
}

TEST(LabTestProtocol, TestSpecificOptionsAreAskedOfTheRightTest) {
  const fs::path cfg = scratch() / "constant_force_other.toml";
  std::ofstream(cfg) << kConfig;
  const auto in = al::parse_run_config(cfg, {});
  EXPECT_THROW(al::compression_options(in), arenite::InputError);  // calibrate's question
  EXPECT_THROW(al::parse_run_config(cfg, {"test.hold_records=0"}), arenite::InputError);
}
