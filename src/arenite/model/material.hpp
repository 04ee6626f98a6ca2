// model/material.hpp — the grain and cement parameters of a rock, in SI units.
//
// Promise: a Material that passed validate() has only physically possible values; the
// config layer converts the file's unit-suffixed keys (…_gpa, …_mpa, …_kg_m3) into the
// SI fields here, and material_schema() is the single list of those keys, their units,
// ranges and defaults (Table 1 of Antony et al., Niger Delta sandstone).
#pragma once

#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "arenite/io/config.hpp"

namespace arenite::model {

struct Material {
  std::string name = "Niger Delta sandstone";
  // grain contact (linear spring-dashpot + Coulomb)
  double grain_density_kg_m3 = 2120.0;
  double contact_modulus_pa = 18.6e9;  ///< E* in kn = pi min(Ra,Rb)^2 E* / (Ra+Rb)
  double stiffness_ratio = 2.5;        ///< K = kn/ks (also k̄n/k̄s for the cement)
  double friction_coefficient = 0.6;   ///< mu
  double contact_damping_ratio = 0.0;  ///< dashpot, fraction of critical
  double local_damping = 0.7;          ///< alpha, non-viscous (PFC)
  // parallel bond (Potyondy & Cundall 2004)
  double bond_modulus_pa = 18.6e9;      ///< Ē in k̄n = Ē/(Ra+Rb)
  double bond_radius_multiplier = 1.0;  ///< λ̄: R̄ = λ̄ min(Ra,Rb)
  double bond_normal_strength_mean_pa = 120e6;
  double bond_normal_strength_sd_pa = 10e6;
  double bond_shear_strength_mean_pa = 120e6;
  double bond_shear_strength_sd_pa = 10e6;
  double bond_friction_angle_rad = 0.0;  ///< φ̄: τ̄c = c̄ − σ̄ tan φ̄ (0: PFC's default)
  double bond_moment_contribution = 1.0;  ///< β̄ on the moment terms of σ̄, τ̄ (PFC pb_mcf)
  // measured structure and bulk properties (used by the specimen builder and reports)
  double porosity = 0.22;
  double coordination_number = 9.0;
  double radius_ratio = 1.66;  ///< max/min grain radius
  double grain_diameter_min_m = 60e-6;
  double grain_diameter_max_m = 100e-6;
  double youngs_modulus_pa = 18.6e9;  ///< bulk, measured (UCS test)
  double poisson_ratio = 0.25;        ///< bulk, measured
  double bulk_density_kg_m3 = 2135.0;

  /// Throws std::invalid_argument naming the first impossible field.
  void validate() const;
  static Material niger_delta_sandstone() { return Material{}; }
};

/// One numeric Material field: its [material] key (unit in the name), the SI member, the
/// factor from the key's unit to SI, the allowed range and what it is.
struct MaterialField {
  const char* key;
  double Material::*field;
  double to_si;
  double min;
  bool min_exclusive;
  double max;
  bool max_exclusive;
  const char* description;
};
/// Every numeric field of Material, once, in the order the schema lists them and every
/// binary format (specimen.bin, engine state) stores them after the name. The schema,
/// validation, TOML writing and both serialisations iterate this list; adding a field
/// here changes those formats, so bump their versions.
std::span<const MaterialField> material_fields();

/// The [material] section: keys with units in their names, ranges, Table 1 defaults.
io::SectionSpec material_schema();
/// Builds a Material from a validated [material] section.
Material material_from_config(const io::ConfigSection& section);
/// A numeric [material] key's value in the key's unit (material_schema(); the Python
/// module's attributes), and setting one; std::invalid_argument for an unknown key.
double material_key_value(const Material& m, std::string_view key);
void set_material_key_value(Material& m, std::string_view key, double value);
/// The [material] section as TOML text (keys of material_schema(), one per line), with
/// an optional trailing comment per key (e.g. provenance) looked up by key name.
std::string material_to_toml(const Material& m,
                             const std::function<std::string(const std::string&)>& comment = {});

}  // namespace arenite::model
