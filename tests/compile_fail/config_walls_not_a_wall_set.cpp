// EXPECT: bdem config: `walls` must model bdem::WallSet
// A config whose `walls` slot names a type that is not a wall set must fail with the sentence
// of check_config<>, not with a template backtrace.
#include <bdem/bdem.hpp>

struct NotAWallSet {
  using scalar = double;
  static constexpr bool enabled = true;  // claims to be walls but has none of the members
};

struct Config : bdem::DefaultConfig<double> {
#ifndef BDEM_COMPILE_OK
  using walls = NotAWallSet;
#endif
};

int main() {
  bdem::Simulator<Config>* sim = nullptr;
  (void)sim;
  return static_cast<int>(sizeof(bdem::Simulator<Config>) == 0);
}
