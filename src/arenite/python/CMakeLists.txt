# The Python module `arenite` (docs/python.md): the package arenite/ (pure Python) and its
# extension arenite/_arenite (pybind11), assembled in <build>/python/ for Debian's
# /usr/bin/python3. scripts/install-python.sh points that interpreter's site directory at it.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the interpreter the module is built for")
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(WARNING "pybind11 not found (Debian: pybind11-dev): the Python module is not built")
  set(ARENITE_PYTHON OFF PARENT_SCOPE)
  return()
endif()

set(ARENITE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no LTO and no stripping; the stage libraries are the executable's own objects.
pybind11_add_module(arenite_python MODULE NO_EXTRAS ${module_sources})
set_target_properties(arenite_python PROPERTIES
  OUTPUT_NAME _arenite
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/arenite
  CXX_VISIBILITY_PRESET hidden)
target_link_libraries(arenite_python PRIVATE arenite_core)
# reproduce and calibrate run `arenite run` processes: this build's executable
target_compile_definitions(arenite_python PRIVATE ARENITE_EXECUTABLE="$<TARGET_FILE:arenite>")
add_dependencies(arenite_python arenite)

# The pure-Python part, copied next to the extension (re-copied when it changes).
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/arenite/*.py)
foreach(f ${package_files})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/arenite/${name} COPYONLY)
endforeach()
