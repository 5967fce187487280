# Script (cmake -P) behind the `package` ctest tests; see bdem_add_package_tests().
#
#   -DMODE=install   -DBUILD_DIR=<bdem build> -DPREFIX=<dir> [-DCONFIG=<cfg>]
#                    [-DINSTALL_CMAKEDIR=<dir relative to PREFIX holding bdemConfig.cmake>]
#       Empties PREFIX and runs `cmake --install BUILD_DIR --prefix PREFIX`.
#   -DMODE=consumer  -DSOURCE_DIR=<consumer project> -DBINARY_DIR=<dir>
#                    [-DPREFIX_PATH=<dir>] [-DBDEM_DIR=<dir>] [-DBDEM_SOURCE_DIR=<dir>]
#                    [-DEXPECTED_CONFIG_DIR=<dir>] -DEXPECTED_VERSION=<x.y.z>
#                    [-DCONFIG=<cfg>] [-DGENERATOR=<gen>] [-DMAKE_PROGRAM=<prog>]
#                    [-DCXX_COMPILER=<c++>] [-DCTEST_COMMAND=<ctest>]
#       Configures SOURCE_DIR in a fresh BINARY_DIR, builds it, and runs its ctest tests.

cmake_minimum_required(VERSION 3.21)

function(_run)
  string(REPLACE ";" " " _pretty "${ARGN}")
  message(STATUS "+ ${_pretty}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "command failed (${_rc}): ${_pretty}")
  endif()
endfunction()

set(_config_args)
if(CONFIG)
  set(_config_args --config "${CONFIG}")
endif()

if(MODE STREQUAL "install")
  foreach(_v BUILD_DIR PREFIX)
    if(NOT ${_v})
      message(FATAL_ERROR "${_v} is required")
    endif()
  endforeach()
  file(REMOVE_RECURSE "${PREFIX}")
  _run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}" ${_config_args})
  if(INSTALL_CMAKEDIR AND NOT EXISTS "${PREFIX}/${INSTALL_CMAKEDIR}/bdemConfig.cmake")
    message(FATAL_ERROR "install did not produce ${PREFIX}/${INSTALL_CMAKEDIR}/bdemConfig.cmake")
  endif()

elseif(MODE STREQUAL "consumer")
  foreach(_v SOURCE_DIR BINARY_DIR EXPECTED_VERSION)
    if(NOT ${_v})
      message(FATAL_ERROR "${_v} is required")
    endif()
  endforeach()
  file(REMOVE_RECURSE "${BINARY_DIR}")

  set(_args -S "${SOURCE_DIR}" -B "${BINARY_DIR}" "-DBDEM_EXPECTED_VERSION=${EXPECTED_VERSION}")
  if(GENERATOR)
    list(APPEND _args -G "${GENERATOR}")
  endif()
  if(MAKE_PROGRAM)
    list(APPEND _args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
  endif()
  if(CXX_COMPILER)
    list(APPEND _args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
  endif()
  if(CONFIG)
    list(APPEND _args "-DCMAKE_BUILD_TYPE=${CONFIG}")
  endif()
  if(PREFIX_PATH)
    list(APPEND _args "-DCMAKE_PREFIX_PATH=${PREFIX_PATH}")
  endif()
  if(BDEM_DIR)
    list(APPEND _args "-Dbdem_DIR=${BDEM_DIR}")
  endif()
  if(BDEM_SOURCE_DIR)
    list(APPEND _args "-DBDEM_SOURCE_DIR=${BDEM_SOURCE_DIR}")
  endif()
  if(EXPECTED_CONFIG_DIR)
    list(APPEND _args "-DBDEM_EXPECTED_CONFIG_DIR=${EXPECTED_CONFIG_DIR}")
  endif()

  _run("${CMAKE_COMMAND}" ${_args})
  _run("${CMAKE_COMMAND}" --build "${BINARY_DIR}" ${_config_args})
  set(_ctest_args --test-dir "${BINARY_DIR}" --output-on-failure --no-tests=error)
  if(CONFIG)
    list(APPEND _ctest_args -C "${CONFIG}")
  endif()
  if(NOT CTEST_COMMAND)
    get_filename_component(_bindir "${CMAKE_COMMAND}" DIRECTORY)
    set(CTEST_COMMAND "${_bindir}/ctest")
  endif()
  _run("${CTEST_COMMAND}" ${_ctest_args})

else()
  message(FATAL_ERROR "MODE must be install or consumer, got '${MODE}'")
endif()
