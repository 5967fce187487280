#include <bdem/version.hpp>

#include <catch2/catch.hpp>

#include <string>

TEST_CASE("version_string matches the CMake project version", "[version]") {
  REQUIRE(std::string(bdem::version_string) == BDEM_PROJECT_VERSION);
}

TEST_CASE("version numbers match version_string", "[version]") {
  const std::string composed = std::to_string(bdem::version_major) + "." +
                               std::to_string(bdem::version_minor) + "." +
                               std::to_string(bdem::version_patch);
  REQUIRE(composed == bdem::version_string);
}
