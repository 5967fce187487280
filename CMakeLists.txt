cmake_minimum_required(VERSION 3.21)
project(bdem VERSION 0.1.0 LANGUAGES CXX)

# Build conventions (nobody needs to edit CMake to add files; new files are picked up by
# CONFIGURE_DEPENDS globs on the next build):
#   tests/unit/<name>.cpp        -> Catch2 test cases "<name>/<case>", ctest label "unit", compiled in
#                                   groups into build/tests/bdem_tests_<group> (a line
#                                   `// bdem-test-group: <group>` in the file; default core)
#   tests/unit/stability_*.cpp   -> same, but ctest label "stability" (default group stability)
#   tests/smoke/CMakeLists.txt   -> optional; call bdem_add_example_smoke_test() there (label "smoke")
#   examples/<name>.cpp          -> executable build/examples/<name>
#   bench/<name>.cpp             -> Google Benchmark executable build/bench/<name>
# See cmake/BdemTesting.cmake for details.

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

get_property(_bdem_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(PROJECT_IS_TOP_LEVEL AND NOT _bdem_multi_config AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Debug Release RelWithDebInfo MinSizeRel)" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

# The project's own targets use standard C++20 (-std=c++20, not gnu++20); consumers choose their own.
if(PROJECT_IS_TOP_LEVEL AND NOT DEFINED CMAKE_CXX_EXTENSIONS)
  set(CMAKE_CXX_EXTENSIONS OFF)
endif()

option(BDEM_BUILD_TESTS "Build the bdem tests" ${PROJECT_IS_TOP_LEVEL})
option(BDEM_BUILD_EXAMPLES "Build the bdem examples" ${PROJECT_IS_TOP_LEVEL})
option(BDEM_BUILD_BENCHMARKS "Build the bdem benchmarks (skipped if Google Benchmark is missing)" ${PROJECT_IS_TOP_LEVEL})
option(BDEM_SANITIZE "Build the tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BDEM_NATIVE "Compile examples and benchmarks with -march=native" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# ---------------------------------------------------------------------------------------------
# The library
# ---------------------------------------------------------------------------------------------
add_library(bdem INTERFACE)
add_library(bdem::bdem ALIAS bdem)
target_include_directories(bdem INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(bdem INTERFACE cxx_std_20)
target_link_libraries(bdem INTERFACE Eigen3::Eigen Boost::headers OpenMP::OpenMP_CXX)

# Warnings for the project's own executables (tests, examples, benchmarks). Never exported.
add_library(bdem_warnings INTERFACE)
target_compile_options(bdem_warnings INTERFACE
  $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>,$<CXX_COMPILER_ID:AppleClang>>:-Wall -Wextra -Wpedantic>
  $<$<CXX_COMPILER_ID:MSVC>:/W4>)

# ---------------------------------------------------------------------------------------------
# Install and package config
# ---------------------------------------------------------------------------------------------
set(BDEM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/bdem")

install(TARGETS bdem EXPORT bdemTargets)
install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/include/"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h" PATTERN "*.ipp" PATTERN "*.inl")
install(EXPORT bdemTargets
  NAMESPACE bdem::
  DESTINATION "${BDEM_INSTALL_CMAKEDIR}")

configure_package_config_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/cmake/bdemConfig.cmake.in"
  "${CMAKE_CURRENT_BINARY_DIR}/bdemConfig.cmake"
  INSTALL_DESTINATION "${BDEM_INSTALL_CMAKEDIR}")
write_basic_package_version_file(
  "${CMAKE_CURRENT_BINARY_DIR}/bdemConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion
  ARCH_INDEPENDENT)
install(FILES
  "${CMAKE_CURRENT_BINARY_DIR}/bdemConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/bdemConfigVersion.cmake"
  DESTINATION "${BDEM_INSTALL_CMAKEDIR}")

# Build-tree use: find_package(bdem) with bdem_DIR=<this build dir>.
export(EXPORT bdemTargets
  NAMESPACE bdem::
  FILE "${CMAKE_CURRENT_BINARY_DIR}/bdemTargets.cmake")

# ---------------------------------------------------------------------------------------------
# Tests, examples, benchmarks
# ---------------------------------------------------------------------------------------------
include(BdemTesting)

if(BDEM_BUILD_TESTS)
  find_package(Catch2 2.13 CONFIG REQUIRED)  # Debian: catch2 (v2.13, header catch2/catch.hpp)
  include(Catch)                             # catch_discover_tests()
  enable_testing()
  bdem_add_unit_tests()
  bdem_add_header_checks()
  bdem_add_odr_test()
  bdem_add_compile_fail_tests()
  bdem_add_package_tests()
endif()

if(BDEM_BUILD_EXAMPLES)
  bdem_add_examples()
endif()

if(BDEM_BUILD_TESTS AND BDEM_BUILD_EXAMPLES AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tests/smoke/CMakeLists.txt")
  add_subdirectory(tests/smoke)
endif()

if(BDEM_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG QUIET)       # Debian: libbenchmark-dev
  if(benchmark_FOUND)
    bdem_add_benchmarks()
  else()
    message(WARNING "BDEM_BUILD_BENCHMARKS is ON but Google Benchmark was not found "
                    "(Debian: libbenchmark-dev); the benchmarks in bench/ are skipped.")
  endif()
endif()
