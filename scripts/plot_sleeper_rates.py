#!/usr/bin/env python3
"""The sleeper's stress against the strain rate (docs/sleeper.md, "Strain rate"), from the
loading.csv and summary.json of build/examples/sleeper runs of one bed at several rates.

  /usr/bin/python3 scripts/plot_sleeper_rates.py RUN [RUN ...] --out FIGURE.png [--note TEXT]
      [--bands 0.005-0.015,0.015-0.03,0.03-0.05]

Left: the stress under the sleeper (MPa), running mean over 0.2 % of strain, against the strain,
one curve per run (labelled by its param_strain_rate_per_s). Right: the mean stress over each
strain band against the rate, log-log, with lines of slope 1 and 2 through the fastest run's
first band for reference. Prints the same means as a table (tab-separated), with the local
exponent d ln(stress) / d ln(rate) between neighbouring rates.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_sleeper import running_mean  # noqa: E402  (the running mean of the sleeper figure)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--note", default="")
    ap.add_argument("--bands", default="0.005-0.015,0.015-0.03,0.03-0.05")
    a = ap.parse_args()
    bands = [tuple(float(v) for v in b.split("-")) for b in a.bands.split(",")]
    runs = []
    for d in a.runs:
        path = os.path.join(d, "loading.csv")
        if not os.path.isfile(path):
            sys.exit(f"plot_sleeper_rates: no loading.csv in {d}")
        rows = list(csv.DictReader(open(path)))
        if not rows:
            sys.exit(f"plot_sleeper_rates: {path} has no rows")
        rate = json.load(open(os.path.join(d, "summary.json")))["param_strain_rate_per_s"]
        eps = [float(r["strain"]) for r in rows]
        sig = [float(r["stress_pa"]) / 1e6 for r in rows]
        means = []
        for lo, hi in bands:
            v = [s for e, s in zip(eps, sig) if lo <= e < hi]
            means.append(sum(v) / len(v) if v and eps[-1] >= hi * 0.999 else None)
        runs.append((rate, eps, sig, means))
    runs.sort(key=lambda r: -r[0])

    print("rate 1/s\t" + "\t".join(f"stress {lo*100:g}-{hi*100:g} % MPa\texponent" for lo, hi in bands))
    for k, (rate, _, _, means) in enumerate(runs):
        cells = []
        for b, m in enumerate(means):
            cells.append("-" if m is None else f"{m:.4g}")
            if k > 0 and m is not None and runs[k - 1][3][b] is not None and m > 0 and runs[k - 1][3][b] > 0:
                cells.append(f"{math.log(runs[k - 1][3][b] / m) / math.log(runs[k - 1][0] / rate):.2f}")
            else:
                cells.append("-")
        print(f"{rate:g}\t" + "\t".join(cells))

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    for rate, eps, sig, _ in runs:
        ax1.plot([100 * e for e in eps], running_mean(eps, sig, 0.002), lw=1.2, label=f"{rate:g} 1/s")
    ax1.set_xlabel("strain (sleeper displacement / h0), %")
    ax1.set_ylabel("stress under the sleeper, MPa (running mean over 0.2 %)")
    ax1.legend()
    ax1.grid(alpha=0.3)
    markers = "osd^v"
    for b, (lo, hi) in enumerate(bands):
        pts = [(r[0], r[3][b]) for r in runs if r[3][b] is not None and r[3][b] > 0]
        if pts:
            ax2.loglog([p[0] for p in pts], [p[1] for p in pts], markers[b % len(markers)] + "-",
                       label=f"mean over {lo*100:g}-{hi*100:g} %")
    ref = runs[0][3][0]
    if ref:
        r0 = runs[0][0]
        xs = [runs[-1][0], r0]
        for p, style in ((1, ":"), (2, "--")):
            ax2.loglog(xs, [ref * (x / r0) ** p for x in xs], "k" + style, lw=0.8, label=f"slope {p}")
    ax2.set_xlabel("strain rate, 1/s (sleeper speed / h0)")
    ax2.set_ylabel("stress, MPa")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3, which="both")
    fig.suptitle("sleeper: one bed at several strain rates" + (f"\n{a.note}" if a.note else ""), fontsize=10)
    fig.tight_layout()
    tmp = a.out + ".part.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, a.out)
    print(a.out)


if __name__ == "__main__":
    main()
