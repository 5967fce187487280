#!/usr/bin/env python3
"""Figure like Fig. 10 of the seed (stress under the sleeper and broken bonds against the
vertical strain) from the loading.csv of build/examples/sleeper; several runs may be overlaid.

  /usr/bin/python3 scripts/plot_sleeper.py OUT_DIR [OUT_DIR ...] [--out FIGURE.png] [--title TEXT]
      [--label TEXT ...] [--note TEXT] [--max-strain PERCENT] [--max-stress MPA]

Left: the sleeper stress (sleeper force / sleeper area, MPa) against the strain (sleeper
displacement / bed height, %), raw samples and their running mean over 0.2 % of strain (the
first-peak analysis of include/bdem/scenes/sleeper.hpp); the first peak and the final stress of
summary.json are marked. Right: the bonds broken since the start of the indentation, or, when
every run is one of rigid stones (sleeper --rigid-stones: nothing breaks), the largest contact
force on one particle over the mean bond tensile strength of the stones. --note adds a line
under the title (e.g. the machine and build); --max-strain and --max-stress limit the axes.
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def running_mean(x, y, window):
    out, lo, hi, s = [], 0, 0, 0.0
    for k in range(len(x)):
        while hi < len(x) and x[hi] <= x[k] + window / 2:
            s += y[hi]
            hi += 1
        while lo < hi and x[lo] < x[k] - window / 2:
            s -= y[lo]
            lo += 1
        out.append(s / (hi - lo) if hi > lo else y[k])
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dirs", nargs="+", help="output folders of the sleeper program (loading.csv, summary.json)")
    ap.add_argument("--out", default=None, help="figure file (default FIRST_OUT_DIR/sleeper_fig10.png)")
    ap.add_argument("--title", default=None)
    ap.add_argument("--label", action="append", default=None, help="legend label per folder (default: the folder name)")
    ap.add_argument("--note", default=None, help="a line under the title")
    ap.add_argument("--max-strain", type=float, default=None, help="strain axis up to this, %%")
    ap.add_argument("--max-stress", type=float, default=None, help="stress axis up to this, MPa")
    a = ap.parse_args()
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.4))
    first = None
    rigid = all(os.path.isfile(os.path.join(d, "summary.json")) and json.load(open(os.path.join(d, "summary.json"))).get("rigid_stones")
                for d in a.out_dirs)
    for n, d in enumerate(a.out_dirs):
        path = os.path.join(d, "loading.csv")
        if not os.path.isfile(path):
            sys.exit(f"plot_sleeper: no loading.csv in {d}")
        rows = list(csv.DictReader(open(path)))
        if not rows:
            sys.exit(f"plot_sleeper: {path} has no rows")
        summ = {}
        sp = os.path.join(d, "summary.json")
        if os.path.isfile(sp):
            summ = json.load(open(sp))
        if first is None:
            first = summ
        e = [100 * float(r["strain"]) for r in rows]
        s = [float(r["stress_pa"]) / 1e6 for r in rows]
        if rigid:
            b = [float(r["max_particle_force_n"]) / summ["mean_bond_tensile_strength_n"] for r in rows]
        else:
            b = [float(r["broken_bonds"]) for r in rows]
        window = 100 * summ.get("param_peak_smooth_strain", 0.002)
        sm = running_mean(e, s, window)
        label = a.label[n] if a.label and n < len(a.label) else os.path.basename(os.path.normpath(d))
        c = f"C{n}"
        ax[0].plot(e, s, ".", ms=1, color=c, alpha=0.25)
        # one legend entry per run (an entry per marker hid the curves under the legend)
        notes = []
        if summ.get("first_peak_found"):
            ax[0].plot([100 * summ["first_peak_strain"]], [summ["first_peak_stress_pa"] / 1e6], "v", color=c, ms=8)
            notes.append(f"first peak (v) {summ['first_peak_stress_pa'] / 1e6:.2f} MPa at {100 * summ['first_peak_strain']:.2f} %")
        if "final_stress_pa" in summ:
            ax[0].plot([100 * summ["final_strain"]], [summ["final_stress_pa"] / 1e6], "s", color=c, ms=6)
            notes.append(f"final (square) {summ['final_stress_pa'] / 1e6:.2f} MPa")
        ax[0].plot(e, sm, "-", lw=1.2, color=c,
                   label=f"{label} (running mean over {window:g} %)" + ("".join("\n  " + x for x in notes)))
        ax[1].plot(e, b, "-", lw=1.2, color=c, label=label)
    # the seed's Fig. 10 in numbers (its text): 4.7 MPa at 0.6 %, 2-4 MPa to 9 %, 6.5 MPa at 15 %
    ax[0].plot([0.6], [4.7], "k*", ms=10, label="seed: first peak 4.7 MPa at 0.6 %")
    ax[0].plot([15], [6.5], "kx", ms=9, label="seed: 6.5 MPa at 15 %")
    ax[0].fill_between([0.6, 9], 2, 4, color="0.85", zorder=0, label="seed: 2-4 MPa from the peak to 9 %")
    ax[0].set_xlabel("vertical strain (sleeper displacement / bed height), %")
    ax[0].set_ylabel("stress under the sleeper, MPa")
    ax[0].legend(fontsize=6.5, loc="upper left")
    ax[1].set_xlabel("vertical strain, %")
    if rigid:
        ax[1].axhline(1, color="k", lw=0.8, ls="--")
        ax[1].set_ylabel("largest particle force / mean bond tensile strength")
        ax[1].set_yscale("log")
    else:
        ax[1].set_ylabel("bonds broken since the start of the indentation")
    ax[1].legend(fontsize=8)
    if a.max_strain:
        for x in ax:
            x.set_xlim(0, a.max_strain)
    if a.max_stress:
        ax[0].set_ylim(0, a.max_stress)
    f = first or {}
    title = a.title or (f"sleeper: {f.get('stones', '?')} stones, {f.get('particles', '?')} particles, "
                        f"strain rate {f.get('param_strain_rate_per_s', 0):g} 1/s, walls {f.get('param_wall_stiffness_factor', 0):g} x k_c")
    fig.suptitle(title + ("\n" + a.note if a.note else ""), fontsize=10)
    fig.tight_layout()
    out = a.out or os.path.join(a.out_dirs[0], "sleeper_fig10.png")
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
