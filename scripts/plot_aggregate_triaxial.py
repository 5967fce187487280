#!/usr/bin/env python3
"""Triaxial tests of rigid-stone aggregates (docs/sleeper.md, "The bed's shear strength"), from
the triaxial.csv and summary.json of build/examples/aggregate_triaxial runs.

  /usr/bin/python3 scripts/plot_aggregate_triaxial.py "LABEL=RUN" ["LABEL=RUN" ...] --out FIGURE.png
      [--note TEXT] [--window 0.005] [--bands 0-0.01,0.01-0.02,0.02-0.03,0.03-0.05,0.05-0.075,0.075-0.1]

Left: the mobilised friction angle asin((sigma_1 - sigma_3) / (sigma_1 + sigma_3)) against the
axial strain, running mean over --window of axial strain (the runs' samples thin behind it).
Right: the volumetric strain (compression positive) against the axial strain. Prints, per run and
strain band, the friction angle of the band's mean stresses asin((<sigma_1> - <sigma_3>) /
(<sigma_1> + <sigma_3>)), the standard deviation of the samples' angles and <sigma_1> / <sigma_3>
(tab-separated), with the summary's peak and residual angles, inertial number and wall time; and,
with --bands-summary LO-HI, one more line per run and the mean and standard deviation over the
runs of the angle over that band, and per run over that band the median and 90th percentile of
|sigma_3 / target - 1|, the mean sigma_3 / target and the mean kinetic energy / (sigma_3 V).
"""
import argparse
import csv
import json
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_sleeper import running_mean  # noqa: E402  (the running mean of the sleeper figure)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    ap.add_argument("--out", required=True)
    ap.add_argument("--note", default="")
    ap.add_argument("--window", type=float, default=0.005)
    ap.add_argument("--bands", default="0-0.01,0.01-0.02,0.02-0.03,0.03-0.05,0.05-0.075,0.075-0.1")
    ap.add_argument("--bands-summary", default="", help="LO-HI: mean and sd over the runs of the angle over this band")
    a = ap.parse_args()
    summary_band = tuple(float(v) for v in a.bands_summary.split("-")) if a.bands_summary else None
    over = []
    noise = []
    bands = [tuple(float(v) for v in b.split("-")) for b in a.bands.split(",")]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    print("run\t" + "\t".join(f"phi {lo:g}-{hi:g} (deg; sd; s1/s3)" for lo, hi in bands) +
          "\tpeak phi\tresidual phi\tinertial number\tshear wall s")
    def band_angle(ea, sig1, sig3, lo, hi):
        sel = [k for k, e in enumerate(ea) if lo <= e < hi]
        if not sel:
            return None, sel
        s1 = statistics.mean(sig1[k] for k in sel)
        s3 = statistics.mean(sig3[k] for k in sel)
        return math.degrees(math.asin((s1 - s3) / (s1 + s3))), sel

    for spec in a.runs:
        if "=" not in spec:
            sys.exit(f"plot_aggregate_triaxial: '{spec}' is not LABEL=RUN_DIR")
        label, d = spec.split("=", 1)
        path = os.path.join(d, "triaxial.csv")
        if not os.path.isfile(path):
            sys.exit(f"plot_aggregate_triaxial: no {path}")
        with open(path) as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(d, "summary.json")) as f:
            summ = json.load(f)
        ea = [float(r["axial_strain"]) for r in rows]
        phi = [float(r["friction_angle_deg"]) for r in rows]
        ev = [float(r["volumetric_strain"]) for r in rows]
        sig1 = [float(r["sigma_1_pa"]) for r in rows]
        sig3 = [0.5 * (float(r["sigma_x_pa"]) + float(r["sigma_y_pa"])) for r in rows]
        (line,) = ax1.plot([100 * e for e in ea], running_mean(ea, phi, a.window), label=label, lw=1.4)
        ax1.plot([100 * e for e in ea], phi, color=line.get_color(), lw=0.3, alpha=0.35)
        ax2.plot([100 * e for e in ea], [100 * v for v in ev], color=line.get_color(), label=label, lw=1.2)
        cells = []
        for lo, hi in bands:
            ang, sel = band_angle(ea, sig1, sig3, lo, hi)
            if ang is None:
                cells.append("-")
                continue
            p = [phi[k] for k in sel]
            ratio = statistics.mean(sig1[k] for k in sel) / statistics.mean(sig3[k] for k in sel)
            cells.append(f"{ang:.1f}; {statistics.pstdev(p):.1f}; {ratio:.2f}")
        if summary_band:
            ang, sel = band_angle(ea, sig1, sig3, *summary_band)
            if ang is not None:
                over.append((label, ang))
                # confinement noise and kinetic energy over the band: |sigma_3 / target - 1| (median,
                # 90th percentile) and the mean kinetic energy / (sigma_3 V), V the box's volume
                target = summ["confinement_pa"]
                v0 = summ["length0_m"] * summ["width0_m"] * summ["height0_m"]
                dev = sorted(abs(sig3[k] / target - 1) for k in sel)
                ke = statistics.mean(float(rows[k]["kinetic_energy_j"]) / (target * v0 * (1 - ev[k])) for k in sel)
                noise.append((label, dev[len(dev) // 2], dev[int(0.9 * len(dev))], statistics.mean(sig3[k] for k in sel) / target, ke))
        print(f"{label}\t" + "\t".join(cells) + f"\t{summ['peak_friction_angle_deg']:.1f}\t{summ['residual_friction_angle_deg']:.1f}"
              f"\t{summ['inertial_number']:.2g}\t{summ['shear_wall_seconds']:.0f}")
    if summary_band and over:
        lo, hi = summary_band
        for label, ang in over:
            print(f"band {lo:g}-{hi:g}\t{label}\t{ang:.2f}")
        vals = [v for _, v in over]
        sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
        print(f"band {lo:g}-{hi:g}: mean {statistics.mean(vals):.2f} deg, sd {sd:.2f} deg over {len(vals)} runs")
        print("run\tmedian |sigma_3/target - 1|\t90th percentile\tmean sigma_3 / target\tmean kinetic energy / (sigma_3 V)")
        for label, med, p90, mean3, ke in noise:
            print(f"{label}\t{med:.3f}\t{p90:.3f}\t{mean3:.4f}\t{ke:.2g}")
    ax1.set_xlabel("axial strain (%)")
    ax1.set_ylabel(f"mobilised friction angle (deg), running mean over {100 * a.window:g} %")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    ax2.set_xlabel("axial strain (%)")
    ax2.set_ylabel("volumetric strain (%), compression positive")
    ax2.grid(alpha=0.3)
    if a.note:
        fig.suptitle(a.note, fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
