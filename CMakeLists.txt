# Arenite: bonded-particle DEM laboratory for cemented granular rock.
cmake_minimum_required(VERSION 3.25)
project(arenite VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ARENITE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ARENITE_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(ARENITE_TESTS "Build the test suite" ON)
option(ARENITE_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(ARENITE_PYTHON "Build the Python module (pybind11, Debian's python3)" ON)
option(ARENITE_WERROR "Treat compiler warnings as errors (CI)" OFF)
if(ARENITE_SANITIZE OR ARENITE_FUZZ)
  set(ARENITE_PYTHON OFF)  # a sanitized module would need the sanitizer runtime preloaded
endif()

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(NLopt 2.7 REQUIRED CONFIG NAMES nlopt_cxx CONFIGS NLoptConfig.cmake)  # libnlopt-cxx-dev: NLopt::nlopt_cxx

add_compile_options(-Wall -Wextra -Wpedantic)
# No floating-point contraction (a*b+c fused into one FMA, GCC's default where the target
# has FMA, e.g. -march=native): whether the compiler fuses depends on how it inlines and
# schedules the code around an expression, so a refactoring that keeps every operation
# would still change results at the last bit. Without it, the bits follow from the
# operations as written (docs/architecture.md, "Same bits").
add_compile_options(-ffp-contract=off)
if(ARENITE_WERROR)
  add_compile_options(-Werror)
endif()
if(ARENITE_PYTHON)
  # The stage libraries go into the Python module (a shared object) as well as into the
  # executable: one set of objects, position-independent, so that both run the same code.
  # -fno-semantic-interposition keeps GCC inlining across functions as it does for the
  # executable's default PIE.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()
if(ARENITE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One library per pipeline stage (src/arenite/<stage>/), linked in the pipeline's one
# direction. New files in a folder are picked up without editing this list.
function(arenite_stage name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/arenite/${name}/*.cpp)
  if(sources)
    add_library(arenite_${name} STATIC ${sources})
    target_include_directories(arenite_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(arenite_${name} PUBLIC ${ARGN})
    target_compile_definitions(arenite_${name} PUBLIC ARENITE_VERSION="${PROJECT_VERSION}"
      ARENITE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  else()
    add_library(arenite_${name} INTERFACE)
    target_include_directories(arenite_${name} INTERFACE ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(arenite_${name} INTERFACE ${ARGN})
  endif()
endfunction()

arenite_stage(io fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
arenite_stage(math Eigen3::Eigen)
arenite_stage(report arenite_io)
arenite_stage(model arenite_io arenite_math)
arenite_stage(physics arenite_model)
arenite_stage(engine arenite_physics OpenMP::OpenMP_CXX)
arenite_stage(lab arenite_model arenite_report)
arenite_stage(sample arenite_engine)
arenite_stage(measure arenite_engine arenite_lab)
arenite_stage(lab_tests arenite_measure arenite_sample)
arenite_stage(calibrate arenite_lab_tests arenite_report NLopt::nlopt_cxx Eigen3::Eigen)
arenite_stage(commands arenite_calibrate arenite_lab_tests arenite_lab arenite_report)
add_library(arenite_core INTERFACE)
target_link_libraries(arenite_core INTERFACE arenite_commands arenite_calibrate arenite_lab_tests arenite_lab arenite_report)

file(GLOB ARENITE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/arenite/cli/*.cpp)
add_executable(arenite ${ARENITE_CLI_SOURCES})
target_link_libraries(arenite PRIVATE arenite_core CLI11::CLI11)
set_target_properties(arenite PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(ARENITE_PYTHON)
  add_subdirectory(src/arenite/python)
endif()
if(ARENITE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ARENITE_BENCH AND NOT ARENITE_SANITIZE AND NOT ARENITE_FUZZ)
  add_subdirectory(bench)
endif()
if(ARENITE_FUZZ)
  add_subdirectory(fuzz)
endif()
