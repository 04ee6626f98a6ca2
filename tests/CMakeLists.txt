# One GoogleTest executable per pipeline stage: tests/<stage>/*_test.cpp.
# New test files are picked up without editing this list.
find_package(GTest REQUIRED)
include(GoogleTest)

# A label matching `slow` marks the end-to-end cases that run whole simulations: seconds
# in Release, minutes under ASan+UBSan (~30x slower). `make asan` leaves them out
# (`ctest -LE slow`); the Release suite and `make asan-full` run them. GoogleTest cases
# matching the filter below are labelled `<stage>.slow` (one label: the discovery script
# cannot pass a list), the others `<stage>`; script tests take the labels of a
# `# ctest-labels: slow` line in the script itself.
set(ARENITE_SLOW_GTESTS
  CalibrateCli.ATiny* CalibrateCli.ARunThatStops* CalibrateCli.FixedModuli*
  CalibrateCli.TensileTargets*
  Determinism.OneAndTwoThreads*
  RunCli.Summary* RunCli.Vtk* RunCliRandomPacking.*
  Skeleton.* SkeletonCheck.*
  Ucs.* Triaxial.* LatticeBlockUniaxial.*
  VNotchRun.* VNotchSpecimen.* LabTestProtocol.TheGenericDriver*
  BrazilianRun.* DirectTensionRun.*)
list(JOIN ARENITE_SLOW_GTESTS ":" ARENITE_SLOW_FILTER)

file(GLOB ARENITE_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${ARENITE_TEST_DIRS})
  if(IS_DIRECTORY ${dir})
    get_filename_component(stage ${dir} NAME)
    file(GLOB stage_sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
    if(stage_sources)
      add_executable(test_${stage} ${stage_sources})
      if(TARGET arenite_${stage})
        set(stage_lib arenite_${stage})
      else()
        set(stage_lib arenite_core)
      endif()
      target_link_libraries(test_${stage} PRIVATE ${stage_lib} GTest::gtest_main GTest::gmock)
      # tests/support/: helpers shared by the suites (no *_test.cpp there, so no suite)
      target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(test_${stage} PRIVATE
        ARENITE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
        ARENITE_BINARY="$<TARGET_FILE:arenite>")
      # Every suite may drive the binary through ARENITE_BINARY: build it first.
      add_dependencies(test_${stage} arenite)
      gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60
        TEST_FILTER "${ARENITE_SLOW_FILTER}" PROPERTIES LABELS ${stage}.slow)
      gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60
        TEST_FILTER "-${ARENITE_SLOW_FILTER}" PROPERTIES LABELS ${stage})
    endif()
  endif()
endforeach()

# Scripted end-to-end checks (CLI behaviour, outputs read back by real readers).
file(GLOB ARENITE_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${ARENITE_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:arenite> ${CMAKE_SOURCE_DIR})
  file(STRINGS ${script} script_labels REGEX "^# ctest-labels: ")
  string(REGEX REPLACE "^# ctest-labels: *" "" script_labels "${script_labels}")
  string(REPLACE " " ";" script_labels "${script_labels}")
  set_tests_properties(cli.${name} PROPERTIES LABELS "cli;${script_labels}")
endforeach()

# The Python module's suites (tests/python/test_*.py, Debian's python3-pytest), one CTest
# test per file, against the module in <build>/python (docs/python.md). Scratch files go to
# <build>/python-tests/<suite>/, which pytest empties at the start of each run.
if(ARENITE_PYTHON)
  file(GLOB ARENITE_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/python-tests)  # pytest creates only the last level
  foreach(suite ${ARENITE_PYTHON_TESTS})
    get_filename_component(name ${suite} NAME_WE)
    add_test(NAME python.${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
              --basetemp=${CMAKE_BINARY_DIR}/python-tests/${name} ${suite}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.${name} PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${ARENITE_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;ARENITE_EXECUTABLE=$<TARGET_FILE:arenite>;ARENITE_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
