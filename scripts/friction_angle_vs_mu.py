#!/usr/bin/env python3
"""The friction angle of an aggregate of rigid stones against the friction coefficient between
its stones (docs/friction.md), from the summary.json of build/examples/aggregate_triaxial runs.

  /usr/bin/python3 scripts/friction_angle_vs_mu.py RUN [RUN ...] [--out FIGURE.png] [--note TEXT]

Prints one markdown table row per run, ordered by mu (`param_friction`): the band angle (the
angle of the mean stresses over `param_band_from`-`param_band_to` of axial strain), the peak
(running mean) and the residual angles, the axial strain at the peak, the volumetric strain at
the end (dilation negative), the solid fraction after the consolidation, the strain rate, the
tangential stiffness ratio, the largest time step and the shear's wall time. With --out, a
figure of the three angles against mu, with the interparticle angle atan(mu) for reference.
"""
import argparse
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="aggregate_triaxial output folders")
    ap.add_argument("--out", default="")
    ap.add_argument("--note", default="")
    args = ap.parse_args()
    rows = []
    for run in args.runs:
        path = os.path.join(run, "summary.json")
        with open(path) as f:
            s = json.load(f)
        rows.append((s.get("param_friction", 0.0), os.path.basename(os.path.normpath(run)), s))
    rows.sort(key=lambda r: (r[0], r[1]))
    print("| run | mu | band angle (deg, %s) | peak (deg) | at axial strain (%%) | residual (deg) | eps_v at the end (%%) "
          "| solid fraction | strain rate (1/s) | k_t / k | largest dt (s) | shear wall time (s) |"
          % ("-".join("%g %%" % (100 * x) for x in (rows[0][2]["param_band_from"], rows[0][2]["param_band_to"]))))
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for mu, name, s in rows:
        print("| %s | %g | %.1f | %.1f | %.1f | %.1f | %.1f | %.3f | %g | %s | %.2e | %.0f |" % (
            name, mu, s["band_friction_angle_deg"], s["peak_friction_angle_deg"], 100 * s["axial_strain_at_peak"],
            s["residual_friction_angle_deg"], 100 * s["final_volumetric_strain"], s["solid_fraction0"],
            s["param_strain_rate_per_s"], "%.3g" % s["param_tangential_stiffness_ratio"] if mu > 0 else "-",
            s["time_step_max_s"], s["shear_wall_seconds"]))
    if not args.out:
        return
    fig, ax = plt.subplots(figsize=(6, 4.5))
    mus = [r[0] for r in rows]
    for key, label, mark in (("peak_friction_angle_deg", "peak", "^"), ("band_friction_angle_deg", "band", "o"),
                             ("residual_friction_angle_deg", "residual", "v")):
        ax.plot(mus, [r[2][key] for r in rows], mark, label=label)
    grid = [i / 100 for i in range(0, int(100 * max(mus)) + 1)]
    ax.plot(grid, [math.degrees(math.atan(m)) for m in grid], "k:", lw=1, label="atan(mu) (one contact)")
    ax.set_xlabel("friction coefficient between stones mu")
    ax.set_ylabel("friction angle of the aggregate (deg)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if args.note:
        fig.text(0.01, 0.005, args.note, fontsize=6.5, va="bottom")
    fig.tight_layout(rect=(0, 0.04 if args.note else 0, 1, 1))
    fig.savefig(args.out, dpi=130)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
