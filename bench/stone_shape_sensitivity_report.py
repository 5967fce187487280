#!/usr/bin/python3
"""Markdown report of bench/stone_shape_sensitivity.sh (docs/single-stone.md, "Stone shape and
failure criterion").

Usage: bench/stone_shape_sensitivity_report.py OUT_DIR VARIANT...

Reads OUT_DIR/VARIANT/stone_KK/summary.json and force_displacement.csv of every variant that
ran (a series whose stones did not fail at least twice has no series summary, only the stones').
Over the stones that failed (summary "failed": the failure criterion of the scene), as the
series summary of stone_crushing does: sigma0 and m of sigma_char = F / d^2 (least-squares
Weibull fit, P_s = 1 - k / (M + 1), as analysis/weibull.hpp; checked against the series
summary when it exists), median failure force, mean upper and lower contact areas at the peak,
median breakage strain, median bonds broken up to the peak, the compressive share of the bonds
broken up to the peak (the scene's compressive_failure_fraction, pooled over the stones) and of
all bonds broken in the recorded test (compressive_breaks / broken_bonds, pooled; the measure
of the rock tests' compressive_failure_fraction), median particles touching each platen at the
peak, the median ratio of each hull area to the cross-sections sum pi r^2 of its particles (the
seed: about 2), the median ratio of the platen distance at first contact d0 to the shortest axis
S of the stone's equal-moment ellipsoid (stone_axis_s_m; how the stone lies: a solid box
lying on its largest face has d0 / S = 1 / 1.29 = 0.78, an ellipsoid lying on its flattest side
1; standing on a narrower side gives more), the failure modes, and per stone pair sigma_char / the reference's (median, and in how
many pairs it is higher).
Then per stone: the failure force of each variant against the reference's, and for the
reference the largest force of the whole recorded test (force_displacement.csv, which goes on
for 10 % more travel after the failure) against the reported failure force.
The machine line comes from the environment variable BDEM_MACHINE (set by the shell script).
"""
import csv
import json
import math
import os
import statistics as st
import sys


def weibull_lsq(v):
    """(sigma0, m) of the least-squares line of ln(ln(1/P_s)) against ln(stress)."""
    s = sorted(v)
    n = len(s)
    x = [math.log(a) for a in s]
    y = [math.log(-math.log(1 - k / (n + 1))) for k in range(1, n + 1)]
    xm, ym = sum(x) / n, sum(y) / n
    sxx = sum((a - xm) ** 2 for a in x)
    sxy = sum((a - xm) * (b - ym) for a, b in zip(x, y))
    m = sxy / sxx
    return math.exp(xm - ym / m), m


def load_variant(d):
    stones = []
    k = 0
    while os.path.isfile(f"{d}/stone_{k:02d}/summary.json"):
        with open(f"{d}/stone_{k:02d}/summary.json") as f:
            j = json.load(f)
        fd = f"{d}/stone_{k:02d}/force_displacement.csv"
        if os.path.isfile(fd):
            with open(fd) as f:
                rows = list(csv.DictReader(f))
            j["max_recorded_force_n"] = max(float(r["force_n"]) for r in rows) if rows else float("nan")
        stones.append(j)
        k += 1
    series = None
    if os.path.isfile(f"{d}/summary.json"):
        with open(f"{d}/summary.json") as f:
            series = json.load(f)
    command = open(f"{d}/command.txt").read().strip() if os.path.isfile(f"{d}/command.txt") else ""
    times = open(f"{d}/time.txt").read().split() if os.path.isfile(f"{d}/time.txt") else []
    if len(times) >= 3:  # /usr/bin/time: wall user sys (a "Command exited with non-zero status" line before them)
        wall, user = float(times[-3]), float(times[-2])
        command += f"   # {wall:.0f} s wall, {user:.0f} s CPU"
    return stones, series, command


def fmt(x, spec):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def main():
    out, names = sys.argv[1], sys.argv[2:]
    data = {}
    for v in names:
        if os.path.isdir(f"{out}/{v}"):
            stones, series, command = load_variant(f"{out}/{v}")
            if stones:
                data[v] = (stones, series, command)
    if not data:
        sys.exit(f"no variant with stone summaries under {out}")
    ref = data.get("reference", (None,))[0]

    print("| variant | failed stones | sigma0 (MPa) | m | median failure force (kN) | mean upper area (mm^2) | "
          "mean lower area (mm^2) | median breakage strain (%) | median bonds broken at the peak | "
          "compressive breaks up to the peak / of all breaks of the test (%) | "
          "median particles on upper / lower platen | median hull / cross-section of the contact particles, upper / lower | "
          "median d0 / S | split / no_recovery | sigma_char / reference's, median (higher in) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    notes = []
    for v in names:
        if v not in data:
            continue
        stones, series, _ = data[v]
        f = [s for s in stones if s["failed"]]
        n = len(f)
        s0 = m = None
        if n >= 2:
            s0, m = weibull_lsq([s["sigma_char_pa"] for s in f])
            if series is not None:
                for key, mine in (("sigma_char_sigma0_pa", s0), ("sigma_char_weibull_modulus", m)):
                    if abs(series[key] - mine) > 1e-6 * abs(series[key]):
                        notes.append(f"{v}: {key} {series[key]:.6g} in the series summary, {mine:.6g} here")
        def med(key, scale=1.0):
            return scale * st.median(s[key] for s in f) if f else None

        def mean(key, scale=1.0):
            return scale * st.mean(s[key] for s in f) if f else None

        broken = sum(s["broken_bonds_at_failure"] for s in f)
        comp_peak = (100 * sum(s["compressive_failure_fraction"] * s["broken_bonds_at_failure"] for s in f) / broken
                     if broken else None)
        broken_all = sum(s["broken_bonds"] for s in f)
        comp_all = 100 * sum(s["compressive_breaks"] for s in f) / broken_all if broken_all else None
        modes = f"{sum(s['failure_mode'] == 'split' for s in f)} / {sum(s['failure_mode'] == 'no_recovery' for s in f)}"
        ratio = "n/a"
        if ref is not None and v != "reference":
            pairs = [s["sigma_char_pa"] / r["sigma_char_pa"] for s, r in zip(stones, ref) if s["failed"] and r["failed"]]
            if pairs:
                ratio = f"{st.median(pairs):.2f} ({sum(a > 1 for a in pairs)} of {len(pairs)})"
        not_failed = [f"{k}: {s['stopped_by']}" for k, s in enumerate(stones) if not s["failed"]]
        if not_failed:
            notes.append(f"{v}: not failed (not counted) " + ", ".join(not_failed))
        print(f"| {v} | {n} of {len(stones)} | {fmt(s0 / 1e6 if s0 else None, '.1f')} | {fmt(m, '.2f')} | "
              f"{fmt(med('failure_force_n', 1e-3), '.0f')} | {fmt(mean('area_upper_m2', 1e6), '.0f')} | "
              f"{fmt(mean('area_lower_m2', 1e6), '.0f')} | {fmt(med('breakage_strain', 100), '.2f')} | "
              f"{fmt(med('broken_bonds_at_failure'), 'g')} | {fmt(comp_peak, '.0f')} / {fmt(comp_all, '.0f')} | "
              f"{fmt(med('contact_particles_upper'), 'g')} / {fmt(med('contact_particles_lower'), 'g')} | "
              f"{fmt(med('hull_to_circle_area_upper'), '.1f')} / {fmt(med('hull_to_circle_area_lower'), '.1f')} | "
              f"{fmt(st.median(s['platen_distance_at_contact_m'] / s['stone_axis_s_m'] for s in f) if f else None, '.2f')} | {modes} | "
              f"{ratio} |")
    print()
    for line in notes:
        print(f"- {line}")
    if notes:
        print()

    # per stone: failure force (kN) and mode of every variant
    print("Failure force per stone (kN; s = split, r = no_recovery, then the largest fragment's share of the particles "
          "at the end; `-` = not failed, with why the test stopped):")
    print()
    vs = [v for v in names if v in data]
    print("| stone (seed) | " + " | ".join(vs) + " |")
    print("|---|" + "---|" * len(vs))
    count = max(len(data[v][0]) for v in vs)
    for k in range(count):
        cells = []
        for v in vs:
            s = data[v][0][k] if k < len(data[v][0]) else None
            if s is None:
                cells.append("")
            elif not s["failed"]:
                cells.append(f"- ({s['stopped_by']})")
            else:
                cells.append(f"{s['failure_force_n'] / 1e3:.0f} {'s' if s['failure_mode'] == 'split' else 'r'} "
                             f"{s['largest_fragment_fraction']:.2f}")
        seed = next((data[v][0][k]["seed"] for v in vs if k < len(data[v][0])), "")
        print(f"| {k} ({seed}) | " + " | ".join(cells) + " |")
    print()

    # the failure force against the largest force of the whole recorded test
    print("Largest force of the whole recorded test (force_displacement.csv: up to the failure decision, then 10 % more "
          "travel than at the peak) over the reported failure force, failed stones:")
    print()
    print("| variant | per stone | median | stones with a larger force after the failure |")
    print("|---|---|---|---|")
    for v in vs:
        f = [s for s in data[v][0] if s["failed"] and "max_recorded_force_n" in s]
        r = [s["max_recorded_force_n"] / s["failure_force_n"] for s in f]
        if r:
            print(f"| {v} | {', '.join(f'{a:.2f}' for a in r)} | {st.median(r):.2f} | {sum(a > 1 + 1e-9 for a in r)} |")
    print()
    print("Commands:")
    print()
    print("```sh")
    for v in vs:
        print(data[v][2])
    print("```")
    print()
    print(f"Machine: {os.environ.get('BDEM_MACHINE', 'unknown')}")


if __name__ == "__main__":
    main()
