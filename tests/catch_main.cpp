// The one Catch2 main, compiled once (object library bdem_catch_main) and linked into every
// test executable built from tests/unit/*.cpp.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
