// lab_tests/lab_test_registry.cpp — the registered lab tests (lab_test.hpp): one row per
// built-in test, in the order `arenite run --help`-style listings show them; the first
// row's word is test.type's default.
#include <fmt/format.h>

#include <stdexcept>

#include "arenite/lab_tests/lab_test.hpp"
#include "arenite/lab_tests/tensile.hpp"
#include "arenite/lab_tests/ucs_triaxial.hpp"
#include "arenite/lab_tests/vnotch.hpp"

namespace arenite::lab_tests {
namespace {

std::vector<LabTestType>& registry() {
  static std::vector<LabTestType> rows = {
      ucs_lab_test(),             // test.type = "ucs"       lab_tests/ucs_triaxial.hpp
      triaxial_lab_test(),        // test.type = "triaxial"  lab_tests/ucs_triaxial.hpp
      vnotch_lab_test(),          // test.type = "vnotch"    lab_tests/vnotch.hpp
      brazilian_lab_test(),       // test.type = "brazilian"       lab_tests/tensile.hpp
      direct_tension_lab_test(),  // test.type = "direct_tension"  lab_tests/tensile.hpp
  };
  return rows;
}

}  // namespace

const std::vector<LabTestType>& lab_test_types() {
  return registry();
}

const LabTestType* find_lab_test(std::string_view type) {
  for (const auto& row : registry())
    if (row.type == type) return &row;
  return nullptr;
}

void register_lab_test(const LabTestType& row) {
  if (row.type.empty() || !row.parse)
    throw std::logic_error("register_lab_test: a row needs a type word and a parse function");
  if (find_lab_test(row.type))
    throw std::logic_error(fmt::format("register_lab_test: test.type \"{}\" is taken", row.type));
  registry().push_back(row);
}

}  // namespace arenite::lab_tests
