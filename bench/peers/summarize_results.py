#!/usr/bin/env python3
"""Summarise run_peers.sh result lines (e.g. $PEERS_LOG_DIR/results.txt) as a
Markdown table, one row per (particles, code, ranks).

A run counts as "clean" when the code got its CPUs (cpu_share_percent >= 95)
and, where recorded, other processes used <= 10 % of the machine during it
(others_load_percent).  On a shared machine only clean runs mean anything; the
table shows the best and the median clean rate and how many runs were clean.

Usage: summarize_results.py [results.txt ...]   (default /tmp/peers-logs/results.txt)
"""

import statistics
import sys


def fields(line):
    out = {}
    for tok in line.split():
        if "=" in tok:
            k, v = tok.split("=", 1)
            out[k] = v
    return out


def num(d, k):
    try:
        return float(d[k])
    except (KeyError, ValueError):
        return None


def main(argv):
    paths = argv[1:] or ["/tmp/peers-logs/results.txt"]
    runs = []
    for p in paths:
        with open(p) as f:
            for line in f:
                if line.startswith("code=") and "particle_steps_per_second=" in line:
                    runs.append(fields(line))
    groups = {}
    for r in runs:
        key = (int(r["particles"]), r["code"], int(r["ranks"]))
        groups.setdefault(key, []).append(r)
    print("| N | code | MPI ranks | steps | best clean [particle-steps/s] | median clean | clean / all runs | best clean loop [s] | all runs (wall-clock rate, cpu share %) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for key in sorted(groups):
        rs = groups[key]
        clean = []
        for r in rs:
            share = num(r, "cpu_share_percent")
            others = num(r, "others_load_percent")
            if share is not None and share >= 95.0 and (others is None or others <= 10.0) \
                    and r.get("sanity") == "ok":
                clean.append(r)
        allruns = ", ".join("%.3g (%s)" % (num(r, "particle_steps_per_second"), r.get("cpu_share_percent", "?"))
                            for r in rs)
        if clean:
            best = max(clean, key=lambda r: num(r, "particle_steps_per_second"))
            med = statistics.median(num(r, "particle_steps_per_second") for r in clean)
            print("| %d | %s | %d | %s | %.3g | %.3g | %d / %d | %s | %s |" % (
                key[0], key[1], key[2], best["steps"], num(best, "particle_steps_per_second"), med,
                len(clean), len(rs), best["loop_seconds"], allruns))
        else:
            print("| %d | %s | %d | %s | – | – | 0 / %d | – | %s |" % (
                key[0], key[1], key[2], rs[0]["steps"], len(rs), allruns))


if __name__ == "__main__":
    main(sys.argv)
