# Conventions for bdem's tests, examples and benchmarks. Nobody needs to edit CMake to add a
# file: every list below is a CONFIGURE_DEPENDS glob, so a new file is picked up by the next
# `cmake --build`.
#
#   tests/unit/<name>.cpp       Catch2 v2 test cases, compiled in groups into the executables
#                               build/tests/bdem_tests_<group> (see bdem_add_unit_tests below),
#                               linked with bdem::bdem, bdem_warnings and a shared Catch2 main
#                               (tests/catch_main.cpp). Each TEST_CASE is its own ctest test named
#                               "<name>/<test case name>", label `unit`.
#   tests/unit/stability_*.cpp  Same, but label `stability` (long-running physics checks).
#                               Both get the compile definitions BDEM_TEST_DATA_DIR
#                               ("<source>/tests/data") and BDEM_PROJECT_VERSION ("0.1.0").
#   tests/smoke/CMakeLists.txt  Optional. Call bdem_add_example_smoke_test() there (label `smoke`).
#   examples/<name>.cpp         Executable `<name>` in build/examples/.
#   bench/<name>.cpp            Google Benchmark executable `<name>` in build/bench/; the file must
#                               provide its own main (BENCHMARK_MAIN();).
#   include/bdem/**/*.hpp       Each header gets a generated TU including only it (twice, to check
#                               the include guard), compiled in object library bdem_header_checks.
#
# Other tests: `odr` (two TUs including <bdem/bdem.hpp> linked together, label `odr`), and the
# package tests (label `package`): package.install, package.find_package,
# package.build_tree, package.add_subdirectory.

set(BDEM_UNIT_TEST_TIMEOUT 900 CACHE STRING "ctest timeout (s) of each unit test case")
set(BDEM_STABILITY_TEST_TIMEOUT 2400 CACHE STRING "ctest timeout (s) of each stability test case")
set(BDEM_SMOKE_TEST_TIMEOUT 900 CACHE STRING "default ctest timeout (s) of each smoke test")

set(_BDEM_TESTING_DIR "${CMAKE_CURRENT_LIST_DIR}")

# Fails with a clear message if a file-derived target name is already taken.
function(_bdem_check_target_name name src)
  if(TARGET ${name})
    message(FATAL_ERROR "bdem: ${src} would define target '${name}', which already exists. "
                        "Rename the file (target names are derived from file names).")
  endif()
endfunction()

# ---------------------------------------------------------------------------------------------
# Unit and stability tests: tests/unit/*.cpp
# ---------------------------------------------------------------------------------------------
function(bdem_add_unit_tests)
  # Usage requirements shared by every test executable.
  add_library(bdem_test_options INTERFACE)
  target_link_libraries(bdem_test_options INTERFACE bdem::bdem bdem_warnings)
  target_include_directories(bdem_test_options INTERFACE "${PROJECT_SOURCE_DIR}/tests")  # <support/...>
  target_compile_definitions(bdem_test_options INTERFACE
    "BDEM_TEST_DATA_DIR=\"${PROJECT_SOURCE_DIR}/tests/data\""
    "BDEM_PROJECT_VERSION=\"${PROJECT_VERSION}\"")
  if(BDEM_SANITIZE)
    target_compile_options(bdem_test_options INTERFACE
      -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(bdem_test_options INTERFACE -fsanitize=address,undefined)
  endif()

  # Catch2's main, compiled once and linked into every test executable. No bdem warnings here:
  # GCC 12 reports false -Wmaybe-uninitialized in Catch2's std::regex use under ASan.
  add_library(bdem_catch_main OBJECT "${PROJECT_SOURCE_DIR}/tests/catch_main.cpp")
  target_link_libraries(bdem_catch_main PUBLIC Catch2::Catch2)
  target_compile_features(bdem_catch_main PUBLIC cxx_std_20)
  if(BDEM_SANITIZE)
    target_compile_options(bdem_catch_main PRIVATE
      -fsanitize=address,undefined -fno-omit-frame-pointer)
  endif()

  file(GLOB _srcs CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/unit/*.cpp")
  list(SORT _srcs)
  # Test files are compiled in groups, one executable per group (build/tests/bdem_tests_<group>),
  # each from one generated translation unit that includes the group's files, every file inside
  # a namespace of its own (so file-local helpers of the same name do not clash). The scene
  # templates are then instantiated once per group instead of once per file: the tests compile
  # about 2.5x faster, which is most of CI's time. A file names its group in a line
  # `// bdem-test-group: <name>`; without it, stability_* files go to `stability` and the others
  # to `core`. Every header a file includes is included once at the top of the generated TU
  # (outside the namespaces), so test files must include what they use and nothing inside a
  # namespace. ctest names and labels stay per file ("<file name>/<test case name>"): Catch2
  # tags every test case with its file name ([#<file name>], tests/catch_main.cpp), and each
  # file's cases are discovered with that tag.
  set(_groups)
  foreach(_src IN LISTS _srcs)
    get_filename_component(_name "${_src}" NAME_WLE)
    _bdem_check_target_name(${_name} "${_src}")
    file(STRINGS "${_src}" _tag REGEX "^// bdem-test-group: *[A-Za-z0-9_]+" LIMIT_COUNT 1)
    if(_tag)
      string(REGEX REPLACE "^// bdem-test-group: *([A-Za-z0-9_]+).*" "\\1" _g "${_tag}")
    elseif(_name MATCHES "^stability_")
      set(_g stability)
    else()
      set(_g core)
    endif()
    list(APPEND _groups ${_g})
    list(APPEND _members_${_g} "${_src}")
  endforeach()
  list(REMOVE_DUPLICATES _groups)

  # `bdem_unit_tests` builds every test executable (in parallel with -j), and nothing else.
  add_custom_target(bdem_unit_tests)
  foreach(_g IN LISTS _groups)
    set(_exe bdem_tests_${_g})
    _bdem_check_target_name(${_exe} "the test group ${_g}")
    set(_includes)
    set(_body)
    set(_k 0)
    foreach(_src IN LISTS _members_${_g})
      file(STRINGS "${_src}" _lines REGEX "^#include ")
      list(APPEND _includes ${_lines})
      math(EXPR _k "${_k} + 1")
      string(APPEND _body "namespace bdem_test_file_${_k} {\n#include \"${_src}\"\n}  // namespace bdem_test_file_${_k}\n")
    endforeach()
    list(REMOVE_DUPLICATES _includes)
    list(SORT _includes)
    list(JOIN _includes "\n" _includes)
    set(_tu "${PROJECT_BINARY_DIR}/test_groups/${_g}.cpp")
    # Written only when the content changes, so an unchanged group is not rebuilt.
    file(CONFIGURE OUTPUT "${_tu}" CONTENT
      "// Generated by cmake/BdemTesting.cmake: the test group `${_g}`.\n${_includes}\n\n${_body}" @ONLY)
    add_executable(${_exe} "${_tu}")
    target_link_libraries(${_exe} PRIVATE bdem_catch_main bdem_test_options)
    add_dependencies(bdem_unit_tests ${_exe})
    set_target_properties(${_exe} PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
    foreach(_src IN LISTS _members_${_g})
      get_filename_component(_name "${_src}" NAME_WLE)
      if(_name MATCHES "^stability_")
        set(_label stability)
        set(_timeout ${BDEM_STABILITY_TEST_TIMEOUT})
      else()
        set(_label unit)
        set(_timeout ${BDEM_UNIT_TEST_TIMEOUT})
      endif()
      catch_discover_tests(${_exe}
        TEST_SPEC "[#${_name}]"
        TEST_PREFIX "${_name}/"
        WORKING_DIRECTORY "${PROJECT_BINARY_DIR}/tests"
        PROPERTIES LABELS ${_label} TIMEOUT ${_timeout})
    endforeach()
  endforeach()
endfunction()

# ---------------------------------------------------------------------------------------------
# Header self-containment: one generated TU per include/bdem/**/*.hpp
# ---------------------------------------------------------------------------------------------
function(bdem_add_header_checks)
  file(GLOB_RECURSE _headers CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/include"
    "${PROJECT_SOURCE_DIR}/include/bdem/*.hpp")
  list(SORT _headers)
  set(_tus)
  foreach(_h IN LISTS _headers)
    string(REGEX REPLACE "\\.hpp$" ".cpp" _cpp "${_h}")
    set(_tu "${PROJECT_BINARY_DIR}/header_checks/${_cpp}")
    # Written only when the content changes, so unchanged TUs are not rebuilt.
    file(CONFIGURE OUTPUT "${_tu}" CONTENT
      "// Generated by cmake/BdemTesting.cmake: <${_h}> must compile on its own.\n#include <${_h}>\n#include <${_h}>  // and be include-guarded\n"
      @ONLY)
    list(APPEND _tus "${_tu}")
  endforeach()
  add_library(bdem_header_checks OBJECT ${_tus})
  target_link_libraries(bdem_header_checks PRIVATE bdem::bdem bdem_warnings)
endfunction()

# ---------------------------------------------------------------------------------------------
# ODR: two TUs including <bdem/bdem.hpp> linked into one executable. A non-inline function or
# variable defined in a header fails the link; the run checks that inline variables have one
# address program-wide.
# ---------------------------------------------------------------------------------------------
function(bdem_add_odr_test)
  set(_dir "${PROJECT_BINARY_DIR}/odr")
  file(CONFIGURE OUTPUT "${_dir}/odr_a.cpp" CONTENT [=[
// Generated by cmake/BdemTesting.cmake (ODR test, TU a).
#include <bdem/bdem.hpp>
#include <cstdio>

const void* bdem_odr_version_address_b();

int main() {
  const void* a = &bdem::version_string;
  const void* b = bdem_odr_version_address_b();
  if (a != b) {
    std::fprintf(stderr, "bdem::version_string has two addresses: %p and %p\n", a, b);
    return 1;
  }
  std::printf("ODR test: bdem %s linked from two TUs\n", bdem::version_string);
  return 0;
}
]=] @ONLY)
  file(CONFIGURE OUTPUT "${_dir}/odr_b.cpp" CONTENT [=[
// Generated by cmake/BdemTesting.cmake (ODR test, TU b).
#include <bdem/bdem.hpp>

const void* bdem_odr_version_address_b() { return &bdem::version_string; }
]=] @ONLY)
  add_executable(bdem_odr_test "${_dir}/odr_a.cpp" "${_dir}/odr_b.cpp")
  target_link_libraries(bdem_odr_test PRIVATE bdem::bdem bdem_warnings)
  set_target_properties(bdem_odr_test PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
  add_test(NAME odr COMMAND bdem_odr_test)
  set_tests_properties(odr PROPERTIES LABELS odr TIMEOUT 60)
endfunction()

# ---------------------------------------------------------------------------------------------
# Package consumers: tests/package/find_package and tests/package/add_subdirectory
# ---------------------------------------------------------------------------------------------
function(bdem_add_package_tests)
  set(_prefix "${PROJECT_BINARY_DIR}/package-prefix")
  set(_work "${PROJECT_BINARY_DIR}/package-tests")
  set(_script "${_BDEM_TESTING_DIR}/BdemPackageTest.cmake")
  get_property(_multi GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(_multi)
    set(_config "$<CONFIG>")
  else()
    set(_config "${CMAKE_BUILD_TYPE}")
  endif()
  set(_common
    "-DCONFIG=${_config}"
    "-DGENERATOR=${CMAKE_GENERATOR}"
    "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
    "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCTEST_COMMAND=${CMAKE_CTEST_COMMAND}"
    "-DEXPECTED_VERSION=${PROJECT_VERSION}")

  add_test(NAME package.install
    COMMAND "${CMAKE_COMMAND}" -DMODE=install
      "-DBUILD_DIR=${PROJECT_BINARY_DIR}" "-DPREFIX=${_prefix}"
      "-DINSTALL_CMAKEDIR=${BDEM_INSTALL_CMAKEDIR}" ${_common}
      -P "${_script}")
  set_tests_properties(package.install PROPERTIES
    FIXTURES_SETUP bdem_package_prefix LABELS package TIMEOUT 300)

  add_test(NAME package.find_package
    COMMAND "${CMAKE_COMMAND}" -DMODE=consumer
      "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/package/find_package"
      "-DBINARY_DIR=${_work}/find_package"
      "-DPREFIX_PATH=${_prefix}"
      "-DEXPECTED_CONFIG_DIR=${_prefix}/${BDEM_INSTALL_CMAKEDIR}"
      ${_common} -P "${_script}")
  set_tests_properties(package.find_package PROPERTIES
    FIXTURES_REQUIRED bdem_package_prefix LABELS package TIMEOUT 600)

  # Same consumer against the build tree's export(EXPORT ...) file.
  add_test(NAME package.build_tree
    COMMAND "${CMAKE_COMMAND}" -DMODE=consumer
      "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/package/find_package"
      "-DBINARY_DIR=${_work}/build_tree"
      "-DBDEM_DIR=${PROJECT_BINARY_DIR}"
      "-DEXPECTED_CONFIG_DIR=${PROJECT_BINARY_DIR}"
      ${_common} -P "${_script}")
  set_tests_properties(package.build_tree PROPERTIES LABELS package TIMEOUT 600)

  add_test(NAME package.add_subdirectory
    COMMAND "${CMAKE_COMMAND}" -DMODE=consumer
      "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/package/add_subdirectory"
      "-DBINARY_DIR=${_work}/add_subdirectory"
      "-DBDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      ${_common} -P "${_script}")
  set_tests_properties(package.add_subdirectory PROPERTIES LABELS package TIMEOUT 600)
endfunction()

# ---------------------------------------------------------------------------------------------
# Examples: examples/*.cpp
# ---------------------------------------------------------------------------------------------
function(bdem_add_examples)
  file(GLOB _srcs CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*.cpp")
  foreach(_src IN LISTS _srcs)
    get_filename_component(_name "${_src}" NAME_WLE)
    _bdem_check_target_name(${_name} "${_src}")
    add_executable(${_name} "${_src}")
    target_link_libraries(${_name} PRIVATE bdem::bdem bdem_warnings)
    if(BDEM_NATIVE)
      target_compile_options(${_name} PRIVATE -march=native)
    endif()
    set_target_properties(${_name} PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/examples")
  endforeach()
endfunction()

# ---------------------------------------------------------------------------------------------
# Benchmarks: bench/*.cpp (Google Benchmark; call find_package(benchmark) first)
# ---------------------------------------------------------------------------------------------
function(bdem_add_benchmarks)
  file(GLOB _srcs CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/bench/*.cpp")
  foreach(_src IN LISTS _srcs)
    get_filename_component(_name "${_src}" NAME_WLE)
    _bdem_check_target_name(${_name} "${_src}")
    add_executable(${_name} "${_src}")
    target_link_libraries(${_name} PRIVATE bdem::bdem bdem_warnings benchmark::benchmark)
    if(BDEM_NATIVE)
      target_compile_options(${_name} PRIVATE -march=native)
    endif()
    set_target_properties(${_name} PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
  endforeach()
endfunction()

# ---------------------------------------------------------------------------------------------
# bdem_add_example_smoke_test(NAME <name> COMMAND <example-target-or-program> [args...]
#                             [WORKING_DIRECTORY <dir>] [TIMEOUT <s>] [LABELS <label>...]
#                             [PASS_REGULAR_EXPRESSION <regex>...] [ENVIRONMENT <VAR=value>...])
#
# Registers ctest test "smoke/<name>" (label `smoke`, plus LABELS) running COMMAND. If the first
# word of COMMAND is a target (e.g. an example `settle`), it is replaced by that executable's
# path. The test runs in WORKING_DIRECTORY, by default build/smoke/<name>/ (created at configure
# time, not emptied between runs), so relative output paths such as `--out out` land there.
# Call it from tests/smoke/CMakeLists.txt, which is included only when both BDEM_BUILD_TESTS
# and BDEM_BUILD_EXAMPLES are ON. Example:
#   bdem_add_example_smoke_test(NAME settle_small COMMAND settle --out out --particles 200)
# ---------------------------------------------------------------------------------------------
function(bdem_add_example_smoke_test)
  cmake_parse_arguments(PARSE_ARGV 0 arg ""
    "NAME;WORKING_DIRECTORY;TIMEOUT"
    "COMMAND;LABELS;PASS_REGULAR_EXPRESSION;ENVIRONMENT")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "bdem_add_example_smoke_test: unknown arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_NAME OR NOT arg_COMMAND)
    message(FATAL_ERROR "bdem_add_example_smoke_test: NAME and COMMAND are required")
  endif()
  if(NOT BDEM_BUILD_TESTS OR NOT BDEM_BUILD_EXAMPLES)
    return()
  endif()
  if(NOT arg_WORKING_DIRECTORY)
    set(arg_WORKING_DIRECTORY "${PROJECT_BINARY_DIR}/smoke/${arg_NAME}")
  endif()
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT ${BDEM_SMOKE_TEST_TIMEOUT})
  endif()
  file(MAKE_DIRECTORY "${arg_WORKING_DIRECTORY}")
  set(_test "smoke/${arg_NAME}")
  add_test(NAME "${_test}" COMMAND ${arg_COMMAND} WORKING_DIRECTORY "${arg_WORKING_DIRECTORY}")
  set(_labels smoke ${arg_LABELS})
  set_tests_properties("${_test}" PROPERTIES LABELS "${_labels}" TIMEOUT ${arg_TIMEOUT})
  if(arg_PASS_REGULAR_EXPRESSION)
    set_tests_properties("${_test}" PROPERTIES PASS_REGULAR_EXPRESSION "${arg_PASS_REGULAR_EXPRESSION}")
  endif()
  if(arg_ENVIRONMENT)
    set_tests_properties("${_test}" PROPERTIES ENVIRONMENT "${arg_ENVIRONMENT}")
  endif()
endfunction()

# ---------------------------------------------------------------------------------------------
# Compile-failure tests: tests/compile_fail/<name>.cpp must NOT compile, and the compiler output
# must match the regular expression on the file's first line, written as
#   // EXPECT: <regex>
# Each file becomes a target excluded from ALL and a ctest (label `compile_fail`) that builds it.
# The same file compiled with -DBDEM_COMPILE_OK must build (checked by the test `<name>_ok`), so a
# test cannot pass by failing for an unrelated reason.
# ---------------------------------------------------------------------------------------------
function(bdem_add_compile_fail_tests)
  file(GLOB _srcs CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/compile_fail/*.cpp")
  foreach(_src IN LISTS _srcs)
    get_filename_component(_name "${_src}" NAME_WLE)
    file(STRINGS "${_src}" _first LIMIT_COUNT 1)
    string(REGEX REPLACE "^// EXPECT: *" "" _expect "${_first}")
    foreach(_variant ko ok)
      set(_target "compile_fail_${_name}_${_variant}")
      _bdem_check_target_name(${_target} "${_src}")
      add_executable(${_target} EXCLUDE_FROM_ALL "${_src}")
      target_link_libraries(${_target} PRIVATE bdem::bdem)
      if(_variant STREQUAL "ok")
        target_compile_definitions(${_target} PRIVATE BDEM_COMPILE_OK)
      endif()
      add_test(NAME compile_fail/${_name}_${_variant}
        COMMAND ${CMAKE_COMMAND} --build "${PROJECT_BINARY_DIR}" --target ${_target})
      set_tests_properties(compile_fail/${_name}_${_variant} PROPERTIES LABELS compile_fail)
    endforeach()
    set_tests_properties(compile_fail/${_name}_ko PROPERTIES
      PASS_REGULAR_EXPRESSION "${_expect}")
  endforeach()
endfunction()
