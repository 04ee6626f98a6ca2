// commands/sample_inputs.cpp — see sample_inputs.hpp.
#include "arenite/commands/sample_inputs.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "arenite/engine/engine_config.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::commands {

model::Material material_of(const io::Config& config, const std::filesystem::path& file) {
  try {
    const model::Material m = config.has_section("material")
                                  ? model::material_from_config(config.section("material"))
                                  : model::Material::niger_delta_sandstone();
    m.validate();
    return m;
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: [material]: {}", file.string(), e.what()));
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: [material]: {}", file.string(), e.what()));
  }
}

SampleInputs read_sample_inputs(const std::filesystem::path& file,
                                const std::vector<std::string>& overrides) {
  io::Schema schema;
  schema.sections.push_back(model::material_schema());
  schema.add(sample::sample_config_schema());
  schema.sections.push_back(engine::engine_schema());
  io::Config config = io::Config::load(file, schema, overrides);
  model::Material material = material_of(config, file);
  sample::SampleOptions options = sample::sample_options_from_config(config, material);
  return {std::move(config), std::move(material), std::move(options)};
}

}  // namespace arenite::commands
