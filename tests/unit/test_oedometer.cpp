// bdem-test-group: scenes
// Oedometer scene: the rigid-stone sedimentation of a handful of small bonded stones reaches rest
// with bounded overlaps and every particle inside the box; the stones keep their bonds (group id =
// stone id, indices remapped); the yield analysis finds a known kink in a synthetic curve; the
// bonded phase saved between two steps and continued ends bit for bit like the uninterrupted one.
// The sleeper box (scenes/sleeper.hpp): a start grid in an L x W box, the first-peak analysis
// on synthetic curves, a tiny bed pressed by the sleeper in vertical force balance, and its
// bonded phase saved between two steps and continued bit for bit.
#include <bdem/io/checkpoint.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <bdem/scenes/sleeper.hpp>

#include <catch2/catch.hpp>

#include <support/lattice_stones.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

namespace {

bdem::scenes::OedometerParams small_params() {
  bdem::scenes::OedometerParams p;
  p.stones = 6;
  p.stone.particles = 40;
  p.grid_gap = 0.05;
  p.max_stress = 2e6;
  return p;
}

/// Largest change of a bond's length from its reference, over r_i + r_j: zero (to rounding)
/// after a rigid-stone phase, which moves every stone as a rigid body.
double worst_bond_length_change(const bdem::scenes::OedometerAssembly& a) {
  double worst = 0;
  for (std::size_t b = 0; b < a.bonds.size(); ++b) {
    const auto i = a.bonds.i[b], j = a.bonds.j[b];
    const double rs = a.system.radius[i] + a.system.radius[j];
    worst = std::max(worst, std::abs(double(a.bonds.reference(b, rs)) - (a.system.x[i] - a.system.x[j]).norm()) / rs);
  }
  return worst;
}

/// The sleeper tests' bed: 5 stones of ~25 particles (two cut from a lattice, placed in turn) sedimented to rest
/// (no compaction, h0 = the top of the sediment), made once.
bdem::scenes::SleeperParams tiny_sleeper_params() {
  bdem::scenes::SleeperParams p;
  p.bed.stones = 5;
  p.bed.stone.particles = 25;
  p.bed.grid_gap = 0.02;
  p.bed.box_width = 0.1;  // m: the lattice stones fill their shapes (the packed ones lose particles to pruning)
  p.max_strain = 0.08;
  p.strain_rate = 0.5;
  p.settle_time = 0.01;
  p.sample_every = 20;
  return p;
}

const bdem::scenes::OedometerAssembly& tiny_sleeper_bed() {
  static const bdem::scenes::OedometerAssembly bed = [] {
    bdem::scenes::SleeperParams p = tiny_sleeper_params();
    // two stones cut from a lattice (tests/support/lattice_stones.hpp), placed in turn
    p.bed.stones = 2;
    const auto made = bdem_test::lattice_oedometer_stones(p.bed, 4);
    p.bed.stones = 5;
    std::vector<bdem::scenes::CrushStone> stones;
    for (int k = 0; k < 5; ++k) stones.push_back(made[k % 2]);
    std::mt19937_64 rng(4);
    auto a = bdem::scenes::assemble_oedometer(p.bed, stones, rng);
    const auto sed = bdem::scenes::sediment_oedometer(p.bed, a);
    REQUIRE(sed.at_rest);
    a.lid = sed.packing.top;
    return a;
  }();
  return bed;
}

}  // namespace

TEST_CASE("oedometer: sedimentation of 6 small stones reaches rest, overlaps bounded, all inside the box", "[oedometer]") {
  bdem::set_threads(1);
  const auto p = small_params();
  const auto stones = bdem::scenes::make_oedometer_stones(p, 7, 2);
  REQUIRE(stones.size() == 6);
  std::mt19937_64 rng(7);
  auto a = bdem::scenes::assemble_oedometer(p, stones, rng);
  // bonds remapped into the aggregate, group = stone id, both ends in that stone
  std::size_t nb = 0;
  for (const auto& s : stones) nb += s.body.bonds.size();
  REQUIRE(a.bonds.size() == nb);
  for (std::size_t b = 0; b < a.bonds.size(); ++b) {
    REQUIRE(a.bonds.group[b] >= 0);
    CHECK(a.stone_of[a.bonds.i[b]] == a.bonds.group[b]);
    CHECK(a.stone_of[a.bonds.j[b]] == a.bonds.group[b]);
  }
  const double weight = a.total_mass * p.gravity;
  const auto r = bdem::scenes::sediment_oedometer(p, a);
  std::cout << "[oedometer] sedimentation: " << a.system.size() << " particles, " << r.steps << " steps, t = " << r.time
            << " s, dt " << r.time_step << " s, KE " << r.kinetic_energy << " J, floor/weight " << r.floor_force / weight
            << ", max overlap/r " << r.packing.max_overlap << " (bound " << p.sediment_overlap << "), height "
            << r.packing.height << " m (start grid " << a.box_height << " m), coordination " << r.packing.coordination
            << ", wall " << r.wall_seconds << " s\n";
  CHECK(r.at_rest);
  CHECK(r.kinetic_energy < p.rest_kinetic_ratio * weight * a.width);
  CHECK(std::abs(r.floor_force / weight - 1) < 1e-3);
  CHECK(r.packing.inside);
  CHECK(r.packing.max_overlap > 0);                   // they touch
  CHECK(r.packing.max_overlap < p.sediment_overlap);  // the whole weight on one contact gives sediment_overlap x r_mean
  CHECK(r.packing.stone_contacts >= 2);               // stacked: 6 stones on a floor of 2 x 2 cells
  CHECK(r.packing.height < 0.7 * a.box_height);       // they fell
  CHECK(r.contacts.max_particle_contacts <= std::size_t(r.assumed_contacts));
  CHECK(r.contacts.max_wall_contacts <= std::size_t(r.assumed_wall_contacts));
  // rigid motion: every bond keeps its length (the stones become the bonded solid unstressed)
  CHECK(worst_bond_length_change(a) < 1e-9);
  for (std::size_t i = 0; i < a.system.size(); ++i) CHECK(a.system.inv_mass[i] == Approx(1.0 / a.system.mass[i]).epsilon(1e-12));
}

TEST_CASE("oedometer: the yield analysis finds the kink of a bilinear curve", "[oedometer]") {
  bdem::scenes::OedometerParams p;
  p.max_stress = 10e6;
  std::vector<bdem::scenes::OedometerSample> s;
  // strain = C (sigma - 0.25 MPa) up to 6 MPa, then 5 C beyond
  const double C = 1e-8;
  for (int k = 0; k <= 2000; ++k) {
    bdem::scenes::OedometerSample x;
    x.stress = x.stress_filtered = 0.25e6 + k * (9.75e6 / 2000);
    x.strain = x.stress <= 6e6 ? C * (x.stress - 0.25e6) : C * (5.75e6) + 5 * C * (x.stress - 6e6);
    s.push_back(x);
  }
  const auto y = bdem::scenes::analyse_yield(p, s, false);
  CHECK(y.yielded);
  CHECK(y.linear_compliance == Approx(C).epsilon(1e-3));
  CHECK(std::abs(y.stress - 6e6) <= 9.75e6 / p.yield_bins + 1);
  // a straight line does not yield
  for (auto& x : s) x.strain = C * (x.stress - 0.25e6);
  CHECK_FALSE(bdem::scenes::analyse_yield(p, s, false).yielded);
}

TEST_CASE("oedometer: the yield does not depend on the sample interval or the lid's impacts", "[oedometer]") {
  // The bilinear curve (C to 6 MPa, 5 C beyond) sampled densely, its instantaneous lid stress
  // with impacts of particles on the lid (+25 % on every seventh sample) and its filtered stress
  // (the load cell) without them. The yield follows the filtered stress, with the crossing
  // interpolated between samples, so every tenth sample gives the same yield and nearly the same
  // C_lin. Following the instantaneous stress (the analysis before 2026-12-24) the impacts reach
  // each level early, and one sample in ten sees other impacts than all of them do.
  bdem::scenes::OedometerParams p;
  p.max_stress = 10e6;
  const double C = 1e-8, delta = 9.75e6 / p.yield_bins;
  std::vector<bdem::scenes::OedometerSample> dense, sparse;
  for (int k = 0; k <= 20000; ++k) {
    bdem::scenes::OedometerSample x;
    x.stress_filtered = 0.25e6 + k * (9.75e6 / 20000);
    x.stress = x.stress_filtered * (k % 7 == 3 ? 1.25 : 1.0);
    x.strain = x.stress_filtered <= 6e6 ? C * (x.stress_filtered - 0.25e6) : C * 5.75e6 + 5 * C * (x.stress_filtered - 6e6);
    dense.push_back(x);
    if (k % 10 == 0) sparse.push_back(x);
  }
  const auto d = bdem::scenes::analyse_yield(p, dense, false);
  const auto sp = bdem::scenes::analyse_yield(p, sparse, false);
  INFO("dense: yield " << d.stress << " Pa, C_lin " << d.linear_compliance << "; every tenth: yield " << sp.stress << " Pa, C_lin "
                       << sp.linear_compliance);
  CHECK(d.yielded);
  CHECK(sp.yielded);
  CHECK(d.stress == sp.stress);
  CHECK(std::abs(d.stress - 6e6) <= delta + 1);
  CHECK(d.linear_compliance == Approx(C).epsilon(1e-3));
  CHECK(sp.linear_compliance == Approx(C).epsilon(1e-3));
  // the instantaneous stress at the samples: its impacts reach every level early, a strain
  // about 25 % of the stress too soon, which bends the resampled curve (here the yield is found
  // 1.5 MPa past the kink)
  const auto old = bdem::scenes::analyse_yield(p, dense, false, bdem::scenes::YieldSignal::instantaneous_at_sample);
  INFO("instantaneous, dense: yield " << old.stress << " Pa");
  CHECK(std::abs(old.stress - 6e6) > 2 * delta);
}

TEST_CASE("oedometer: a slip is not the yield, the collapse after it is", "[oedometer]") {
  // linear (C) to 6 MPa, then 5 C, with three slips on the way: at 1.5, 3 and 4.5 MPa the
  // stress drops to 60 % while the strain jumps by 5 x the strain of one resampled interval,
  // and the lid lands with a 10 % overshoot before the curve goes on stiff (the sample sequence
  // of the slips of docs/oedometer.md, seeds 3 and 4). Every window of the automatic linear
  // range below 6 MPa holds a slip, as on the measured curves.
  bdem::scenes::OedometerParams p;
  p.max_stress = 10e6;
  const double C = 1e-8, delta = 9.75e6 / p.yield_bins, jump = 5 * C * delta;
  std::vector<bdem::scenes::OedometerSample> s;
  double offset = 0;
  auto add = [&](double stress, double strain) {
    bdem::scenes::OedometerSample x;
    x.stress = x.stress_filtered = stress;
    x.strain = strain;
    s.push_back(x);
  };
  auto line = [&](double x) { return offset + (x <= 6e6 ? C * (x - 0.25e6) : C * 5.75e6 + 5 * C * (x - 6e6)); };
  for (int k = 0; k <= 4000; ++k) {
    const double x = 0.25e6 + k * (9.75e6 / 4000);
    for (const double slip : {1.5e6, 3e6, 4.5e6})
      if (x >= slip && x - 9.75e6 / 4000 < slip) {
        add(0.6 * x, line(x) + 0.5 * jump);  // the stress drops while the aggregate gives way
        offset += jump;
        add(1.1 * x, line(x));  // the lid lands: an overshoot, then the stiff curve again
      }
    add(x, line(x));
  }
  // the level alone (the criterion before the window): the first slip is the yield
  p.yield_window = 1;
  const auto old = bdem::scenes::analyse_yield(p, s, false);
  INFO("level alone: linear range " << old.linear_from << " - " << old.linear_to << " Pa, yield " << old.stress << " Pa");
  CHECK(old.yielded);
  CHECK(old.stress < 4.6e6);
  // the window of 5 intervals: the kink at 6 MPa
  p.yield_window = 5;
  const auto y = bdem::scenes::analyse_yield(p, s, false);
  INFO("window 5: linear range " << y.linear_from << " - " << y.linear_to << " Pa, yield " << y.stress << " Pa");
  CHECK(y.yielded);
  CHECK(std::abs(y.stress - 6e6) <= delta + 1);
  // a run that stopped at the strain limit on the runaway: the levels never reached count as
  // soft, so a yield near the end of the curve is found (here the curve ends 2 levels after
  // the kink)
  std::vector<bdem::scenes::OedometerSample> cut;
  for (const auto& x : s)
    if (x.stress <= 6e6 + 2 * delta) cut.push_back(x);
  const auto r = bdem::scenes::analyse_yield(p, cut, true);
  INFO("cut 2 levels past the kink, runaway: yield " << r.stress << " Pa");
  CHECK(r.yielded);
  CHECK(std::abs(r.stress - 6e6) <= delta + 1);
  // without the runaway the intervals past the end of the curve count as stiff: 2 soft of 5 is
  // no majority, so that cut curve has no yield; nor has a curve cut just past a slip
  const auto c = bdem::scenes::analyse_yield(p, cut, false);
  INFO("cut 2 levels past the kink, no runaway: linear range " << c.linear_from << " - " << c.linear_to << " Pa, yield " << c.stress << " Pa");
  CHECK_FALSE(c.yielded);
  std::vector<bdem::scenes::OedometerSample> early;
  for (const auto& x : s)
    if (x.stress <= 4.5e6 + 0.6 * delta) early.push_back(x);
  p.yield_window = 5;
  const auto e = bdem::scenes::analyse_yield(p, early, false);
  INFO("cut after the second slip: yield " << e.stress << " Pa");
  CHECK_FALSE(e.yielded);
}

TEST_CASE("oedometer: a collapse that the lid overshoots is the yield", "[oedometer]") {
  // Linear (C) to 7.855 MPa, then the aggregate gives way: the strain jumps by 16 % while the
  // stress stays, the lid catches up and overshoots through the next levels at almost no strain
  // (0.01 % per level), and the stress settles: the shape of the frictional seed-4 run of
  // docs/oedometer.md ("The yield and the sample interval"). Of the five intervals from the level
  // of the jump only one is soft, so the majority alone misses the yield; the window's secant
  // compliance (0.16 / 5 levels) finds it. A slip (the jump 5 x one level's linear strain) is
  // still not the yield.
  bdem::scenes::OedometerParams p;
  p.max_stress = 10e6;
  const double C = 1e-9, delta = 9.75e6 / p.yield_bins, kink = 0.25e6 + 39 * delta;
  auto curve = [&](double jump) {
    std::vector<bdem::scenes::OedometerSample> s;
    auto add = [&](double stress, double strain) {
      bdem::scenes::OedometerSample x;
      x.stress = x.stress_filtered = stress;
      x.strain = strain;
      s.push_back(x);
    };
    for (int k = 0; k <= 3900; ++k) add(0.25e6 + k * (kink - 0.25e6) / 3900, C * k * (kink - 0.25e6) / 3900);
    const double e0 = C * (kink - 0.25e6);
    for (int k = 1; k <= 100; ++k) add(kink + 0.2 * delta * k / 100, e0 + jump * k / 100);  // gives way
    for (int k = 1; k <= 50; ++k) add(kink + 0.2 * delta + 5.5 * delta * k / 50, e0 + jump + 5e-4 * k / 50);  // the overshoot
    return s;
  };
  const auto collapse = curve(0.16);
  p.yield_window = 5;
  const auto y = bdem::scenes::analyse_yield(p, collapse, false);
  INFO("collapse: linear range " << y.linear_from << " - " << y.linear_to << " Pa, C_lin " << y.linear_compliance << ", yield "
                                 << y.stress << " Pa");
  CHECK(y.yielded);
  CHECK(std::abs(y.stress - kink) <= delta + 1);
  const auto slip = curve(5 * C * delta);
  const auto n = bdem::scenes::analyse_yield(p, slip, false);
  INFO("slip: yield " << n.stress << " Pa");
  CHECK_FALSE(n.yielded);
}

TEST_CASE("oedometer: the largest filtered lid stress leaves out the impacts of a falling lid", "[oedometer]") {
  // A plateau at 8 MPa (the lid holding the target after a collapse) with one impact of the
  // falling lid: 20 microseconds at 25 MPa (the mu = 1 run of docs/oedometer.md reached 25 MPa so),
  // sampled every microsecond, filtered as the run filters the lid stress (first-order low-pass,
  // stress_filter_time 0.1 ms). The instantaneous peak is the impact; the filtered one is the
  // plateau plus what 20 microseconds of 17 MPa excess leave in a 0.1 ms filter,
  // 17 MPa (1 - exp(-0.2)) = 3.08 MPa, far below the impact.
  const double tau = 1e-4, dt = 1e-6;
  std::vector<bdem::scenes::OedometerSample> s;
  double filtered = 8e6;
  for (int k = 0; k < 2000; ++k) {
    bdem::scenes::OedometerSample x;
    x.stress = (k >= 1000 && k < 1020) ? 25e6 : 8e6;
    filtered -= std::expm1(-dt / tau) * (x.stress - filtered);
    x.stress_filtered = filtered;
    x.strain = 0.1 + 1e-6 * k;
    s.push_back(x);
  }
  const auto inst = bdem::scenes::largest_stress(s, false), filt = bdem::scenes::largest_stress(s, true);
  CHECK(inst.stress == 25e6);
  CHECK(inst.strain == s[1000].strain);  // the first sample of the impact
  CHECK(filt.stress == Approx(8e6 + 17e6 * -std::expm1(-0.2)).epsilon(1e-9));
  CHECK(filt.strain == s[1019].strain);  // the filter's peak: the last sample of the impact
  const auto none = bdem::scenes::largest_stress({}, true);
  CHECK(none.stress == 0);
  CHECK(none.strain == 0);
}

TEST_CASE("oedometer: the runaway is the first sample with the given share of the bonds broken, after a precursor burst", "[oedometer]") {
  // The shape of the frictional 90-stone runs of docs/oedometer.md ("The full case with
  // friction"): 40,000 breakable bonds, a precursor burst of 200 breaks at 5.6 MPa (5 % of the
  // bonds per MPa over 0.1 MPa: past the collapse-onset rate of 2 %/MPa), quiet again, then the
  // runaway from 7 MPa. The 2.5 % share (1,000 bonds) is first reached in the runaway.
  std::vector<bdem::scenes::OedometerSample> s;
  for (int k = 0; k <= 100; ++k) {
    bdem::scenes::OedometerSample x;
    x.target = 0.1e6 * k;
    x.stress_filtered = 0.98 * x.target;
    x.strain = 1e-3 * k;
    x.broken = k < 56 ? 0 : k < 70 ? 200 : 200 + std::size_t(400 * (k - 69));
    s.push_back(x);
  }
  const auto* r = bdem::scenes::first_broken_share(s, 40000, 0.025);
  REQUIRE(r != nullptr);
  CHECK(r == &s[71]);  // 200 + 400 x 2 = 1,000: the share reached with equality counts
  CHECK(r->target == Approx(7.1e6));
  CHECK(bdem::scenes::first_broken_share(s, 40000, 0.005) == &s[56]);  // 200 >= 200: the precursor
  CHECK(bdem::scenes::first_broken_share(s, 40000, 0.9) == nullptr);   // 36,000 never reached
  CHECK(bdem::scenes::first_broken_share(s, 0, 0.025) == nullptr);
  CHECK(bdem::scenes::first_broken_share({}, 40000, 0.025) == nullptr);
}

TEST_CASE("oedometer: the automatic linear range skips a compaction stage", "[oedometer]") {
  // compliant compaction (5 C) to 2.7 MPa, linear (C) to 6 MPa, then 5 C: the shape of the
  // 27-stone run of docs/oedometer.md, whose fixed range [0.5, 3] MPa lay in the compaction
  bdem::scenes::OedometerParams p;
  p.max_stress = 10e6;
  const double C = 1e-8;
  auto strain = [&](double x) {
    if (x <= 2.7e6) return 5 * C * (x - 0.25e6);
    if (x <= 6e6) return 5 * C * 2.45e6 + C * (x - 2.7e6);
    return 5 * C * 2.45e6 + C * 3.3e6 + 5 * C * (x - 6e6);
  };
  std::vector<bdem::scenes::OedometerSample> s;
  for (int k = 0; k <= 4000; ++k) {
    bdem::scenes::OedometerSample x;
    x.stress = x.stress_filtered = 0.25e6 + k * (9.75e6 / 4000);
    x.strain = strain(x.stress);
    s.push_back(x);
  }
  const auto y = bdem::scenes::analyse_yield(p, s, false);
  const double delta = 9.75e6 / p.yield_bins;
  INFO("linear range " << y.linear_from << " - " << y.linear_to << " Pa, yield " << y.stress << " Pa");
  CHECK(y.yielded);
  CHECK(y.linear_compliance == Approx(C).epsilon(1e-3));
  CHECK(y.linear_from >= 2.7e6 - delta);
  CHECK(y.linear_to <= 6e6 + delta);
  CHECK(std::abs(y.stress - 6e6) <= delta + 1);
  // the fixed range [2 sigma_c, 0.3 max_stress] = [0.5, 3] MPa mixes both stages (C_lin about
  // 4.5 C), and 3 x that is more than the collapse's 5 C: the yield at 6 MPa is missed
  p.linear_auto = false;
  const auto f = bdem::scenes::analyse_yield(p, s, false);
  CHECK(f.linear_from == Approx(0.5e6));
  CHECK(f.linear_to == Approx(3e6));
  CHECK(f.linear_compliance > 3 * C);
  CHECK_FALSE(f.yielded);
}

// The loading phase keeps the lid on the aggregate and its stress on the target (issue 5,
// deliverable 1): 6 stones of ~30 particles (rigidified, the default), compacted at 0.25 MPa,
// converted, held at 0.25 MPa until the lid is at rest, then ramped to 2 MPa at 100 MPa/s.
// Fails if the hold does not end at rest within 1 % of 0.25 MPa, if the lid loses contact (a
// sample without lid stress at a target above 1.5 MPa), if |target - stress| / target exceeds 5 %
// on the quasi-static part of the ramp (below) or 1 % at the end of the hold. Slow (stones, sedimentation, 1e6 bonded
// steps): excluded from the sanitizer pass of .ci/run.
TEST_CASE("oedometer: the lid stress tracks the target ramp of a small aggregate, no loss of contact",
          "[oedometer][oedometer_loading]") {
  bdem::set_threads(1);
  bdem::scenes::OedometerParams p;
  p.stones = 6;
  p.stone.particles = 30;
  p.grid_gap = 0.02;
  p.max_stress = 2e6;
  p.stress_rate = 1e8;
  p.relax_time = 0.15;
  p.lag_check_from = 1.5e6;
  // The pass of this case depends on the particular packing (a frictionless slip at about 1.53
  // MPa on this one, see below); any change of the rigid phases' rounding or time step gives
  // another packing of the same statistics, on which the first slip comes elsewhere (measured:
  // at 0.5 MPa with the per-body step in both rigid phases, and with the lists without pairs
  // inside a stone alone). So this case keeps the rigid settings it was written with: the
  // Gershgorin time-step bound and the plain half neighbor lists (bitwise the earlier run); the
  // compaction as it was then: Gershgorin step, lid mass raised with the step, no rattler
  // exemption, 50 ms stages (with the per-body step, the implicit lid and the auto time limit of
  // the compaction this aggregate slips at 0.64 MPa, measured); and the bonded phase's step of
  // then, guard x 0.5. (At the default, spectral x 0.9, the same packing passes every check but
  // the last: the lag at the end of the 0.9 ms hold after the slip's ring-down is 1.05 % against
  // 0.34 %; the lid mass is the same, 0.286 kg, so that is the ring-down of another trajectory
  // after the slip, not a heavier lid.)
  p.rigid_body_bound = false;
  p.rigid_skip_internal_pairs = false;
  p.rigid_body_bound_compaction = false;
  p.compaction_piston_implicit = false;
  p.rattler_load_fraction = 0;
  p.compaction_max_time = 0.05;
  p.stone.rock.time_step_method = bdem::scenes::TimeStepMethod::guard;
  p.stone.rock.dt_fraction = 0.5;
  p.relax_damping_rate = 2000;  // the hold's damping of then (the default is 500/s since 2026-12-22)
  p.sample_every = 200;
  REQUIRE(p.stone.rigidify);  // the default: stones without zero-stiffness modes
  const auto stones = bdem::scenes::make_oedometer_stones(p, 1, 2);
  std::mt19937_64 rng(1);
  auto a = bdem::scenes::assemble_oedometer(p, stones, rng);
  CHECK(bdem::scenes::stone_floppy_modes(a) == 0);
  bdem::scenes::sediment_oedometer(p, a);
  const auto c = bdem::scenes::compact_oedometer(p, a);
  const auto r = bdem::scenes::load_oedometer(p, a);
  std::size_t zero_above = 0;
  for (const auto& s : r.samples)
    if (s.target >= p.lag_from() && !(s.stress > 0)) ++zero_above;
  // Quasi-static part of the ramp: from 0.5 MPa (2 sigma_c, after the first compaction) up to the
  // first sample whose kinetic energy exceeds 1 % of the work the lid has done on the sample (a
  // slip of the frictionless stones: the aggregate gives way and no stress control can hold the
  // stress; this aggregate has one at about 1.53 MPa, where the ratio jumps from below 1e-3 to
  // 0.01 and then 0.76, and the stress drops to a third).
  const double A = a.width * a.width;
  double work = 0, worst_qs = 0, slip_at = 0;
  for (std::size_t k = 1; k < r.samples.size(); ++k) {
    const auto& s0 = r.samples[k - 1];
    const auto& s1 = r.samples[k];
    work += 0.5 * (s0.stress + s1.stress) * A * (s0.height - s1.height);
    if (s1.target < 0.5e6) continue;
    if (s1.kinetic_energy > 1e-2 * work) {
      slip_at = s1.target;
      break;
    }
    worst_qs = std::max(worst_qs, std::abs(s1.target - s1.stress) / s1.target);
  }
  std::cout << "[oedometer] loading: compaction at rest " << c.stiff.at_rest << ", relaxation at rest " << r.relax_at_rest
            << " after " << r.relax_steps << " steps, stress after relaxation " << r.stress_after_relaxation
            << " Pa, zero-stress samples " << r.zero_stress_samples << " (" << zero_above << " above " << p.lag_from()
            << " Pa), max |lag| / target from 0.5 MPa to the first slip (target " << slip_at << " Pa) " << worst_qs
            << ", above " << p.lag_from() << " Pa " << r.max_lag_fraction << ", at the end " << r.final_lag_fraction
            << ", max stress " << r.max_measured_stress << " Pa, strain " << r.final_strain << ", time step " << r.time_step
            << " s (" << r.time_step_method << "), lid mass " << r.piston_mass << " kg\n";
  // the rigid stones carry the lid after the conversion: the hold ends at rest on the target
  CHECK(r.relax_at_rest);
  CHECK(std::abs(r.stress_after_relaxation / p.compaction_stress - 1) < 0.01);
  CHECK(zero_above == 0);
  CHECK(worst_qs < 0.05);
  CHECK((slip_at == 0 || slip_at > 1e6));  // quasi-static at least to half the ramp
  CHECK(r.final_lag_fraction < 0.01);
}

namespace {

// Two stones of 2 x 2 x 2 touching spheres (all 28 pairs of a stone bonded at their distance),
// one on the other in a 30 mm box, lid on the top: a bonded phase of a few hundred steps in
// which bonds break, without making and compacting real stones.
bdem::scenes::OedometerAssembly two_cube_stones() {
  bdem::scenes::OedometerAssembly a;
  const double r = 0.004, k = 1e7, rho = 2700;
  a.width = 0.03;
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d c(0.5 * a.width + (s ? 0.3 * r : 0.0), 0.5 * a.width, s ? 6 * r : 2 * r);
    const auto first = bdem::Index(a.system.size());
    for (int n = 0; n < 8; ++n) {
      const Eigen::Vector3d x = c + r * Eigen::Vector3d(n & 1 ? 1 : -1, n & 2 ? 1 : -1, n & 4 ? 1 : -1);
      a.system.add(x, r, rho);
      a.stone_of.push_back(s);
      a.cluster.push_back(-1);
      a.total_mass += a.system.mass.back();
      a.spheres_volume += bdem::sphere_volume(r);
    }
    for (int i = 0; i < 8; ++i)
      for (int j = i + 1; j < 8; ++j) {
        const double d = (a.system.x[first + i] - a.system.x[first + j]).norm();
        a.bonds.add(first + i, first + j, k, 2.0, 100.0, 400.0, true, s);
        a.bonds.rest_length.push_back(d);
      }
    a.stone_volume.push_back(std::pow(4 * r, 3));
    a.stone_particles.push_back(8);
  }
  double top = 0;
  for (std::size_t i = 0; i < a.system.size(); ++i) top = std::max(top, a.system.x[i].z() + a.system.radius[i]);
  a.lid = top;
  a.box_height = 2 * top;
  a.mean_radius = r;
  a.mean_bond_stiffness = k;
  a.stones_volume = 2 * std::pow(4 * r, 3);
  a.stone_particles_min = a.stone_particles_max = 8;
  a.stone_particles_mean = 8;
  a.converted_at_stress = 5e3;
  return a;
}

// The loading of two_cube_stones(): a short hold and a fast ramp to 2 MPa, dense samples.
bdem::scenes::OedometerParams two_cube_params() {
  bdem::scenes::OedometerParams p;
  p.max_stress = 2e6;
  p.stress_rate = 1e9;
  p.relax_time = 1e-3;
  p.sample_every = 10;
  return p;
}

}  // namespace

TEST_CASE("oedometer: a bonded phase saved between two steps and continued ends exactly like the uninterrupted one",
          "[oedometer][checkpoint]") {
  bdem::set_threads(1);
  bdem::scenes::OedometerParams p = two_cube_params();
  const auto a = two_cube_stones();
  std::vector<Eigen::Vector3d> x_full;
  bdem::scenes::OedometerCallbacks cb_full;
  cb_full.on_end = [&](const bdem::scenes::OedometerSim& sim) { x_full = sim.system().x; };
  const auto full = bdem::scenes::load_oedometer(p, a, cb_full);
  std::cout << "[oedometer] checkpoint case: " << full.relax_steps << " + " << full.loading_steps << " steps, "
            << full.broken_total << " of " << full.breakable_bonds << " bonds broken, collapse " << full.collapse_detected
            << ", stopped by " << full.stopped_by << ", max stress " << full.max_measured_stress << " Pa, final strain "
            << full.final_strain << "\n";
  REQUIRE(full.relax_steps > 100);
  REQUIRE(full.loading_steps > 100);
  REQUIRE(full.broken_total > 0);  // the saved state includes a break log and damaged bonds
  // the hold's wall time is measured at the first loading step and lies inside the bonded phase's
  CHECK(full.relax_wall_seconds > 0);
  CHECK(full.relax_wall_seconds < full.wall_seconds);
  const auto file = std::filesystem::temp_directory_path() / ("bdem_test_oedometer_ckpt_" + std::to_string(::getpid()) + ".bin");
  for (const std::size_t at : {full.relax_steps / 2, full.relax_steps + full.loading_steps / 2}) {
    INFO("checkpoint after step " << at);
    {
      bdem::scenes::OedometerLoadRun run(p, a);
      while (run.sim().steps() < at) run.advance();
      bdem::io::CheckpointSections extra;
      auto w = extra.add("test/oedometer");
      run.state_for_checkpoint().write(w);
      bdem::io::save_checkpoint(file, run.sim(), extra);
    }
    bdem::scenes::OedometerSim sim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}});
    const auto extra = bdem::io::load_checkpoint(file, sim);
    bdem::scenes::OedometerLoadState state;
    auto r = extra.reader("test/oedometer");
    state.read(r);
    CHECK(state.phase == (at < full.relax_steps ? bdem::scenes::OedometerLoadState::Phase::relaxing
                                                : bdem::scenes::OedometerLoadState::Phase::loading));
    bdem::scenes::OedometerLoadRun cont(p, a, std::move(sim), std::move(state));
    while (!cont.finished()) cont.advance();
    std::vector<Eigen::Vector3d> x;
    bdem::scenes::OedometerCallbacks cb;
    cb.on_end = [&](const bdem::scenes::OedometerSim& s) { x = s.system().x; };
    const auto res = cont.finish(cb);
    CHECK(res.stopped_by == full.stopped_by);
    CHECK(res.relax_steps == full.relax_steps);
    CHECK(res.loading_steps == full.loading_steps);
    CHECK(res.broken_total == full.broken_total);
    CHECK(res.broken_in_relaxation == full.broken_in_relaxation);
    CHECK(res.collapse_detected == full.collapse_detected);
    CHECK(res.collapse_stress == full.collapse_stress);
    CHECK(res.max_lag_fraction == full.max_lag_fraction);
    CHECK(res.max_wall_speed == full.max_wall_speed);
    CHECK(res.max_measured_stress == full.max_measured_stress);
    CHECK(res.final_strain == full.final_strain);
    CHECK(res.fragments == full.fragments);
    // the wall times carry across the restart (a checkpoint of the loading keeps the hold's)
    CHECK(res.relax_wall_seconds > 0);
    CHECK(res.relax_wall_seconds < res.wall_seconds);
    REQUIRE(res.samples.size() == full.samples.size());
    bool same = true;
    for (std::size_t k = 0; k < res.samples.size(); ++k) {
      const auto &s = res.samples[k], &f = full.samples[k];
      same = same && s.time == f.time && s.target == f.target && s.stress == f.stress && s.stress_bottom == f.stress_bottom &&
             s.strain == f.strain && s.broken == f.broken && s.kinetic_energy == f.kinetic_energy &&
             s.wall_velocity == f.wall_velocity && s.dynamic_stress == f.dynamic_stress && s.touching == f.touching;
    }
    CHECK(same);
    CHECK(x == x_full);
  }
  std::filesystem::remove(file);
}

TEST_CASE("oedometer: the spectral time step of the bonded phase is at least the guard's, and a saved state keeps it",
          "[oedometer][spectral]") {
  bdem::set_threads(1);
  bdem::scenes::OedometerParams p = two_cube_params();
  const auto a = two_cube_stones();
  p.stone.rock.time_step_method = bdem::scenes::TimeStepMethod::guard;
  p.stone.rock.dt_fraction = 0.5;
  const auto guard = bdem::scenes::load_oedometer(p, a);
  p.stone.rock.time_step_method = bdem::scenes::TimeStepMethod::spectral;
  p.stone.rock.dt_fraction = 0.9;
  const auto spec = bdem::scenes::load_oedometer(p, a);
  std::cout << "[oedometer] spectral case: guard step " << guard.time_step << " s (critical " << guard.critical_time_step
            << "), spectral " << spec.spectral_time_step << " s, with allowance " << spec.stable_time_step << " s, step "
            << spec.time_step << " s; loading steps " << guard.loading_steps << " / " << spec.loading_steps << "\n";
  CHECK(guard.time_step_method == "guard");
  CHECK(guard.stable_time_step == guard.critical_time_step);
  CHECK(spec.time_step_method == "spectral");
  CHECK(spec.critical_time_step == guard.critical_time_step);  // the same aggregate at the conversion
  // the step with the allowance is never below the guard's, and never above the spectral step without it
  CHECK(spec.stable_time_step >= spec.critical_time_step);
  CHECK(spec.spectral_time_step >= spec.stable_time_step);
  CHECK(spec.time_step == Approx(0.9 * spec.stable_time_step).epsilon(1e-12));
  // both runs reach the same end (the strain limit or the end of the hold), with finite fields
  CHECK(spec.stopped_by == guard.stopped_by);
  CHECK(std::isfinite(spec.max_measured_stress));
  CHECK(std::isfinite(spec.final_strain));
  CHECK(spec.loading_steps < guard.loading_steps);  // guard: 0.5 x its smaller step
  // a saved loading state carries the method and the steps
  bdem::scenes::OedometerLoadRun run(p, a);
  while (run.sim().steps() < spec.relax_steps + 10) run.advance();
  bdem::io::CheckpointSections extra;
  auto w = extra.add("test/oedometer");
  run.state_for_checkpoint().write(w);
  bdem::scenes::OedometerLoadState st;
  auto r = extra.reader("test/oedometer");
  st.read(r);
  CHECK(st.res.time_step_method == "spectral");
  CHECK(st.res.stable_time_step == spec.stable_time_step);
  CHECK(st.res.spectral_time_step == spec.spectral_time_step);
}

TEST_CASE("oedometer: a rigid time step above the rigid bound is refused", "[oedometer]") {
  bdem::scenes::OedometerParams p;
  p.rigid_dt_fraction = 1.0;
  CHECK_NOTHROW(p.validate());
  p.rigid_dt_fraction = 1.01;
  CHECK_THROWS_WITH(p.validate(), Catch::Matchers::Contains("rigid_dt_fraction"));
}

// wait_lag_fraction: the ramp's clock stops while the lid stress lags the target by more than the
// fraction. Fails if a sample's target rose faster than the ramp rate, if the wait is not
// reported, if the run with the wait off differs from the default, or if the ramp and hold are not
// counted on the target's clock (the waiting run must be longer by the time waited). (A lid slowed
// to 2 mm/s on this frictionless column waits for 4.8 s and ends at the strain limit without lid
// stress: the column gives way, which is no test of the wait.)
TEST_CASE("oedometer: a target that waits for the lid never runs ahead of the ramp, which runs on the target clock",
          "[oedometer][stress_control]") {
  bdem::set_threads(1);
  bdem::scenes::OedometerParams p = two_cube_params();
  p.compaction_stress = 0.02e6;  // low stresses: no bond breaks, the stack stays standing
  p.max_stress = 0.4e6;
  p.stress_rate = 1e8;
  auto a = two_cube_stones();
  for (std::size_t i = 0; i < a.system.size(); ++i)  // the upper cube straight above the lower: a column that cannot tip
    if (a.stone_of[i] == 1) a.system.x[i].x() = a.system.x[i - 8].x();
  const auto base = bdem::scenes::load_oedometer(p, a);
  std::cout << "[oedometer] waiting target, base: stopped by " << base.stopped_by << ", broken " << base.broken_total
            << ", final lag " << base.final_lag_fraction << ", loading steps " << base.loading_steps << "\n";
  p.wait_lag_fraction = 0;
  const auto off = bdem::scenes::load_oedometer(p, a);
  CHECK(off.target_wait == 0);
  CHECK(off.loading_steps == base.loading_steps);
  CHECK(off.max_measured_stress == base.max_measured_stress);  // bitwise: off is the default
  p.wait_lag_fraction = 0.05;
  p.max_wall_speed = 0.05;  // a slower lid than the ramp needs at its start: the target waits
  const auto wait = bdem::scenes::load_oedometer(p, a);
  p.wait_lag_fraction = 0;
  const auto run_on = bdem::scenes::load_oedometer(p, a);
  std::cout << "[oedometer] waiting target: waited " << wait.target_wait << " s, loading steps " << wait.loading_steps
            << " (on its clock " << run_on.loading_steps << "), final lag " << wait.final_lag_fraction << " ("
            << run_on.final_lag_fraction << "), largest overshoot " << wait.max_overshoot_fraction << " ("
            << run_on.max_overshoot_fraction << "), stopped by " << wait.stopped_by << "\n";
  CHECK(wait.target_wait > 0);
  REQUIRE(wait.samples.size() > 2);
  for (std::size_t k = 1; k < wait.samples.size(); ++k) {
    const auto& s0 = wait.samples[k - 1];
    const auto& s1 = wait.samples[k];
    CHECK(s1.target - s0.target <= p.stress_rate * (s1.time - s0.time) * (1 + 1e-9) + 1e-6);
  }
  // the ramp and the hold are counted on the target's clock: the run is longer by the wait
  CHECK(wait.stopped_by == "max_stress_held");
  CHECK(run_on.stopped_by == "max_stress_held");
  const double extra = double(wait.loading_steps) - double(run_on.loading_steps);
  CHECK(std::abs(extra * wait.time_step - wait.target_wait) <= 1.01 * double(p.sample_every) * wait.time_step);
}

// The rigid compaction stages with the per-body time step (rigid_body_bound_compaction) and the
// implicit lid piston (compaction_piston_implicit): the lid keeps its physical mass, and even a
// lid 100x lighter than the default (piston_mass_ratio 0.01), whose explicit update would be
// unstable on its contact springs at this step (omega_p dt > 2, checked), stays stable: every
// stage holds its target stress (soft stage at rest on sigma_c, unloading and stiffening on
// sigma_u), no non-finite state, the lid never leaves the stones after the ramp. Two stones of
// 2 x 2 x 2 spheres (two_cube_stones), so it takes well under a second.
TEST_CASE("oedometer: the compaction with the per-body step keeps a light implicit lid stable and on target", "[oedometer]") {
  bdem::set_threads(1);
  bdem::scenes::OedometerParams p;
  p.rigid_body_bound_compaction = true;
  p.compaction_piston_implicit = true;
  p.piston_mass_ratio = 0.01;
  auto a = two_cube_stones();
  a.mean_stone_diameter = std::cbrt(6 * a.stones_volume / 2 / std::numbers::pi);
  const double A = a.width * a.width;
  const double n_layer = A / (2 * std::sqrt(3.0) * a.mean_radius * a.mean_radius);
  const double m_mean = a.total_mass / double(a.system.size());
  std::size_t checks = 0, lost = 0;
  bool finite = true;
  double worst_after_ramp = 0;  // |lid stress / target - 1| of the soft stage's checks from 2 ramp times on
  int stage = 0;
  double last_time = 0;
  const auto c = bdem::scenes::compact_oedometer(p, a, [&](const bdem::scenes::OedometerRigidSim&, const bdem::scenes::RigidPhaseResult& r) {
    if (r.time < last_time) ++stage;  // a new stage starts at t = 0
    last_time = r.time;
    ++checks;
    finite = finite && std::isfinite(r.lid_stress) && std::isfinite(r.lid_velocity) && std::isfinite(r.kinetic_energy);
    if (stage == 0 && r.time > 2 * p.compaction_ramp_time) {
      lost += r.lid_stress == 0;
      worst_after_ramp = std::max(worst_after_ramp, std::abs(r.lid_stress / p.compaction_stress - 1));
    }
  });
  const double su = p.unload_stress();
  std::cout << "[oedometer] light implicit lid, per-body step: piston " << c.soft.piston_mass << " kg, omega_p dt " << c.soft.piston_omega_dt
            << " (soft) " << c.stiff.piston_omega_dt << " (last stiffening), soft at rest " << c.soft.at_rest << " after " << c.soft.steps
            << " steps of " << c.soft.time_step << " s, lid stress " << c.soft.lid_stress << " Pa (worst check after the ramp "
            << worst_after_ramp << "), unload " << c.unload.lid_stress << " Pa at rest " << c.unload.at_rest << ", stiffening "
            << c.stiff.lid_stress << " Pa at rest " << c.stiff.at_rest << ", " << checks << " checks\n";
  CHECK(finite);
  CHECK(c.soft.piston_mass == Approx(0.01 * n_layer * m_mean).epsilon(1e-12));  // not raised by the step
  CHECK(c.stiff.piston_mass == Approx(c.soft.piston_mass).epsilon(1e-12));
  CHECK(c.soft.piston_omega_dt > 2);  // beyond the explicit update's limit
  CHECK(c.soft.at_rest);
  CHECK(std::abs(c.soft.lid_stress / p.compaction_stress - 1) < p.compaction_tolerance);
  CHECK(lost == 0);
  CHECK(worst_after_ramp < 0.1);
  CHECK(std::abs(c.unload.lid_stress / su - 1) < p.compaction_tolerance);
  CHECK(std::abs(c.stiff.lid_stress / su - 1) < p.compaction_tolerance);
}

TEST_CASE("oedometer: rescaling a saved aggregate's strengths equals making its stones with that strength scale", "[oedometer]") {
  bdem::set_threads(1);
  auto p = small_params();
  p.stones = 2;
  p.box_width = 0.2;  // m: room for two stones on the grid
  p.stone.particles = 20;
  const auto made1 = bdem::scenes::make_oedometer_stones(p, 3, 1);
  std::mt19937_64 rng1(3);
  auto a = bdem::scenes::assemble_oedometer(p, made1, rng1);
  CHECK(a.strength_scale == 1);
  p.strength_scale = 2.5;
  const auto made2 = bdem::scenes::make_oedometer_stones(p, 3, 1);
  std::mt19937_64 rng2(3);
  const auto b = bdem::scenes::assemble_oedometer(p, made2, rng2);
  CHECK(b.strength_scale == 2.5);
  // a file round trip keeps the scale the bonds were made with
  const auto file = std::filesystem::temp_directory_path() / ("bdem_oedo_scale_" + std::to_string(::getpid()) + ".bin");
  bdem::scenes::save_oedometer_assembly(file, a, "assembled");
  auto loaded = bdem::scenes::load_oedometer_assembly(file).first;
  std::filesystem::remove(file);
  CHECK(loaded.strength_scale == 1);
  bdem::scenes::rescale_oedometer_strengths(loaded, 2.5);
  CHECK(loaded.strength_scale == 2.5);
  REQUIRE(loaded.bonds.size() == b.bonds.size());
  REQUIRE(loaded.system.size() == b.system.size());
  double worst = 0;
  std::size_t same_pairs = 0;
  for (std::size_t k = 0; k < b.bonds.size(); ++k) {
    same_pairs += loaded.bonds.i[k] == b.bonds.i[k] && loaded.bonds.j[k] == b.bonds.j[k] && loaded.bonds.stiffness[k] == b.bonds.stiffness[k];
    worst = std::max({worst, std::abs(loaded.bonds.tensile_strength[k] / b.bonds.tensile_strength[k] - 1),
                      std::abs(loaded.bonds.compressive_strength[k] / b.bonds.compressive_strength[k] - 1)});
  }
  CHECK(same_pairs == b.bonds.size());
  CHECK(worst < 1e-12);
  // and the factor is not 1: the unscaled aggregate differs by 2.5
  CHECK(b.bonds.tensile_strength[0] == Approx(2.5 * a.bonds.tensile_strength[0]).epsilon(1e-12));
  CHECK_THROWS_AS(bdem::scenes::rescale_oedometer_strengths(loaded, -1.0), bdem::InvalidParameter);
}

TEST_CASE("oedometer: a saved aggregate carries the parameters its stones were made with", "[oedometer]") {
  bdem::set_threads(1);
  auto p = small_params();
  p.stones = 2;
  p.box_width = 0.2;  // m
  p.stone.particles = 20;
  p.stone.rock.bond_gap = 0.1;
  p.stone.rigidity_max_gap = 0.6;
  const auto made = bdem::scenes::make_oedometer_stones(p, 3, 1);
  std::mt19937_64 rng(5);
  const auto a = bdem::scenes::assemble_oedometer(p, made, rng);
  REQUIRE(a.has_recipe);
  const auto file = std::filesystem::temp_directory_path() / ("bdem_oedo_recipe_" + std::to_string(::getpid()) + ".bin");
  bdem::scenes::save_oedometer_assembly(file, a, "assembled");
  const auto loaded = bdem::scenes::load_oedometer_assembly(file).first;
  std::filesystem::remove(file);
  REQUIRE(loaded.has_recipe);
  // a command with other stone parameters takes the aggregate's and names each difference
  auto q = small_params();
  q.stone.particles = 175;
  q.stone.stone.size = 0.04;
  const auto diff = bdem::scenes::apply_oedometer_recipe(loaded, q);
  CHECK(q.stone.particles == 20);
  CHECK(q.stone.stone.size == p.stone.stone.size);
  CHECK(q.stone.rock.bond_gap == 0.1);
  CHECK(q.stone.rigidity_max_gap == 0.6);
  CHECK(q.stone.rock.tensile_strength == p.stone.rock.tensile_strength);
  auto names = [&](const std::string& key) {
    for (const auto& d : diff)
      if (d.rfind(key + " = ", 0) == 0) return true;
    return false;
  };
  CHECK(diff.size() == 4);
  CHECK(names("particles"));
  CHECK(names("stone_size"));
  CHECK(names("bond_gap"));
  CHECK(names("rigidity_max_gap"));
  // the same command again: nothing differs
  CHECK(bdem::scenes::apply_oedometer_recipe(loaded, q).empty());
  // an aggregate without the record leaves the parameters alone
  auto old = loaded;
  old.has_recipe = false;
  auto r = small_params();
  CHECK(bdem::scenes::apply_oedometer_recipe(old, r).empty());
  CHECK(r.stone.particles == small_params().stone.particles);
}

TEST_CASE("oedometer: the sedimentation time limit scales with the box height, at least 5 s, unless set", "[oedometer]") {
  bdem::scenes::OedometerParams p;
  bdem::scenes::OedometerAssembly a;
  a.box_height = 2.937;  // m, the default full case of seed 3 (24 grid pitches of 0.1224 m)
  // eta H_box / g = 10 x 2.937 / 9.81 = 2.994 s; x 3
  CHECK(bdem::scenes::sediment_time_limit(p, a) == Approx(3 * 10 * 2.937 / 9.81).epsilon(1e-12));
  a.box_height = 0.3;  // a small box: the 5 s floor
  CHECK(bdem::scenes::sediment_time_limit(p, a) == 5.0);
  p.sediment_damping_rate = 100;  // heavier damping: slower fall, longer limit
  CHECK(bdem::scenes::sediment_time_limit(p, a) == Approx(3 * 100 * 0.3 / 9.81).epsilon(1e-12));
  p.sediment_max_time = 2.5;  // a fixed limit wins
  CHECK(bdem::scenes::sediment_time_limit(p, a) == 2.5);
  p.sediment_max_time = -1;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("sediment_max_time"));
}

namespace {

/// (1 + gap) x twice the largest reach of a member surface from the stone's centre of mass, m
double stone_pitch(const bdem::scenes::CrushStone& s, double gap) {
  const auto& X = s.body.system;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0;
  for (std::size_t i = 0; i < X.size(); ++i) {
    c += X.mass[i] * X.x[i];
    m += X.mass[i];
  }
  c /= m;
  double reach = 0;
  for (std::size_t i = 0; i < X.size(); ++i) reach = std::max(reach, (X.x[i] - c).norm() + X.radius[i]);
  return (1 + gap) * 2 * reach;
}

/// smallest gap between spheres of two different stones over (r_i + r_j); every particle inside
/// [0, L] x [0, W] x [0, H]
double assembly_min_gap(const bdem::scenes::OedometerAssembly& a, bool& inside) {
  const auto& X = a.system;
  double worst = std::numeric_limits<double>::infinity();
  inside = true;
  for (std::size_t i = 0; i < X.size(); ++i) {
    const auto& x = X.x[i];
    const double r = X.radius[i];
    inside = inside && x.x() - r >= 0 && x.y() - r >= 0 && x.z() - r >= 0 && x.x() + r <= a.box_length() && x.y() + r <= a.width &&
             x.z() + r <= a.box_height;
    for (std::size_t j = i + 1; j < X.size(); ++j)
      if (a.stone_of[i] != a.stone_of[j])
        worst = std::min(worst, (X.x[i] - X.x[j]).norm() / (r + X.radius[j]) - 1);
  }
  return worst;
}

}  // namespace

TEST_CASE("oedometer: one large stone leaves the other layers of the start grid their own pitch", "[oedometer]") {
  auto p = small_params();
  p.stones = 1;  // one stone made, copied
  const auto made = bdem_test::lattice_oedometer_stones(p, 11);
  REQUIRE(made.size() == 1);
  p.stones = 12;
  // twelve copies of one stone (one pitch), stone 3 made twice as large (positions and radii about its centre)
  std::vector<bdem::scenes::CrushStone> stones(12, made[0]);
  const double small = stone_pitch(made[0], p.grid_gap);
  {
    auto& X = stones[3].body.system;
    const double f = 2 * small / stone_pitch(stones[3], p.grid_gap);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < X.size(); ++i) c += X.x[i] / double(X.size());
    for (std::size_t i = 0; i < X.size(); ++i) {
      X.x[i] = c + f * (X.x[i] - c);
      X.radius[i] *= f;
      X.mass[i] *= f * f * f;
      X.inv_mass[i] = 1 / X.mass[i];
    }
  }
  const double large = stone_pitch(stones[3], p.grid_gap);
  REQUIRE(large == Approx(2 * small).epsilon(1e-9));
  p.box_width = 2.5 * small;  // one large stone per row (2.5 / 2), at least two small ones
  bool inside = false;

  p.grid_layer_pitch = false;  // one pitch from the largest stone: one stone per layer
  std::mt19937_64 rng_u(5);
  const auto u = bdem::scenes::assemble_oedometer(p, stones, rng_u);
  CHECK(u.grid_per_row == 1);
  CHECK(u.grid_layers == 12);
  CHECK(u.grid_pitch == Approx(large).epsilon(1e-12));
  CHECK(u.box_height == Approx(13 * large).epsilon(1e-12));
  CHECK(assembly_min_gap(u, inside) > 0);
  CHECK(inside);

  p.grid_layer_pitch = true;  // the default: stones 0-2 (2 x 2 cells), stone 3 alone, 4-7, 8-11
  std::mt19937_64 rng_l(5);
  const auto l = bdem::scenes::assemble_oedometer(p, stones, rng_l);
  CHECK(l.grid_per_row == 2);
  CHECK(l.grid_layers == 4);
  CHECK(l.grid_pitch == Approx(large).epsilon(1e-12));
  CHECK(l.box_height == Approx(5 * large).epsilon(1e-12));  // four layers a pitch D apart
  CHECK(assembly_min_gap(l, inside) > 0);
  CHECK(inside);
  // stone 3 has a layer of its own: its particles above every particle of stones 0-2, below 4-11
  double lo3 = 1e9, hi3 = -1e9, hi_below = -1e9, lo_above = 1e9;
  for (std::size_t i = 0; i < l.system.size(); ++i) {
    const auto k = l.stone_of[i];
    const double z = l.system.x[i].z(), r = l.system.radius[i];
    if (k == 3) {
      lo3 = std::min(lo3, z - r);
      hi3 = std::max(hi3, z + r);
    } else if (k < 3) {
      hi_below = std::max(hi_below, z + r);
    } else {
      lo_above = std::min(lo_above, z - r);
    }
  }
  CHECK(hi_below < lo3);
  CHECK(hi3 < lo_above);

  // stones of equal pitch: both layouts give the same grid
  std::vector<bdem::scenes::CrushStone> same(9, made[0]);
  p.stones = 9;
  std::mt19937_64 r1(5), r2(5);
  const auto e1 = bdem::scenes::assemble_oedometer(p, same, r1);
  p.grid_layer_pitch = false;
  const auto e2 = bdem::scenes::assemble_oedometer(p, same, r2);
  CHECK(e1.grid_per_row == 2);
  CHECK(e2.grid_per_row == 2);
  CHECK(e1.grid_layers == 3);
  CHECK(e2.grid_layers == 3);
  CHECK(e1.box_height == e2.box_height);
  for (std::size_t i = 0; i < e1.system.size(); ++i) CHECK(e1.system.x[i] == e2.system.x[i]);  // bit for bit
}

TEST_CASE("oedometer: a box of length 1.5 W holds 1.5x the stones per layer, all inside and apart", "[oedometer][sleeper]") {
  auto p = small_params();
  p.stones = 1;
  const auto made = bdem_test::lattice_oedometer_stones(p, 11);
  const double d = stone_pitch(made[0], p.grid_gap);
  p.stones = 12;
  const std::vector<bdem::scenes::CrushStone> stones(12, made[0]);
  p.box_width = 2.2 * d;  // 2 per row along y
  p.box_length_ratio = 1.5;  // L = 3.3 d: 3 per row along x, 6 per layer
  std::mt19937_64 rng(5);
  const auto a = bdem::scenes::assemble_oedometer(p, stones, rng);
  CHECK(a.box_length() == Approx(1.5 * a.width).epsilon(1e-15));
  CHECK(a.area() == Approx(1.5 * a.width * a.width).epsilon(1e-15));
  CHECK(a.grid_layers == 2);
  bool inside = false;
  CHECK(assembly_min_gap(a, inside) > 0);
  CHECK(inside);
  // stones spread over the whole length: some particle beyond 2 W (a square cell would stop at W)
  double xmax = 0;
  for (const auto& x : a.system.x) xmax = std::max(xmax, x.x());
  CHECK(xmax > 2 * d);
  // the default box keeps its volume: L W^2 = stones x V / fill fraction
  auto q = small_params();
  q.box_length_ratio = 1.5;
  CHECK(q.length() * q.width() * q.width() == Approx(q.stones * bdem::mean_stone_volume(q.stone.stone) / q.fill_solid_fraction));
}

TEST_CASE("oedometer: the inflation's start grid is a dilute cube of cells, stones apart, cells drawn at random", "[oedometer]") {
  auto p = small_params();
  p.stones = 1;
  const auto made = bdem_test::lattice_oedometer_stones(p, 11);
  const double d = stone_pitch(made[0], p.grid_gap);
  p.stones = 10;  // 3 x 3 x 3 cells (2 x 2 x 2 hold 8)
  p.generation = bdem::scenes::AggregateMethod::inflation;
  const std::vector<bdem::scenes::CrushStone> stones(10, made[0]);
  std::mt19937_64 rng(3);
  const auto a = bdem::scenes::assemble_oedometer(p, stones, rng);
  CHECK(a.grid_per_row == 3);
  CHECK(a.grid_layers == 3);
  CHECK(a.width == Approx(3 * d).epsilon(1e-12));
  CHECK(a.box_length() == Approx(a.width).epsilon(1e-15));
  CHECK(a.lid == Approx(a.width).epsilon(1e-15));
  CHECK(a.box_height == a.lid);
  bool inside = false;
  CHECK(assembly_min_gap(a, inside) > 0);
  CHECK(inside);
  // the cells are drawn at random: the top layer is not the empty one
  double top = 0;
  for (std::size_t i = 0; i < a.system.size(); ++i) top = std::max(top, a.system.x[i].z());
  CHECK(top > 2 * d);
  // a sleeper box: L = 1.5 W, H = W; 10 stones need n = 2 (3 x 2 x 2 = 12 cells)
  p.box_length_ratio = 1.5;
  std::mt19937_64 rng2(3);
  const auto b = bdem::scenes::assemble_oedometer(p, stones, rng2);
  CHECK(b.grid_per_row == 2);
  CHECK(b.box_length() == Approx(3 * d).epsilon(1e-12));
  CHECK(assembly_min_gap(b, inside) > 0);
  CHECK(inside);
  // the box is what the inflation makes of it: a set width is refused
  p.box_width = 0.5;
  CHECK_THROWS_WITH(p.validate(), Catch::Matchers::Contains("box_width") && Catch::Matchers::Contains("inflation"));
}

TEST_CASE("oedometer: 8 small stones inflated in a box jam with the walls loaded, bounded overlaps, rigid stones",
          "[oedometer]") {
  bdem::set_threads(1);
  auto p = small_params();
  p.stones = 8;
  p.generation = bdem::scenes::AggregateMethod::inflation;
  p.inflation_rate = 2;
  // two stones cut from a lattice (tests/support/lattice_stones.hpp), each placed four times (in
  // random orientations)
  p.stones = 2;
  const auto made = bdem_test::lattice_oedometer_stones(p, 5);
  p.stones = 8;
  std::vector<bdem::scenes::CrushStone> stones;
  for (int k = 0; k < 8; ++k) stones.push_back(made[k % 2]);
  std::mt19937_64 rng(5);
  auto a = bdem::scenes::assemble_oedometer(p, stones, rng);
  const double w0 = a.width;
  const auto r = bdem::scenes::inflate_oedometer(p, a, 5);
  const auto& ph = r.phase;
  std::cout << "[oedometer] inflation: " << a.system.size() << " particles, " << ph.steps << " steps (" << r.growth_steps
            << " growing), t = " << ph.time << " s, dt " << ph.time_step << " s, growth " << r.growth_factor << ", solid fraction "
            << r.start_solid_fraction << " -> " << ph.packing.solid_fraction << ", wall stress stop " << r.stop_wall_stress
            << " Pa, end " << r.wall_stress << " Pa [" << r.wall_stress_min << ", " << r.wall_stress_max << "], max overlap/r "
            << ph.packing.max_overlap << ", coordination " << ph.packing.coordination << ", KE " << ph.kinetic_energy << " J, at rest "
            << ph.at_rest << ", probes " << r.probes << ", wall " << ph.wall_seconds << " s\n";
  CHECK(r.jammed);
  CHECK(r.stop_wall_stress >= p.inflation_stress);
  CHECK(r.stop_wall_stress < 2 * p.inflation_stress);  // stopped as the stress rose, not long after
  CHECK(r.growth_factor > 1.3);                        // it did grow (from a dilute grid)
  CHECK(a.width == Approx(w0 / r.growth_factor).epsilon(1e-12));
  CHECK(a.box_length() == Approx(a.width).epsilon(1e-9));  // the box stays a cube
  CHECK(a.lid == Approx(a.width).epsilon(1e-9));
  CHECK(ph.packing.solid_fraction > 2 * r.start_solid_fraction);
  CHECK(ph.packing.solid_fraction < 0.75);
  CHECK(ph.packing.inside);
  CHECK(ph.packing.stone_contacts >= 4);
  // no gravity: every wall is pushed, the floor not more than the others on average
  CHECK(r.wall_stress_min > 0);
  CHECK(r.floor_stress < r.wall_stress_max * (1 + 1e-12));
  // a stone's share of the stress on one contact overlaps it by compaction_overlap x r x
  // inflation_stress / compaction_stress (the soft stiffness k_1): 1e-3 r, allow 10x
  CHECK(ph.packing.max_overlap < 10 * p.compaction_overlap * p.inflation_stress / p.compaction_stress);
  // rigid motion: every bond keeps its length
  CHECK(worst_bond_length_change(a) < 1e-9);
  for (std::size_t i = 0; i < a.system.size(); ++i) CHECK(a.system.inv_mass[i] == Approx(1.0 / a.system.mass[i]).epsilon(1e-12));
  // the compaction goes on from the inflated box
  const auto c = bdem::scenes::compact_oedometer(p, a);
  std::cout << "[oedometer] inflated, then compacted: solid fraction " << c.soft_packing.solid_fraction << ", soft stage at rest "
            << c.soft.at_rest << "\n";
  CHECK(c.soft_packing.inside);
  CHECK(c.soft_packing.solid_fraction >= ph.packing.solid_fraction * 0.98);
}

TEST_CASE("sleeper: the first peak of a curve with a plateau and a later rise, through the noise", "[sleeper]") {
  // the seed's Fig. 10 in outline: linear to 4.7 MPa at 0.6 %, down to 3 MPa, a plateau, up to
  // 6.5 MPa at 15 %; one sample of a particle hitting the sleeper at 0.1 % strain (8 MPa) and
  // sample noise of +-0.3 MPa
  std::vector<bdem::scenes::SleeperSample> s;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> noise(-0.3e6, 0.3e6);
  for (int k = 0; k <= 1500; ++k) {
    bdem::scenes::SleeperSample x;
    x.strain = 1e-4 * k;
    const double e = x.strain;
    double sig = e < 0.006 ? 4.7e6 * e / 0.006 : e < 0.01 ? 4.7e6 - 1.7e6 * (e - 0.006) / 0.004 : e < 0.07 ? 3e6 : 3e6 + 3.5e6 * (e - 0.07) / 0.08;
    if (k == 10) sig = 8e6;
    x.stress = sig + noise(rng);
    s.push_back(x);
  }
  const auto sm = bdem::scenes::detail::smoothed_stress(s, 0.002);
  const std::size_t k = bdem::scenes::detail::first_peak(sm, 0.25, 0.25);
  REQUIRE(k < s.size());
  CHECK(s[k].strain == Approx(0.006).margin(0.0008));
  CHECK(sm[k] == Approx(4.7e6 * 0.95).epsilon(0.06));  // the running mean over 0.2 % rounds the tip off
  // without the smoothing the single hit at 0.1 % is taken for the peak
  std::vector<double> raw;
  for (const auto& x : s) raw.push_back(x.stress);
  CHECK(bdem::scenes::detail::first_peak(raw, 0.25, 0.25) == 10);
  // a curve that only rises has no first peak
  std::vector<double> rising(100);
  for (int i = 0; i < 100; ++i) rising[i] = 1e5 * i;
  CHECK(bdem::scenes::detail::first_peak(rising, 0.25, 0.25) == rising.size());
}

TEST_CASE("sleeper: a tiny bed pressed by the sleeper carries its load to the floor", "[sleeper]") {
  // 5 stones of ~25 particles sedimented to rest (the compaction is left out to keep the test
  // short: h0 = the top of the sediment); the box walls are frictionless planes, so only the
  // floor carries vertical load: averaged over the loading, floor force = sleeper force + weight
  // (up to the mean inertial force, small at this rate). The sleeper starts clear of every
  // particle and must meet the bed.
  bdem::set_threads(1);
  const bdem::scenes::SleeperParams p = tiny_sleeper_params();
  const auto& a = tiny_sleeper_bed();
  bool overlap_at_start = true;
  bdem::scenes::SleeperCallbacks cb;
  cb.on_settled = [&](const bdem::scenes::OedometerSim& sim) {
    const std::size_t w = sim.walls().find("sleeper");
    double worst = -1;
    for (std::size_t i = 0; i < sim.system().size(); ++i)
      worst = std::max(worst, double(sim.walls().overlap(w, sim.system().x[i], sim.system().radius[i])));
    overlap_at_start = worst > 0;
  };
  const auto r = bdem::scenes::run_sleeper(p, a, cb);
  CHECK_FALSE(overlap_at_start);
  CHECK(r.stopped_by == "max_strain");
  CHECK(r.samples.back().strain >= p.max_strain);
  CHECK(r.max_stress > 0);
  const double weight = a.total_mass * p.bed.gravity;
  const double As = r.sleeper_length * r.sleeper_width, Af = a.area();
  double sleeper = 0, floor = 0;
  std::size_t n = 0;
  for (const auto& s : r.samples)
    if (s.strain > 0.01) {
      sleeper += s.stress * As;
      floor += s.floor_stress * Af;
      ++n;
    }
  REQUIRE(n > 100);
  sleeper /= double(n);
  floor /= double(n);
  std::cout << "[sleeper] tiny bed: " << a.system.size() << " particles, mean sleeper force " << sleeper << " N, floor " << floor
            << " N, weight " << weight << " N, max stress " << r.max_stress << " Pa, " << r.broken_total << " bonds broken\n";
  CHECK(sleeper > 0.2 * weight);  // the sleeper pushed on the bed
  CHECK(floor == Approx(sleeper + weight).epsilon(0.03));
}

TEST_CASE("sleeper: a bonded phase saved between two steps and continued ends exactly like the uninterrupted one",
          "[sleeper][checkpoint]") {
  // saved in the settling and in the indentation (SleeperRun, SleeperState::write / read, the
  // Simulator's checkpoint), continued at 2 threads: the same samples, results and positions
  bdem::set_threads(1);
  bdem::scenes::SleeperParams p = tiny_sleeper_params();
  // a quarter of the test bed's settling time, and 4x its strain rate to 0.5 %: about 7,500 steps
  // of each phase (three runs of them are most of this test's time, 30-40x longer under the
  // sanitizers in CI)
  p.settle_time = 0.0025;
  p.max_strain = 0.005;
  p.strain_rate = 2;
  const auto& a = tiny_sleeper_bed();
  std::vector<Eigen::Vector3d> x_full;
  bdem::scenes::SleeperCallbacks cb_full;
  cb_full.on_end = [&](const bdem::scenes::OedometerSim& sim) { x_full = sim.system().x; };
  const auto full = bdem::scenes::run_sleeper(p, a, cb_full);
  std::cout << "[sleeper] checkpoint case: " << full.settle_steps << " + " << full.loading_steps << " steps, max stress "
            << full.max_stress << " Pa, " << full.broken_total << " bonds broken\n";
  REQUIRE(full.settle_steps > 100);
  REQUIRE(full.loading_steps > 100);
  REQUIRE(full.stopped_by == "max_strain");
  const auto file = std::filesystem::temp_directory_path() / ("bdem_test_sleeper_ckpt_" + std::to_string(::getpid()) + ".bin");
  for (const std::size_t at : {full.settle_steps / 2, full.settle_steps + full.loading_steps / 2}) {
    INFO("checkpoint after step " << at);
    bdem::set_threads(1);
    {
      bdem::scenes::SleeperRun run(p, a);
      while (run.sim().steps() < at) run.advance();
      bdem::io::CheckpointSections extra;
      auto w = extra.add("test/sleeper");
      run.state_for_checkpoint().write(w);
      bdem::io::save_checkpoint(file, run.sim(), extra);
    }
    bdem::scenes::OedometerSim sim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}});
    const auto extra = bdem::io::load_checkpoint(file, sim);
    bdem::scenes::SleeperState state;
    auto r = extra.reader("test/sleeper");
    state.read(r);
    CHECK(state.phase == (at < full.settle_steps ? bdem::scenes::SleeperState::Phase::settling
                                                 : bdem::scenes::SleeperState::Phase::loading));
    bdem::set_threads(2);
    bdem::scenes::SleeperRun cont(p, a, std::move(sim), std::move(state));
    while (!cont.finished()) cont.advance();
    std::vector<Eigen::Vector3d> x;
    bdem::scenes::SleeperCallbacks cb;
    cb.on_end = [&](const bdem::scenes::OedometerSim& s) { x = s.system().x; };
    const auto res = cont.finish(cb);
    CHECK(res.stopped_by == full.stopped_by);
    CHECK(res.settle_steps == full.settle_steps);
    CHECK(res.settled == full.settled);
    CHECK(res.loading_steps == full.loading_steps);
    CHECK(res.sleeper_start == full.sleeper_start);
    CHECK(res.max_stress == full.max_stress);
    CHECK(res.first_peak_stress == full.first_peak_stress);
    CHECK(res.final_stress == full.final_stress);
    CHECK(res.broken_total == full.broken_total);
    CHECK(res.kinetic_to_work_max == full.kinetic_to_work_max);
    CHECK(res.time_step == full.time_step);
    CHECK(res.settle_wall_seconds > 0);
    CHECK(res.settle_wall_seconds <= res.wall_seconds);
    REQUIRE(res.samples.size() == full.samples.size());
    bool same = true;
    for (std::size_t k = 0; k < res.samples.size(); ++k) {
      const auto &s = res.samples[k], &f = full.samples[k];
      same = same && s.time == f.time && s.displacement == f.displacement && s.stress == f.stress && s.floor_stress == f.floor_stress &&
             s.broken_total == f.broken_total && s.kinetic_energy == f.kinetic_energy && s.work == f.work && s.touching == f.touching &&
             s.max_overlap == f.max_overlap && s.step == f.step;
    }
    CHECK(same);
    CHECK(x == x_full);
  }
  bdem::set_threads(1);
  std::filesystem::remove(file);
  // a state whose Simulator is not the sleeper test's is refused
  bdem::scenes::SleeperRun other(p, a);
  bdem::scenes::SleeperState bad = other.state_for_checkpoint();
  bad.sleeper = 0;  // the wall "xmin"
  CHECK_THROWS_AS(bdem::scenes::SleeperRun(p, a, other.sim(), bad), bdem::io::CheckpointError);
}

TEST_CASE("sleeper: the stones' rigid-body kinetic energy is all of a rigid motion and none of a vibration", "[sleeper]") {
  // stone 0: 5 particles (not coplanar) moving as a rigid body, v = v0 + w x (x - c): the whole
  // kinetic energy is rigid. Stone 1: 4 particles at rest but for a breathing mode (each moves
  // along its offset from the centre of mass, no momentum, no angular momentum) on top of a
  // translation u: only 1/2 M |u|^2 is rigid.
  bdem::System<double> X;
  std::vector<std::int32_t> stone;
  const Eigen::Vector3d v0(0.3, -0.2, 0.1), w(2.0, -1.0, 0.5), u(0.0, 0.05, -0.1);
  const std::vector<Eigen::Vector3d> p0{{0, 0, 0}, {0.01, 0, 0}, {0, 0.012, 0}, {0, 0, 0.009}, {0.007, 0.004, 0.011}};
  const std::vector<double> m0{1.0, 2.0, 1.5, 0.7, 1.2};
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double M0 = 0;
  for (std::size_t i = 0; i < p0.size(); ++i) c += m0[i] * p0[i], M0 += m0[i];
  c /= M0;
  double e_rigid0 = 0;
  for (std::size_t i = 0; i < p0.size(); ++i) {
    const Eigen::Vector3d v = v0 + w.cross(p0[i] - c);
    X.add(p0[i], 0.001, 1.0);
    X.mass.back() = m0[i];
    X.v.back() = v;
    stone.push_back(0);
    e_rigid0 += 0.5 * m0[i] * v.squaredNorm();
  }
  const std::vector<Eigen::Vector3d> d{{1, 1, 1}, {-1, -1, 1}, {-1, 1, -1}, {1, -1, -1}};  // a tetrahedron about the origin
  const Eigen::Vector3d c1(0.1, 0.1, 0.1);
  double e_total1 = 0;
  for (const auto& di : d) {
    X.add(c1 + 0.01 * di, 0.001, 1.0);
    X.mass.back() = 0.5;
    X.v.back() = u + 0.2 * di;  // breathing: along the offset
    stone.push_back(1);
    e_total1 += 0.25 * X.v.back().squaredNorm();
  }
  const double e1_rigid = 0.5 * 2.0 * u.squaredNorm();
  const double got = bdem::scenes::detail::rigid_stone_kinetic_energy(X, stone, 2);
  std::cout << "[sleeper] rigid kinetic energy " << got << " J of " << e_rigid0 + e_total1 << " J (rigid " << e_rigid0 + e1_rigid
            << " J)\n";
  CHECK(got == Approx(e_rigid0 + e1_rigid).epsilon(1e-12));
  CHECK(e_total1 > 10 * e1_rigid);  // the vibration is most of stone 1's energy
  // each stone alone
  CHECK(bdem::scenes::detail::rigid_stone_kinetic_energy(X, std::vector<std::int32_t>{0, 0, 0, 0, 0, -1, -1, -1, -1}, 2) ==
        Approx(e_rigid0).epsilon(1e-12));
}
