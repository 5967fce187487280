// Particles escaping a box with an open side are detected and reported, or removed, as
// configured; they are never integrated silently to infinity.
#include <catch2/catch.hpp>

#include <bdem/bdem.hpp>

#include <string>

namespace {
struct Cfg : bdem::DefaultConfig<double> {};

/// 30 spheres shot upwards out of a box without a lid (floor and four side walls only).
bdem::Simulator<Cfg> open_box() {
  bdem::set_threads(1);
  bdem::System<double> s;
  for (int k = 0; k < 30; ++k) s.add({2.5e-3 * (k % 5) + 2e-3, 2.5e-3 * (k / 5 % 5) + 2e-3, 2e-3 + 3e-3 * (k / 25)}, 1e-3, 2650, {0, 0, 1.0});
  bdem::PlaneWalls<double> w;
  const double k = 1e5, e = 0.5;
  w.add_plane("floor", {0, 0, 0}, {0, 0, 1}, k, e);
  w.add_plane("xmin", {0, 0, 0}, {1, 0, 0}, k, e);
  w.add_plane("xmax", {0.015, 0, 0}, {-1, 0, 0}, k, e);
  w.add_plane("ymin", {0, 0, 0}, {0, 1, 0}, k, e);
  w.add_plane("ymax", {0, 0.015, 0}, {0, -1, 0}, k, e);
  bdem::Simulator<Cfg> sim(std::move(s), {.neighbor = bdem::VerletList<double>(2e-4), .contact = {k, e}, .walls = w});
  sim.set_time_step(0.5 * sim.critical_time_step());
  sim.set_finite_check_every(10);
  return sim;
}
}  // namespace

TEST_CASE("A particle leaving an open box stops the run with a message naming it when so configured", "[stability][escape]") {
  auto sim = open_box();
  sim.set_escape_bounds({0, 0, 0}, {0.015, 0.015, 0.02}, bdem::EscapeAction::stop);
  std::string msg;
  try {
    for (int k = 0; k < 2000000; ++k) sim.step();
  } catch (const bdem::ParticleEscaped& e) {
    msg = e.what();
  }
  INFO(msg);
  REQUIRE(msg.find("left the escape bounds") != std::string::npos);
  // 1 m/s upwards against gravity reaches 5.1 cm: it must leave a 2 cm high region, at about
  // t = 0.02 s, long before the 2e6-step limit
  CHECK(sim.time() < 0.05);
}

TEST_CASE("Particles leaving an open box are removed, logged and no longer move when so configured", "[stability][escape]") {
  auto sim = open_box();
  sim.set_escape_bounds({0, 0, 0}, {0.015, 0.015, 0.02}, bdem::EscapeAction::remove);
  const int steps = static_cast<int>(0.2 / sim.time_step());
  for (int k = 0; k < steps; ++k) sim.step();
  REQUIRE(sim.escapes().size() >= 1);
  for (const auto& ev : sim.escapes()) {
    CHECK(ev.position.z() > 0.02);
    const auto i = ev.particle;
    CHECK((sim.system().flags[i] & bdem::flag::removed));
    CHECK(sim.system().v[i].norm() == 0.0);
    CHECK(sim.system().x[i].z() < 0.021);  // frozen just past the bound, not flying on
  }
  // every particle is either removed or inside the box
  for (std::size_t i = 0; i < sim.system().size(); ++i)
    if (!(sim.system().flags[i] & bdem::flag::removed)) CHECK(sim.system().x[i].z() <= 0.02);
}
