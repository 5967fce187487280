#!/usr/bin/env python3
"""Points of a run's loading.csv (sleeper, oedometer, ...) quoted in the docs: the values of some
columns at the first row at or past given values of an x column, and the smallest / largest
value of a column or its increase over a window of x. With --smooth W the column stress_pa is
first replaced by its running mean over W of x (the sleeper's first-peak smoothing, 0.002 of
strain; scripts/sleeper_force_limit.py).

  /usr/bin/python3 scripts/loading_points.py RUN_DIR --x target_stress_pa --at 1e6,3e6 --cols strain,broken_bonds
  /usr/bin/python3 scripts/loading_points.py RUN_DIR --x strain --smooth 0.002 --window 0.026 0.032 --min stress_pa
  /usr/bin/python3 scripts/loading_points.py RUN_DIR --x strain --window 0.0256 0.0259 --increase broken_bonds
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sleeper_force_limit import smoothed  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--x", default="strain", help="the x column (default strain)")
    ap.add_argument("--at", help="comma-separated x values: the first row at or past each")
    ap.add_argument("--cols", default="strain,stress_pa,broken_bonds", help="columns printed with --at")
    ap.add_argument("--smooth", type=float, default=0, help="running mean of stress_pa over this of x first")
    ap.add_argument("--window", type=float, nargs=2, metavar=("X0", "X1"), help="x window of --min / --max / --increase")
    ap.add_argument("--min", help="column whose smallest value in the window is printed, with its x")
    ap.add_argument("--max", help="column whose largest value in the window is printed, with its x")
    ap.add_argument("--increase", help="column whose increase over the window is printed")
    a = ap.parse_args()
    path = os.path.join(a.run, "loading.csv")
    if not os.path.isfile(path):
        sys.exit(f"loading_points.py: no loading.csv in {a.run}")
    rows = list(csv.DictReader(open(path)))
    if not rows or a.x not in rows[0]:
        sys.exit(f"loading_points.py: {path} has no rows or no column '{a.x}'")
    x = [float(r[a.x]) for r in rows]
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    if a.smooth > 0:
        col["stress_pa"] = smoothed(x, col["stress_pa"], a.smooth)
    if a.at:
        names = a.cols.split(",")
        for k in names:
            if k not in col:
                sys.exit(f"loading_points.py: no column '{k}'")
        print("\t".join([f"{a.x} (asked)"] + names))
        for v in (float(t) for t in a.at.split(",")):
            i = next((i for i, xv in enumerate(x) if xv >= v), None)
            print("\t".join([f"{v:g}"] + (["past the run"] if i is None else [f"{col[k][i]:.6g}" for k in names])))
    if a.window:
        idx = [i for i, xv in enumerate(x) if a.window[0] <= xv <= a.window[1]]
        if not idx:
            sys.exit("loading_points.py: no row in the window")
        for mode, k in (("min", a.min), ("max", a.max)):
            if k:
                i = (min if mode == "min" else max)(idx, key=lambda j: col[k][j])
                print(f"{mode} {k} in [{a.window[0]:g}, {a.window[1]:g}]: {col[k][i]:.6g} at {a.x} {x[i]:.6g}")
        if a.increase:
            k = a.increase
            print(f"increase of {k} over [{a.window[0]:g}, {a.window[1]:g}]: {col[k][idx[-1]] - col[k][idx[0]]:.6g} "
                  f"({col[k][idx[0]]:.6g} -> {col[k][idx[-1]]:.6g})")


if __name__ == "__main__":
    main()
