# Consumer of an installed (or build-tree) bdem: run by the ctest tests package.find_package
# and package.build_tree.
cmake_minimum_required(VERSION 3.21)
project(bdem_find_package_consumer LANGUAGES CXX)

find_package(bdem 0.1 CONFIG REQUIRED)
message(STATUS "bdem ${bdem_VERSION} from ${bdem_DIR}")

if(DEFINED BDEM_EXPECTED_VERSION AND NOT bdem_VERSION VERSION_EQUAL BDEM_EXPECTED_VERSION)
  message(FATAL_ERROR "found bdem ${bdem_VERSION}, expected ${BDEM_EXPECTED_VERSION}")
endif()
if(DEFINED BDEM_EXPECTED_CONFIG_DIR)
  file(REAL_PATH "${bdem_DIR}" _found)
  file(REAL_PATH "${BDEM_EXPECTED_CONFIG_DIR}" _expected)
  if(NOT _found STREQUAL _expected)
    message(FATAL_ERROR "found bdem in ${_found}, expected ${_expected}")
  endif()
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE bdem::bdem)
if(DEFINED BDEM_EXPECTED_VERSION)
  target_compile_definitions(consumer PRIVATE "BDEM_EXPECTED_VERSION=\"${BDEM_EXPECTED_VERSION}\"")
endif()

enable_testing()
add_test(NAME consumer COMMAND consumer)
