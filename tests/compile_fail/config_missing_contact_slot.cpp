// EXPECT: bdem config: missing slot `using contact
// A config that does not derive from DefaultConfig and forgets a slot gets told which one.
#include <bdem/bdem.hpp>

struct Config {
  using scalar = double;
  static constexpr bool rotation = false;
  using neighbor = bdem::VerletList<double>;
#ifdef BDEM_COMPILE_OK
  using contact = bdem::LinearSpringDashpot<double>;
#endif
  using integrator = bdem::VelocityVerlet<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::NoBonds;
  using failure = bdem::NeverFails<double>;
};

int main() { return static_cast<int>(sizeof(bdem::Simulator<Config>) == 0); }
