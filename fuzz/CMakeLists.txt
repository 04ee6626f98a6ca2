# fuzz/CMakeLists.txt — libFuzzer targets (clang only: configure with the `fuzz` preset).
#
# Every fuzz/fuzz_<name>.cpp (defining LLVMFuzzerTestOneInput) becomes an executable
# fuzz_<name> in the build directory's top level (build/fuzz/fuzz_<name>), linked with
# -fsanitize=fuzzer; its seed corpus is fuzz/corpus/<name>/ and scripts/run-fuzzers.sh
# runs them all. They link arenite_io_fuzz:
# the io stage compiled with toml++ in header-only mode, so that the TOML parser itself is
# instrumented for coverage (the Debian libtomlplusplus.so is not). A target that needs
# more stages adds them with target_link_libraries(fuzz_<name> PRIVATE ...) below.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ARENITE_FUZZ needs clang with libFuzzer: use `cmake --preset fuzz`")
endif()

file(GLOB ARENITE_IO_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/arenite/io/*.cpp)
add_library(arenite_io_fuzz STATIC ${ARENITE_IO_FUZZ_SOURCES})
get_target_property(ARENITE_TOML_INCLUDES tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(arenite_io_fuzz PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_include_directories(arenite_io_fuzz SYSTEM PUBLIC ${ARENITE_TOML_INCLUDES})
target_compile_definitions(arenite_io_fuzz PUBLIC TOML_HEADER_ONLY=1
  ARENITE_VERSION="${PROJECT_VERSION}" ARENITE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(arenite_io_fuzz PUBLIC fmt::fmt nlohmann_json::nlohmann_json)
# toml++'s assertions stay on, minus one known-benign upstream precondition (see the header).
target_compile_options(arenite_io_fuzz PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_assert.hpp)

file(GLOB ARENITE_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${ARENITE_FUZZERS})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE arenite_io_fuzz)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
