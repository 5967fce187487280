#pragma once
// Version of the bdem library. Keep in sync with project(VERSION ...) in the top-level
// CMakeLists.txt; tests/unit/test_version.cpp checks that the two agree.

namespace bdem {

inline constexpr int version_major = 0;
inline constexpr int version_minor = 1;
inline constexpr int version_patch = 0;
inline constexpr const char* version_string = "0.1.0";

}  // namespace bdem
