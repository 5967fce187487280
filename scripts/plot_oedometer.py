#!/usr/bin/env python3
"""Figures like Fig. 8 of the seed (vertical strain and broken bonds against vertical stress)
from the loading.csv of build/examples/oedometer.

  /usr/bin/python3 scripts/plot_oedometer.py OUT_DIR [--out FIGURE.png] [--title TEXT]

Draws, against the measured lid stress (MPa): the vertical strain (%) and the bonds broken since
the start of loading; the target stress is drawn against the measured one as a check of the
stress control (a valid run lies on the diagonal). Values from summary.json (yield stress,
collapse onset) are marked when present.
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", help="output folder of the oedometer program (loading.csv, summary.json)")
    ap.add_argument("--out", default=None, help="figure file (default OUT_DIR/oedometer_fig8.png)")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    path = os.path.join(a.out_dir, "loading.csv")
    if not os.path.isfile(path):
        sys.exit(f"plot_oedometer: no loading.csv in {a.out_dir}")
    rows = list(csv.DictReader(open(path)))
    if not rows:
        sys.exit(f"plot_oedometer: {path} has no rows")
    s = [float(r["stress_pa"]) / 1e6 for r in rows]
    t = [float(r["target_stress_pa"]) / 1e6 for r in rows]
    e = [100 * float(r["strain"]) for r in rows]
    b = [float(r["broken_bonds"]) for r in rows]
    summ = {}
    sp = os.path.join(a.out_dir, "summary.json")
    if os.path.isfile(sp):
        summ = json.load(open(sp))
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    ax[0].plot(s, e, ".", ms=2)
    ax[0].set_xlabel("vertical stress (lid), MPa")
    ax[0].set_ylabel("vertical strain, %")
    ax[1].plot(s, b, ".", ms=2, color="C3")
    ax[1].set_xlabel("vertical stress (lid), MPa")
    ax[1].set_ylabel("broken bonds since the start of loading")
    ax[2].plot(t, s, ".", ms=2, color="C2")
    lim = max(max(t), max(s))
    ax[2].plot([0, lim], [0, lim], "k--", lw=0.8)
    ax[2].set_xlabel("target stress, MPa")
    ax[2].set_ylabel("measured lid stress, MPa")
    if summ.get("yielded"):
        for k in (0, 1):
            ax[k].axvline(summ["yield_stress_pa"] / 1e6, color="k", ls=":", lw=0.8, label="yield_stress_pa")
    if summ.get("collapse_detected"):
        for k in (0, 1):
            ax[k].axvline(summ["collapse_stress_pa"] / 1e6, color="C1", ls="--", lw=0.8, label="collapse onset")
    if summ.get("yielded") or summ.get("collapse_detected"):
        ax[0].legend(fontsize=8)
    title = a.title or (f"{summ.get('stones', '?')} stones, {summ.get('particles', '?')} particles, "
                        f"{summ.get('param_stress_rate_pa_per_s', 0) / 1e6:g} MPa/s")
    fig.suptitle(title)
    fig.tight_layout()
    out = a.out or os.path.join(a.out_dir, "oedometer_fig8.png")
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
