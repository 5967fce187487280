// bdem-test-group: solids
// rock_test scene: a smoke-sized unconfined compression test finishes, fails with a finite peak
// stress and writes its summary; bad parameters are refused.
#include <bdem/io/checkpoint.hpp>
#include <bdem/io/json.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <support/rock_smoke_params.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>
#include <unistd.h>

namespace {

using bdem::ScopedThreads;

using bdem_test::smoke_params;  // tests/support/rock_smoke_params.hpp

/// Quasi-static loading through grips or jaws: both ends carry the same force (within 5 % of the
/// peak) until the first bond breaks (a break sends stress waves through the specimen). Returns
/// the number of samples before that break.
std::size_t check_equal_end_forces(const bdem::scenes::RockResult& r) {
  std::size_t intact = 0;
  for (const auto& s : r.samples) {
    if (s.broken > 0) break;
    ++intact;
    CHECK(std::abs(s.stress_top - s.stress_bottom) < 0.05 * r.peak_stress);
  }
  return intact;
}

}  // namespace

TEST_CASE("A smoke-sized uniaxial test finishes, fails with a finite peak and writes its summary", "[rock_test][smoke]") {
  ScopedThreads one(1);  // a shared 2-core machine: oversubscribed threads only slow this down
  const auto p = smoke_params();
  std::mt19937_64 rng(1);
  const auto sp = bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
  REQUIRE(sp.system.size() >= 100);
  REQUIRE(sp.system.size() <= 1000);
  REQUIRE(sp.bonds.size() > sp.system.size());
  const auto r = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp);
  CHECK(r.stopped_by == "failure");
  CHECK(r.failed);
  CHECK(std::isfinite(r.peak_stress));
  CHECK(r.peak_stress > 1e6);
  CHECK(r.strain_at_peak > 0);
  CHECK(r.broken_bonds > 0);
  // the failure peak, not the oscillation after the relaxation (see the next case)
  CHECK(r.strain_at_peak > 1e-3);
  CHECK(r.broken_bonds > r.broken_at_peak);
  CHECK(r.compressive_failure_fraction >= 0);
  CHECK(r.compressive_failure_fraction <= 1);
  CHECK(r.samples.size() > 10);
  CHECK(r.samples.front().strain == 0.0);
  CHECK(r.initial_stress == r.samples.front().stress);
  // the stress is the mean of the platen stresses
  for (const auto& s : r.samples) CHECK(s.stress == Approx(0.5 * (s.stress_top + s.stress_bottom)));

  const auto dir = std::filesystem::temp_directory_path() / "bdem_test_rock_test";
  std::filesystem::create_directories(dir);
  bdem::io::JsonSummary js;
  js.set("particles", static_cast<long long>(sp.system.size()));
  js.set("bonds", static_cast<long long>(sp.bonds.size()));
  bdem::scenes::add_headline_to_summary(js, bdem::scenes::RockTestKind::uniaxial, r, sp);
  bdem::scenes::add_result_to_summary(js, r, "");
  bdem::scenes::add_specimen_to_summary(js, sp);
  bdem::scenes::add_params_to_summary(js, p, sp);
  js.write(dir / "summary.json");
  const auto back = bdem::io::read_flat_json(dir / "summary.json");
  for (const char* key : {"ucs_pa", "youngs_modulus_pa", "strain_at_peak", "broken_bonds", "compressive_failure_fraction",
                          "residual_stress_pa", "class_ii", "initial_stress_pa", "kinetic_to_elastic_at_peak",
                          "inertial_number_at_peak", "particles", "bonds"}) {
    INFO(key);
    CHECK(back.count(key) == 1);
  }
  CHECK(bdem::io::json_number(back.at("ucs_pa")) == r.peak_stress);
  std::filesystem::remove_all(dir);
}

// The bulk bond coordination excludes the surface layer, whose particles have fewer bonding
// partners (the box walls of the packing, the carved surface of a cylinder): it must exceed the
// specimen's mean and count only particles at least 4 mean radii inside the surface.
TEST_CASE("The bulk bond coordination counts only the particles away from the surface and exceeds the mean", "[rock_test]") {
  using bdem::scenes::RockTestKind;
  using bdem::scenes::SpecimenShape;
  ScopedThreads one(1);
  auto p = smoke_params();
  p.width = 0.012;  // m: 12 x 12 x 24 mm, about 1,000 particles, so that the bulk is not empty
  std::mt19937_64 rng(3);
  const auto pk = bdem::scenes::make_rock_packing<double>(p, RockTestKind::uniaxial, rng);
  for (const SpecimenShape shape : {SpecimenShape::prism, SpecimenShape::cylinder}) {
    INFO(bdem::scenes::to_string(shape));
    p.shape = shape;
    std::mt19937_64 r2(4);
    const auto sp = bdem::scenes::make_specimen_from<double>(p, RockTestKind::uniaxial, pk, r2);
    std::vector<int> partners(sp.system.size(), 0);
    for (std::size_t b = 0; b < sp.bonds.size(); ++b) {
      ++partners[sp.bonds.i[b]];
      ++partners[sp.bonds.j[b]];
    }
    const double m = 4 * sp.mean_radius, c = 0.5 * p.width;
    std::size_t n = 0, sum = 0;
    for (std::size_t i = 0; i < sp.system.size(); ++i) {
      const auto& x = sp.system.x[i];
      const double lateral = shape == SpecimenShape::prism
                                 ? std::min({x.x(), p.width - x.x(), x.y(), p.width - x.y()})
                                 : c - std::hypot(x.x() - c, x.y() - c);
      if (lateral >= m && std::min(x.z(), sp.height - x.z()) >= m) {
        ++n;
        sum += std::size_t(partners[i]);
      }
    }
    REQUIRE(n >= 50);
    CHECK(sp.interior_particles == n);
    CHECK(sp.interior_bond_coordination == Approx(double(sum) / double(n)).epsilon(1e-12));
    CHECK(sp.interior_bond_coordination > sp.bond_coordination + 0.2);
  }
}

// The packing's time-like rates are given for particles of mean radius packing_rate_radius:
// make_rock_packing scales the growth and damping rates by packing_rate_radius / r_mean, which is
// the packing of make_box_packing with those rates given directly; at r_mean equal to the
// reference the rates are used as given.
TEST_CASE("The packing rates scale with the reference radius over the mean radius", "[rock_test]") {
  using bdem::scenes::RockTestKind;
  ScopedThreads one(1);
  auto p = smoke_params();
  p.packing_rate_radius = 1.6e-3;  // m: twice the smoke packing's mean radius of 0.8 mm
  std::mt19937_64 r1(7), r2(7), r3(7);
  const auto scaled = bdem::scenes::make_rock_packing<double>(p, RockTestKind::uniaxial, r1);
  const double scale = p.packing_rate_radius / bdem::scenes::packing_mean_radius(p, bdem::scenes::packing_box(p, RockTestKind::uniaxial));
  CHECK(scale == Approx(2).epsilon(1e-12));
  auto q = p;
  q.growth_rate *= scale;
  q.packing_damping_rate *= scale;
  q.packing_rate_radius = 0;
  const auto direct = bdem::scenes::make_rock_packing<double>(q, RockTestKind::uniaxial, r2);
  REQUIRE(scaled.system.size() == direct.system.size());
  bool same = true;
  for (std::size_t i = 0; i < scaled.system.size(); ++i) same = same && scaled.system.x[i] == direct.system.x[i] && scaled.system.radius[i] == direct.system.radius[i];
  CHECK(same);
  CHECK(scaled.steps == direct.steps);
  // and the rates matter: the unscaled packing is another one
  q.growth_rate = p.growth_rate;
  q.packing_damping_rate = p.packing_damping_rate;
  const auto unscaled = bdem::scenes::make_rock_packing<double>(q, RockTestKind::uniaxial, r3);
  CHECK(unscaled.steps != scaled.steps);
}

// The unloading transient after the relaxation (preload 0: the top platen backs off the
// packing's prestress; the stress then oscillates by more than drop_fraction within 0.1 % strain)
// is an elastic oscillation, not a failure: a drop counts only once min_failure_breaks bonds have
// broken since the peak. Without that criterion the same test at 0.9 x the spectral step stops
// at the transient with no bond broken (docs/speed-vs-error.md, "Spectral time step").
TEST_CASE("A stress drop without broken bonds is not read as failure", "[rock_test]") {
  ScopedThreads one(1);
  auto p = smoke_params();
  p.time_step_method = bdem::scenes::TimeStepMethod::spectral;
  p.dt_fraction = 0.9;
  p.min_failure_breaks = 0;  // the detector before the criterion
  std::mt19937_64 rng(1);
  const auto sp = bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
  const auto r = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp);
  INFO("stopped by " << r.stopped_by << " at strain " << r.final_strain << ", peak " << r.peak_stress << " Pa at strain "
                     << r.strain_at_peak << ", broken " << r.broken_bonds);
  // the false failure the criterion removes: a "peak" of an elastic oscillation, no bond broken
  CHECK(r.stopped_by == "failure");
  CHECK(r.strain_at_peak < 1e-3);
  CHECK(r.broken_bonds == 0);
  // with the default criterion the same specimen and step reach the real peak (the smoke case above)
}

TEST_CASE("Direct tension: the grips pull the prism apart, bonds break in tension, strength follows the bond tensile strength",
          "[rock_test][tension]") {
  ScopedThreads one(1);
  using bdem::scenes::RockTestKind;
  auto p = smoke_params();
  p.compressive_strength = 40e9;  // no compressive breaks: the tensile strength alone sets the peak
  // the shipped bond rule (gap bonds, stress free): the smoke packing's overlaps would otherwise
  // store several hundred MPa of prestress, which breaks bonds as soon as the specimen is free
  p.bond_gap = 0.08;
  p.prestress_fraction = 0;
  std::mt19937_64 rng(5);
  const auto pk = bdem::scenes::make_rock_packing<double>(p, RockTestKind::tension, rng);
  std::mt19937_64 r1(7), r2(7);
  const auto sp = bdem::scenes::make_specimen_from<double>(p, RockTestKind::tension, pk, r1);
  const auto r = bdem::scenes::run_rock_test(p, RockTestKind::tension, sp);
  CHECK(r.stopped_by == "failure");
  CHECK(r.failed);
  CHECK(r.peak_stress > 1e6);
  CHECK(r.strain_at_peak > 0);
  REQUIRE(r.broken_bonds > 0);
  CHECK(r.compressive_failure_fraction < 0.5);
  CHECK(r.youngs_modulus > 0);
  CHECK(r.peak_force == Approx(r.peak_stress * r.area0));
  // quasi-static pulling: both grips carry the same force until the first bond breaks
  CHECK(check_equal_end_forces(r) > 20);
  // strain = grip displacement / H0 at the platen velocity
  CHECK(r.samples.back().strain == Approx(r.platen_velocity * r.samples.back().time / r.height0));

  // twice the bond tensile strength: about twice the peak (the same specimen and clusters)
  auto p2 = p;
  p2.tensile_strength = 2 * p.tensile_strength;
  const auto sp2 = bdem::scenes::make_specimen_from<double>(p2, RockTestKind::tension, pk, r2);
  const auto q = bdem::scenes::run_rock_test(p2, RockTestKind::tension, sp2);
  CHECK(q.peak_stress / r.peak_stress == Approx(2.0).epsilon(0.1));

  // a brittle peak below min_peak_strain (direct tension of a stiff, weak granite peaks near 1e-4)
  // still counts as failure once early_peak_break_fraction of the bonds broke since it; here the
  // threshold is put above this specimen's peak instead. Without the rule the test cannot fail
  // and runs on to max_strain.
  auto pb = p;
  pb.min_peak_strain = 2 * r.strain_at_peak;
  pb.max_strain = 3 * r.final_strain;
  const auto b = bdem::scenes::run_rock_test(pb, RockTestKind::tension, sp);
  INFO("peak at strain " << r.strain_at_peak << ", drop at " << r.drop_strain << ", bonds " << r.bonds
                          << "; brittle rule: stopped by " << b.stopped_by << " at " << b.final_strain);
  CHECK(b.stopped_by == "failure");
  CHECK(b.failed);
  CHECK(b.peak_stress == r.peak_stress);
  CHECK(b.strain_at_peak == r.strain_at_peak);
  CHECK(b.final_strain < pb.max_strain);
  pb.early_peak_break_fraction = 1;  // off
  const auto c = bdem::scenes::run_rock_test(pb, RockTestKind::tension, sp);
  CHECK(c.stopped_by == "max_strain");
  CHECK_FALSE(c.failed);
  CHECK(c.peak_stress == r.peak_stress);

  // the grips must leave a gauge section
  auto bad = p;
  bad.grip_length = 0.5 * bad.width * bad.aspect;
  CHECK_THROWS_AS(bdem::scenes::run_rock_test(bad, RockTestKind::tension, sp), bdem::InvalidParameter);
}

// touching_planes: every platen and face plane starts at the outermost particle surface along its
// normal, so no particle overlaps a plane at the first step; at the packing box (the default) the
// packing's wall overlaps press the specimen from the first step.
TEST_CASE("touching_planes starts every plane at the outermost particle surface", "[rock_test]") {
  using bdem::scenes::RockTestKind;
  ScopedThreads one(1);
  auto p = smoke_params();
  p.disc_diameter = 0.01;  // m: a small disc (the packings are most of this case's time)
  p.disc_thickness = 0.005;
  std::mt19937_64 rng(1);
  const auto prism = bdem::scenes::make_rock_packing<double>(p, RockTestKind::uniaxial, rng);
  const auto disc = bdem::scenes::make_rock_packing<double>(p, RockTestKind::brazilian, rng);
  for (const RockTestKind kind : {RockTestKind::uniaxial, RockTestKind::brazilian, RockTestKind::triaxial}) {
    INFO("test " << bdem::scenes::to_string(kind));
    p.confinement = kind == RockTestKind::triaxial ? 1e6 : 0.0;
    const auto sp = bdem::scenes::make_specimen_from<double>(p, kind, kind == RockTestKind::brazilian ? disc : prism, rng);
    // the largest overlap of a particle with each plane (negative: the smallest gap), / mean radius
    auto overlaps = [&](bool touching) {
      auto q = p;
      q.touching_planes = touching;
      const bdem::scenes::RockTestRun run(q, kind, sp);
      const auto& W = run.sim().walls();
      const auto& X = run.sim().system();
      std::vector<double> out;
      for (std::size_t w = 0; w < W.size(); ++w) {
        double m = -1e300;
        for (std::size_t i = 0; i < X.size(); ++i)
          m = std::max(m, double(X.radius[i]) - double(W[w].normal.dot(X.x[i] - W[w].point)));
        out.push_back(m / sp.mean_radius);
      }
      return out;
    };
    const auto touching = overlaps(true);
    const auto box = overlaps(false);
    REQUIRE(touching.size() == box.size());
    REQUIRE(touching.size() >= 4);
    double largest_box = -1e300;
    for (std::size_t w = 0; w < touching.size(); ++w) {
      CHECK(std::abs(touching[w]) < 1e-9);  // touching: the outermost particle just touches
      largest_box = std::max(largest_box, box[w]);
    }
    CHECK(largest_box > 1e-4);  // at the box some particle overlaps some plane
  }
}

// jaw_angle_deg > 0: the Brazilian disc is loaded by conforming rigid jaws (its own surface
// particles within the half angle of the loaded diameter's ends, gripped when loading starts)
// instead of flat platens.
TEST_CASE("Brazilian with conforming jaws: the jaws are the surface particles at the diameter's ends and carry equal forces", "[rock_test]") {
  using bdem::scenes::RockTestKind;
  ScopedThreads one(1);
  auto p = smoke_params();
  p.disc_diameter = 0.012;  // m
  p.disc_thickness = 0.005;
  p.jaw_angle_deg = 15;
  // the shipped bond rule (gap bonds, stress free): with overlap bonds only this small disc has
  // about 5 bonds per particle, a floppy central-force network that follows the jaws freely
  p.bond_gap = 0.08;
  p.prestress_fraction = 0;
  std::mt19937_64 rng(3);
  const auto sp = bdem::scenes::make_specimen<double>(p, RockTestKind::brazilian, rng);
  // the jaws by hand: the outer shell within 15 deg of +z / -z about the centre of the extent
  const auto& X0 = sp.system;
  double xlo = 1e300, xhi = -1e300, zlo = 1e300, zhi = -1e300, rmax = 0;
  for (std::size_t i = 0; i < X0.size(); ++i) {
    xlo = std::min(xlo, double(X0.x[i].x())); xhi = std::max(xhi, double(X0.x[i].x()));
    zlo = std::min(zlo, double(X0.x[i].z())); zhi = std::max(zhi, double(X0.x[i].z()));
    rmax = std::max(rmax, double(X0.radius[i]));
  }
  bdem::scenes::RockTestRun run(p, RockTestKind::brazilian, sp);
  while (run.state().phase == bdem::scenes::RockTestState::Phase::relaxing) run.advance();
  // loading has started: the gripped particles are the jaws, all in the outer shell at the ends
  const auto& X = run.sim().system();
  const double cx = 0.5 * (xlo + xhi), cz = 0.5 * (zlo + zhi);
  std::size_t top = 0, bottom = 0;
  for (std::size_t i = 0; i < X.size(); ++i) {
    if (!(X.flags[i] & bdem::flag::fixed)) continue;
    const double dx = double(X.x[i].x()) - cx, dz = double(X.x[i].z()) - cz;
    const double angle = std::atan2(std::abs(dx), std::abs(dz)) * 180 / std::numbers::pi;
    CHECK(angle <= 15.0 + 1.0);  // the disc relaxed a little since the specimen was made
    CHECK(std::hypot(dx, dz) + double(X.radius[i]) > 0.5 * p.disc_diameter - 2.5 * rmax);
    (dz > 0 ? top : bottom) += 1;
  }
  CHECK(top >= 2);
  CHECK(bottom >= 2);
  // the platens are parked: no particle touches them
  const auto& W = run.sim().walls();
  CHECK(double(W[run.state().top].point.z()) > zhi + 1.0 * p.disc_diameter);
  CHECK(double(W[run.state().bottom].point.z()) < zlo - 1.0 * p.disc_diameter);
  while (!run.finished()) run.advance();
  const auto r = run.finish();
  CHECK(r.stopped_by == "failure");
  CHECK(r.peak_stress > 1e6);
  REQUIRE(r.broken_bonds > 0);
  // quasi-static: both jaws carry the same force until the first bond breaks
  CHECK(check_equal_end_forces(r) > 10);
  // the strain is the jaw displacement over the disc's extent
  CHECK(r.samples.back().strain == Approx(r.platen_velocity * r.samples.back().time / r.height0));

  auto bad = p;
  bad.jaw_angle_deg = 50;
  CHECK_THROWS_AS(bad.validate(), bdem::InvalidParameter);
}

TEST_CASE("A rock test saved between two steps and continued ends exactly like the uninterrupted test", "[rock_test][checkpoint]") {
  ScopedThreads one(1);
  using bdem::scenes::RockTestKind;
  // triaxial (servo-controlled planes) and direct tension (gripped particles moved rigidly)
  const RockTestKind kind = GENERATE(RockTestKind::triaxial, RockTestKind::tension);
  INFO("test " << bdem::scenes::to_string(kind));
  auto p = smoke_params();
  p.width = 0.006;  // about 110 particles
  p.relax_steps = 400;
  if (kind == RockTestKind::tension) {
    p.bond_gap = 0.08;  // stress-free bonds (see the tension test case)
    p.prestress_fraction = 0;
  }
  std::mt19937_64 rng(3);
  const auto sp = bdem::scenes::make_specimen<double>(p, kind, rng);
  p.confinement = 2e6;
  const auto full = bdem::scenes::run_rock_test(p, kind, sp);
  REQUIRE(full.loading_steps > 100);
  const auto file = std::filesystem::temp_directory_path() / ("bdem_test_rock_test_ckpt_" + std::to_string(::getpid()) + ".bin");
  // interrupted in the relaxation, at its last step, and in the loading
  for (const std::size_t at : {std::size_t(150), p.relax_steps, p.relax_steps + full.loading_steps / 2}) {
    INFO("checkpoint after step " << at);
    bdem::scenes::RockTestRun run(p, kind, sp);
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
    CHECK(cont.steps_done() == at);
    while (!cont.finished()) cont.advance();
    const auto res = cont.finish();
    CHECK(res.stopped_by == full.stopped_by);
    CHECK(res.loading_steps == full.loading_steps);
    CHECK(res.peak_stress == full.peak_stress);
    CHECK(res.strain_at_peak == full.strain_at_peak);
    CHECK(res.youngs_modulus == full.youngs_modulus);
    CHECK(res.lateral_stress_error == full.lateral_stress_error);
    CHECK(res.broken_bonds == full.broken_bonds);
    CHECK(res.bond_stress_p50 == full.bond_stress_p50);
    CHECK(res.kinetic_to_elastic_at_peak == full.kinetic_to_elastic_at_peak);
    REQUIRE(res.samples.size() == full.samples.size());
    bool same = true;
    for (std::size_t k = 0; k < res.samples.size(); ++k)
      same = same && res.samples[k].stress == full.samples[k].stress && res.samples[k].strain == full.samples[k].strain &&
             res.samples[k].lateral_stress == full.samples[k].lateral_stress && res.samples[k].broken == full.samples[k].broken;
    CHECK(same);
  }
  std::filesystem::remove(file);
}

TEST_CASE("Bad rock-test parameters throw InvalidParameter naming the parameter", "[rock_test][errors]") {
  auto names = [](auto&& f, const char* name) {
    try {
      f();
    } catch (const bdem::InvalidParameter& e) {
      return std::string(e.what()).find(std::string("'") + name + "'") != std::string::npos;
    }
    return false;
  };
  auto p = smoke_params();
  p.strain_rate = -1;
  CHECK(names([&] { p.validate(); }, "strain_rate"));
  p = smoke_params();
  p.radius_max = 0.5 * p.radius_min;
  CHECK(names([&] { p.validate(); }, "radius_max"));
  p = smoke_params();
  p.drop_fraction = 1.5;
  CHECK(names([&] { p.validate(); }, "drop_fraction"));
  p = smoke_params();
  p.early_peak_break_fraction = 0;  // every peak before min_peak_strain would count
  CHECK(names([&] { p.validate(); }, "early_peak_break_fraction"));
  p = smoke_params();
  p.shape = bdem::scenes::SpecimenShape::cylinder;
  std::mt19937_64 rng(1);
  CHECK(names([&] { (void)bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::triaxial, rng); }, "shape"));
  p = smoke_params();
  p.confinement = 0;
  CHECK_THROWS_AS(bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::triaxial, bdem::scenes::Specimen<double>{}),
                  bdem::InvalidParameter);
}

TEST_CASE("Mohr-Coulomb friction angles from the envelope slope", "[rock_test]") {
  CHECK(bdem::scenes::friction_angle_deg(1.0) == Approx(0.0).margin(1e-12));
  CHECK(bdem::scenes::friction_angle_deg(3.0) == Approx(30.0).epsilon(1e-12));  // q = tan^2(60 deg) = 3
  CHECK(bdem::scenes::friction_angle_deg(std::pow(std::tan((45 + 24.5) * std::numbers::pi / 180), 2)) == Approx(49.0).epsilon(1e-10));
  CHECK(std::isnan(bdem::scenes::friction_angle_deg(-1.0)));
}
