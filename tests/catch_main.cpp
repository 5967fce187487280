// The one Catch2 main, compiled once (object library bdem_catch_main) and linked into every
// test executable (the groups of tests/unit/*.cpp, cmake/BdemTesting.cmake). Every test case is
// tagged with the name of its file, [#<file name>] (Catch2's --filenames-as-tags, always on):
// ctest discovers and names the cases of each file by that tag, and
//   build/tests/bdem_tests_<group> "[#test_oedometer]"
// runs one file's cases by hand.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char* argv[]) {
  Catch::Session session;
  if (const int rc = session.applyCommandLine(argc, argv); rc != 0) return rc;
  session.configData().filenamesAsTags = true;
  return session.run();
}
