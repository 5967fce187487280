// EXPECT: needs a half neighbor list
// A frictional contact law with full Verlet lists is refused: the contact history is kept per
// pair of a half list.
#include <bdem/bdem.hpp>

struct Config : bdem::DefaultConfig<double> {
  static constexpr bool rotation = true;
#ifdef BDEM_COMPILE_OK
  using neighbor = bdem::HalfVerletList<double>;
#else
  using neighbor = bdem::VerletList<double>;
#endif
  using contact = bdem::CoulombSpringDashpot<double>;
};

int main() { return static_cast<int>(sizeof(bdem::Simulator<Config>) == 0); }
