// lab_tests/run_config.cpp — see run_config.hpp.
#include "arenite/lab_tests/run_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/sample/builder.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// The run schema's float keys: inclusive maximum.
io::KeySpec fkey(const char* name, double def, double lo, bool lo_ex, std::optional<double> hi,
                 const char* desc) {
  return io::float_key(name, def, lo, lo_ex, hi, false, desc);
}

}  // namespace

namespace {

/// Adds `keys` to `into`, skipping a name `into` has already (the first declaration wins).
void add_keys(std::vector<io::KeySpec>& into, std::vector<io::KeySpec> keys) {
  for (auto& k : keys) {
    if (std::none_of(into.begin(), into.end(),
                     [&](const io::KeySpec& x) { return x.name == k.name; }))
      into.push_back(std::move(k));
  }
}

}  // namespace

io::SectionSpec test_schema() {
  std::vector<std::string> types;
  std::string help;
  for (const auto& row : lab_test_types()) {
    types.emplace_back(row.type);
    help += fmt::format("{}{}: {}", help.empty() ? "" : "; ", row.type, row.description);
  }
  io::SectionSpec s;
  s.name = "test";
  s.required = true;
  s.description = "the virtual lab test (test.type: one of the registered lab tests)";
  s.keys = {io::string_key("type", types.front(), types, help)};
  std::vector<io::KeySpec> common = {
      io::string_key("specimen_dir", "", {},
                     "load this saved specimen (DIR/specimen.bin) instead of building one"),
      io::string_key("lab_curve", "", {},
                     "CSV (axial_stress_mpa, axial_strain, lateral_strain) to overlay and reduce"),
  };
  for (const auto& row : lab_test_types())
    if (row.test_keys) add_keys(s.keys, row.test_keys());
  add_keys(s.keys, std::move(common));
  return s;
}

io::SectionSpec output_schema() {
  const OutputOptions d;
  io::SectionSpec s;
  s.name = "output";
  s.description = "what the run writes besides summary.json, curve.csv and cracks.csv";
  s.keys = {
      io::bool_key("vtk", d.vtk, "write ParaView files to DIR/vtk"),
      fkey("vtk_every_axial_strain", d.vtk_every_axial_strain, 0.0, true, 1.0,
           "a VTK frame every this much axial strain"),
      io::bool_key("plots", d.plots, "write PNG plots to DIR/plots (needs gnuplot)"),
      fkey("section_half_thickness_diameters", d.section_half_thickness_diameters, 0.0, true, 10.0,
           "mid-section slab half thickness, mean grain diameters"),
      io::string_key("progress", d.progress, {"auto", "on", "off"},
                     "progress line on stderr (auto: when stderr is a terminal, else every 30 s)"),
      io::bool_key("checkpoints", d.checkpoints,
                   "write checkpoints to DIR/checkpoints (arenite resume DIR continues a run)"),
      io::integer_key(
          "checkpoint_every_steps", static_cast<std::int64_t>(d.checkpoint_every_steps), 0, 1e15,
          "a checkpoint every this many engine steps (0 = about five during the expected loading)"),
      fkey("checkpoint_every_minutes", d.checkpoint_every_minutes, 0.0, false, 1e6,
           "also a checkpoint every this many minutes of wall time (0 = off)"),
      io::integer_key("checkpoints_kept", static_cast<std::int64_t>(d.checkpoints_kept), 1, 1e6,
                      "keep the newest N checkpoints"),
  };
  return s;
}

namespace {

/// The [sample] keys that choose the packing and shape the specimen (the lattice reads
/// them too); every other key of the schema is the builder's alone.
constexpr std::array<std::string_view, 11> kShapeKeys{
    "geometry",     "packing",         "grains",        "seed",
    "diameter_mm",  "height_mm",       "width_mm",      "block_height_mm",
    "thickness_mm", "notch_angle_deg", "notch_depth_mm"};

/// The builder's structure keys (targets, tolerances, clump growth): the keys that only
/// the random packing uses.
std::vector<io::KeySpec> builder_only_sample_keys() {
  std::vector<io::KeySpec> keys;
  for (const auto& k : sample::sample_schema().keys)
    if (std::find(kShapeKeys.begin(), kShapeKeys.end(), k.name) == kShapeKeys.end())
      keys.push_back(k);
  return keys;
}

}  // namespace

io::SectionSpec run_sample_schema() {
  io::SectionSpec s = sample::sample_schema();  // the one [sample] schema of every command
  for (const auto& row : lab_test_types())
    if (row.sample_keys) add_keys(s.keys, row.sample_keys());
  return s;
}

io::Schema run_schema() {
  io::Schema schema;
  schema.sections.push_back(model::material_schema());
  schema.sections.push_back(run_sample_schema());
  schema.sections.push_back(sample::clump_mix_schema());
  schema.sections.push_back(engine::engine_schema());
  schema.sections.push_back(test_schema());
  schema.sections.push_back(output_schema());
  return schema;
}

namespace {
RunInputs inputs_from_config(const io::Config& cfg, const fs::path& file, const fs::path& base);
}  // namespace

RunInputs parse_run_config(const fs::path& file, const std::vector<std::string>& overrides) {
  const io::Config cfg = io::Config::load(file, run_schema(), overrides);
  return inputs_from_config(cfg, file, file.has_parent_path() ? file.parent_path() : fs::path("."));
}

RunInputs parse_run_config_text(const std::string& toml_text, const std::string& source_name,
                                const fs::path& config_file, const fs::path& base_dir,
                                const std::vector<std::string>& overrides) {
  const io::Config cfg =
      io::Config::parse(toml_text, source_name, run_schema(), overrides, base_dir);
  return inputs_from_config(cfg, config_file, base_dir);
}

namespace {
RunInputs inputs_from_config(const io::Config& cfg, const fs::path& file, const fs::path& base) {
  RunInputs in;
  in.config_file = file;
  in.config_base_dir = base;
  in.config_json = cfg.to_json(false);
  in.config_toml = cfg.to_toml();
  if (cfg.has_section("material"))
    in.material = model::material_from_config(cfg.section("material"));
  try {
    in.material.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: [material]: {}", file.string(), e.what()));
  }
  if (cfg.has_section("engine"))
    in.engine = engine::engine_options_from_config(cfg.section("engine"));
  const auto& t = cfg.section("test");
  in.test_type = t.get_string("type");
  in.specimen_dir = t.get_string("specimen_dir");
  in.lab_curve = t.get_string("lab_curve");
  if (!in.lab_curve.empty() && fs::path(in.lab_curve).is_relative())
    in.lab_curve = (base / in.lab_curve).string();
  if (!in.specimen_dir.empty() && fs::path(in.specimen_dir).is_relative())
    in.specimen_dir = (base / in.specimen_dir).string();
  if (!in.lab_curve.empty()) {  // read now: a bad file is bad input, before any output
    const auto tab = io::read_numeric_csv(
        in.lab_curve, {"axial_stress_mpa", "axial_strain", "lateral_strain"}, 3);
    (void)tab;
  }
  if (cfg.has_section("output")) {
    const auto& out = cfg.section("output");
    in.output.vtk = out.get_bool("vtk");
    in.output.vtk_every_axial_strain = out.get_float("vtk_every_axial_strain");
    in.output.plots = out.get_bool("plots");
    in.output.section_half_thickness_diameters = out.get_float("section_half_thickness_diameters");
    in.output.progress = out.get_string("progress");
    in.output.checkpoints = out.get_bool("checkpoints");
    in.output.checkpoint_every_steps =
        static_cast<std::uint64_t>(out.get_int("checkpoint_every_steps"));
    in.output.checkpoint_every_minutes = out.get_float("checkpoint_every_minutes");
    in.output.checkpoints_kept = static_cast<std::size_t>(out.get_int("checkpoints_kept"));
  }
  in.sample_grains = sample::kDefaultGrains;
  if (cfg.has_section("sample")) {
    const auto& sm = cfg.section("sample");
    in.sample_grains = static_cast<std::size_t>(sm.get_int("grains"));
    in.sample_diameter_m = sm.get_float("diameter_mm") * 1e-3;
    in.sample_height_m = sm.get_float("height_mm") * 1e-3;
    in.sample_seed = static_cast<std::uint64_t>(sm.get_int("seed"));
    in.sample_packing = sm.get_string("packing");
    if (in.sample_packing == "lattice") {
      // the builder's keys would be ignored: refuse them when set to anything but their default
      // (a checkpoint's effective config lists every key with its value, defaults included)
      const auto differs_from_default = [&sm](const io::KeySpec& k) {
        if (!sm.given(k.name)) return false;
        if (const auto* d = std::get_if<double>(&k.default_value))
          return sm.get_float(k.name) != *d;
        if (const auto* i = std::get_if<std::int64_t>(&k.default_value))
          return sm.get_int(k.name) != *i;
        if (const auto* t = std::get_if<std::string>(&k.default_value))
          return sm.get_string(k.name) != *t;
        return true;  // no default: given means set
      };
      for (const auto& k : builder_only_sample_keys()) {
        if (differs_from_default(k))
          throw InputError(fmt::format(
              "{}: sample.{} applies to the builder's random packing only, but sample.packing = "
              "\"lattice\" (remove the key or set packing = \"random\")",
              sm.origin(k.name), k.name));
      }
      const auto& mix =
          cfg.has_section("sample.clump_mix") ? &cfg.section("sample.clump_mix") : nullptr;
      bool mix_set = false;
      for (const auto& t : sample::clump_mix_schema().keys)
        mix_set = mix_set || (mix && mix->get_float(t.name) != 0.0);
      if (mix_set)
        throw InputError(
            fmt::format("{}: [sample.clump_mix] applies to the builder's random packing only, but "
                        "sample.packing = \"lattice\"",
                        file.string()));
    } else {
      sample::read_structure_options(cfg, in.material, in.builder);
      in.builder.geometry = std::make_shared<sample::CylinderSpecimen>(
          sample::CylinderDimensions{in.sample_diameter_m, in.sample_height_m});
    }
  } else {
    in.builder.grains = in.sample_grains;
    in.builder.seed = in.sample_seed;
    in.builder.target_porosity = in.material.porosity;
    in.builder.target_coordination_number = in.material.coordination_number;
    in.builder.radius_ratio = in.material.radius_ratio;
  }
  const LabTestType* row = find_lab_test(in.test_type);
  if (!row)  // the schema allows registered words only: a row removed since the check
    throw InputError(fmt::format("{}: test.type = \"{}\" is not a registered lab test",
                                 t.origin("type"), in.test_type));
  if (cfg.has_section("sample") && cfg.section("sample").given("geometry") &&
      !row->specimen_geometry.empty() &&
      cfg.section("sample").get_string("geometry") != row->specimen_geometry) {
    const auto& sm = cfg.section("sample");
    throw InputError(fmt::format(
        "{}: sample.geometry = \"{}\", but test.type = \"{}\" loads a {} (remove the key or "
        "set it to \"{}\")",
        sm.origin("geometry"), sm.get_string("geometry"), in.test_type, row->specimen_geometry,
        row->specimen_geometry));
  }
  in.lab_test = row->parse(cfg, in);
  return in;
}
}  // namespace

sample::Specimen build_random_specimen(const sample::SampleOptions& options,
                                       const model::Material& material) {
  fmt::print(
      stderr,
      "[sample] building {} grains ({}), porosity {:.3f}, coordination number {:.2f}, seed {}\n",
      options.grains, options.geometry->describe(), options.target_porosity,
      options.target_coordination_number, options.seed);
  std::fflush(stderr);
  auto spec = sample::build_specimen(options, material, [](const std::string& line) {
    fmt::print(stderr, "[sample] {}\n", line);
    std::fflush(stderr);
  });
  fmt::print(stderr,
             "[sample] built: {} grains, {} spheres, {} bonds, porosity {:.4f}, coordination "
             "number {:.3f} in {:.1f} s\n",
             spec.stats.grains, spec.stats.spheres, spec.stats.bonds, spec.stats.porosity,
             spec.stats.coordination_number, spec.stats.build_wall_s);
  return spec;
}

sample::Specimen make_specimen(const RunInputs& in) {
  return in.lab_test->make_specimen(in);
}

}  // namespace arenite::lab_tests
