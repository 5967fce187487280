# Consumer that vendors bdem with add_subdirectory: run by the ctest test
# package.add_subdirectory.
cmake_minimum_required(VERSION 3.21)
project(bdem_add_subdirectory_consumer LANGUAGES CXX)

if(NOT DEFINED BDEM_SOURCE_DIR)
  get_filename_component(BDEM_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
endif()

set(BDEM_BUILD_TESTS OFF)
set(BDEM_BUILD_EXAMPLES OFF)
set(BDEM_BUILD_BENCHMARKS OFF)
add_subdirectory("${BDEM_SOURCE_DIR}" bdem)

if(NOT TARGET bdem::bdem)
  message(FATAL_ERROR "add_subdirectory(bdem) did not define bdem::bdem")
endif()
foreach(_t bdem_header_checks bdem_catch_main bdem_odr_test)
  if(TARGET ${_t})
    message(FATAL_ERROR "bdem built its tests (${_t}) although BDEM_BUILD_TESTS is OFF")
  endif()
endforeach()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE bdem::bdem)
if(DEFINED BDEM_EXPECTED_VERSION)
  target_compile_definitions(consumer PRIVATE "BDEM_EXPECTED_VERSION=\"${BDEM_EXPECTED_VERSION}\"")
endif()

enable_testing()
add_test(NAME consumer COMMAND consumer)
