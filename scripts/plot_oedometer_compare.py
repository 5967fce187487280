#!/usr/bin/env python3
"""Several oedometer runs in one figure (e.g. one aggregate at several stress rates): vertical
strain and bonds broken since the start of loading against the target stress and against the
measured lid stress, with each run's collapse onset (summary.json) marked.

  /usr/bin/python3 scripts/plot_oedometer_compare.py --out FIGURE.png [--floor] DIR=LABEL [DIR=LABEL ...]

DIR is an output folder of build/examples/oedometer (loading.csv, summary.json). --floor adds,
dashed, the same curves against the floor's stress (stress_bottom_pa) to the right column: with
friction at the side walls (--wall-friction) the floor carries less than the lid.
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(d):
    path = os.path.join(d, "loading.csv")
    if not os.path.isfile(path):
        sys.exit(f"plot_oedometer_compare: no loading.csv in {d}")
    rows = list(csv.DictReader(open(path)))
    if not rows:
        sys.exit(f"plot_oedometer_compare: {path} has no rows")
    summ = {}
    sp = os.path.join(d, "summary.json")
    if os.path.isfile(sp):
        summ = json.load(open(sp))
    return rows, summ


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="DIR=LABEL")
    ap.add_argument("--out", required=True, help="figure file (PNG)")
    ap.add_argument("--title", default=None)
    ap.add_argument("--floor", action="store_true", help="also against the floor stress (dashed, right column)")
    a = ap.parse_args()
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5), sharey="row")
    for spec in a.runs:
        d, _, label = spec.partition("=")
        rows, summ = load(d)
        t = [float(r["target_stress_pa"]) / 1e6 for r in rows]
        s = [float(r["stress_pa"]) / 1e6 for r in rows]
        e = [100 * float(r["strain"]) for r in rows]
        b = [float(r["broken_bonds"]) for r in rows]
        label = label or d
        for col, x in enumerate((t, s)):
            line, = ax[0][col].plot(x, e, label=label, lw=1.2)
            ax[1][col].plot(x, b, color=line.get_color(), lw=1.2, label=label)
            if summ.get("collapse_detected"):
                xc = summ["collapse_target_stress_pa" if col == 0 else "collapse_stress_pa"] / 1e6
                ax[0][col].plot([xc], [100 * summ["collapse_strain"]], "o", color=line.get_color(), ms=6)
            if a.floor and col == 1:
                fl = [float(r["stress_bottom_pa"]) / 1e6 for r in rows]
                ax[0][1].plot(fl, e, "--", color=line.get_color(), lw=1.0)
                ax[1][1].plot(fl, b, "--", color=line.get_color(), lw=1.0)
    ax[0][0].set_ylabel("vertical strain (%)")
    ax[1][0].set_ylabel("bonds broken since the start of loading")
    right = "measured lid stress (MPa); dashed: floor stress" if a.floor else "measured lid stress (MPa)"
    for col, name in enumerate(("target stress (MPa)", right)):
        ax[1][col].set_xlabel(name)
        for r in range(2):
            ax[r][col].grid(alpha=0.3)
            ax[r][col].set_xlim(0, 10.5)
    ax[0][0].set_ylim(0, 8)
    ax[0][1].set_ylim(0, 8)
    ax[0][0].legend(loc="upper left", fontsize=8)
    ax[0][1].text(0.98, 0.02, "dots: collapse onset (summary.json)", transform=ax[0][1].transAxes, ha="right",
                  va="bottom", fontsize=8)
    if a.title:
        fig.suptitle(a.title, fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(a.out)


if __name__ == "__main__":
    main()
