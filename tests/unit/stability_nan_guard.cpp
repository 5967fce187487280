// A NaN or Inf appearing in any field stops the run with a message that names the step, the
// particle, its neighbors and their force contributions.
#include <catch2/catch.hpp>

#include <bdem/bdem.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace {
struct Cfg : bdem::DefaultConfig<double> {
  using body_force = bdem::NoBodyForce<double>;
};
}  // namespace

TEST_CASE("A run at a time step far above the stable limit is stopped by the finite check, naming the particle",
          "[stability][nan]") {
  bdem::set_threads(1);
  bdem::System<double> s;
  // a chain of overlapping spheres between two walls, integrated at 50x the stable step
  for (int k = 0; k < 10; ++k) s.add({1.9e-3 * k, 0, 0}, 1e-3, 2650);
  bdem::PlaneWalls<double> walls;
  walls.add_box({-1.5e-3, -2e-3, -2e-3}, {1.9e-3 * 9 + 1.5e-3, 2e-3, 2e-3}, 1e6, 0.9);
  bdem::Simulator<Cfg> sim(std::move(s), {.neighbor = bdem::VerletList<double>(2e-4), .contact = {1e6, 0.9}, .walls = walls});
  sim.set_time_step(50 * sim.critical_time_step(), bdem::TimeStepCheck::allow_unstable);
  sim.set_finite_check_every(1);
  std::string message;
  std::size_t steps_before = 0;
  try {
    for (int k = 0; k < 100000; ++k) sim.step();
  } catch (const bdem::NumericalError& e) {
    message = e.what();
    steps_before = sim.steps();
  }
  INFO(message);
  REQUIRE(!message.empty());                                    // the run was stopped
  CHECK(steps_before < 100000);
  CHECK(message.find("non-finite state at step") != std::string::npos);
  CHECK(message.find("in particle") != std::string::npos);
  CHECK(message.find("neighbors") != std::string::npos);
}

TEST_CASE("The finite check passes on a healthy run and finds a NaN planted in one velocity", "[stability][nan]") {
  bdem::set_threads(1);
  bdem::System<double> s;
  for (int k = 0; k < 5; ++k) s.add({2.5e-3 * k, 0, 0}, 1e-3, 2650);
  bdem::Simulator<Cfg> sim(std::move(s), {.neighbor = bdem::VerletList<double>(2e-4), .contact = {1e5, 0.5}});
  sim.set_time_step(0.5 * sim.critical_time_step());
  sim.run(200);
  REQUIRE_NOTHROW(sim.check_finite());
  sim.mutable_system().v[3].y() = std::numeric_limits<double>::quiet_NaN();
  try {
    sim.check_finite();
    FAIL("check_finite did not throw");
  } catch (const bdem::NumericalError& e) {
    CHECK(e.particle() == 3);
    CHECK(std::string(e.what()).find("particle 3") != std::string::npos);
  }
}
