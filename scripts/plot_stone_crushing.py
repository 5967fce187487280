#!/usr/bin/env python3
"""Figures of a stone_crushing run (build/examples/stone_crushing).

    python3 scripts/plot_stone_crushing.py OUT [OUT2 ...]

For a single stone (OUT/force_displacement.csv): OUT/force_displacement.png, the platen force
against the platen travel with the failure point of OUT/summary.json marked.
For a series (OUT/weibull.csv): OUT/weibull.png, the Weibull plot of seed Eq. 5 like the seed's
Fig. 6: ln(ln(1/P_s)) against ln(stress / MPa) for sigma_char, p_min and p_avg, with the
least-squares lines of OUT/summary.json.
Needs matplotlib (Debian: python3-matplotlib). Every figure states the run it was drawn from.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def caption(summary):
    keys = ("version", "threads", "target_particles", "mean_particles", "particles", "param_platen_speed_m_per_s")
    return ", ".join(f"{k}={summary[k]:.4g}" if isinstance(summary.get(k), float) else f"{k}={summary[k]}"
                     for k in keys if k in summary)


def plot_single(out):
    rows = read_csv(os.path.join(out, "force_displacement.csv"))
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    travel = [1e3 * float(r["travel_m"]) for r in rows]
    force = [1e-3 * float(r["force_n"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(travel, force, lw=0.8, label="mean platen force")
    d0 = s["platen_distance_at_contact_m"]
    df = s["platen_distance_at_failure_m"]
    ax.plot([1e3 * (d0 - df)], [1e-3 * s["failure_force_n"]], "o", color="C3",
            label=f"failure: {s['failure_force_n'] / 1e3:.3g} kN, sigma_char {s['sigma_char_pa'] / 1e6:.3g} MPa")
    ax.set_xlabel("platen travel (mm)")
    ax.set_ylabel("force (kN)")
    ax.set_title(f"single stone, {s['particles']} particles, breakage strain {100 * s['breakage_strain']:.2f} %", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.text(0.01, 0.005, caption(s), fontsize=6, color="0.4")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    path = os.path.join(out, "force_displacement.png")
    fig.savefig(path, dpi=130)
    print(path)


def plot_series(out):
    rows = read_csv(os.path.join(out, "weibull.csv"))
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    y = [float(r["y_lnln"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for name, label, marker in (("sigma_char", "sigma_char = F/d^2", "o"), ("p_min", "p_min = F/A_max", "s"),
                                ("p_avg", "p_avg = 2F/(A_min+A_max)", "^")):
        x = [math.log(float(r[name + "_pa"]) / 1e6) for r in rows]
        m = s[name + "_weibull_modulus"]
        s0 = s[name + "_sigma0_pa"] / 1e6
        r2 = s[name + "_r_squared"]
        pts = ax.plot(x, y, marker, ms=4, mfc="none",
                      label=f"{label}: sigma0 {s0:.3g} MPa, m {m:.2f}, R^2 {r2:.2f}")
        xs = [min(x) - 0.1, max(x) + 0.1]
        ax.plot(xs, [m * (v - math.log(s0)) for v in xs], "-", lw=0.8, color=pts[0].get_color())
    ax.set_xlabel("ln(stress / MPa)")
    ax.set_ylabel("ln(ln(1/P_s))")
    ax.set_title(f"Weibull plot, {s['stones']} stones of ~{s['mean_particles']:.0f} particles (seed Fig. 6)", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    fig.text(0.01, 0.005, caption(s), fontsize=6, color="0.4")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    path = os.path.join(out, "weibull.png")
    fig.savefig(path, dpi=130)
    print(path)


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    for out in argv[1:]:
        if os.path.exists(os.path.join(out, "weibull.csv")):
            plot_series(out)
        elif os.path.exists(os.path.join(out, "force_displacement.csv")):
            plot_single(out)
        else:
            print(f"plot_stone_crushing: error: {out} holds neither weibull.csv nor force_displacement.csv", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
