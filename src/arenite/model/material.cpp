// model/material.cpp — Material validation, its [material] schema (Table 1 defaults) and
// the conversion between the file's unit-suffixed keys and SI fields.
#include "arenite/model/material.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <stdexcept>

namespace arenite::model {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// One row per key: the file's name, the SI field, the factor from file unit to SI.
const MaterialField kKeys[] = {
    {"grain_density_kg_m3", &Material::grain_density_kg_m3, 1.0, 100.0, false, 30000.0, false,
     "grain (solid) density, kg/m^3"},
    {"contact_modulus_gpa", &Material::contact_modulus_pa, 1e9, 1e-3, false, 2000.0, false,
     "grain contact modulus E*, GPa: kn = pi min(Ra,Rb)^2 E*/(Ra+Rb)"},
    {"stiffness_ratio", &Material::stiffness_ratio, 1.0, 0.0, true, 100.0, false,
     "grain contact stiffness ratio K = kn/ks (also for the cement)"},
    {"friction_coefficient", &Material::friction_coefficient, 1.0, 0.0, false, 10.0, false,
     "grain friction coefficient mu"},
    {"contact_damping_ratio", &Material::contact_damping_ratio, 1.0, 0.0, false, 1.0, false,
     "contact dashpot, fraction of critical damping"},
    {"local_damping", &Material::local_damping, 1.0, 0.0, false, 1.0, true,
     "local non-viscous damping coefficient alpha"},
    {"bond_modulus_gpa", &Material::bond_modulus_pa, 1e9, 1e-3, false, 2000.0, false,
     "parallel-bond modulus E-bar, GPa: kn-bar = E-bar/(Ra+Rb)"},
    {"bond_radius_multiplier", &Material::bond_radius_multiplier, 1.0, 0.0, true, 2.0, false,
     "bond radius multiplier lambda-bar: R-bar = lambda-bar min(Ra,Rb)"},
    {"bond_normal_strength_mean_mpa", &Material::bond_normal_strength_mean_pa, 1e6, 1e-3, false,
     1e5, false, "bond tensile (normal) strength, mean, MPa"},
    {"bond_normal_strength_sd_mpa", &Material::bond_normal_strength_sd_pa, 1e6, 0.0, false, 1e5,
     false, "bond tensile (normal) strength, standard deviation, MPa"},
    {"bond_shear_strength_mean_mpa", &Material::bond_shear_strength_mean_pa, 1e6, 1e-3, false, 1e5,
     false, "bond shear strength, mean, MPa"},
    {"bond_shear_strength_sd_mpa", &Material::bond_shear_strength_sd_pa, 1e6, 0.0, false, 1e5,
     false, "bond shear strength, standard deviation, MPa"},
    {"bond_friction_angle_deg", &Material::bond_friction_angle_rad, kDegree, 0.0, false, 90.0, true,
     "bond friction angle phi-bar, degrees: shear strength c-bar - sigma-bar tan(phi-bar), "
     "sigma-bar = F-bar_n/A (tension positive); 0 = no friction term"},
    {"bond_moment_contribution", &Material::bond_moment_contribution, 1.0, 0.0, false, 1.0, false,
     "bond moment contribution factor beta-bar on the bending and twisting terms of the bond "
     "stresses (PFC pb_mcf); 1 = the full moments"},
    {"porosity", &Material::porosity, 1.0, 0.0, false, 1.0, true, "measured porosity (fraction)"},
    {"coordination_number", &Material::coordination_number, 1.0, 0.0, true, 14.0, false,
     "measured average coordination number (bonded contacts per grain)"},
    {"radius_ratio", &Material::radius_ratio, 1.0, 1.0, false, 20.0, false,
     "grain radius ratio max/min"},
    {"grain_diameter_min_um", &Material::grain_diameter_min_m, 1e-6, 0.0, true, 1e6, false,
     "smallest real grain diameter, um"},
    {"grain_diameter_max_um", &Material::grain_diameter_max_m, 1e-6, 0.0, true, 1e6, false,
     "largest real grain diameter, um"},
    {"youngs_modulus_gpa", &Material::youngs_modulus_pa, 1e9, 1e-3, false, 2000.0, false,
     "measured bulk Young's modulus, GPa"},
    {"poisson_ratio", &Material::poisson_ratio, 1.0, -1.0, true, 0.5, true,
     "measured bulk Poisson's ratio"},
    {"bulk_density_kg_m3", &Material::bulk_density_kg_m3, 1.0, 100.0, false, 30000.0, false,
     "measured bulk density, kg/m^3"},
};
static_assert(sizeof(Material) == sizeof(std::string) + std::size(kKeys) * sizeof(double),
              "every numeric Material field has its row in kKeys");

void require(bool ok, const char* field, double value, const char* allowed) {
  if (!ok) {
    throw std::invalid_argument(
        fmt::format("material: {} = {:.12g} is impossible (allowed: {})", field, value, allowed));
  }
}

}  // namespace

std::span<const MaterialField> material_fields() {
  return kKeys;
}

void Material::validate() const {
  for (const auto& k : kKeys) {
    const double v = this->*k.field / k.to_si;
    const bool low_ok = k.min_exclusive ? v > k.min : v >= k.min;
    const bool high_ok = k.max_exclusive ? v < k.max : v <= k.max;
    if (!std::isfinite(v) || !low_ok || !high_ok) {
      throw std::invalid_argument(fmt::format(
          "material: {} = {} is impossible (allowed: {} {} "
          "value {} {})",
          k.key, v, k.min, k.min_exclusive ? "<" : "<=", k.max_exclusive ? "<" : "<=", k.max));
    }
  }
  require(grain_diameter_max_m >= grain_diameter_min_m, "grain_diameter_max_um",
          grain_diameter_max_m * 1e6, ">= grain_diameter_min_um");
}

io::SectionSpec material_schema() {
  io::SectionSpec section;
  section.name = "material";
  section.includable = true;
  section.description = "grain, contact and cement parameters (Table 1 defaults)";
  const Material defaults;
  section.keys.push_back(io::string_key("name", defaults.name, {}, "material name"));
  for (const auto& k : kKeys) {
    section.keys.push_back(
        io::float_key(k.key, defaults.*k.field / k.to_si, k.min, k.min_exclusive,
                      std::isfinite(k.max) ? std::optional<double>(k.max) : std::nullopt,
                      k.max_exclusive, k.description));
  }
  return section;
}

namespace {
const MaterialField& material_key(std::string_view key) {
  for (const auto& k : kKeys)
    if (key == k.key) return k;
  throw std::invalid_argument(fmt::format("material: no key '{}'", key));
}
}  // namespace

double material_key_value(const Material& m, std::string_view key) {
  const auto& k = material_key(key);
  return m.*k.field / k.to_si;
}

void set_material_key_value(Material& m, std::string_view key, double value) {
  const auto& k = material_key(key);
  m.*k.field = value * k.to_si;
}

Material material_from_config(const io::ConfigSection& section) {
  Material m;
  m.name = section.get_string("name");
  for (const auto& k : kKeys) m.*k.field = section.get_float(k.key) * k.to_si;
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  return m;
}

std::string material_to_toml(const Material& m,
                             const std::function<std::string(const std::string&)>& comment) {
  std::string out = "[material]\n";
  auto line = [&](const std::string& key, const std::string& value) {
    out += fmt::format("{} = {}", key, value);
    if (comment) {
      const std::string c = comment(key);
      if (!c.empty()) out += "  # " + c;
    }
    out += '\n';
  };
  std::string quoted = "\"";
  for (char ch : m.name) {
    if (ch == '"' || ch == '\\') quoted += '\\';
    quoted += ch;
  }
  quoted += '"';
  line("name", quoted);
  for (const auto& k : kKeys) {
    // 15 significant digits hide the SI↔file unit conversion's last-bit noise
    // (60e-6 m → 60 um, not 60.00000000000001); integers keep a decimal point so the value
    // stays a TOML float.
    std::string v = fmt::format("{:.15g}", m.*k.field / k.to_si);
    if (v.find_first_of(".eEn") == std::string::npos) v += ".0";
    line(k.key, v);
  }
  return out;
}

}  // namespace arenite::model
