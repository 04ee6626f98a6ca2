// sample/sample_config.cpp — [sample] keys (units in the names), ranges and defaults.
#include "arenite/sample/sample_config.hpp"

#include <fmt/format.h>

#include <cmath>

#include "arenite/io/errors.hpp"
#include "arenite/model/clump_shape.hpp"

namespace arenite::sample {

namespace {

// Shorthand over the io builders for this section's numeric keys.
io::KeySpec num(const char* name, double def, double lo, bool lo_ex, double hi, bool hi_ex,
                const char* desc, bool integer = false, bool with_default = true) {
  if (integer) return io::integer_key(name, static_cast<std::int64_t>(def), lo, hi, desc);
  return io::float_key(name, with_default ? std::optional<double>(def) : std::nullopt, lo, lo_ex,
                       hi, hi_ex, desc);
}

}  // namespace

const char* to_string(Cementation c) {
  return c == Cementation::Overlap ? "overlap" : "overgrowth";
}
const char* to_string(BondRadiusRule r) {
  return r == BondRadiusRule::Neck ? "neck" : "smaller_sphere";
}

io::SectionSpec sample_schema() {
  const SampleOptions d;
  const CylinderDimensions cyl;
  const VNotchBlockDimensions vn;
  const BrazilianDiscDimensions bd;
  io::SectionSpec s;
  s.name = "sample";
  s.description = "the virtual specimen: geometry, resolution, structure targets";
  io::KeySpec geom;
  geom.name = "geometry";
  geom.type = io::ValueType::String;
  geom.allowed = {"cylinder", "vnotch", "brazilian"};  // no default: the test's own shape
  geom.description =
      "specimen shape (arenite sample: cylinder when not given; arenite run: the lab test's "
      "own, cylinder for ucs and triaxial, vnotch for vnotch)";
  s.keys.push_back(geom);
  {
    io::KeySpec k;
    k.name = "packing";
    k.type = io::ValueType::String;
    k.default_value = std::string("random");
    k.allowed = {"random", "lattice"};
    k.description =
        "random: the specimen builder (docs/specimen.md: jammed clumps grown to the target "
        "porosity and coordination); lattice: the FCC development specimen of arenite run "
        "(porosity about 0.50, fast, for tests)";
    s.keys.push_back(k);
  }
  s.keys.push_back(num("diameter_mm", cyl.diameter_m * 1e3, 0, true, 1e4, false,
                       "cylinder or disc diameter, mm (cylinder default 38, disc 38)"));
  s.keys.push_back(num("height_mm", cyl.height_m * 1e3, 0, true, 1e4, false,
                       "cylinder height, mm (default 90)"));
  s.keys.push_back(
      num("width_mm", vn.width_m * 1e3, 0, true, 1e4, false, "V-notch block width, mm"));
  s.keys.push_back(
      num("block_height_mm", vn.height_m * 1e3, 0, true, 1e4, false, "V-notch block height, mm"));
  s.keys.push_back(num("thickness_mm", vn.thickness_m * 1e3, 0, true, 1e4, false,
                       "V-notch block thickness, mm (disc: thickness_mm too, default 19)", false,
                       false));
  s.keys.push_back(num("notch_angle_deg", vn.notch_angle_deg, 0, true, 180, true,
                       "V-notch opening angle, degrees (paper: 50)"));
  s.keys.push_back(
      num("notch_depth_mm", vn.notch_depth_m * 1e3, 0, true, 1e4, false, "V-notch depth, mm"));
  (void)bd;
  s.keys.push_back(num("grains", static_cast<double>(kDefaultGrains), 50, false, 1e8, false,
                       "target number of grains (resolution; the builder upscales)", true));
  s.keys.push_back(num("target_porosity", 0.22, 0, true, 1, true,
                       "target porosity, fraction (default: the material's)", false, false));
  s.keys.push_back(num("target_coordination_number", 9.0, 0, true, 14, false,
                       "target bonded contacts per grain (default: the material's)", false, false));
  s.keys.push_back(num("porosity_tolerance", d.porosity_tolerance, 0, true, 0.1, false,
                       "allowed |achieved - target| porosity, absolute"));
  s.keys.push_back(num("coordination_tolerance", d.coordination_tolerance, 0, true, 3, false,
                       "allowed |achieved - target| coordination number"));
  s.keys.push_back(num("seed", static_cast<double>(kDefaultSeed), 0, false, 9.2e18, false,
                       "random seed (placement, sizes, orientations, strengths)", true));
  s.keys.push_back(num(
      "radius_ratio", 1.66, 1, false, 10, false,
      "grain radius ratio: largest / smallest equivalent-volume radius (default: the material's)",
      false, false));
  s.keys.push_back(io::string_key(
      "cementation", std::string(to_string(d.cementation)), {"overlap", "overgrowth"},
      "how the jammed grains reach the porosity: overlap (spheres inflated into their "
      "neighbours, the overlaps are the cement, contacts force-free from their reference "
      "overlaps) or overgrowth (members grown into the pores: a diagnostic, the grains "
      "interlock)"));
  s.keys.push_back(num("bond_installation_gap_fraction", d.bond_installation_gap_fraction, 0, false,
                       0.5, false,
                       "overlap: grain pairs within this gap are bonded besides the overlapping "
                       "ones, fraction of the mean sphere radius"));
  s.keys.push_back(io::string_key(
      "bond_radius", std::string(to_string(d.bond_radius)), {"smaller_sphere", "neck"},
      "overlap: bond radius = bond_radius_multiplier x (the smaller sphere's radius, or the "
      "neck radius of the overlap lens; neck bonds only overlapping pairs)"));
  s.keys.push_back(num("max_spheres_per_grain", d.max_spheres_per_grain, 1, false, 24, false,
                       "overgrowth: most overlapping spheres a grain may grow to", true));
  s.keys.push_back(num("min_member_radius_fraction", d.min_member_radius_fraction, 0.2, false, 1,
                       false, "overgrowth: smallest overgrowth sphere / smallest packed sphere"));
  s.keys.push_back(num("overgrowth_clearance_fraction", d.overgrowth_clearance_fraction, 0, false,
                       0.2, false,
                       "overgrowth: gap an overgrowth sphere leaves to other grains, fraction "
                       "of the mean packed sphere radius"));
  s.keys.push_back(num("member_reach", d.member_reach, 0, false, 0.95, false,
                       "overgrowth: how far (x member radius) a member centre may lie outside "
                       "the grain's first sphere"));
  s.keys.push_back(
      num("max_gap_fraction", d.max_gap_fraction, 0, false, 1, false,
          "overgrowth: largest bond gap tolerance, fraction of the mean sphere radius"));
  s.keys.push_back(io::string_key(
      "clump_mix", std::string("auto"), {"auto", "table"},
      "auto: the builder grows clumps to reach the targets; table: use [sample.clump_mix]"));
  return s;
}

io::SectionSpec clump_mix_schema() {
  io::SectionSpec s;
  s.name = "sample.clump_mix";
  s.description =
      "fractions of the grains per clump shape (used when sample.clump_mix = \"table\")";
  for (const auto& t : model::clump_library()) {
    io::KeySpec k = num(t.name.c_str(), 0.0, 0, false, 1, false, "fraction of the grains");
    s.keys.push_back(k);
  }
  return s;
}

io::Schema sample_config_schema() {
  io::Schema sc;
  sc.sections.push_back(sample_schema());
  sc.sections.push_back(clump_mix_schema());
  return sc;
}

void read_structure_options(const io::Config& config, const model::Material& m, SampleOptions& o) {
  const auto& s = config.section("sample");
  o.grains = static_cast<std::size_t>(s.get_int("grains"));
  o.target_porosity = s.has("target_porosity") ? s.get_float("target_porosity") : m.porosity;
  o.target_coordination_number = s.has("target_coordination_number")
                                     ? s.get_float("target_coordination_number")
                                     : m.coordination_number;
  o.porosity_tolerance = s.get_float("porosity_tolerance");
  o.coordination_tolerance = s.get_float("coordination_tolerance");
  o.seed = static_cast<std::uint64_t>(s.get_int("seed"));
  o.radius_ratio = s.has("radius_ratio") ? s.get_float("radius_ratio") : m.radius_ratio;
  o.max_spheres_per_grain = static_cast<int>(s.get_int("max_spheres_per_grain"));
  o.max_gap_fraction = s.get_float("max_gap_fraction");
  o.min_member_radius_fraction = s.get_float("min_member_radius_fraction");
  o.member_reach = s.get_float("member_reach");
  o.overgrowth_clearance_fraction = s.get_float("overgrowth_clearance_fraction");
  o.auto_clump_mix = s.get_string("clump_mix") == "auto";
  o.cementation =
      s.get_string("cementation") == "overlap" ? Cementation::Overlap : Cementation::Overgrowth;
  o.bond_installation_gap_fraction = s.get_float("bond_installation_gap_fraction");
  o.bond_radius =
      s.get_string("bond_radius") == "neck" ? BondRadiusRule::Neck : BondRadiusRule::SmallerSphere;
  if (!o.auto_clump_mix) {
    if (!config.has_section("sample.clump_mix")) {
      throw InputError(
          "[sample] clump_mix = \"table\" needs a [sample.clump_mix] table of fractions");
    }
    const auto& t = config.section("sample.clump_mix");
    o.clump_mix.clear();
    double sum = 0.0;
    for (const auto& tpl : model::clump_library()) {
      const double f = t.get_float(tpl.name);
      if (f > 0) o.clump_mix.push_back({tpl.name, f});
      sum += f;
    }
    if (std::fabs(sum - 1.0) > 1e-6) {
      throw InputError("[sample.clump_mix]: the fractions sum to " + std::to_string(sum) +
                       ", they must sum to 1");
    }
  }
}

SampleOptions sample_options_from_config(const io::Config& config, const model::Material& m) {
  SampleOptions o;
  const auto& s = config.section("sample");
  if (s.get_string("packing") != "random")
    throw InputError(fmt::format(
        "{}: sample.packing = \"{}\": arenite sample builds the random packing only (the lattice "
        "is arenite run's development specimen)",
        s.origin("packing"), s.get_string("packing")));
  const std::string g = s.has("geometry") ? s.get_string("geometry") : std::string("cylinder");
  if (g == "cylinder") {
    o.geometry = std::make_shared<CylinderSpecimen>(
        CylinderDimensions{s.get_float("diameter_mm") * 1e-3, s.get_float("height_mm") * 1e-3});
  } else if (g == "vnotch") {
    VNotchBlockDimensions d;
    d.width_m = s.get_float("width_mm") * 1e-3;
    d.height_m = s.get_float("block_height_mm") * 1e-3;
    if (s.has("thickness_mm")) d.thickness_m = s.get_float("thickness_mm") * 1e-3;
    d.notch_angle_deg = s.get_float("notch_angle_deg");
    d.notch_depth_m = s.get_float("notch_depth_mm") * 1e-3;
    try {
      o.geometry = std::make_shared<VNotchBlock>(d);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("[sample] V-notch block: ") + e.what());
    }
  } else {
    BrazilianDiscDimensions d;
    d.diameter_m = s.given("diameter_mm") ? s.get_float("diameter_mm") * 1e-3 : d.diameter_m;
    if (s.has("thickness_mm")) d.thickness_m = s.get_float("thickness_mm") * 1e-3;
    o.geometry = std::make_shared<BrazilianDisc>(d);
  }
  read_structure_options(config, m, o);
  return o;
}

}  // namespace arenite::sample
