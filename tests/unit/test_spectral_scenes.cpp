// bdem-test-group: scenes
// The spectral time step in the scenes (RockParams::time_step_method, used by rock_test and
// stone_crushing) and the Simulator's spectral check: the option is wired (the reported step is
// dt_fraction x the spectral step with allowance, the expected ratio to the guard's), the step
// is recomputed when loading starts, thread-count independent, and bad input is refused naming
// the parameter.
#include <bdem/bdem.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <bdem/scenes/stone_crushing.hpp>
#include <bdem/simulator/spectral_time_step.hpp>

#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <unistd.h>

namespace {

using bdem::ScopedThreads;
using bdem::scenes::RockTestKind;
using bdem::scenes::TimeStepMethod;

bdem::scenes::RockParams small_rock() {
  bdem::scenes::RockParams p;
  p.width = 0.008;  // 8 x 8 x 16 mm, about 270 particles (tests/smoke: rock_test_uniaxial_small)
  p.radius_min = 0.6e-3;
  p.radius_max = 1.0e-3;
  p.packing_rate_radius = 0;  // the packing rates as given (the packing this test was written with)
  p.strain_rate = 40;
  p.relax_steps = 300;
  p.sample_every = 10;
  return p;
}

const bdem::scenes::Specimen<double>& rock_specimen() {
  static const bdem::scenes::Specimen<double> sp = [] {
    std::mt19937_64 rng(5);
    return bdem::scenes::make_specimen<double>(small_rock(), RockTestKind::uniaxial, rng);
  }();
  return sp;
}

bool names(const std::function<void()>& f, const std::string& what) {
  try {
    f();
  } catch (const bdem::InvalidParameter& e) {
    return std::string(e.what()).find(what) != std::string::npos;
  }
  return false;
}

}  // namespace

TEST_CASE("rock_test: the spectral method sets dt_fraction x the spectral step with allowance, the guard method is unchanged",
          "[rock_test][timestep]") {
  const ScopedThreads one(1);
  const auto& sp = rock_specimen();
  auto p = small_rock();
  p.dt_fraction = 0.9;
  p.time_step_method = TimeStepMethod::guard;  // (explicit: the guard run of the comparison)

  bdem::scenes::RockTestRun guard(p, RockTestKind::uniaxial, sp);
  const double dtc = guard.sim().critical_time_step();
  CHECK(guard.sim().time_step() == 0.9 * dtc);

  p.time_step_method = TimeStepMethod::spectral;
  bdem::scenes::RockTestRun spec(p, RockTestKind::uniaxial, sp);
  // the certificate of the set-up configuration, computed independently here
  const bdem::SpectralTimeStep st = bdem::spectral_time_step(spec.sim());
  CHECK(spec.sim().critical_time_step() == dtc);  // the same configuration
  CHECK(spec.sim().time_step() == 0.9 * st.time_step_with_allowance);
  const double ratio = st.time_step_with_allowance / dtc;
  INFO("spectral with allowance / guard = " << ratio);
  CHECK(ratio > 1.1);  // the spectral step is a real gain on a bonded specimen (1.35 measured on the rock prism)

  // run both to the end: the reported numbers carry the ratio and the method
  while (!guard.finished()) guard.advance();
  while (!spec.finished()) spec.advance();
  const auto rg = guard.finish(), rs = spec.finish();
  CHECK(rg.time_step_method == "guard");
  CHECK(rs.time_step_method == "spectral");
  CHECK(rs.critical_time_step == rg.critical_time_step);
  CHECK(rg.stable_time_step == rg.critical_time_step);
  CHECK(rs.stable_time_step == st.time_step_with_allowance);
  CHECK(rs.spectral_time_step == st.time_step);
  CHECK(rs.time_step / rg.time_step == Approx(ratio).epsilon(1e-12));
  CHECK(rg.final_time_step == rg.time_step);  // the guard's step never changes
  // the spectral step is recomputed when loading starts (the face planes parked, the damping
  // off): the stiffness can only fall, the step grow
  CHECK(rs.final_time_step != rs.time_step);
  CHECK(rs.final_time_step >= 0.9 * rs.critical_time_step);
  // the same test: a peak of the bonded solid (~150 MPa here), close to the guard's
  INFO("UCS guard " << rg.peak_stress << " Pa, spectral " << rs.peak_stress << " Pa");
  CHECK(rg.peak_stress > 50e6);
  CHECK(rs.peak_stress == Approx(rg.peak_stress).epsilon(0.05));
  CHECK(rs.loading_steps < rg.loading_steps);  // fewer steps for the same strain
}

TEST_CASE("rock_test spectral method: the same time steps and result with 1 and 2 threads", "[rock_test][timestep]") {
  const auto& sp = rock_specimen();
  auto p = small_rock();
  p.time_step_method = TimeStepMethod::spectral;
  p.spectral_recheck_fraction = 0.005;  // recomputed often
  p.max_steps = 6000;                   // the whole test is not needed: some breaks and rechecks are
  auto run = [&](int threads) {
    const ScopedThreads t(threads);
    bdem::scenes::RockTestRun r(p, RockTestKind::uniaxial, sp);
    while (!r.finished()) r.advance();
    return r.finish();
  };
  const auto a = run(1), b = run(2);
  INFO("loading steps " << a.loading_steps << ", peak " << a.peak_stress << " at " << a.strain_at_peak << ", final strain " << a.final_strain << ", broken " << a.broken_bonds << " before loading " << a.broken_before_loading << ", dt " << a.time_step << " -> " << a.final_time_step);
  CHECK(a.broken_bonds > 5);
  CHECK(a.time_step == b.time_step);
  CHECK(a.final_time_step == b.final_time_step);
  CHECK(a.peak_stress == b.peak_stress);
  CHECK(a.loading_steps == b.loading_steps);
}

TEST_CASE("rock_test spectral method: a run continued from a checkpoint ends exactly like the uninterrupted one",
          "[rock_test][timestep][checkpoint]") {
  const ScopedThreads one(1);
  const auto& sp = rock_specimen();
  auto p = small_rock();
  p.time_step_method = TimeStepMethod::spectral;
  p.spectral_recheck_fraction = 0.005;  // recomputed often, also after the checkpoint
  const auto full = bdem::scenes::run_rock_test(p, RockTestKind::uniaxial, sp);
  REQUIRE(full.broken_bonds > 20);
  const auto file = std::filesystem::temp_directory_path() / ("bdem_test_spectral_ckpt_" + std::to_string(::getpid()) + ".bin");
  for (const std::size_t at : {std::size_t(100), p.relax_steps + full.loading_steps / 2}) {
    INFO("checkpoint after step " << at);
    bdem::scenes::RockTestRun run(p, RockTestKind::uniaxial, sp);
    while (run.steps_done() < at) run.advance();
    {
      bdem::io::CheckpointSections extra;
      auto w = extra.add("test/rock");
      run.state_for_checkpoint().write(w);
      bdem::io::save_checkpoint(file, run.sim(), extra);
    }
    bdem::scenes::RockSim sim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}});
    const auto extra = bdem::io::load_checkpoint(file, sim);
    bdem::scenes::RockTestState st;
    auto r = extra.reader("test/rock");
    st.read(r);
    bdem::scenes::RockTestRun cont(p, std::move(sim), std::move(st));
    while (!cont.finished()) cont.advance();
    const auto res = cont.finish();
    CHECK(res.time_step_method == "spectral");
    CHECK(res.time_step == full.time_step);
    CHECK(res.stable_time_step == full.stable_time_step);
    CHECK(res.spectral_time_step == full.spectral_time_step);
    CHECK(res.final_time_step == full.final_time_step);
    CHECK(res.loading_steps == full.loading_steps);
    CHECK(res.peak_stress == full.peak_stress);
    CHECK(res.broken_bonds == full.broken_bonds);
  }
  std::filesystem::remove(file);
}

TEST_CASE("stone_crushing: the spectral method sets dt_fraction x the spectral step with allowance", "[stone_crushing][timestep]") {
  const ScopedThreads one(1);
  bdem::scenes::StoneCrushParams p;
  p.particles = 60;
  p.platen_speed = 0.5;
  p.relax_steps = 300;
  p.rock.packing_relax_steps = 500;
  p.rock.deflation_rounds = 3;
  p.max_travel_fraction = 0.02;  // short: only the time steps are checked
  std::mt19937_64 rng(11);
  auto stone = bdem::scenes::make_crush_stone(p, rng);
  bdem::scenes::place_stone(p, stone);
  p.rock.dt_fraction = 0.7;
  p.rock.time_step_method = TimeStepMethod::guard;  // (explicit: the guard run of the comparison)
  bdem::scenes::StoneCrushRun guard(p, stone);
  p.rock.time_step_method = TimeStepMethod::spectral;
  bdem::scenes::StoneCrushRun spec(p, stone);
  const bdem::SpectralTimeStep st = bdem::spectral_time_step(spec.sim());
  const double dtc = guard.sim().critical_time_step();
  // (the damping cap 0.1 / eta of the relaxation is ~10 x longer: not active)
  CHECK(guard.sim().time_step() == 0.7 * dtc);
  CHECK(spec.sim().time_step() == 0.7 * st.time_step_with_allowance);
  CHECK(spec.sim().time_step() / guard.sim().time_step() == Approx(st.time_step_with_allowance / dtc).epsilon(1e-12));
  CHECK(st.time_step_with_allowance / dtc > 1.1);
  while (!spec.finished()) spec.advance();
  const auto r = spec.finish();
  CHECK(r.time_step_method == "spectral");
  CHECK(r.stable_time_step == st.time_step_with_allowance);
  CHECK(r.final_time_step > 0);
}

TEST_CASE("Spectral time step: bad input is refused naming the parameter, the guard is unchanged", "[timestep][errors]") {
  const ScopedThreads one(1);
  auto p = small_rock();
  p.spectral_recheck_fraction = 0;
  CHECK(names([&] { p.validate(); }, "spectral_recheck_fraction"));
  p.spectral_recheck_fraction = 1.5;
  CHECK(names([&] { p.validate(); }, "spectral_recheck_fraction"));
  CHECK(names([] { (void)bdem::scenes::time_step_method_from_string("fast"); }, "time_step_method"));
  CHECK(bdem::scenes::time_step_method_from_string("spectral") == TimeStepMethod::spectral);

  bdem::scenes::RockTestRun run(small_rock(), RockTestKind::uniaxial, rock_specimen());
  auto sim = run.sim();  // a copy
  const double dtc = sim.critical_time_step();
  const double dts = bdem::spectral_time_step(sim).time_step_with_allowance;
  REQUIRE(dts > 1.05 * dtc);
  const double between = 0.5 * (dtc + dts);
  // the default check is the guard's, as before: a step above it is refused ...
  CHECK_THROWS_AS(sim.set_time_step(between), bdem::UnstableTimeStep);
  // ... unless certified by the spectral bound, which refuses what is above its own limit
  const bdem::TimeStepCertificate cert = bdem::certify_time_step(sim);
  CHECK(cert.limit() == dts);
  CHECK_NOTHROW(sim.set_time_step(between, cert));
  CHECK(sim.time_step() == between);
  try {
    sim.set_time_step(1.01 * dts, cert);
    FAIL("not refused");
  } catch (const bdem::UnstableTimeStep& e) {
    CHECK(std::string(e.what()).find("certified stable limit") != std::string::npos);
  }
  CHECK(sim.time_step() == between);  // untouched
  CHECK(names([&] { sim.set_time_step(-1.0, cert); }, "time_step"));
  // a certificate is for one simulator in one state
  auto other = run.sim();
  CHECK(names([&] { other.set_time_step(between, cert); }, "certificate"));
  sim.step();
  CHECK(names([&] { sim.set_time_step(between, cert); }, "certificate"));
  CHECK(names([&] { (void)bdem::set_spectral_time_step(sim, 0.0); }, "fraction"));
  CHECK(names([&] { (void)bdem::set_spectral_time_step(sim, 1.2); }, "fraction"));
  CHECK(names([&] { (void)bdem::set_spectral_time_step(sim, 0.5, -1.0); }, "max_step"));
  CHECK(sim.time_step() == between);
  const auto st = bdem::set_spectral_time_step(sim, 0.5);
  CHECK(sim.time_step() == 0.5 * st.time_step_with_allowance);
}
