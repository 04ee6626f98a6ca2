// python/bindings.hpp — the parts of the extension `arenite._arenite`, one function per file
// (module.cpp calls them from PYBIND11_MODULE).
#pragma once

#include <pybind11/pybind11.h>

namespace arenite::python {

/// Material, Specimen and Simulation (objects.cpp).
void bind_objects(pybind11::module_& m);

}  // namespace arenite::python
