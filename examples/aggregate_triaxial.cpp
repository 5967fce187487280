// aggregate_triaxial: drained triaxial compression of a ballast aggregate of rigid stones in a
// cubical cell of frictionless walls (scenes/aggregate_triaxial.hpp): its peak and residual
// friction angles at a confining stress, the shear strength the sleeper's bed resists with.
//
//   build/examples/oedometer --stones 90 --assembly-out out/oed/agg ...     # or sleeper --assembly-out
//   build/examples/aggregate_triaxial --assembly-in out/oed/agg-compacted.bin --confinement 1e5 --out out/tx
//
// Reads a compacted aggregate saved by oedometer or sleeper with --assembly-out (stage
// "compacted"); its stones are rigid and unbreakable here (their bonds are not evaluated).
// Output in OUT: triaxial.csv (one row per sample of the shear) and summary.json (flat, SI units;
// friction angles in degrees). Both are written at the end, atomically: a failed run leaves none.
#include <bdem/app/cli.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/io/json.hpp>
#include <bdem/scenes/aggregate_triaxial.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

int run(int argc, char** argv) {
  bdem::app::Cli cli("aggregate_triaxial",
                     "Drained triaxial compression of an aggregate of rigid stones (a file of oedometer or sleeper --assembly-out): "
                     "isotropic consolidation to --confinement, then the lid at a constant strain rate with the side walls held at "
                     "the confinement. All values in SI units.");
  bdem::app::CommonOptions common;
  common.out = "out/aggregate_triaxial";
  bdem::app::add_common_options(cli, common);
  bdem::scenes::TriaxialParams p;
  std::string assembly_in;
  cli.option("--assembly-in", assembly_in, "file", "compacted aggregate saved by oedometer or sleeper --assembly-out (required)");
  cli.option("--confinement", p.confinement, "Pa", "confining stress sigma_3 of every wall in the consolidation and of the side walls in the shear",
             std::pair{1.0, 1e9});
  cli.option("--strain-rate", p.strain_rate, "1/s", "axial strain rate of the shear (lid speed = rate x height)", std::pair{1e-9, 1e3});
  cli.option("--max-strain", p.max_strain, "", "axial strain at which the shear ends", std::pair{1e-6, 0.5});
  cli.option("--contact-stiffness", p.contact_stiffness, "N/m", "stone-stone contact stiffness (walls 2x); 0 = from --contact-overlap",
             std::pair{0.0, 1e15});
  cli.option("--contact-overlap", p.contact_overlap, "",
             "with --contact-stiffness 0: k = sigma_3 d^2 / (overlap r_mean), d the mean stone diameter", std::pair{1e-9, 0.1});
  cli.option("--damping-ratio", p.damping_ratio, "", "contact and wall dashpots, ratio to critical", std::pair{1e-9, 0.999999});
  cli.option("--consolidation-damping-rate", p.consolidation_damping_rate, "1/s", "absolute damping of the stones in the consolidation",
             std::pair{0.0, 1e6});
  cli.option("--shear-damping-rate", p.shear_damping_rate, "1/s", "absolute damping of the stones in the shear (0: contact dashpots only)",
             std::pair{0.0, 1e6});
  cli.option("--consolidation-ramp-time", p.consolidation_ramp_time, "s", "time of the ramp to the confinement", std::pair{0.0, 1e3});
  cli.option("--consolidation-max-time", p.consolidation_max_time, "s", "the consolidation ends here if not at rest before",
             std::pair{1e-9, 1e4});
  cli.option("--gravity", p.gravity, "m/s^2", "gravity along -z (0: a homogeneous stress state)", std::pair{0.0, 1e3});
  cli.option("--dt-fraction", p.dt_fraction, "", "time step / the rigid bodies' stable bound", std::pair{1e-6, 1.0});
  cli.option("--sample-every", p.sample_every, "steps", "steps between rows of triaxial.csv",
             std::pair{std::size_t(1), std::size_t(1) << 40});
  cli.option("--peak-window", p.peak_window_strain, "", "running mean of the friction angle over this axial strain for the peak; 0 = none",
             std::pair{0.0, 0.5});
  cli.option("--band-from", p.band_from, "", "axial strain where the band of band_friction_angle_deg starts", std::pair{0.0, 0.5});
  cli.option("--band-to", p.band_to, "", "axial strain where that band ends; 0 = --max-strain", std::pair{0.0, 0.5});
  cli.option("--friction", p.friction, "",
             "Coulomb coefficient between stones (beyond the seed, whose contacts are frictionless; the walls stay frictionless); 0 = none",
             std::pair{0.0, 10.0});
  cli.option("--tangential-stiffness-ratio", p.tangential_stiffness_ratio, "", "with --friction > 0: tangential / normal contact stiffness",
             std::pair{1e-6, 1.0});
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;
  if (assembly_in.empty()) throw bdem::InvalidParameter("invalid parameter '--assembly-in': required (a file of oedometer or sleeper --assembly-out)");
  p.validate();
  if (!std::filesystem::is_regular_file(assembly_in))
    throw bdem::InvalidParameter("invalid parameter '--assembly-in': '" + assembly_in + "' is not a readable file");
  auto [a, stage] = bdem::scenes::load_oedometer_assembly(assembly_in);
  if (stage != "compacted")
    throw bdem::InvalidParameter("invalid parameter '--assembly-in': stage '" + stage + "' (expected compacted: an aggregate after its compaction)");
  const std::filesystem::path dir(common.out);
  bdem::io::ensure_output_directory(dir);
  bdem::set_threads(common.threads);
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto say = [&](const char* fmt, auto... args) {
    if (!common.quiet) std::fprintf(stderr, fmt, args...);
  };
  say("aggregate_triaxial: %zu stones, %zu particles, box %.4g x %.4g x %.4g m from %s, %d threads\n", a.stone_volume.size(),
      a.system.size(), a.box_length(), a.width, a.lid, assembly_in.c_str(), bdem::max_threads());

  long long checks = 0;
  const auto res = bdem::scenes::run_aggregate_triaxial(p, a, [&](int stage_no, const bdem::scenes::TriaxialProgress& sim, const auto& r) {
    if (common.quiet || ++checks % 50 != 0) return;
    if (stage_no == 1)
      say("  consolidation: t %.4g s, step %zu, time step %.3g s\n", sim.time, sim.steps, sim.time_step);
    else if (!r.samples.empty())
      say("  shear: axial strain %.4g, phi %.4g deg, eps_v %.4g\n", r.samples.back().axial_strain, r.samples.back().friction_angle_deg,
          r.samples.back().volumetric_strain);
  });

  bdem::io::CsvWriter csv(dir / "triaxial.csv",
                          {"time_s", "step", "axial_strain", "lateral_strain_x", "lateral_strain_y", "volumetric_strain", "sigma_1_pa",
                           "sigma_x_pa", "sigma_y_pa", "deviator_pa", "mean_stress_pa", "friction_angle_deg", "kinetic_energy_j"});
  for (const auto& s : res.samples) {
    const double s3 = 0.5 * (s.sigma_x + s.sigma_y);
    csv.row(s.time, double(s.step), s.axial_strain, s.lateral_strain_x, s.lateral_strain_y, s.volumetric_strain, s.sigma_1, s.sigma_x,
            s.sigma_y, s.sigma_1 - s3, (s.sigma_1 + s.sigma_x + s.sigma_y) / 3, s.friction_angle_deg, s.kinetic_energy);
  }
  csv.close();

  bdem::io::JsonSummary js;
  js.set("program", "aggregate_triaxial");
  js.set("version", bdem::version_string);
  js.set("assembly_in", assembly_in);
  js.set("stones", static_cast<long long>(res.stones));
  js.set("particles", static_cast<long long>(res.particles));
  js.set("confinement_pa", p.confinement);
  js.set("contact_stiffness_n_per_m", res.contact_stiffness);
  js.set("wall_stiffness_n_per_m", res.wall_stiffness);
  js.set("inertial_number", res.inertial_number);
  js.set("consolidated", res.consolidated);
  js.set("consolidation_steps", static_cast<long long>(res.consolidation_steps));
  js.set("consolidation_time_s", res.consolidation_time);
  js.set("start_stress_x_pa", res.start_stress_x);
  js.set("start_stress_y_pa", res.start_stress_y);
  js.set("start_stress_z_pa", res.start_stress_z);
  js.set("height0_m", res.height0);
  js.set("length0_m", res.length0);
  js.set("width0_m", res.width0);
  js.set("solid_fraction0", res.solid_fraction0);
  js.set("peak_friction_angle_deg", res.peak_friction_angle_deg);
  js.set("peak_stress_ratio", res.peak_stress_ratio);
  js.set("axial_strain_at_peak", res.axial_strain_at_peak);
  js.set("volumetric_strain_at_peak", res.volumetric_strain_at_peak);
  js.set("residual_friction_angle_deg", res.residual_friction_angle_deg);
  js.set("band_friction_angle_deg", res.band_friction_angle_deg);
  js.set("band_stress_ratio", res.band_stress_ratio);
  js.set("band_samples", static_cast<long long>(res.band_samples));
  js.set("param_band_from", p.band_from);
  js.set("param_band_to", p.band_to > 0 ? p.band_to : p.max_strain);
  js.set("final_volumetric_strain", res.final_volumetric_strain);
  js.set("max_kinetic_ratio", res.max_kinetic_ratio);
  js.set("max_confinement_error", res.max_confinement_error);
  js.set("reached_max_strain", res.reached_max_strain);
  js.set("shear_steps", static_cast<long long>(res.shear_steps));
  js.set("shear_time_s", res.shear_time);
  js.set("time_step_min_s", res.time_step_min);
  js.set("time_step_max_s", res.time_step_max);
  js.set("consolidation_wall_seconds", res.consolidation_wall_seconds);
  js.set("shear_wall_seconds", res.shear_wall_seconds);
  js.set("param_strain_rate_per_s", p.strain_rate);
  js.set("param_max_strain", p.max_strain);
  js.set("param_contact_overlap", p.contact_overlap);
  js.set("param_damping_ratio", p.damping_ratio);
  js.set("param_consolidation_damping_rate_per_s", p.consolidation_damping_rate);
  js.set("param_shear_damping_rate_per_s", p.shear_damping_rate);
  js.set("param_gravity_m_per_s2", p.gravity);
  js.set("param_dt_fraction", p.dt_fraction);
  js.set("param_peak_window_strain", p.peak_window_strain);
  js.set("param_friction", p.friction);
  js.set("param_tangential_stiffness_ratio", p.tangential_stiffness_ratio);
  js.set("threads", bdem::max_threads());
  js.set("wall_seconds", since());
  js.write(dir / "summary.json");
  if (!common.quiet)
    std::printf("aggregate_triaxial: %zu stones at sigma_3 = %.4g kPa (%s): phi %.3g deg over %.3g-%.3g %% axial strain, peak %.3g deg (sigma_1 / sigma_3 %.3g) at axial strain %.3g %%, "
                "eps_v there %.3g %%; residual phi %.3g deg; inertial number %.2g; %.1f s; output in %s\n",
                res.stones, p.confinement / 1e3, res.consolidated ? "consolidated at rest" : "consolidation NOT at rest",
                res.band_friction_angle_deg, 100 * p.band_from, 100 * (p.band_to > 0 ? p.band_to : p.max_strain), res.peak_friction_angle_deg, res.peak_stress_ratio, 100 * res.axial_strain_at_peak, 100 * res.volumetric_strain_at_peak,
                res.residual_friction_angle_deg, res.inertial_number, since(), dir.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("aggregate_triaxial", [&] { return run(argc, argv); });
}
