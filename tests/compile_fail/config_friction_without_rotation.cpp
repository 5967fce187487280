// EXPECT: needs `static constexpr bool rotation = true;`
// A frictional contact law in a config without rotation is refused with a message saying what
// to add (its torques need the angular fields of the System).
#include <bdem/bdem.hpp>

struct Config : bdem::DefaultConfig<double> {
#ifdef BDEM_COMPILE_OK
  static constexpr bool rotation = true;
#endif
  using neighbor = bdem::HalfVerletList<double>;
  using contact = bdem::CoulombSpringDashpot<double>;
};

int main() { return static_cast<int>(sizeof(bdem::Simulator<Config>) == 0); }
