#!/usr/bin/python3
"""The section "Spectral time step" of docs/speed-vs-error.md from the runs of
bench/spectral_speed_vs_error.sh.

  spectral_speed_vs_error_report.py RUN_DIR MD MACHINE QUICK

Replaces the text between the markers <!-- spectral-step:begin --> and <!-- spectral-step:end -->
of MD (appends the section if the markers are missing)."""
import csv
import datetime
import json
import os
import sys

BEGIN = "<!-- spectral-step:begin -->"
END = "<!-- spectral-step:end -->"


def times(run, name):
    with open(os.path.join(run, name, "time.txt")) as f:
        w, u, s = (float(x) for x in f.read().split()[:3])
    return w, u + s


def pct(e, digits=2):
    return "-" if e is None else f"{100 * e:+.{digits}f} %"


def fastest_within(rows, key, cost, limit=0.02):
    ok = [r for r in rows if r[key] is not None and abs(r[key]) <= limit]
    return min(ok, key=lambda r: r[cost]) if ok else None


def rock_section(run, prefix="rock", settings=(("guard", "0.1"), ("guard", "0.9"), ("spectral", "0.5"), ("spectral", "0.7"),
                                               ("spectral", "0.9"))):
    data = {}
    for m, f in settings:
        name = f"{prefix}_{m}_{f}"
        p = os.path.join(run, name, "summary.json")
        if not os.path.exists(p):
            data[(m, f)] = None
            continue
        with open(p) as fh:
            js = json.load(fh)
        w, c = times(run, name)
        data[(m, f)] = {"js": js, "wall": w, "cpu": c}
    ref = data[("guard", "0.1")]
    if ref is None:
        return ["(the reference run of the rock test failed: see its stderr.txt)", ""], []
    u0, e0 = ref["js"]["ucs_pa"], ref["js"]["youngs_modulus_pa"]
    out = ["| method | dt_fraction | UCS (MPa) | UCS error | E (GPa) | E error | stable step / guard | final time step (s) | "
           "steps | loading steps | CPU (s) | wall (s) |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for m, f in settings:
        d = data[(m, f)]
        if d is None:
            out.append(f"| {m} | {f} | failed | | | | | | | | | |")
            continue
        js = d["js"]
        eu = js["ucs_pa"] / u0 - 1
        ee = js["youngs_modulus_pa"] / e0 - 1
        ratio = js["stable_time_step_s"] / js["critical_time_step_s"]
        rows.append({"m": m, "f": f, "eu": eu, "ee": ee, "err": max(abs(eu), abs(ee)), "steps": js["steps"], "cpu": d["cpu"],
                     "ref": (m, f) == ("guard", "0.1")})
        out.append(f"| {m} | {f}{' (ref)' if (m, f) == ('guard', '0.1') else ''} | {js['ucs_pa'] / 1e6:.1f} | {pct(eu)} | "
                   f"{js['youngs_modulus_pa'] / 1e9:.2f} | {pct(ee)} | {ratio:.3f} | {js['final_time_step_s']:.3g} | "
                   f"{js['steps']} | {js['loading_steps']} | {d['cpu']:.1f} | {d['wall']:.1f} |")
    info = {"particles": ref["js"].get("particles"), "bonds": ref["js"].get("bonds"), "rows": rows,
            "rate": ref["js"].get("param_strain_rate_per_s")}
    return out + [""], info


def stone_section(run, dirname="stone"):
    p = os.path.join(run, dirname, "sweep.csv")
    with open(p) as f:
        rows = list(csv.DictReader(f))
    seeds = sorted({int(float(x["seed"])) for x in rows})
    key = lambda x: ("spectral" if float(x["spectral"]) else "guard", f"{float(x['dt_fraction']):g}")
    settings = []
    for x in rows:
        if key(x) not in settings:
            settings.append(key(x))
    by = {(int(float(x["seed"])),) + key(x): x for x in rows}
    refk = ("guard", "0.1")
    parts = [int(float(by[(s,) + refk]["particles"])) for s in seeds]
    out = ["| method | dt_fraction | " + " | ".join(f"stone {s} sigma_char (MPa)" for s in seeds) +
           " | median abs. error | largest error | median abs. diff. from guard x 0.9 | stable step / guard (mean) | loading steps (sum) | mean crushing CPU (s) | "
           "mean crushing wall (s) |", "|---|---" + "|---" * (len(seeds) + 7) + "|"]
    res = []
    for k in settings:
        cells, errs, cpu, wall, steps, ratio, broken, diffs = [], [], 0.0, 0.0, 0, 0.0, False, []
        for s in seeds:
            x, x0 = by[(s,) + k], by[(s,) + refk]
            cpu += float(x["crushing_cpu_s"]) / len(seeds)
            wall += float(x["crushing_wall_s"]) / len(seeds)
            steps += int(float(x["loading_steps"]))
            if float(x["failed"]) < 0:
                broken = True
                cells.append("error")
                continue
            # the stable step that dt_fraction multiplies at the set-up, over the guard's
            ratio += float(x["stable_time_step_s"]) / float(x["critical_time_step_s"]) / len(seeds)
            sc, sc0 = float(x["sigma_char_pa"]), float(x0["sigma_char_pa"])
            e = sc / sc0 - 1
            errs.append(e)
            xg = by.get((s, "guard", "0.9"))
            if xg is not None and float(xg["failed"]) >= 0:
                diffs.append(abs(sc / float(xg["sigma_char_pa"]) - 1))
            mode = float(x["failed"]) and float(x0["failed"]) and x["failure_mode_split"] != x0["failure_mode_split"]
            cells.append(f"{sc / 1e6:.2f} ({pct(e, 1)})" + ("" if float(x["failed"]) > 0 else " *") + (" +" if mode else ""))
        ok = errs and not broken
        med = sorted(abs(e) for e in errs)[len(errs) // 2] if ok else None
        dmed = sorted(diffs)[len(diffs) // 2] if ok and len(diffs) == len(seeds) else None
        worst = max(errs, key=abs) if ok else None
        res.append({"m": k[0], "f": k[1], "err": med, "worst": worst, "steps": steps, "cpu": cpu, "ref": k == refk})
        out.append(f"| {k[0]} | {k[1]}{' (ref)' if k == refk else ''} | " + " | ".join(cells) +
                   (f" | {100 * med:.2f} % | {pct(worst, 1)}" if ok else " | - | -") +
                   (f" | {100 * dmed:.2f} %" if dmed is not None else " | -") +
                   f" | {ratio:.3f} | {steps} | {cpu:.1f} | {wall:.1f} |")
    # stones whose sigma_char moves by more than 5 % at some setting
    jumpy = []
    for s in seeds:
        errs = [(float(by[(s,) + k]["sigma_char_pa"]) / float(by[(s,) + refk]["sigma_char_pa"]) - 1, k) for k in settings
                if float(by[(s,) + k]["failed"]) >= 0]
        big = [e for e in errs if abs(e[0]) > 0.05]
        if big:
            worst = max(big, key=lambda e: abs(e[0]))
            jumpy.append(f"stone {s} ({len(big)} of {len(errs) - 1} settings; at most {pct(worst[0], 1)}, {worst[1][0]} x {worst[1][1]})")
    rest = max((abs(float(by[(s,) + k]["sigma_char_pa"]) / float(by[(s,) + refk]["sigma_char_pa"]) - 1)
                for s in seeds if all(s != int(j.split()[1]) for j in jumpy) for k in settings
                if float(by[(s,) + k]["failed"]) >= 0), default=None)
    speed = float(rows[0]["platen_speed_m_per_s"])
    out += ["", "`*` did not fail (stopped by the travel limit or ejected); its sigma_char is the largest force seen. `+` failure "
            "mode (split or no recovery) differs from the reference run.", ""]
    return out, {"seeds": seeds, "particles": parts, "rows": res, "jumpy": jumpy, "rest": rest, "speed": speed}


def verdict(rows, scene, errname):
    base = next((r for r in rows if (r["m"], r["f"]) == ("guard", "0.9")), None)
    best = fastest_within([r for r in rows if not r["ref"]], "err", "steps")
    if best is None:
        return f"No setting of the {scene} is within 2 % of the reference on {errname}."
    text = (f"Fastest within 2 % of the reference on {errname} ({'the fewest steps' if scene == 'rock test' else 'the fewest loading steps'}): "
            f"**{best['m']} x {best['f']}**")
    if base is not None and best is not base:
        text += (f", {base['steps'] / best['steps']:.2f} x fewer steps and {base['cpu'] / best['cpu']:.2f} x less CPU than the "
                 f"default guard x 0.9")
    elif base is not None:
        text += " (the default)"
    return text + "."


def main():
    run, md, machine, quick = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
    loads = []
    with open(os.path.join(run, "load.txt")) as f:
        for line in f:
            p = line.split()
            if len(p) > 2 and "load average:" in line:
                loads.append(f"{p[0]} {p[1][11:16]} UTC: {line.split('load average:')[-1].strip()}")
    rock, rinfo = rock_section(run)
    stone, sinfo = stone_section(run)
    have_def = os.path.exists(os.path.join(run, "stone_defaults", "sweep.csv"))
    if have_def:
        rockd, rdinfo = rock_section(run, "rockdef", (("guard", "0.1"), ("guard", "0.9"), ("spectral", "0.7"), ("spectral", "0.9")))
        stoned, sdinfo = stone_section(run, "stone_defaults")
    today = datetime.date.today()
    lines = [BEGIN, "## Spectral time step (rock test and stone crushing)", ""]
    if quick:
        lines += ["**QUICK MODE (SSE_QUICK=1): tiny scenes for testing the pipeline; these numbers mean nothing.**", ""]
    lines += [
        f"Generated by `bench/spectral_speed_vs_error.sh` on {today}: {machine}; every run single-threaded (`--threads 1`, "
        f"`OMP_NUM_THREADS=1`, niced), on a shared machine (load averages over 1, 5, 15 min: {'; '.join(loads)}): CPU times "
        "are the cost axis, step counts are exact.", "",
        "`--time-step-method spectral` (`RockParams::time_step_method`) makes `--dt-fraction` a fraction of the spectral "
        "step with allowance (`simulator/spectral_time_step.hpp`: the Lanczos estimate of the largest eigenvalue of the "
        "bond, contact and wall springs acting now, plus the Gershgorin bound of the contacts and walls that may touch "
        "later; never below the guard's step) instead of the guard's Gershgorin step. The step is computed at the set-up, "
        "again when loading starts (face planes parked or upper platen placed, damping off) and whenever another 2 % of "
        "the bonds has broken (`spectral_recheck_fraction`); the Simulator accepts it through its certificate (`certify_time_step`, `set_time_step(dt, certificate)`), the guard is not switched off. "
        "Settings of the references of the sections above (not the current defaults): strain rate 10 1/s and platen "
        "speed 0.2 m/s; the reference is the guard's step x 0.1 at that rate, run again here. The relaxation before "
        "loading is a fixed number of steps, so a longer step also relaxes for a longer time (as in the time-step sweeps "
        "above).", "",
        f"### Uniaxial rock test ({rinfo['particles'] if rinfo else '?'} particles; the packing of "
        "`bench/speed_vs_error.sh`, made by the same command)", "",
        "Headline: the UCS, E beside it; error relative to the reference; \"stable step / guard\" is the step that "
        "dt_fraction multiplies at the set-up over the guard's step; \"final time step\" the step at the end (after "
        "the recomputations). CPU: the process (packing load included).", ""]
    lines += [f"Strain rate {rinfo['rate']:g} 1/s (the reference's):", ""] + rock
    if rinfo:
        lines += [verdict(rinfo["rows"], "rock test", "both UCS and E"), ""]
    if have_def:
        lines += [f"Strain rate {rdinfo['rate']:g} 1/s (the default), against guard x 0.1 at that rate:", ""] + rockd
        lines += [verdict(rdinfo["rows"], "rock test", "both UCS and E"), ""]
    lines += [f"### Single-stone crushing ({len(sinfo['seeds'])} stones, seeds {', '.join(map(str, sinfo['seeds']))}; "
              f"{', '.join(map(str, sinfo['particles']))} particles; `examples/stone_sweep.cpp`)", "",
              "Headline: sigma_char of each stone; error per stone against its reference; criterion: the median of the "
              "stones' |errors|, as in the section above. \"stable step / guard\": the step that dt_fraction multiplies at the set-up over the guard's "
              "(the mean of the stones). CPU: the crushing alone.", ""]
    lines += [f"Platen speed {sinfo['speed']:g} m/s (the reference's):", ""] + stone
    lines += [verdict(sinfo["rows"], "stone crushing test", "the median sigma_char"), ""]
    if have_def:
        lines += [f"Platen speed {sdinfo['speed']:g} m/s (the default), against guard x 0.1 at that speed:", ""] + stoned
        lines += [verdict(sdinfo["rows"], "stone crushing test", "the median sigma_char"), ""]
    lines += ["### Reading", ""]
    for name, info in [("reference's", sinfo)] + ([("default", sdinfo)] if have_def else []):
        if info["jumpy"]:
            lines.append(f"- Stones at the {name} platen speed whose sigma_char moves by more than 5 %: "
                         + "; ".join(info["jumpy"]) + (f"; the others stay within {100 * info['rest']:.2f} %" if info["rest"] is not None else "")
                         + ". Stone 1 is the stone that changes its failure path (split or no recovery after a drop) under "
                         "almost any change of the setting in the time-step sweep of the guard above too: a bifurcation, "
                         "not an integration error, which is why the criterion is the median.")
        else:
            lines.append(f"- At the {name} platen speed every stone stays within 5 % of its reference at every setting.")
    if have_def:
        g = next(r for r in sdinfo["rows"] if (r["m"], r["f"]) == ("guard", "0.9"))
        lines.append(f"- At the default platen speed the default itself (guard x 0.9) is {100 * g['err']:.2f} % (median) from "
                     "guard x 0.1; the spectral steps are as far, and their sigma_char is that of guard x 0.9 within the "
                     "\"median abs. diff.\" column. The relaxation before loading is a fixed number of steps (2000), so "
                     "guard x 0.1 also relaxes the stone for 9x less time than guard x 0.9; this study does not separate "
                     "that from the integration error.")
    lines += ["- Rock test: the spectral step with allowance is the set-up step x dt_fraction; the step is recomputed when "
              "loading starts (the face planes parked: the step grows) and as bonds break (\"final time step\"). The "
              "allowance (6 contacts of the contact stiffness against the lightest particle and 3 walls, for every "
              "particle) takes most of the spectral gain: the step without it is about 2x the guard's "
              "(docs/design.md).", ""]
    lines += ["**Default since 2026-12-13: spectral x 0.9** (`time_step_method = spectral`, `dt_fraction = 0.9`; `rock_test`, `stone_crushing` and the oedometer's bonded phase). Rock test: spectral x 0.9 is within 2 % at both strain rates in 1.26-1.34 x fewer steps. Stones: at the default platen speed no setting is within 2 % of guard x 0.1 (guard x 0.9, the default before, not either: 3.76 %), and spectral x 0.9 gives the sigma_char of guard x 0.9 within 0.06 % (median) in 1.24 x fewer loading steps. The switch was held back at first: at spectral x 0.9 the smoke-sized uniaxial test of `tests/unit/test_rock_test.cpp` (preload 0: the top platen is servo-controlled while the specimen relaxes) reported a failure at 0.06 % strain with no bond broken (after the relaxation its stress rises from 7.4 to 9.4 MPa and falls to 2.1 MPa within 0.05 % strain), against a peak of 119 MPa at 1.8 % strain with the guard; both steps show the same unloading transient after the relaxation (the stress falls from the unrelaxed prestress, 10.2 / 7.4 MPa, to 2-3 MPa within 0.05 % strain, oscillating); with the guard its largest value comes before `min_peak_strain` (2e-4) and is not a peak, with the spectral step an oscillation at 6e-4 strain is, and the fall after it read as failure. The failure detector now counts a drop (or a plateau) only once `min_failure_breaks` (default 1) bonds have broken since the peak: an elastic oscillation breaks nothing. With it the smoke test at spectral x 0.9 peaks at 123.5 MPa at 1.86 % strain (guard x 0.9: 119.5 MPa at 1.81 %, unchanged by the criterion); without it (`min_failure_breaks = 0`) the false failure comes back, which `tests/unit/test_rock_test.cpp` checks (`scripts/time_step_diagnostics/rock_smoke_transient.cpp` prints both runs). The scripts behind the committed results pin `--time-step-method guard`.", END]
    block = "\n".join(lines)
    text = open(md).read() if os.path.exists(md) else ""
    if BEGIN in text and END in text:
        a, b = text.index(BEGIN), text.index(END) + len(END)
        text = text[:a] + block + text[b:]
    else:
        text = text.rstrip("\n") + ("\n\n" if text else "") + block + "\n"
    with open(md, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
