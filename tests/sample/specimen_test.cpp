// tests/sample/specimen_test.cpp — the Specimen hand-over: make_simulation turns deviates
// into strengths with the material's mean and SD, save → load is bitwise, and corrupt,
// truncated, foreign or wrong-version specimen.bin files are refused with InputError
// naming the file.
#include "arenite/sample/specimen.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "arenite/io/errors.hpp"
#include "arenite/model/clump_shape.hpp"

namespace arenite::sample {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("arenite_specimen_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Three grains in a row along x (a sphere, a doublet, a sphere), two bonds.
Specimen small_specimen() {
  Specimen sp;
  sp.geometry = std::make_shared<CylinderSpecimen>(CylinderDimensions{0.01, 0.02});
  sp.material = model::Material::niger_delta_sandstone();
  const double rho = sp.material.grain_density_kg_m3;
  sp.grains.push_back(engine::sphere_grain(Vec3(-0.002, 0, 0.01), 0.001, rho));
  const auto d = model::clump_template("doublet").scaled(0.001);
  engine::GrainSpec g;
  g.position = Vec3(0.0, 0, 0.01);
  g.orientation = Quat(Eigen::AngleAxisd(0.3, Vec3(0, 0, 1)));
  g.mass = rho * d.volume;
  g.principal_inertia = rho * d.principal_moments_per_density;
  for (const auto& s : d.spheres) g.spheres.push_back({s.centre, s.radius});
  sp.grains.push_back(g);
  sp.grains.push_back(engine::sphere_grain(Vec3(0.002, 0, 0.01), 0.0011, rho));
  sp.bonds.push_back({0, 1, 1.5, -0.5});
  sp.bonds.push_back({2, 3, -20.0, 0.25});  // far tail: strength would be negative
  sp.stats.grains = 3;
  sp.stats.spheres = 4;
  sp.stats.bonds = 2;
  sp.stats.porosity = 0.9123456789;
  sp.stats.coordination_number = 4.0 / 3.0;
  sp.stats.radius_ratio = 1.1;
  sp.stats.seed = 77;
  sp.stats.clump_mix = {{"sphere", 2.0 / 3.0}, {"doublet", 1.0 / 3.0}};
  sp.stats.notes = {"hand made", "for the round trip"};
  return sp;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_all(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

TEST(Specimen, MakeSimulationUsesTheMaterialsStrengthMeanAndSd) {
  const Specimen sp = small_specimen();
  model::Material m = sp.material;
  m.bond_normal_strength_mean_pa = 100e6;
  m.bond_normal_strength_sd_pa = 8e6;
  m.bond_shear_strength_mean_pa = 50e6;
  m.bond_shear_strength_sd_pa = 4e6;
  const auto sim = sp.make_simulation(m, {});
  ASSERT_EQ(sim.grain_count(), 3u);
  ASSERT_EQ(sim.sphere_count(), 4u);
  ASSERT_EQ(sim.bond_count(), 2u);
  EXPECT_DOUBLE_EQ(sim.bond(0).normal_strength_pa, 100e6 + 8e6 * 1.5);
  EXPECT_DOUBLE_EQ(sim.bond(0).shear_strength_pa, 50e6 - 4e6 * 0.5);
  EXPECT_DOUBLE_EQ(sim.bond(1).normal_strength_pa, 0.01 * 100e6);  // clipped, stays > 0
  EXPECT_DOUBLE_EQ(sim.bond(1).shear_strength_pa, 50e6 + 4e6 * 0.25);
  EXPECT_EQ(sim.bond(1).sphere_a, 2u);
  EXPECT_EQ(sim.bond(1).sphere_b, 3u);
  EXPECT_DOUBLE_EQ(sim.material().stiffness_ratio, m.stiffness_ratio);
  // the same specimen with another material: strengths follow that material
  const auto sim2 = sp.make_simulation(sp.material, {});
  EXPECT_DOUBLE_EQ(sim2.bond(0).normal_strength_pa, 120e6 + 10e6 * 1.5);
}

TEST(Specimen, SaveLoadRoundTripIsBitwise) {
  const fs::path dir = scratch("roundtrip");
  const Specimen sp = small_specimen();
  save_specimen(sp, dir);
  ASSERT_TRUE(fs::exists(dir / "specimen.bin"));
  ASSERT_TRUE(fs::exists(dir / "specimen.json"));
  const Specimen back = load_specimen(dir);
  ASSERT_EQ(back.grains.size(), sp.grains.size());
  for (std::size_t i = 0; i < sp.grains.size(); ++i) {
    const auto &a = sp.grains[i], &b = back.grains[i];
    EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), sizeof(double) * 3), 0);
    EXPECT_EQ(a.orientation.coeffs(), b.orientation.coeffs());
    EXPECT_EQ(a.mass, b.mass);
    EXPECT_EQ(a.principal_inertia, b.principal_inertia);
    ASSERT_EQ(a.spheres.size(), b.spheres.size());
    for (std::size_t k = 0; k < a.spheres.size(); ++k) {
      EXPECT_EQ(a.spheres[k].offset, b.spheres[k].offset);
      EXPECT_EQ(a.spheres[k].radius, b.spheres[k].radius);
    }
  }
  ASSERT_EQ(back.bonds.size(), 2u);
  EXPECT_EQ(back.bonds[1].sphere_a, 2u);
  EXPECT_EQ(back.bonds[1].normal_strength_deviate, -20.0);
  EXPECT_EQ(back.stats.porosity, sp.stats.porosity);
  EXPECT_EQ(back.stats.coordination_number, sp.stats.coordination_number);
  EXPECT_EQ(back.stats.clump_mix, sp.stats.clump_mix);
  EXPECT_EQ(back.stats.notes, sp.stats.notes);
  EXPECT_EQ(back.stats.seed, 77u);
  EXPECT_EQ(back.material.name, sp.material.name);
  EXPECT_EQ(back.material.bond_normal_strength_sd_pa, sp.material.bond_normal_strength_sd_pa);
  ASSERT_TRUE(back.geometry);
  EXPECT_EQ(back.geometry->kind(), "cylinder");
  EXPECT_EQ(back.geometry->volume_m3(), sp.geometry->volume_m3());
  // saving what was loaded reproduces the file byte for byte
  const fs::path dir2 = scratch("roundtrip2");
  save_specimen(back, dir2);
  EXPECT_EQ(read_all(dir / "specimen.bin"), read_all(dir2 / "specimen.bin"));
  // the summary has the promised keys
  const auto j = nlohmann::json::parse(read_all(dir / "specimen.json"));
  for (const char* k :
       {"grains", "spheres", "bonds", "porosity", "coordination_number", "radius_ratio",
        "radius_ratio_quantity", "sphere_radius_ratio", "build_wall_s", "upscaling_factor",
        "clump_mix", "grain_size_histogram", "seed"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["grains"], 3);
}

// The paper's grain radius ratio on a hand-computable arrangement: a sphere of 0.9 mm, two
// 1 mm spheres at 1 mm (union 8π/3 − 5π/12 = 9π/4 mm³, r_eq = (27/16)^(1/3) = 1.19055 mm)
// and three pairwise touching 1 mm spheres (union 4π mm³, r_eq = 3^(1/3) = 1.44225 mm):
// grain ratio 3^(1/3)/0.9 = 1.60250, where the spheres alone span 1/0.9 = 1.111.
TEST(Specimen, GrainRadiusRatioOfAHandComputableArrangement) {
  const double mm = 1e-3;
  const std::vector<std::vector<model::MemberSphere>> grains = {
      {{Vec3(0, 0, 0), 0.9 * mm}},
      {{Vec3(0, 0, 0), mm}, {Vec3(mm, 0, 0), mm}},
      {{Vec3(0, 0, 0), mm}, {Vec3(2 * mm, 0, 0), mm}, {Vec3(mm, std::sqrt(3.0) * mm, 0), mm}}};
  std::vector<double> v;
  for (const auto& g : grains) v.push_back(model::union_mass_properties(g, 1e-4).volume);
  EXPECT_NEAR(v[0], 4.0 / 3.0 * M_PI * std::pow(0.9 * mm, 3), 1e-12 * v[0]);
  EXPECT_NEAR(v[1], 9.0 * M_PI / 4.0 * mm * mm * mm, 1e-9 * v[1]);
  EXPECT_NEAR(v[2], 4.0 * M_PI * mm * mm * mm, 1e-3 * v[2]);
  EXPECT_NEAR(grain_radius_ratio(v), std::cbrt(3.0) / 0.9, 1e-3);
  EXPECT_NEAR(grain_radius_ratio({v[0], v[1]}), std::cbrt(27.0 / 16.0) / 0.9, 1e-9);
  EXPECT_DOUBLE_EQ(grain_radius_ratio({v[1]}), 1.0);
  EXPECT_EQ(grain_radius_ratio({}), 0.0);
  EXPECT_THROW(grain_radius_ratio({v[0], 0.0}), std::invalid_argument);
  // specimen.json: radius_ratio is the stats' grain ratio, sphere_radius_ratio is over
  // the member spheres (small_specimen: spheres 1 mm and 1.1 mm, the doublet's members
  // 0.83995 mm; its grains' equivalent radii 1, 1, 1.1 mm)
  Specimen sp = small_specimen();
  std::vector<double> sv;
  for (const auto& g : sp.grains) sv.push_back(g.mass / sp.material.grain_density_kg_m3);
  EXPECT_NEAR(grain_radius_ratio(sv), 1.1, 1e-4);
  sp.stats.radius_ratio = grain_radius_ratio(sv);
  sp.stats.packed_sphere_radius_ratio = 1.25;
  const auto j = sp.summary_json();
  EXPECT_DOUBLE_EQ(j.at("radius_ratio").get<double>(), sp.stats.radius_ratio);
  EXPECT_NEAR(j.at("sphere_radius_ratio").get<double>(), 1.1 / 0.83995, 1e-4);
  EXPECT_DOUBLE_EQ(j.at("packed_sphere_radius_ratio").get<double>(), 1.25);
  EXPECT_FALSE(small_specimen().summary_json().contains("packed_sphere_radius_ratio"));
}

/// The payload of `sp` saved by this build, taken back to format version 3 (before the
/// bond friction angle and moment contribution factor), 2 (before each bond's radius and
/// the cementation record and skeleton check as well) or 1 (before the sphere ratios as
/// well), with its header and checksum.
std::string older_version_file(const Specimen& sp, const fs::path& dir, std::uint32_t version) {
  save_specimen(sp, dir);
  const std::string v3 = read_all(dir / "specimen.bin");
  constexpr std::size_t header = 8 + 4 + 8;
  std::uint64_t length = 0;
  std::memcpy(&length, v3.data() + 12, 8);
  std::string payload = v3.substr(header, length);
  // version 4's two material doubles: after the name (u64 length, bytes), at their places
  // in the field list
  {
    std::string name_record(8, '\0');
    const std::uint64_t name_size = sp.material.name.size();
    std::memcpy(name_record.data(), &name_size, 8);
    name_record += sp.material.name;
    const std::size_t fields_start = payload.find(name_record) + name_record.size();
    std::size_t index = 0;
    for (const auto& f : model::material_fields()) {
      if (f.field == &model::Material::bond_friction_angle_rad) break;
      ++index;
    }
    EXPECT_EQ(model::material_fields()[index + 1].field,
              &model::Material::bond_moment_contribution);
    payload.erase(fields_start + 8 * index, 16);
  }
  if (version == 3) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (unsigned char ch : payload) h = (h ^ ch) * 0x100000001b3ULL;
    length = payload.size();
    std::string out = v3.substr(0, 8);
    out.append(reinterpret_cast<const char*>(&version), 4);
    out.append(reinterpret_cast<const char*>(&length), 8);
    out += payload;
    out.append(reinterpret_cast<const char*>(&h), 8);
    return out;
  }
  // version 3's trailing block: cementation (method, flag, pairs, rule, 9 doubles) and the
  // skeleton check (flag, grains, flag, 5 doubles)
  const auto& c = sp.stats.cementation;
  const std::size_t v3_tail =
      8 + c.method.size() + 4 + 8 + 8 + c.bond_radius.size() + 9 * 8 + 4 + 8 + 4 + 5 * 8;
  payload.erase(payload.size() - v3_tail);
  // the stats before it: counts, 10 doubles, seed, clump mix, notes
  std::size_t after_doubles = 8 + 8 + 8;  // seed, mix count, note count
  for (const auto& [k, f] : sp.stats.clump_mix) after_doubles += 8 + k.size() + 8;
  for (const auto& n : sp.stats.notes) after_doubles += 8 + n.size();
  const std::size_t stats = 3 * 8 + 10 * 8 + after_doubles;
  // each bond's radius: the last 8 of its 32 bytes
  const std::size_t bonds_start = payload.size() - stats - 32 * sp.bonds.size();
  for (std::size_t i = sp.bonds.size(); i-- > 0;) payload.erase(bonds_start + 32 * i + 24, 8);
  if (version == 1) payload.erase(payload.size() - after_doubles - 16, 16);  // the v2 doubles
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char ch : payload) h = (h ^ ch) * 0x100000001b3ULL;
  length = payload.size();
  std::string out = v3.substr(0, 8);
  out.append(reinterpret_cast<const char*>(&version), 4);
  out.append(reinterpret_cast<const char*>(&length), 8);
  out += payload;
  out.append(reinterpret_cast<const char*>(&h), 8);
  return out;
}

// A version-3 file (before the bond friction angle and moment contribution factor) is
// read with their defaults, φ̄ = 0 and β̄ = 1; the rest of the material as saved.
TEST(Specimen, ReadsVersionThreeFilesWithTheBondOptionsOff) {
  Specimen sp = small_specimen();
  sp.material.bond_friction_angle_rad = 0.5;
  sp.material.bond_moment_contribution = 0.25;
  sp.material.bond_shear_strength_sd_pa = 4e6;
  const fs::path dir = scratch("version3");
  write_all(dir / "specimen.bin", older_version_file(sp, dir, 3));
  const Specimen back = load_specimen(dir);
  EXPECT_EQ(back.material.bond_friction_angle_rad, 0.0);
  EXPECT_EQ(back.material.bond_moment_contribution, 1.0);
  EXPECT_EQ(back.material.bond_shear_strength_sd_pa, 4e6);
  EXPECT_EQ(back.material.bulk_density_kg_m3, sp.material.bulk_density_kg_m3);
  EXPECT_EQ(back.bonds.size(), sp.bonds.size());
}

// A version-1 file (before the grain ratio: no sphere ratios in the stats, radius_ratio
// over all spheres) is still read: its radius_ratio becomes sphere_radius_ratio and
// radius_ratio is the grains' equivalent-radius ratio from their masses.
TEST(Specimen, ReadsVersionOneFiles) {
  Specimen sp = small_specimen();
  sp.stats.radius_ratio = 1.5;  // what version 1 stored: the ratio over all spheres
  const fs::path dir = scratch("version1");
  write_all(dir / "specimen.bin", older_version_file(sp, dir, 1));
  const Specimen back = load_specimen(dir);
  EXPECT_DOUBLE_EQ(back.stats.sphere_radius_ratio, 1.5);
  EXPECT_NEAR(back.stats.radius_ratio, 1.1, 1e-4);  // equivalent radii 1, 1, 1.1 mm
  EXPECT_EQ(back.stats.packed_sphere_radius_ratio, 0.0);
  EXPECT_EQ(back.grains.size(), sp.grains.size());
  EXPECT_EQ(back.stats.notes, sp.stats.notes);
  EXPECT_EQ(back.stats.cementation.method, "overgrowth");
}

// A version-2 file (before the overlap cementation) is read as an overgrowth specimen: no
// reference overlaps, every bond with the engine's λ̄·min(Ra, Rb), no skeleton check.
TEST(Specimen, ReadsVersionTwoFilesAsOvergrowthSpecimens) {
  Specimen sp = small_specimen();
  sp.stats.cementation.method = "overlap";
  sp.stats.cementation.reference_overlaps = true;
  sp.bonds[0].radius_m = 0.4e-3;
  sp.stats.sphere_radius_ratio = 1.25;
  const fs::path dir = scratch("version2");
  write_all(dir / "specimen.bin", older_version_file(sp, dir, 2));
  const Specimen back = load_specimen(dir);
  EXPECT_EQ(back.stats.cementation.method, "overgrowth");
  EXPECT_FALSE(back.stats.cementation.reference_overlaps);
  EXPECT_FALSE(back.stats.skeleton.done);
  ASSERT_EQ(back.bonds.size(), 2u);
  EXPECT_EQ(back.bonds[0].radius_m, 0.0);
  EXPECT_EQ(back.bonds[1].normal_strength_deviate, -20.0);
  EXPECT_DOUBLE_EQ(back.stats.sphere_radius_ratio, 1.25);
}

TEST(Specimen, OtherGeometriesRoundTrip) {
  for (int kind = 0; kind < 3; ++kind) {
    Specimen sp = small_specimen();
    if (kind == 0) sp.geometry = std::make_shared<VNotchBlock>();
    if (kind == 1) sp.geometry = std::make_shared<BrazilianDisc>();
    if (kind == 2) sp.geometry = std::make_shared<CuboidSpecimen>();
    const fs::path dir = scratch("geom" + std::to_string(kind));
    save_specimen(sp, dir);
    const Specimen back = load_specimen(dir);
    EXPECT_EQ(back.geometry->describe(), sp.geometry->describe());
    EXPECT_EQ(back.geometry->volume_m3(), sp.geometry->volume_m3());
  }
}

void expect_refused(const fs::path& dir, const std::string& fragment) {
  try {
    load_specimen(dir);
    FAIL() << "loaded a bad file, expected: " << fragment;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find((dir / "specimen.bin").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

TEST(Specimen, CorruptTruncatedForeignAndMissingFilesAreRefused) {
  const fs::path dir = scratch("bad");
  save_specimen(small_specimen(), dir);
  const std::string good = read_all(dir / "specimen.bin");

  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x10);
  write_all(dir / "specimen.bin", flipped);
  expect_refused(dir, "checksum");

  for (std::size_t cut : {good.size() - 1, good.size() / 2, std::size_t{12}, std::size_t{3}}) {
    write_all(dir / "specimen.bin", good.substr(0, cut));
    expect_refused(dir, cut < 8 ? "magic" : "truncated");
  }

  write_all(dir / "specimen.bin", "solid 1\nfacet normal 0 0 1\n" + std::string(100, 'x'));
  expect_refused(dir, "magic");

  std::string version = good;
  version[8] = 9;
  write_all(dir / "specimen.bin", version);
  expect_refused(dir, "version 9");

  fs::remove(dir / "specimen.bin");
  expect_refused(dir, "cannot open");
}

}  // namespace
}  // namespace arenite::sample
