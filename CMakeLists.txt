cmake_minimum_required(VERSION 3.20)
project(detour LANGUAGES CXX C VERSION 0.1.0)

# One build for every part of detour; see README.md and ../shared/DESIGN.md for the layout.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(DETOUR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DETOUR_BUILD_BENCHMARKS "Build the benchmarks (tools/bench)" OFF)
option(DETOUR_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)

# ---- dependencies (all from Debian packages; tools/bootstrap installs them) ----
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)
add_library(lcm::lcm UNKNOWN IMPORTED)
set_target_properties(lcm::lcm PROPERTIES IMPORTED_LOCATION ${LCM_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${LCM_INCLUDE_DIR})

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(octomap REQUIRED)
find_package(Bullet REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(embree 3 QUIET)
find_path(ZSTD_INCLUDE_DIR zstd.h REQUIRED)   # depth frames on the bus (components/core/depth_codec)
find_library(ZSTD_LIBRARY zstd REQUIRED)
add_library(zstd::zstd UNKNOWN IMPORTED)
set_target_properties(zstd::zstd PROPERTIES IMPORTED_LOCATION ${ZSTD_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${ZSTD_INCLUDE_DIR})
if(DETOUR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()
if(DETOUR_BUILD_BENCHMARKS)
  find_package(ompl REQUIRED)   # the benches time themselves (median of repetitions); no Google Benchmark
endif()

set(DETOUR_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(DETOUR_ISOLATE ${CMAKE_CURRENT_SOURCE_DIR}/tools/isolate)

# The test drivers compile at -O1 (master_test.cpp 26 s -> 13-17 s; the whole build changed within noise), and what
# they drive (the libraries, the processes) stays at the build type's level. (At -O1 an lcm-gen constant passed by
# reference to EXPECT_EQ needs a definition it has not: pass a copy, int8_t{T::CONST}.)
set(DETOUR_TEST_OPT -O1)
# The headers every test driver parses (GoogleTest, Eigen, yaml-cpp, the standard library), parsed once: each
# detour_test reuses this precompiled header, so it is built with the drivers' own flags.
if(DETOUR_BUILD_TESTS)
  add_library(detour_test_pch OBJECT test/pch.cpp)
  target_link_libraries(detour_test_pch PRIVATE GTest::gtest GTest::gmock Eigen3::Eigen yaml-cpp)
  target_compile_options(detour_test_pch PRIVATE ${DETOUR_TEST_OPT})
  target_precompile_headers(detour_test_pch PRIVATE
    <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <Eigen/Geometry> <yaml-cpp/yaml.h>
    <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdlib> <filesystem> <fstream> <functional>
    <iostream> <map> <memory> <optional> <random> <set> <sstream> <string> <thread> <vector>)
endif()

# detour_test(NAME SOURCES ... LIBS ... [ISOLATED] [LABELS ...] [TIMEOUT s])
# ISOLATED runs every test case in its own private network namespace (tools/isolate);
# SERIAL runs its cases alone (whole flights: they need the two cores to keep real time).
function(detour_test name)
  if(NOT DETOUR_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "ISOLATED;SERIAL" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_compile_options(${name} PRIVATE ${DETOUR_TEST_OPT})
  target_precompile_headers(${name} REUSE_FROM detour_test_pch)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(T_ISOLATED)
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR ${DETOUR_ISOLATE})
  endif()
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  # NO_PRETTY_VALUES: a parameterised case is named by its name generator alone (".../world1_4ms", not
  # ".../world1_4ms  # GetParam() = ..."): ctest reads its timings (test/ctest_costs.txt) by names without spaces,
  # and the paper flights, never found there, started last.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT} RUN_SERIAL ${serial}
    ENVIRONMENT "DETOUR_SOURCE_DIR=${DETOUR_SOURCE_DIR}")
  # The bin folder travels as a definition: an ENVIRONMENT list would be split by gtest_discover_tests.
  target_compile_definitions(${name} PRIVATE DETOUR_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    DETOUR_TEST_SOURCE_DIR="${DETOUR_SOURCE_DIR}")
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(components)   # runtime + config libraries, and one thin main per process
add_subdirectory(sim)
add_subdirectory(mapper)
add_subdirectory(planner)
add_subdirectory(supervisor)
add_subdirectory(test)

# The layering (docs/architecture.md): no library includes a folder above or beside it, no cycles.
if(DETOUR_BUILD_TESTS)
  add_test(NAME include_layers_test COMMAND ${DETOUR_SOURCE_DIR}/tools/include_layers --quiet)
  add_test(NAME include_layers_self_test COMMAND ${DETOUR_SOURCE_DIR}/tools/include_layers --self-test)
  set_tests_properties(include_layers_test include_layers_self_test PROPERTIES LABELS unit TIMEOUT 60)
endif()

if(DETOUR_BUILD_FUZZERS)
  add_subdirectory(test/fuzz)
endif()
