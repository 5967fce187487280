#!/usr/bin/python3
"""Report of bench/speed_vs_error.sh: one table per sweep and one plot of error against cost per scene.

usage: speed_vs_error_report.py RUN_DIR OUT.md FIGURE_DIR QUICK(0|1)

RUN_DIR/manifest.txt lists the runs ("scene sweep value ref name"); every run folder holds the
program's outputs and time.txt ("wall user sys" of /usr/bin/time).
"""
import csv
import datetime
import json
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import ticker  # noqa: E402

TOL = 0.02  # "within 2 % of the reference"
G = math.sqrt(2.0 / 27.0)  # settle's Gershgorin bound (12 contacts, 3 walls) / the exact limit of one pair, equal spheres

# defaults of the knobs when this study was run (the programs' --help until 2026-12-13); the
# recommendation is compared with them. The fixed knobs of each sweep are pinned to these values in
# bench/speed_vs_error.sh, so the study reproduces after the defaults changed (CHANGED_DEFAULTS).
DEFAULTS = {
    ("collision", "dt"): "0.5",
    ("settle", "dt"): "0.5", ("settle", "skin"): "0.1",
    ("stone", "dt"): "0.5", ("stone", "speed"): "0.2",
    ("rock", "dt"): "0.5", ("rock", "rate"): "10", ("rock", "skin"): "0.4",
}


# defaults changed after this study, to its recommendations (a sentence of the document)
CHANGED_DEFAULTS = ("**Defaults changed after this study** (2026-12-13), to the recommendations above: time step 0.9 x "
                    "the guard's step in `settle` and in `rock_test` and `stone_crushing` (`RockParams::dt_fraction`), "
                    "strain rate 20 1/s in `rock_test`, platen speed 0.1 m/s in `stone_crushing`, and 0.1 of the pair "
                    "limit in `collision`. A combined check of the new rock and stone defaults (both knobs at once) is "
                    "in `docs/speed-vs-error-defaults.md`. The oedometer kept 0.5 of the guard's step (not studied "
                    "here; section \"Oedometer\" below). Later the same day the bonded scenes (`rock_test`, "
                    "`stone_crushing`, the oedometer's bonded phase) moved to 0.9 x the spectral step (sections "
                    "\"Spectral time step\" and \"Oedometer\"). The results in `granite-results.md` and `single-stone-results.md` were taken at the old "
                    "defaults, and their scripts pin them.")


def sh(cmd):
    return subprocess.run(["sh", "-c", cmd], capture_output=True, text=True).stdout.strip()


def load_json(path):
    with open(path) as f:
        return json.load(f)


def times(run, name):
    with open(os.path.join(run, name, "time.txt")) as f:
        w, u, s = (float(x) for x in f.read().split()[:3])
    return {"wall": w, "cpu": u + s}


def run_ok(run, name):
    """False when the run exited non-zero (its rc.txt); such runs are listed as failed."""
    p = os.path.join(run, name, "rc.txt")
    if not os.path.exists(p):
        return True
    with open(p) as f:
        return f.read().strip() == "0"


def failed_row(run, name, value, ncols):
    with open(os.path.join(run, name, "rc.txt")) as f:
        rc = f.read().strip()
    msg = ""
    p = os.path.join(run, name, "stderr.txt")
    if os.path.exists(p):
        with open(p) as f:
            tail = [l.strip() for l in f if l.strip()]
        msg = tail[-1][:160].replace("|", "/") if tail else ""
    return f"| {value} | **failed** (exit status {rc}): {msg} |" + " |" * (ncols - 2)


def pct(x, digits=2):
    return f"{100 * x:+.{digits}f} %"


def fastest_within(rows, err_key, cost_key, tol=TOL):
    """The row with the smallest cost whose |error| <= tol (the reference included)."""
    ok = [r for r in rows if r[err_key] is not None and abs(r[err_key]) <= tol]
    return min(ok, key=lambda r: r[cost_key]) if ok else None


RECS = []  # (scene, sweep, recommended, default, unit), in the order of the document


NOISE = {}  # scene -> relative spread (max / min - 1) of the CPU time of identical runs


WNOISE = {}  # the same for the wall time


def cpu_noise(scene, groups):
    """groups: lists of (CPU, wall) times of runs with identical results (the same setting in several sweeps)."""
    groups = [g for g in groups if len(g) > 1]
    spreads = [max(c for c, _ in g) / min(c for c, _ in g) - 1 for g in groups]
    wspreads = [max(w for _, w in g) / min(w for _, w in g) - 1 for g in groups]
    if spreads:
        NOISE[scene] = max(spreads)
        WNOISE[scene] = max(wspreads)
    return NOISE.get(scene)


def recommendation(scene, sweep, best, unit="", how="the fastest within 2 % of the reference", rows=None, cost_key=None):
    d = DEFAULTS.get((scene, sweep))
    if best is None:
        RECS.append((scene, sweep, None, d, unit, ""))
        return "No setting of this sweep is within 2 % of the reference."
    # a gain in CPU time smaller than the spread of identical runs is no gain
    if rows and cost_key == "cpu_like" and d is not None and best["value"] != d and scene in NOISE:
        dr = next((r for r in rows if r["value"] == d), None)
        if dr is not None:
            gain = 1 - best["cost"] / dr["cost"]
            if gain <= NOISE[scene]:
                RECS.append((scene, sweep, d, d, unit, f"fastest {best['value']}{unit} within the timing noise"))
                return (f"**No change recommended** (default {d}{unit}): the cheapest run within 2 %, {best['value']}{unit}, "
                        f"costs only {100 * gain:.0f} % less than the default, inside the {100 * NOISE[scene]:.0f} % spread of "
                        "the CPU time of identical runs in this scene.")
    RECS.append((scene, sweep, best["value"], d, unit,
                 f"units of the pair's limit: {float(best['value']) / G:.2f} of settle's bound" if scene == "collision" else ""))
    s = f"**Recommended: {best['value']}{unit}** ({how})"
    if d is not None:
        s += "; the default when this ran was " + d + unit + (" (the same)." if best["value"] == d else
                                                       ", so the recommendation **differs from the default**.")
    else:
        s += "."
    return s


def manifest(run):
    rows = []
    with open(os.path.join(run, "manifest.txt")) as f:
        for line in f:
            p = line.split()
            if len(p) == 5:
                rows.append({"scene": p[0], "sweep": p[1], "value": p[2], "ref": p[3] == "1", "name": p[4]})
    return rows


def plot(png, title, xlabel, ylabel, series, note):
    """series: list of (label, [(x, |err|, annotation)], style)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    floor = 1e-6
    for label, pts, style in series:
        if not pts:
            continue
        ax.plot([p[0] for p in pts], [100 * max(abs(p[1]), floor) for p in pts], style, label=label, ms=4)
        for p in pts:
            ax.annotate(p[2] + (" (= ref)" if p[1] == 0 else ""), (p[0], 100 * max(abs(p[1]), floor)), fontsize=6.5,
                        xytext=(3, 3), textcoords="offset points")
        if any(p[1] == 0 for p in pts):
            note += "; errors of exactly 0 (identical to the reference) are drawn at 1e-4 %"
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.axhline(100 * TOL, color="gray", lw=0.8, ls="--")
    fig.canvas.draw()
    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        axis.set_major_formatter(ticker.FormatStrFormatter("%g"))
        # label the minor ticks too when the axis spans less than about two decades
        axis.set_minor_formatter(ticker.FormatStrFormatter("%g") if hi / lo < 30 else ticker.NullFormatter())
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=10)
    fig.text(0.01, 0.005, note, fontsize=6.5)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    fig.savefig(png, dpi=130)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------
def collision_section(run, runs, figdir, note):
    out = ["## Two-sphere collision (`examples/collision.cpp`)", "",
           "A normal impact of two equal spheres (radius 1 mm, 2650 kg/m^3, k = 1e5 N/m, relative speed 0.1 m/s, no "
           "gravity), run through the Simulator with velocity Verlet. Reference: the exact restitution (the input e) and "
           "contact duration of the repulsive-only linear spring-dashpot (`contact/restitution.hpp`), not a run. The "
           "time step is a fraction of the pair's exact stability limit (`critical_time_step()` with max_contacts = 1, "
           "see the program's header). Each row is the mean over 16 collisions whose contact starts at evenly spaced "
           "points of a step; \"max\" is the largest error of the 16. Cost: the CPU time of the stepping per collision "
           "(mean of 16 x 40 collisions; the set-up of the Simulators excluded; for two particles it is the fixed "
           "overhead of a step, a few microseconds, times the steps) and the number of steps in contact, which is "
           "what a contact costs inside a scene. The wall time per collision (set-up included) is listed too.", ""]
    sweeps = {}
    for r in runs:
        sweeps.setdefault(r["sweep"], []).append(r)
    series = []
    recs = {}
    for sweep, label in [("dt_double", "e = 0.5, double"), ("dt_float", "e = 0.5, float"),
                         ("dt_e0.2", "e = 0.2, double"), ("dt_e0.9", "e = 0.9, double"), ("dt_e1", "e = 1 (no damping), double")]:
        if sweep not in sweeps:
            continue
        rows = []
        for r in sweeps[sweep]:
            s = load_json(os.path.join(run, r["name"], "summary.json"))
            rows.append({"value": r["value"], "s": s, "err_e": s["restitution_error_mean"], "err_t": s["contact_time_error_mean"],
                         "cost": s["cpu_seconds_per_collision"], "dtf": float(r["value"])})
        rows.sort(key=lambda x: x["dtf"])
        out += [f"### Time step, {label}", "",
                "| time step / critical | steps in contact | restitution | error | max error | contact time (s) | error | max error | "
                "time step (s) | CPU per collision (us) | wall per collision (us) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for x in rows:
            s = x["s"]
            out.append(f"| {x['value']} | {s['mean_steps_in_contact']:.1f} | {s['restitution_mean']:.5f} | {pct(x['err_e'])} | "
                       f"{100 * s['restitution_error_max_abs']:.2f} % | {s['contact_time_mean_s']:.4g} | {pct(x['err_t'])} | "
                       f"{100 * s['contact_time_error_max_abs']:.2f} % | {s['time_step_s']:.3g} | "
                       f"{1e6 * s['cpu_seconds_per_collision']:.0f} | {1e6 * s['wall_seconds_per_collision']:.0f} |")
        # cost falls with the time step; "fastest" = the largest fraction (steps are deterministic, wall times noisy)
        ok_e = [x for x in rows if abs(x["err_e"]) <= TOL]
        ok_t = [x for x in rows if abs(x["err_t"]) <= TOL]
        be = max(ok_e, key=lambda x: x["dtf"]) if ok_e else None
        bt = max(ok_t, key=lambda x: x["dtf"]) if ok_t else None
        recs[sweep] = (be, bt)
        out += ["", f"Largest time step with the mean restitution within 2 % of e: {be['value'] if be else 'none'}; "
                f"with the contact time within 2 %: {bt['value'] if bt else 'none'}.", ""]
        if sweep == "dt_e1":  # undamped: the restitution error is tiny below 0.9; plot the contact time (second order)
            series.append((f"contact time, {label}", [(x["cost"] * 1e6, x["err_t"], x["value"]) for x in rows], "v--"))
            continue
        series.append((f"restitution, {label}", [(x["cost"] * 1e6, x["err_e"], x["value"]) for x in rows],
                       "o-" if "double" in label and "0.5" in label else "s:" if "float" in label else "^-."))
        if sweep in ("dt_double", "dt_float"):
            series.append((f"contact time, {label}", [(x["cost"] * 1e6, x["err_t"], x["value"]) for x in rows],
                           "o--" if "double" in label else "s--"))
    png = os.path.join(figdir, "speed_vs_error_collision.png")
    plot(png, "two-sphere collision: error against cost", "CPU time of the stepping per collision (us)",
         "|error| (%) against the exact law", series, note)
    be, bt = recs.get("dt_double", (None, None))
    fl = sweeps.get("dt_float")
    out += ["### Reading", ""]
    if be is not None:
        out.append(f"- **Headline: the restitution.** With e = 0.5 the largest time step within 2 % is {be['value']} of the pair's "
                   f"limit ({be['s']['mean_steps_in_contact']:.0f} steps per contact); the contact time needs "
                   f"{bt['value'] if bt else 'a smaller step than any run'}. Both errors fall linearly with the time step "
                   "(first order), not quadratically as velocity Verlet would give for conservative forces: velocity-"
                   "dependent forces see the half-step velocity (`integrator/velocity_verlet.hpp`: one force evaluation "
                   "per step), an O(dt) lag of the dashpot." + undamped_text(sweeps, run) + " Near the stability limit "
                   "(1-2 steps per contact) the restitution is far off and can exceed 1.")
    out.append("- The fractions here are of the exact limit of one pair. The scene programs use the Gershgorin bound of "
               "`Simulator::critical_time_step()` with 12 contacts (settle; 6 unbonded contacts plus the bonds in the rock "
               "and stone tests) and up to 3 walls, which for equal spheres is sqrt(2 / 27) = 0.27 of the pair's limit: "
               "settle's default 0.5 is 0.136 of the pair limit, where this table gives about "
               + interp_err(recs.get("dt_double", (None, None)), sweeps, run, 0.5 * G) + "; 0.9 of settle's bound is "
               f"{0.9 * G:.3f} of the pair limit, with about " + interp_err(recs.get("dt_double", (None, None)), sweeps, run, 0.9 * G)
               + (f". The 2 % limit on the restitution found here, {be['value']} of the pair limit, is {float(be['value']) / G:.2f} "
                  "of settle's bound." if be is not None else "."))
    if fl and "dt_double" in sweeps:
        ed = {r["value"]: load_json(os.path.join(run, r["name"], "summary.json"))["restitution_mean"] for r in sweeps["dt_double"]}
        ef = {r["value"]: load_json(os.path.join(run, r["name"], "summary.json"))["restitution_mean"] for r in fl}
        diff = max(abs(ef[v] / ed[v] - 1) for v in ef if v in ed)
        s0 = load_json(os.path.join(run, sweeps["dt_double"][0]["name"], "summary.json"))
        ov = s0["max_overlap_m"] / s0["radius_m"]
        ulp = s0["radius_m"] * 2.0 ** -23 / s0["max_overlap_m"]
        out.append(f"- float against double: the mean restitution differs by at most {100 * diff:.2f} % over the time steps, "
                   f"small against the time-step error: the largest overlap is {ov:.1e} of the radius, and float resolves "
                   f"positions near the centres (within about 1 mm of the origin) to {ulp:.0e} of that overlap. The float "
                   "run costs about the same. See the settling box for where float fails.")
    out += ["- " + recommendation("collision", "dt", be, how="the largest time step with the mean restitution within 2 % of e"), "  The collision program has no default of its own beyond 0.5; "
            "the number that matters for the scenes is the mapping above.", "",
            f"![collision](figures/speed_vs_error_collision.png)", ""]
    return out


def undamped_text(sweeps, run):
    rows = []
    for r in sweeps.get("dt_e1", []):
        s = load_json(os.path.join(run, r["name"], "summary.json"))
        rows.append((float(r["value"]), s["restitution_error_mean"], s["contact_time_error_mean"]))
    if len(rows) < 3:
        return ""
    rows.sort()
    small = [x for x in rows if x[0] <= 0.2]
    return (f" Without damping (e = 1, last table) the restitution stays within {100 * max(abs(x[1]) for x in small):.3f} % "
            f"of 1 up to 0.2 of the limit and the contact time error grows about as dt^2 "
            f"({pct(rows[0][2], 3)} at {rows[0][0]:g}, {pct(small[-1][2], 3)} at {small[-1][0]:g}), as expected of velocity "
            "Verlet.")


def interp_err(rec, sweeps, run, f):
    rows = []
    for r in sweeps.get("dt_double", []):
        s = load_json(os.path.join(run, r["name"], "summary.json"))
        rows.append((float(r["value"]), s["restitution_error_mean"], s["contact_time_error_mean"]))
    rows.sort()
    for (f0, e0, t0), (f1, e1, t1) in zip(rows, rows[1:]):
        if f0 <= f <= f1:
            w = (f - f0) / (f1 - f0)
            return f"{pct(e0 + w * (e1 - e0), 1)} on the restitution and {pct(t0 + w * (t1 - t0), 1)} on the contact time (interpolated)"
    return "(outside the swept range)"


# ------------------------------------------------------------------------------------------------
def mean_height(path):
    z, n = 0.0, 0
    with open(path) as f:
        for line in f:
            p = line.split()
            if len(p) == 4 and not line.startswith(("#", "box")):
                z += float(p[2])
                n += 1
    return z / n


def settle_section(run, runs, figdir, note):
    sweeps = {}
    failed = {}
    for r in runs:
        d = os.path.join(run, r["name"])
        if not run_ok(run, r["name"]):
            failed.setdefault(r["sweep"], []).append(r)
            continue
        s = load_json(os.path.join(d, "summary.json"))
        t = times(run, r["name"])
        x = dict(r)
        x.update({"s": s, "h": mean_height(os.path.join(d, "packing.txt")), "cpu": t["cpu"], "wall": t["wall"],
                  "ff": s["floor_force_n"] / s["total_weight_n"], "us_step": 1e6 * t["cpu"] / s["steps"]})
        sweeps.setdefault(r["sweep"], []).append(x)
    n = next(iter(sweeps.values()))[0]["s"]["particles"]
    out = ["## Settling box (`examples/settle.cpp`)", "",
           f"{n} spheres (radii 0.8-1.2 mm, k = 1e5 N/m, e = 0.5, no friction, no extra damping) poured from a lattice into a "
           "closed box and run until the kinetic energy is below 1e-3 N m g d (the program's rest criterion). **Headline: "
           "the mean height of the particle centres at rest** (from the saved packing; it is the potential energy per "
           "particle divided by m g). Also shown: the floor force over the weight at the end, the simulated time to rest, "
           "the solid fraction of the interior (a small region here, so noisy) and the neighbor-list rebuilds. Cost: CPU "
           "time of the process (single thread); wall time beside it.", ""]
    series = []
    recs = {}
    ident = {}
    for rows in sweeps.values():
        for x in rows:
            ident.setdefault((x["s"]["steps"], x["s"]["neighbor_rebuilds"], x["h"], x["s"].get("scalar")), []).append(
                (x["us_step"], x["wall"]))
    cpu_noise("settle", ident.values())
    hdr = ("| {k} | mean height (mm) | error | floor force / weight | time to rest (s) | solid fraction | steps | rebuilds | "
           "CPU (s) | CPU per step (us) | wall (s) |")
    titles = {"dt": ("time step (fraction of critical)", "time step / critical"),
              "skin": ("Verlet skin (fraction of the largest diameter), time step 0.5", "skin / diameter"),
              "scalar": ("float against double (time step 0.5, skin 0.1)", "scalar"),
              "seed": ("seed (the default setting; the scatter of the packing itself)", "seed")}
    for sweep in ["dt", "skin", "scalar", "seed"]:
        rows = sweeps.get(sweep)
        if not rows:
            continue
        ref = next(x for x in rows if x["ref"])
        for x in rows:
            x["err"] = x["h"] / ref["h"] - 1
        if sweep in ("dt", "skin"):
            rows.sort(key=lambda x: float(x["value"]))
        t, k = titles[sweep]
        out += [f"### {t}", "", hdr.format(k=k), "|---|---|---|---|---|---|---|---|---|---|---|"]
        for x in rows:
            s = x["s"]
            out.append(f"| {x['value']}{' (ref)' if x['ref'] else ''} | {1e3 * x['h']:.4f} | {pct(x['err'])} | {x['ff']:.4f} | "
                       f"{s['simulated_time_s']:.4f}{'' if s['at_rest'] else ' (not at rest)'} | {s['solid_fraction']:.4f} | "
                       f"{s['steps']} | {s['neighbor_rebuilds']} | {x['cpu']:.1f} | {x['us_step']:.1f} | {x['wall']:.1f} |")
        for r in failed.get(sweep, []):
            out.append(failed_row(run, r["name"], r["value"], 11))
        out.append("")
        if sweep in ("dt", "skin"):
            # the skin does not change the physics, but the chaotic pouring reaches rest after a different number
            # of steps: its cost is compared per step
            for x in rows:
                x["cost"] = x["s"]["steps"] if sweep == "dt" else x["us_step"]
            best = fastest_within(rows, "err", "cost")
            recs[sweep] = best
            how = ("the fewest steps within 2 % of the reference" if sweep == "dt" else
                   "the cheapest per step within 2 % of the reference: the number of steps to rest varies with the rounding")
            out += [recommendation("settle", sweep, best, how=how, rows=rows, cost_key="steps" if sweep == "dt" else "cpu_like"), ""]
            series.append((titles[sweep][1], [(x["cpu"], x["err"], x["value"]) for x in rows if not x["ref"]],
                           "o-" if sweep == "dt" else "s-"))
        elif sweep == "scalar":
            series.append(("float vs double", [(x["cpu"], x["err"], x["value"]) for x in rows if not x["ref"]], "D"))
        else:
            series.append(("other seeds (scatter)", [(x["cpu"], x["err"], "seed " + x["value"]) for x in rows if not x["ref"]], "x"))
    png = os.path.join(figdir, "speed_vs_error_settle.png")
    plot(png, "settling box: error of the mean height against cost", "CPU time (s), one thread",
         "|mean height error| (%) vs reference", series, note)
    seeds = [x for x in sweeps.get("seed", []) if not x["ref"]]
    scatter = max((abs(x["err"]) for x in seeds), default=None)
    out += ["### Reading", ""]
    if scatter is not None:
        out.append(f"- The packing is chaotic: the same setting with another seed moves the mean height by up to "
                   f"{100 * scatter:.2f} %. Differences of that size between settings are the scatter of one packing, not "
                   "integration error"
                   + ("; the 2 % criterion is well above it." if scatter < 0.01 else
                      "; it is of the order of the 2 % criterion, so the recommendations below are weak." ))
    dts = sweeps.get("dt", [])
    if dts:
        worst = max(dts, key=lambda x: abs(x["err"]))
        out.append(f"- Time step: the largest change of the mean height is {pct(worst['err'])} (at {worst['value']}); the cost "
                   "falls as 1 / time step. The rest criterion ends every run at about the same simulated time, so the "
                   "step count is the cost.")
    sk = sweeps.get("skin", [])
    if sk:
        cheapest = min(sk, key=lambda x: x["us_step"])
        same = all(x["err"] == 0 for x in sk)
        out.append("- Verlet skin: the skin never changes which contacts are found (the list is rebuilt before any pair can "
                   "cross the skin: largest displacement plus largest radius growth > skin / 2), only the order of the "
                   "partners and hence the rounding; "
                   + ("the results are identical here. " if same else
                      "the runs still differ because the pouring amplifies rounding (the same chaos as between seeds). ") +
                   "The cost "
                   f"per step is the balance of rebuilds against list length; the cheapest here is {cheapest['value']} "
                   f"({cheapest['us_step']:.1f} us CPU per step, {cheapest['s']['neighbor_rebuilds']} rebuilds). "
                   "The only rebuild policy of `VerletList` is that displacement trigger; there is no fixed-interval "
                   "policy to compare (`LinkedCells`, a rebuild every step, is a different neighbor type that "
                   "settle does not expose).")
    sc = {x["value"]: x for x in sweeps.get("scalar", [])}
    if "float" in sc and "double" in sc:
        f, d = sc["float"], sc["double"]
        out.append(f"- float: the mean height moves by {pct(f['err'])}, but the floor force over the weight is "
                   f"{f['ff']:.3f} against {d['ff']:.3f} in double and the interior solid fraction {f['s']['solid_fraction']:.3f} "
                   f"against {d['s']['solid_fraction']:.3f}; CPU time {f['cpu']:.1f} s against {d['cpu']:.1f} s. In this "
                   "scene a particle's own weight compresses a contact by m g / k = "
                   f"{2650 * 4 / 3 * math.pi * 1e-9 * 9.81 / 1e5:.1e} m (radius 1 mm) and the largest overlap at rest is "
                   f"{d['s']['max_overlap_over_radius'] * 1e-3:.1e} m, while float resolves a position at the mean height "
                   f"({1e3 * d['h']:.0f} mm) only to {2.0 ** (math.floor(math.log2(d['h'])) - 23):.1e} m: the contact forces "
                   "of the lightly loaded contacts near the top of the bed are quantised to tens of percent. Nor is float "
                   "faster here. "
                   "**float is not recommended for resting granular beds;** the library is generic in the scalar and "
                   "`settle --scalar float` runs, but double is the supported choice.")
    out += ["", "![settle](figures/speed_vs_error_settle.png)", ""]
    return out


# ------------------------------------------------------------------------------------------------
def stone_section(run, runs, figdir, note):
    r = runs[0]
    d = os.path.join(run, r["name"])
    rows = []
    with open(os.path.join(d, "sweep.csv")) as f:
        for x in csv.DictReader(f):
            rows.append(x)
    seeds = sorted({int(float(x["seed"])) for x in rows})
    settings = []
    for x in rows:
        key = (f"{float(x['dt_fraction']):g}", f"{float(x['platen_speed_m_per_s']):g}")
        if key not in settings:
            settings.append(key)
    by = {(int(float(x["seed"])), f"{float(x['dt_fraction']):g}", f"{float(x['platen_speed_m_per_s']):g}"): x for x in rows}
    parts = {s: int(float(by[(s, settings[0][0], settings[0][1])]["particles"])) for s in seeds}
    pack_cpu = sum(float(by[(s, settings[0][0], settings[0][1])]["packing_cpu_s"]) for s in seeds) / len(seeds)
    dts = sorted({float(a) for a, b in settings if b == "0.2"} or {float(a) for a, _ in settings})
    out = ["## Single-stone crushing (`examples/stone_sweep.cpp`, the test of `examples/stone_crushing.cpp`)", "",
           f"{len(seeds)} stone{'s' if len(seeds) > 1 else ''} (seed{'s' if len(seeds) > 1 else ''} {', '.join(map(str, seeds))}; {', '.join(str(parts[s]) for s in seeds)} particles), each cut, "
           "bonded and placed once and crushed at every setting with `run_stone_crushing`, the loop of `stone_crushing` "
           "(the same seed and setting give the same failure force as `stone_crushing --threads 1`, bit for bit; checked "
           "for seed 1 at the defaults). **Headline: sigma_char = F / d^2 of each stone.** Error: per stone, relative to the "
           "reference setting of the sweep. The criterion for the recommendation is the **median** of the stones' |errors| "
           "(the middle stone of three): a single stone can change its failure path (a chip breaking off first instead of "
           "a split) at almost any change of the setting, which the largest error then reflects; the largest error is "
           "listed beside it. `+` marks a failure mode (split or no recovery) other than at the reference. Cost: mean CPU "
           f"time of the crushing per stone (the packing, {pack_cpu:.0f} s CPU per stone, is the same for every setting and "
           "excluded).", ""]
    series = []

    def table(title, keys, refkey, sweep, unit):
        out.append(f"### {title}")
        out.append("")
        out.append("| setting | " + " | ".join(f"stone {s} sigma_char (MPa)" for s in seeds) +
                   " | median abs. error | largest error | failed | mean crushing CPU (s) | mean crushing wall (s) |")
        out.append("|---" * (len(seeds) + 6) + "|")
        res = []
        for key in keys:
            cells, errs, fails, cpu, wall = [], [], 0, 0.0, 0.0
            broken = False
            for s in seeds:
                x, x0 = by[(s,) + key], by[(s,) + refkey]
                cpu += float(x["crushing_cpu_s"]) / len(seeds)
                wall += float(x["crushing_wall_s"]) / len(seeds)
                if float(x["failed"]) < 0:  # the run threw (stone_sweep's stderr has the message)
                    broken = True
                    cells.append("error (unstable?)")
                    continue
                sc, sc0 = float(x["sigma_char_pa"]), float(x0["sigma_char_pa"])
                e = sc / sc0 - 1 if sc0 > 0 else float("nan")
                errs.append(e)
                fails += int(float(x["failed"]))
                mode_changed = float(x["failed"]) and float(x0["failed"]) and x["failure_mode_split"] != x0["failure_mode_split"]
                cells.append(f"{sc / 1e6:.2f} ({pct(e, 1)})" + ("" if float(x["failed"]) else " *") + (" +" if mode_changed else ""))
                per_stone.setdefault(s, []).append(e)
            v = key[0] if sweep == "dt" else key[1]
            ok = errs and not broken
            worst = max(errs, key=abs) if ok else None
            med = sorted(abs(e) for e in errs)[len(errs) // 2] if ok else None
            steps = sum(float(by[(s,) + key]["loading_steps"]) for s in seeds)
            res.append({"value": v, "err": med, "worst": worst, "cpu": cpu, "ref": key == refkey, "cost": steps})
            tail = (f" | {100 * med:.2f} % | {pct(worst, 1)} | {fails} of {len(seeds)} | {cpu:.1f} | {wall:.1f} |" if ok else
                    f" | - | - | {fails} of {len(seeds)} | {cpu:.1f} | {wall:.1f} |")
            out.append(f"| {v}{unit}{' (ref)' if key == refkey else ''} | " + " | ".join(cells) + tail)
        out.append("")
        out.append("`*` did not fail (stopped by the travel limit or ejected); its sigma_char is the largest force seen. "
                   "`+` failure mode differs from the reference run.")
        out.append("")
        best = fastest_within(res, "err", "cost")
        out.append(recommendation("stone", sweep, best, unit, how="the fewest loading steps with the median error within 2 %"))
        out.append("")
        lab = {"dt": "time step / critical (0.2 m/s)", "speed": "platen speed m/s (time step 0.5)"}[sweep]
        series.append((lab + ", median", [(x["cpu"], x["err"], x["value"]) for x in res if not x["ref"] and x["err"] is not None],
                       "o-" if sweep == "dt" else "s-"))
        series.append((lab + ", largest", [(x["cpu"], x["worst"], x["value"]) for x in res if not x["ref"] and x["worst"] is not None],
                       "o:" if sweep == "dt" else "s:"))
        return res

    per_stone = {}

    speed_keys = [k for k in settings if k[0] == "0.5"]
    speed_keys.sort(key=lambda k: float(k[1]))
    dt_speed = "0.2" if any(k[1] == "0.2" for k in settings) else speed_keys[len(speed_keys) // 2][1] if speed_keys else settings[0][1]
    dt_keys = [k for k in settings if k[1] == dt_speed]
    dt_keys.sort(key=lambda k: float(k[0]))
    if dt_keys:
        table(f"time step (fraction of critical), platen speed {dt_speed} m/s", dt_keys, dt_keys[0], "dt", "")
    speed_res = None
    if len(speed_keys) > 1:
        speed_res = table("platen speed (m/s), time step 0.5 of critical", speed_keys, speed_keys[0], "speed", " m/s")
    png = os.path.join(figdir, "speed_vs_error_stone.png")
    plot(png, "single-stone crushing: sigma_char error over the stones", "mean crushing CPU time per stone (s)",
         "median and largest |sigma_char error| (%) vs reference", series, note)
    jumpy = [s for s in seeds if max(abs(e) for e in per_stone.get(s, [0])) > 0.1]
    flips = [s for s in jumpy if len({x["failure_mode_split"] for x in rows if int(float(x["seed"])) == s and float(x["failed"]) > 0}) > 1]
    smooth = [s for s in seeds if s not in jumpy]
    out += ["### Reading", ""]
    if jumpy:
        out.append(f"- Stone{'s' if len(jumpy) > 1 else ''} {', '.join(map(str, jumpy))} change{'' if len(jumpy) > 1 else 's'} "
                   "sigma_char by more than 10 % between settings, up and down without a trend"
                   + (" (the failure mode flips between a split and no recovery after a drop"
                      + ("; seed 1 is stone 0 of the speed study in `single-stone.md`, which lost a large chip first at "
                         "0.05 m/s" if 1 in flips else "") + ")" if flips else "")
                   + ": a bifurcation of the failure path, not a convergence error that a smaller step or a slower platen "
                   "would remove. "
                   + (f"Stone{'s' if len(smooth) > 1 else ''} {', '.join(map(str, smooth))} change{'' if len(smooth) > 1 else 's'} "
                      f"by at most {100 * max(max(abs(e) for e in per_stone[s]) for s in smooth):.1f} % over all settings."
                      if smooth else ""))
    if speed_res:
        dflt = next((x for x in speed_res if x["value"] == DEFAULTS[("stone", "speed")]), None)
        if dflt is not None and dflt["err"] is not None:
            out.append(f"- At the default platen speed ({dflt['value']} m/s) the median error against {speed_res[0]['value']} m/s "
                       f"is {100 * dflt['err']:.1f} %, "
                       + ("within" if dflt["err"] <= TOL else "just above" if dflt["err"] <= 1.5 * TOL else "above")
                       + " the 2 % criterion; with three stones (one of them bifurcating) this is a weak signal, and it "
                       "agrees with the 6-stone study below (0.2 m/s within 3 % on four of the five failing stones).")
    out += ["- The platen-speed study of [`single-stone.md`](single-stone.md#platen-speed) (6 stones of ~300 particles at "
            "0.025-0.4 m/s against 0.025 m/s, not rerun here) found four of five failing stones within 3 % at 0.2 m/s and "
            "one stone whose failure path changes with the speed; the table above repeats the speed sweep on these stones "
            "against 0.05 m/s only.",
            "- Resolution (particles per stone), for information, from the 20-stone series of "
            "[`single-stone-results.md`](single-stone-results.md) (not rerun here): sigma0 of sigma_char 34 / 30 / 27 / 25 "
            "MPa at N = 300 / 500 / 700 / 1000 with 39 / 75 / 91 / 101 s wall per stone (packing included). The strength "
            "falls with N, as in the paper (a size effect of the model, not a convergence error), so N is a modelling "
            "choice fixed by the paper's Table 2, not a knob to trade for speed.",
            "- float: the crushing test (`StoneCrushRun`, built on the rock test's engine) is double only; see below.",
            "", "![stone](figures/speed_vs_error_stone.png)", ""]
    return out


# ------------------------------------------------------------------------------------------------
def rock_section(run, runs, figdir, note):
    sweeps = {}
    failed = {}
    for r in runs:
        if not run_ok(run, r["name"]):
            failed.setdefault(r["sweep"], []).append(r)
            continue
        s = load_json(os.path.join(run, r["name"], "summary.json"))
        t = times(run, r["name"])
        x = dict(r)
        x.update({"s": s, "cpu": t["cpu"], "wall": t["wall"]})
        sweeps.setdefault(r["sweep"], []).append(x)
    n = next(iter(sweeps.values()))[0]["s"]["particles"]
    ident = {}
    for rows in sweeps.values():
        for x in rows:
            ident.setdefault((x["s"]["ucs_pa"], x["s"]["steps"], x["s"].get("neighbor_rebuilds")), []).append((x["cpu"], x["wall"]))
    cpu_noise("rock", ident.values())
    out = ["## Uniaxial rock test (`examples/rock_test.cpp --test uniaxial`)", "",
           f"The shipped defaults on one saved packing ({n:,} particles; the same bonds and clusters in every run). "
           "**Headline: the UCS**; E beside it. Error: relative to the reference of each sweep (smallest time step, slowest "
           "loading; for the skin, the default 0.4, since the skin does not change the contacts found). Cost: CPU time of "
           "the process (single thread, loading the saved packing included).", ""]
    series = []
    titles = {"dt": ("time step (fraction of critical)", "time step / critical", ""),
              "rate": ("strain rate (1/s)", "strain rate 1/s", " 1/s"),
              "skin": ("Verlet skin (fraction of the mean radius)", "skin / mean radius", "")}
    for sweep in ["dt", "rate", "skin"]:
        rows = sweeps.get(sweep)
        if not rows:
            continue
        rows.sort(key=lambda x: float(x["value"]))
        ref = next(x for x in rows if x["ref"])
        for x in rows:
            x["err"] = x["s"]["ucs_pa"] / ref["s"]["ucs_pa"] - 1
            x["err_e"] = x["s"]["youngs_modulus_pa"] / ref["s"]["youngs_modulus_pa"] - 1
        t, lab, unit = titles[sweep]
        out += [f"### {t}", "", "| setting | UCS (MPa) | UCS error | E (GPa) | E error | time step (s) | steps | rebuilds | "
                "CPU (s) | wall (s) |", "|---|---|---|---|---|---|---|---|---|---|"]
        for x in rows:
            s = x["s"]
            out.append(f"| {x['value']}{' (ref)' if x['ref'] else ''} | {s['ucs_pa'] / 1e6:.1f} | {pct(x['err'])} | "
                       f"{s['youngs_modulus_pa'] / 1e9:.1f} | {pct(x['err_e'])} | {s['time_step_s']:.3g} | {s['steps']} | "
                       f"{s.get('neighbor_rebuilds', '')} | {x['cpu']:.1f} | {x['wall']:.1f} |")
        for r in failed.get(sweep, []):
            out.append(failed_row(run, r["name"], r["value"], 10))
        for x in rows:
            x["cost"] = x["s"]["steps"] if sweep in ("dt", "rate") else x["cpu"]
        best = fastest_within(rows, "err", "cost")
        how = ("the fewest steps within 2 % of the reference" if sweep in ("dt", "rate") else
               "the least CPU time within 2 % of the reference")
        out += ["", recommendation("rock", sweep, best, unit, how=how, rows=rows,
                                   cost_key="steps" if sweep in ("dt", "rate") else "cpu_like"), ""]
        series.append((lab, [(x["cpu"], x["err"], x["value"]) for x in rows if not x["ref"]],
                       {"dt": "o-", "rate": "s-", "skin": "^-"}[sweep]))
    png = os.path.join(figdir, "speed_vs_error_uniaxial.png")
    plot(png, "uniaxial rock test: speed against error", "CPU time (s), one thread", "|UCS error| (%) vs reference", series, note)
    out += ["### Reading", "",
            "- The relaxation before loading is a fixed number of steps (`--relax-steps`, default 3000), so a smaller "
            "time step also relaxes the specimen for a shorter simulated time; part of the difference between the smallest "
            "time step and the others is that, not integration error. The critical step is the Gershgorin bound of "
            "`Simulator::critical_time_step`, which is conservative: "
            + (f"{max(float(x['value']) for x in sweeps.get('dt', []))} of it was stable here." if sweeps.get("dt") else "") ,
            "- Verlet skin: as in the settling box it changes only the cost and at most the rounding (the lists are "
            "always complete); "
            + ("here UCS and E are identical bit for bit at every skin (most of the load is in the bonds, whose forces "
               "are summed in bond order, independent of the lists). "
               if all(x["err"] == 0 and x["err_e"] == 0 for x in sweeps.get("skin", [])) else
               "the UCS differences are rounding amplified by the breakage cascade. ")
            + "The skin (`--skin`, fraction of the mean radius) is new with this study; its default 0.4 is the value the "
            "test always used.",
            "- Resolution (particles per specimen), by reference to [`granite.md`](granite.md) (not rerun here): UCS 160, "
            "199, 247 MPa and E 61, 69, 81 GPa at 1,104, 2,157 and 4,213 particles in the same prism, **not converged**; "
            "the calibration holds for the shipped particle size only. Resolution is therefore not a speed knob of this "
            "test yet.",
            "- float: not supported for the rock test and the stone crushing test. `RockTestRun` and `StoneCrushRun` "
            "hold a `Simulator<RockConfig<double>>` and do their bookkeeping (servo, samples, checkpoints) in double; "
            "`RockConfig<float>` compiles, but making the two test drivers generic is more than a small change and was "
            "not done. The settling box shows what float costs in a resting contact network.",
            "", "![uniaxial](figures/speed_vs_error_uniaxial.png)", ""]
    return out


# ------------------------------------------------------------------------------------------------
def main():
    run, md, figdir, quick = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
    os.makedirs(figdir, exist_ok=True)
    cpu = sh("lscpu | sed -n 's/^Model name: *//p'")
    ncpu = sh("nproc --all")
    commit = sh("git rev-parse --short HEAD") + (" (with local changes)" if sh("git status --porcelain -- include examples bench") else "")
    cxx = sh("sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' build/CMakeCache.txt")
    cxxv = sh(f"'{cxx}' --version | head -1") if cxx else "?"
    # load averages at the start and end of every invocation of the script on this folder
    loads = []
    with open(os.path.join(run, "load.txt")) as f:
        for line in f:
            p = line.split()
            if len(p) > 2 and "load average:" in line:
                loads.append(f"{p[0]} {p[1][11:16]} UTC: {line.split('load average:')[-1].strip()}")
    load_text = "; ".join(loads)
    today = datetime.date.today()
    note = f"bench/speed_vs_error.sh, {today}, {cpu}, 1 thread, commit {commit}"
    runs = manifest(run)
    by = {}
    for r in runs:
        by.setdefault(r["scene"], []).append(r)
    cpu_total = sum(times(run, r["name"])["cpu"] for r in runs)
    wall_total = sum(times(run, r["name"])["wall"] for r in runs)
    lines = ["# Speed against error (generated)", ""]
    if quick:
        lines += ["**QUICK MODE (SVE_QUICK=1): tiny scenes for testing the pipeline; these numbers mean nothing.**", ""]
    lines += [f"Generated by `bench/speed_vs_error.sh` on {today}: {cpu} ({ncpu} cores), {cxxv}, Release build, commit "
              f"{commit}; every run single-threaded (`--threads 1`, `OMP_NUM_THREADS=1`). Total {cpu_total / 60:.1f} min CPU "
              f"and {wall_total / 60:.1f} min wall over {len(runs)} runs.", "",
              "For each scene and each knob that trades accuracy for speed: the scene's headline number, its error against "
              "the reference run at the most accurate setting of the sweep (or against the exact solution, for the "
              "collision), the cost, a plot of error against cost, and a **recommended setting: the fastest within 2 % of "
              "the reference on the headline.** Recommendations that differ from the defaults of the time are marked "
              "(they became the defaults after the study: see the end).", "",
              f"**Timing noise.** The machine is shared ({ncpu} cores; load averages over 1, 5, 15 min: {load_text}), so "
              "wall times are inflated by other jobs and vary from run to run (see the spread of identical runs in the "
              "summary, and the wall / CPU ratios in the tables); the cost axis "
              "is therefore the CPU time of each single-threaded process (user + system, from `/usr/bin/time`), which "
              "is less affected, and only ratios within one run of the script should be compared. Several settings "
              "appear in more than one sweep (each sweep's default); their repeated runs give the remaining scatter of "
              "the CPU times. Step counts are exact.", ""]
    for scene, fn in [("collision", collision_section), ("settle", settle_section), ("stone", stone_section), ("rock", rock_section)]:
        if scene in by:
            lines += fn(run, by[scene], figdir, note)
    names = {"collision": "two-sphere collision", "settle": "settling box", "stone": "single-stone crushing",
             "rock": "uniaxial rock test"}
    knobs = {"dt": "time step / critical", "skin": "Verlet skin", "rate": "strain rate", "speed": "platen speed"}
    lines += ["## Summary of the recommendations", "",
              "| scene | knob | recommended (fastest within 2 %) | default when run | differs | note |", "|---|---|---|---|---|---|"]
    for scene, sweep, rec, d, unit, why in RECS:
        lines.append(f"| {names[scene]} | {knobs.get(sweep, sweep)} | {rec + unit if rec else 'none'} | "
                     f"{d + unit if d else '-'} | {'**yes**' if rec and d and rec != d else 'no'} | {why} |")
    if NOISE:
        lines += ["", "Spread of the CPU time of identical runs (the same setting run in several sweeps, identical results): "
                  + ", ".join(f"{names[k]} {100 * v:.0f} %" for k, v in NOISE.items())
                  + "; of their wall time: " + ", ".join(f"{names[k]} {100 * v:.0f} %" for k, v in WNOISE.items())
                  + ". Skin recommendations are judged against it (a gain below the spread is no gain); time step, strain "
                  "rate and platen speed by their step counts, which are exact."]
    lines += ["", "Every recommendation comes from one scene configuration, one "
              "run of this script and (except the collision) one to three specimens; the time step recommendations of "
              "the collision are in units of the pair's limit, those of the other scenes in units of their Gershgorin "
              "bound (see the collision's reading).", "", CHANGED_DEFAULTS, ""]
    # the sections of bench/spectral_speed_vs_error.sh and bench/oedometer_speed_vs_error.sh (also with OSE_FRICTION), kept
    # as they are (those scripts regenerate them)
    for begin, end in (("<!-- spectral-step:begin -->", "<!-- spectral-step:end -->"),
                       ("<!-- oedometer:begin -->", "<!-- oedometer:end -->"),
                       ("<!-- oedometer-friction:begin -->", "<!-- oedometer-friction:end -->")):
        if os.path.exists(md):
            old = open(md).read()
            if begin in old and end in old:
                lines += [old[old.index(begin):old.index(end) + len(end)], ""]
    with open(md, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
