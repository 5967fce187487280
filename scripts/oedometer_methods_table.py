#!/usr/bin/env python3
"""Table of full oedometer runs by generation method and seed, with the paired comparison of the
collapse onsets (docs/oedometer.md, "Four seeds by both methods").

    scripts/oedometer_methods_table.py [--reanalyse BIN [--filtered]] [--given METHOD:SEED=MPA ...] METHOD:SEED=DIR ...

METHOD is a label (e.g. sedimentation, inflation), SEED the seed; DIR an `oedometer --out`
folder (summary.json, loading.csv). The yield is the summary's `yield_stress_pa` when the run
had the yield window (`param_yield_window` in the summary); for runs before it, BIN (a build of
scripts/oedometer_diagnostics/reanalyse_yield.cpp) computes the yield with window 5 from the
run's loading.csv, following the instantaneous stress as those runs did (`--instantaneous`; the
summaries since 2026-12-24, sixteenth session, follow the filtered stress and say so in
`yield_signal`); without BIN such a yield is printed as "-". With --filtered, BIN recomputes the
yield of every run with the definition BIN was built with (today's: filtered stress, secant),
so a table mixes no definitions. --given adds the collapse onset (target, MPa) of a run whose
folder is not at hand (quoted from an earlier table) to the paired comparison only.
Prints a markdown table per run and, for the seeds that have both of the first two METHODs, the
paired differences of the collapse onset (target stress): mean, standard deviation, Student's t
and its two-sided p (exact for 1-3 degrees of freedom, else a normal approximation).
"""
import argparse
import json
import math
import os
import re
import subprocess


def yield_window5(summary, directory, binary, filtered=False):
    if not filtered and "param_yield_window" in summary:
        return summary["yield_stress_pa"] if summary.get("yielded") else None, summary["param_yield_window"]
    if not binary:
        return None, None
    args = [binary, directory] + ([] if filtered else ["--instantaneous"]) + ["5"]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    m = re.search(r"window 5: yielded (yes|no), yield ([0-9.eE+-]+) Pa", out)
    if not m:
        raise SystemExit(f"unexpected output of {binary} for {directory}:\n{out}")
    return (float(m.group(2)) if m.group(1) == "yes" else None), 5


def t_p_two_sided(t, dof):
    # closed forms of Student's t CDF for 1, 2 and 3 degrees of freedom
    if dof == 1:
        cdf = 0.5 + math.atan(t) / math.pi
    elif dof == 2:
        cdf = 0.5 + t / (2 * math.sqrt(2 + t * t))
    elif dof == 3:
        x = t / math.sqrt(3)
        cdf = 0.5 + (x / (1 + x * x) + math.atan(x)) / math.pi
    else:
        cdf = 0.5 * (1 + math.erf(t / math.sqrt(2)))
    return 2 * (1 - cdf)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="METHOD:SEED=DIR")
    ap.add_argument("--reanalyse", default=None, help="reanalyse_yield binary for runs without the yield window")
    ap.add_argument("--filtered", action="store_true", help="with --reanalyse: every run's yield by BIN's (today's) definition")
    ap.add_argument("--given", action="append", default=[], help="METHOD:SEED=MPA, a collapse onset for the comparison only")
    a = ap.parse_args()
    if a.filtered and not a.reanalyse:
        raise SystemExit("--filtered needs --reanalyse BIN")
    rows, methods = {}, []
    for spec in a.given:
        label, value = spec.split("=", 1)
        method, seed = label.split(":")
        if method not in methods:
            methods.append(method)
        rows[(method, seed)] = float(value)
    print("| method | seed | solid fraction | coordination | collapse onset: target (measured) MPa, strain | "
          "yield (window) MPa | largest measured stress MPa | bonds broken | stones intact |")
    print("|---|---|---|---|---|---|---|---|---|")
    for spec in a.runs:
        label, directory = spec.split("=", 1)
        method, seed = label.split(":")
        if method not in methods:
            methods.append(method)
        with open(os.path.join(directory, "summary.json")) as f:
            s = json.load(f)
        y, w = yield_window5(s, directory, a.reanalyse, a.filtered)
        onset = s["collapse_target_stress_pa"] / 1e6 if s.get("collapse_detected") else None
        rows[(method, seed)] = onset
        onset_text = (f"{onset:.2f} ({s['collapse_stress_pa'] / 1e6:.2f}), {100 * s['collapse_strain']:.2f} %"
                      if onset is not None else "none")
        yield_text = f"{y / 1e6:.2f} ({w})" if y is not None else "-"
        # a run from a compacted --assembly-in file did no compaction: its summary has 0 there
        sf = f"{s['solid_fraction']:.4f}" if s["solid_fraction"] > 0 else "(file)"
        co = f"{s['coordination']:.2f}" if s["solid_fraction"] > 0 else "(file)"
        print(f"| {method} | {seed} | {sf} | {co} | {onset_text} | {yield_text} | "
              f"{s['max_measured_stress_pa'] / 1e6:.2f} | {100 * s['broken_bonds_total'] / s['breakable_bonds']:.1f} % | "
              f"{100 * s['stones_intact_fraction']:.0f} % |")
    if len(methods) >= 2:
        m0, m1 = methods[0], methods[1]
        seeds = sorted({k[1] for k in rows if (m0, k[1]) in rows and (m1, k[1]) in rows
                        and rows[(m0, k[1])] is not None and rows[(m1, k[1])] is not None})
        d = [rows[(m1, k)] - rows[(m0, k)] for k in seeds]
        if len(d) >= 2:
            mean = sum(d) / len(d)
            sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (len(d) - 1))
            t = mean / (sd / math.sqrt(len(d))) if sd > 0 else float("inf")
            print()
            print(f"collapse onset (target), {m1} - {m0}, seeds {', '.join(seeds)}: "
                  + ", ".join(f"{x:+.2f}" for x in d)
                  + f" MPa; mean {mean:+.2f} MPa, sd {sd:.2f} MPa, t = {t:.2f} ({len(d) - 1} dof), "
                  f"two-sided p = {t_p_two_sided(abs(t), len(d) - 1):.3f}; {m1} later in {sum(x > 0 for x in d)} of {len(d)}")
            for m in (m0, m1):
                v = [rows[(m, k)] for k in seeds]
                print(f"{m}: mean onset {sum(v) / len(v):.2f} MPa, range {min(v):.2f}-{max(v):.2f} MPa")


if __name__ == "__main__":
    main()
