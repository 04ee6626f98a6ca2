// sample/specimen.cpp — see specimen.hpp. make_simulation, the summary JSON and the
// specimen.bin format:
//   bytes 0..7   magic "ARNSPEC\0"
//   bytes 8..11  format version (uint32, little-endian)
//   bytes 12..19 payload length in bytes (uint64)
//   payload      geometry, material, grains, bonds, stats (little-endian doubles/ints)
//   last 8 bytes FNV-1a 64-bit hash of the payload
// Every read is bounds-checked; a file that fails any check is refused with an
// InputError naming the file and the defect.
#include "arenite/sample/specimen.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "arenite/io/atomic_file.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/io/input_file.hpp"
#include "arenite/sample/structure.hpp"

namespace arenite::sample {

namespace {

constexpr char kMagic[8] = {'A', 'R', 'N', 'S', 'P', 'E', 'C', '\0'};
// version 2 adds sphere_radius_ratio and packed_sphere_radius_ratio to the stats and makes
// radius_ratio the grain (equivalent-radius) ratio; version 3 adds each bond's radius and
// the cementation record (method, reference overlaps, inflation, bond radii); versions 1
// and 2 are still read (as overgrowth specimens: no reference overlaps, R̄ = λ̄·min);
// version 4 adds the material's bond friction angle and moment contribution factor
// (older files read them as their defaults, 0 and 1).
constexpr std::uint32_t kFormatVersion = 4;
constexpr std::uint64_t kMaxCount = 1ULL << 32;  // sanity bound on element counts

static_assert(std::endian::native == std::endian::little,
              "specimen.bin is written little-endian; add byte swapping for this platform");

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void f64(double v) { pod(v); }
  void u64(std::uint64_t v) { pod(v); }
  void u32(std::uint32_t v) { pod(v); }
  void str(const std::string& s) {
    u64(s.size());
    out_.append(s);
  }
  void vec3(const Vec3& v) {
    f64(v.x());
    f64(v.y());
    f64(v.z());
  }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& data, std::size_t begin, std::size_t end, std::string file)
      : d_(data), pos_(begin), end_(end), file_(std::move(file)) {}
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  double f64() {
    const double v = pod<double>();
    if (!std::isfinite(v)) fail("a non-finite number");
    return v;
  }
  std::uint64_t u64() { return pod<std::uint64_t>(); }
  std::uint32_t u32() { return pod<std::uint32_t>(); }
  std::uint64_t count(const char* what) {
    const std::uint64_t n = u64();
    if (n > kMaxCount || n > end_ - pos_) fail(fmt::format("an impossible {} count {}", what, n));
    return n;
  }
  std::string str() {
    const std::uint64_t n = count("string length");
    need(n);
    std::string s = d_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  Vec3 vec3() {
    const double x = f64(), y = f64(), z = f64();
    return {x, y, z};
  }
  bool at_end() const { return pos_ == end_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(
        fmt::format("{}: not a valid specimen file: {} at payload byte {}", file_, what, pos_));
  }

 private:
  void need(std::size_t n) const {
    if (n > end_ - pos_) fail("payload ends early (truncated)");
  }
  const std::string& d_;
  std::size_t pos_, end_;
  std::string file_;
};

// Material fields in model::material_fields() order (the name first). Adding a field to
// Material changes this layout: bump kFormatVersion. A file of an older version has no
// bond friction angle and moment contribution factor (version 4): they keep their defaults.
template <class F>
void for_each_material_field(model::Material& m, F&& f, std::uint32_t version = kFormatVersion) {
  for (const auto& field : model::material_fields()) {
    if (version < 4 && (field.field == &model::Material::bond_friction_angle_rad ||
                        field.field == &model::Material::bond_moment_contribution))
      continue;
    f(m.*field.field);
  }
}

void write_geometry(Writer& w, const SpecimenGeometry& g) {
  w.str(g.kind());
  if (const auto* c = dynamic_cast<const CylinderSpecimen*>(&g)) {
    w.f64(c->dimensions().diameter_m);
    w.f64(c->dimensions().height_m);
  } else if (const auto* b = dynamic_cast<const CuboidSpecimen*>(&g)) {
    w.f64(b->dimensions().width_m);
    w.f64(b->dimensions().thickness_m);
    w.f64(b->dimensions().height_m);
  } else if (const auto* v = dynamic_cast<const VNotchBlock*>(&g)) {
    w.f64(v->dimensions().width_m);
    w.f64(v->dimensions().height_m);
    w.f64(v->dimensions().thickness_m);
    w.f64(v->dimensions().notch_angle_deg);
    w.f64(v->dimensions().notch_depth_m);
  } else if (const auto* d = dynamic_cast<const BrazilianDisc*>(&g)) {
    w.f64(d->dimensions().diameter_m);
    w.f64(d->dimensions().thickness_m);
  } else {
    throw std::invalid_argument("save_specimen: unknown geometry kind '" + g.kind() + "'");
  }
}

std::shared_ptr<const SpecimenGeometry> read_geometry(Reader& r) {
  const std::string kind = r.str();
  try {
    if (kind == "cylinder") {
      CylinderDimensions d;
      d.diameter_m = r.f64();
      d.height_m = r.f64();
      return std::make_shared<CylinderSpecimen>(d);
    }
    if (kind == "cuboid") {
      CuboidDimensions d;
      d.width_m = r.f64();
      d.thickness_m = r.f64();
      d.height_m = r.f64();
      return std::make_shared<CuboidSpecimen>(d);
    }
    if (kind == "vnotch" || kind == "v_notch_block") {  // v_notch_block: older files
      VNotchBlockDimensions d;
      d.width_m = r.f64();
      d.height_m = r.f64();
      d.thickness_m = r.f64();
      d.notch_angle_deg = r.f64();
      d.notch_depth_m = r.f64();
      return std::make_shared<VNotchBlock>(d);
    }
    if (kind == "brazilian" || kind == "brazilian_disc") {  // brazilian_disc: older files
      BrazilianDiscDimensions d;
      d.diameter_m = r.f64();
      d.thickness_m = r.f64();
      return std::make_shared<BrazilianDisc>(d);
    }
  } catch (const std::invalid_argument& e) {
    r.fail(std::string("impossible geometry (") + e.what() + ")");
  }
  r.fail("unknown geometry kind '" + kind + "'");
}

}  // namespace

engine::Simulation Specimen::make_simulation(const model::Material& mat,
                                             const engine::EngineOptions& options) const {
  engine::Simulation sim(mat, options);
  for (const auto& g : grains) {
    engine::GrainSpec spec = g;
    spec.velocity = Vec3::Zero();
    spec.angular_velocity = Vec3::Zero();
    spec.fixed = false;
    sim.add_grain(spec);
  }
  // σc = mean + SD·z, clipped at 1 % of the mean so that a far-tail deviate cannot give
  // a zero or negative strength (docs/specimen.md).
  const auto strength = [](double mean, double sd, double z) {
    return std::max(mean + sd * z, 0.01 * mean);
  };
  for (const auto& b : bonds) {
    sim.add_bond(b.sphere_a, b.sphere_b,
                 strength(mat.bond_normal_strength_mean_pa, mat.bond_normal_strength_sd_pa,
                          b.normal_strength_deviate),
                 strength(mat.bond_shear_strength_mean_pa, mat.bond_shear_strength_sd_pa,
                          b.shear_strength_deviate),
                 mat.bond_radius_multiplier * b.radius_m);
  }
  if (stats.cementation.reference_overlaps) sim.adopt_overlaps_as_reference();
  return sim;
}

double grain_radius_ratio(const std::vector<double>& volumes_m3) {
  if (volumes_m3.empty()) return 0.0;
  const auto [lo, hi] = std::minmax_element(volumes_m3.begin(), volumes_m3.end());
  if (!(*lo > 0.0)) throw std::invalid_argument("grain_radius_ratio: a grain without volume");
  // (3V/4π)^(1/3) is monotone in V: the ratio of the radii is the cube root of the ratio
  return std::cbrt(*hi / *lo);
}

nlohmann::json Specimen::summary_json() const {
  const auto& s = stats;
  nlohmann::json j;
  j["geometry"] = geometry ? geometry->kind() : std::string("none");
  j["geometry_description"] = geometry ? geometry->describe() : std::string();
  j["specimen_volume_m3"] = geometry ? geometry->volume_m3() : 0.0;
  j["material"] = material.name;
  j["grains"] = s.grains;
  j["spheres"] = s.spheres;
  j["bonds"] = s.bonds;
  j["porosity"] = s.porosity;
  j["porosity_uncertainty"] = s.porosity_uncertainty;
  j["coordination_number"] = s.coordination_number;
  j["radius_ratio"] = s.radius_ratio;
  j["radius_ratio_quantity"] =
      "grain radius ratio: largest / smallest equivalent-volume radius (3V/4pi)^(1/3) of the "
      "grains (clump unions)";
  {
    double lo = 0.0, hi = 0.0;
    for (const auto& g : grains)
      for (const auto& m : g.spheres) {
        lo = lo > 0.0 ? std::min(lo, m.radius) : m.radius;
        hi = std::max(hi, m.radius);
      }
    j["sphere_radius_ratio"] = lo > 0.0 ? hi / lo : s.sphere_radius_ratio;
  }
  if (s.packed_sphere_radius_ratio > 0.0)
    j["packed_sphere_radius_ratio"] = s.packed_sphere_radius_ratio;
  j["mean_grain_radius_m"] = s.mean_grain_radius_m;
  j["upscaling_factor"] = s.upscaling_factor;
  j["build_wall_s"] = s.build_wall_s;
  j["relaxation_stress_pa"] = s.relaxation_stress_pa;
  j["seed"] = s.seed;
  j["clump_mix"] = s.clump_mix;
  {
    const auto& c = s.cementation;
    nlohmann::json cj{{"method", c.method},
                      {"reference_overlaps", c.reference_overlaps},
                      {"inflation_factor", c.inflation_factor},
                      {"packed_porosity", c.packed_porosity},
                      {"overlapping_sphere_pairs", c.overlapping_pairs},
                      {"reference_overlap_mean_fraction", c.reference_overlap_mean_fraction},
                      {"reference_overlap_max_fraction", c.reference_overlap_max_fraction},
                      {"installation_gap_m", c.installation_gap_m},
                      {"bond_radius", c.bond_radius},
                      {"bond_radius_mean_m", c.bond_radius_mean_m},
                      {"bond_radius_min_m", c.bond_radius_min_m},
                      {"bond_radius_max_m", c.bond_radius_max_m}};
    if (c.core_porosity >= 0.0) cj["core_porosity"] = c.core_porosity;
    cj["quantities"] =
        "reference overlap: delta0 / min(Ra, Rb) over sphere pairs of different grains that "
        "overlap as built; bond radius: R = lambda x (min(Ra, Rb) or the lens neck radius)";
    j["cementation"] = cj;
  }
  if (s.skeleton.done) {
    const auto& k = s.skeleton;
    j["skeleton_check"] = {
        {"proxy_grains", k.grains},
        {"confining_pressure_mpa", k.confining_pressure_pa * 1e-6},
        {"friction_coefficient", k.friction_coefficient},
        {"friction_angle_peak_deg", k.friction_angle_peak_deg},
        {"friction_angle_end_deg", k.friction_angle_end_deg},
        {"axial_strain_at_peak", k.axial_strain_at_peak},
        {"peak_reached", k.peak_reached},
        {"quantity",
         "mobilised friction angle asin((s1/s3 - 1)/(s1/s3 + 1)) of the grains without cement: a "
         "proxy specimen with the same builder options and seed, consolidated, its bonds "
         "removed, loaded triaxially"}};
  }
  j["notes"] = s.notes;
  // grain-size histogram of equivalent-volume radii (from mass and grain density)
  if (!grains.empty() && material.grain_density_kg_m3 > 0) {
    std::vector<double> radii;
    radii.reserve(grains.size());
    for (const auto& g : grains) {
      radii.push_back(std::cbrt(3.0 * g.mass / (4.0 * M_PI * material.grain_density_kg_m3)));
    }
    const Histogram h = grain_size_histogram(radii, 10);
    j["grain_size_histogram"] = {{"quantity", "equivalent-volume grain radius, m"},
                                 {"edges_m", h.edges},
                                 {"counts", h.counts}};
  }
  return j;
}

void save_specimen(const Specimen& sp, const std::filesystem::path& dir) {
  if (!sp.geometry) throw std::invalid_argument("save_specimen: the specimen has no geometry");
  Writer w;
  write_geometry(w, *sp.geometry);
  model::Material m = sp.material;
  w.str(m.name);
  for_each_material_field(m, [&](double& v) { w.f64(v); });
  w.u64(sp.grains.size());
  for (const auto& g : sp.grains) {
    w.vec3(g.position);
    w.f64(g.orientation.w());
    w.f64(g.orientation.x());
    w.f64(g.orientation.y());
    w.f64(g.orientation.z());
    w.vec3(g.velocity);
    w.vec3(g.angular_velocity);
    w.f64(g.mass);
    w.vec3(g.principal_inertia);
    w.u32(g.fixed ? 1u : 0u);
    w.u64(g.spheres.size());
    for (const auto& s : g.spheres) {
      w.vec3(s.offset);
      w.f64(s.radius);
    }
  }
  w.u64(sp.bonds.size());
  for (const auto& b : sp.bonds) {
    w.u32(b.sphere_a);
    w.u32(b.sphere_b);
    w.f64(b.normal_strength_deviate);
    w.f64(b.shear_strength_deviate);
    w.f64(b.radius_m);
  }
  const auto& s = sp.stats;
  w.u64(s.grains);
  w.u64(s.spheres);
  w.u64(s.bonds);
  for (double v : {s.porosity, s.porosity_uncertainty, s.coordination_number, s.radius_ratio,
                   s.mean_grain_radius_m, s.upscaling_factor, s.build_wall_s,
                   s.relaxation_stress_pa, s.sphere_radius_ratio, s.packed_sphere_radius_ratio}) {
    w.f64(v);
  }
  w.u64(s.seed);
  w.u64(s.clump_mix.size());
  for (const auto& [name, frac] : s.clump_mix) {
    w.str(name);
    w.f64(frac);
  }
  w.u64(s.notes.size());
  for (const auto& n : s.notes) w.str(n);
  const auto& c = s.cementation;
  w.str(c.method);
  w.u32(c.reference_overlaps ? 1u : 0u);
  w.u64(c.overlapping_pairs);
  w.str(c.bond_radius);
  for (double v :
       {c.inflation_factor, c.packed_porosity, c.core_porosity, c.reference_overlap_mean_fraction,
        c.reference_overlap_max_fraction, c.installation_gap_m, c.bond_radius_mean_m,
        c.bond_radius_min_m, c.bond_radius_max_m}) {
    w.f64(v);
  }
  const auto& k = s.skeleton;
  w.u32(k.done ? 1u : 0u);
  w.u64(k.grains);
  w.u32(k.peak_reached ? 1u : 0u);
  for (double v : {k.confining_pressure_pa, k.friction_coefficient, k.friction_angle_peak_deg,
                   k.friction_angle_end_deg, k.axial_strain_at_peak}) {
    w.f64(v);
  }

  const std::string& payload = w.bytes();
  std::string file(kMagic, sizeof kMagic);
  const std::uint32_t version = kFormatVersion;
  const std::uint64_t length = payload.size();
  file.append(reinterpret_cast<const char*>(&version), sizeof version);
  file.append(reinterpret_cast<const char*>(&length), sizeof length);
  file.append(payload);
  const std::uint64_t hash = fnv1a64(payload);
  file.append(reinterpret_cast<const char*>(&hash), sizeof hash);

  std::filesystem::create_directories(dir);
  io::write_file_atomic(dir / "specimen.bin", file);
  io::write_file_atomic(dir / "specimen.json", sp.summary_json().dump(2) + "\n");
}

Specimen load_specimen(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "specimen.bin";
  const std::string name = path.string();
  // a regular file only: a link to /dev/zero would be read without end, a FIFO block
  if (const std::string why = io::input_file_problem(path, io::kMaxBinaryBytes); !why.empty())
    throw InputError(fmt::format("{}: cannot open the specimen file: it {}", name, why));
  const std::string data = io::read_input_file(path, "specimen file", io::kMaxBinaryBytes);
  constexpr std::size_t header = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  if (data.size() < sizeof kMagic || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0) {
    throw InputError(fmt::format("{}: not an Arenite specimen file (wrong magic bytes)", name));
  }
  if (data.size() < header + sizeof(std::uint64_t)) {
    throw InputError(fmt::format("{}: truncated specimen file ({} bytes)", name, data.size()));
  }
  std::uint32_t version = 0;
  std::uint64_t length = 0;
  std::memcpy(&version, data.data() + sizeof kMagic, sizeof version);
  std::memcpy(&length, data.data() + sizeof kMagic + sizeof version, sizeof length);
  if (version < 1 || version > kFormatVersion) {
    throw InputError(
        fmt::format("{}: specimen format version {} is not supported (this build reads "
                    "versions 1 to {}); rebuild it with `arenite sample`",
                    name, version, kFormatVersion));
  }
  if (length != data.size() - header - sizeof(std::uint64_t)) {
    throw InputError(
        fmt::format("{}: truncated or padded specimen file (payload {} bytes declared, "
                    "{} present)",
                    name, length, data.size() >= header + 8 ? data.size() - header - 8 : 0));
  }
  std::uint64_t stored_hash = 0;
  std::memcpy(&stored_hash, data.data() + header + length, sizeof stored_hash);
  if (stored_hash != fnv1a64(data.substr(header, length))) {
    throw InputError(fmt::format("{}: checksum mismatch: the specimen file is corrupt", name));
  }

  Reader r(data, header, header + length, name);
  Specimen sp;
  sp.geometry = read_geometry(r);
  sp.material.name = r.str();
  for_each_material_field(
      sp.material, [&](double& v) { v = r.f64(); }, version);
  const std::uint64_t ng = r.count("grain");
  sp.grains.resize(ng);
  std::uint64_t total_spheres = 0;
  for (auto& g : sp.grains) {
    g.position = r.vec3();
    const double qw = r.f64(), qx = r.f64(), qy = r.f64(), qz = r.f64();
    g.orientation = Quat(qw, qx, qy, qz);
    g.velocity = r.vec3();
    g.angular_velocity = r.vec3();
    g.mass = r.f64();
    g.principal_inertia = r.vec3();
    g.fixed = r.u32() != 0;
    const std::uint64_t ns = r.count("sphere");
    if (ns == 0) r.fail("a grain without spheres");
    g.spheres.resize(ns);
    for (auto& s : g.spheres) {
      s.offset = r.vec3();
      s.radius = r.f64();
      if (!(s.radius > 0)) r.fail("a non-positive sphere radius");
    }
    total_spheres += ns;
  }
  const std::uint64_t nb = r.count("bond");
  sp.bonds.resize(nb);
  for (auto& b : sp.bonds) {
    b.sphere_a = r.u32();
    b.sphere_b = r.u32();
    if (b.sphere_a >= total_spheres || b.sphere_b >= total_spheres)
      r.fail("a bond to a missing sphere");
    b.normal_strength_deviate = r.f64();
    b.shear_strength_deviate = r.f64();
    if (version >= 3) {
      b.radius_m = r.f64();
      if (b.radius_m < 0.0) r.fail("a negative bond radius");
    }
  }
  auto& s = sp.stats;
  s.grains = r.u64();
  s.spheres = r.u64();
  s.bonds = r.u64();
  for (double* v :
       {&s.porosity, &s.porosity_uncertainty, &s.coordination_number, &s.radius_ratio,
        &s.mean_grain_radius_m, &s.upscaling_factor, &s.build_wall_s, &s.relaxation_stress_pa}) {
    *v = r.f64();
  }
  if (version >= 2) {
    s.sphere_radius_ratio = r.f64();
    s.packed_sphere_radius_ratio = r.f64();
  } else {
    // version 1 stored the ratio over all spheres as radius_ratio: keep it under its name
    // and give radius_ratio the grains' equivalent-radius ratio from their masses
    s.sphere_radius_ratio = s.radius_ratio;
    if (sp.material.grain_density_kg_m3 > 0.0) {
      std::vector<double> v;
      for (const auto& g : sp.grains) v.push_back(g.mass / sp.material.grain_density_kg_m3);
      if (!v.empty() && *std::min_element(v.begin(), v.end()) > 0.0)
        s.radius_ratio = grain_radius_ratio(v);
    }
  }
  s.seed = r.u64();
  const std::uint64_t nm = r.count("clump mix entry");
  for (std::uint64_t i = 0; i < nm; ++i) {
    std::string key = r.str();
    s.clump_mix[key] = r.f64();
  }
  const std::uint64_t nn = r.count("note");
  for (std::uint64_t i = 0; i < nn; ++i) s.notes.push_back(r.str());
  if (version >= 3) {
    auto& c = s.cementation;
    c.method = r.str();
    if (c.method != "overlap" && c.method != "overgrowth" && c.method != "arrays")
      r.fail("an unknown cementation method '" + c.method + "'");
    c.reference_overlaps = r.u32() != 0;
    c.overlapping_pairs = r.u64();
    c.bond_radius = r.str();
    if (c.bond_radius != "smaller_sphere" && c.bond_radius != "neck")
      r.fail("an unknown bond radius rule '" + c.bond_radius + "'");
    for (double* v : {&c.inflation_factor, &c.packed_porosity, &c.core_porosity,
                      &c.reference_overlap_mean_fraction, &c.reference_overlap_max_fraction,
                      &c.installation_gap_m, &c.bond_radius_mean_m, &c.bond_radius_min_m,
                      &c.bond_radius_max_m}) {
      *v = r.f64();
    }
    auto& k = s.skeleton;
    k.done = r.u32() != 0;
    k.grains = r.u64();
    k.peak_reached = r.u32() != 0;
    for (double* v : {&k.confining_pressure_pa, &k.friction_coefficient, &k.friction_angle_peak_deg,
                      &k.friction_angle_end_deg, &k.axial_strain_at_peak}) {
      *v = r.f64();
    }
  }
  if (!r.at_end()) r.fail("unexpected bytes after the last field");
  if (s.grains != ng || s.spheres != total_spheres || s.bonds != nb) {
    r.fail("the stored counts disagree with the stored grains, spheres and bonds");
  }
  return sp;
}

}  // namespace arenite::sample
