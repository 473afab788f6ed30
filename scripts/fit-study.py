#!/usr/bin/env python3
"""The calibration study of docs/fit.md, re-run by one command:

    cargo build --release && python3 scripts/fit-study.py [--gelcrawl PATH] [--set KEY=VALUE ...]

1. `gelcrawl fit scenarios/paper-calibration.fit.toml`: mu_inf (mu_bar = 1) fitted to 0.32 cm.
2. For every point of a scan over the physically open parameters (mu_bar, b, the taus, and the
   prefactor k of the normal pressure (3.4), which enters the model only through the friction
   stress mu p_n and is therefore the same as multiplying mu_inf, mu_bar and b by k), mu_inf is
   refitted to 0.32 cm and the paper's qualitative observations are tested:
     A  the steady step at s/w = 0.3, c = 0.67 is clearly positive: >= 0.05 cm and not locked
        (ten times the 0.004 cm creep of today's locked calibration);
     B  it is smaller than the step at s/w = 0.5 (0.32 cm by the fit);
     C  the largest step at s/w = 0.5 (`gelcrawl optimize` over c in [0.05, 1]) lies at a
        confinement between 0.2 and 0.5.
Extra --set overrides apply to every run (e.g. --set friction.stick=exact). The friction law
used is printed; docs/fit.md runs the study with the law named both ways (--set
friction.stick=exact and --set friction.stick=regularised), since the default may change.
Prints a Markdown table on stdout; `--csv PATH` also writes the rows (full precision) to a CSV,
the committed result files docs/results/fit-study-*.csv that docs/fit.md quotes (listed in
tests/quoted/files.txt). Standard library only.
"""

import argparse
import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASE = os.path.join(ROOT, "scenarios", "paper-c0.67-sw0.5.toml")
C0 = 0.1748


def gelcrawl(exe, args):
    p = subprocess.run([exe] + args, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"gelcrawl {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return json.loads(p.stdout)


def sets(overrides):
    return [a for o in overrides for a in ("--set", o)]


def calibration(point, extra, b, k):
    """A calibration file: mu_inf fitted to 0.32 cm with the point's overrides."""
    # mu+ = (mu_inf - b/2)(1 - w) + mu_bar w > 0 at every c in [0.05, 1] needs mu_inf > b/2
    lo = 0.5 * b + 0.01
    lines = [
        f'name = "scan"',
        f'base = "{BASE}"',
        "[set]",
        # the base must be valid with the point's b before the parameter is set
        f'"friction.mu_inf" = {lo + 0.2 * k:.6f}',
    ]
    for o in list(point) + list(extra):
        key, value = o.split("=", 1)
        try:
            float(value)
            lines.append(f'"{key}" = {value}')
        except ValueError:
            lines.append(f'"{key}" = "{value}"')
    lines += [
        "[[parameter]]",
        'key = "friction.mu_inf"',
        f"start = {lo + 0.2 * k:.6f}",
        f"min = {lo:.6f}",
        f"max = {lo + 1.5 * k:.6f}",
        "[[observation]]",
        'name = "c = 0.67, s/w = 0.5"',
        'quantity = "mean_step"',
        'value = "0.32 cm"',
        'sigma = "0.02 cm"',
    ]
    return "\n".join(lines) + "\n"


def study_point(exe, label, point, extra, tmp):
    vals = dict(o.split("=", 1) for o in point)
    b = float(vals.get("friction.b", 1.453))
    k = float(vals.get("friction.mu_bar", 1.0))
    path = os.path.join(tmp, f"scan-{abs(hash(label))}.fit.toml")
    with open(path, "w") as f:
        f.write(calibration(point, extra, b, max(k, 1.0)))
    fit = gelcrawl(exe, ["fit", path, "--json", "-j", "1"])
    mu = fit["parameters"][0]["estimate"]
    se = fit["parameters"][0]["standard_error"]
    common = list(point) + list(extra) + [f"friction.mu_inf={mu!r}"]
    r03 = gelcrawl(exe, ["run", "-q", "--json"] + sets(common + ["friction.s_over_w=0.3"]))
    r05 = gelcrawl(exe, ["run", "-q", "--json"] + sets(common))
    opt = gelcrawl(
        exe,
        ["optimize", "--json", "-j", "1", "--vary", "geometry.confinement=0.05:1"]
        + sets(common + ["friction.s_over_w=0.5"]),
    )
    s03 = r03["mean_step_steady_m"]
    s05 = r05["mean_step_steady_m"]
    a = s03 >= 5e-4 and not r03["locked"]
    bb = s03 < s05
    c = 0.2 <= opt["optimum"][0] <= 0.5
    return {
        "label": label,
        "mu_inf": mu,
        "se": se,
        "converged": fit["converged"],
        "iterations": fit["iterations"],
        "mean_step_05_cm": fit["observations"][0]["model"][0] * 100,
        "step_03_cm": s03 * 100,
        "locked_03": r03["locked"],
        "step_05_cm": s05 * 100,
        "c_star": opt["optimum"][0],
        "step_star_cm": opt["value"] * 100,
        "A": a,
        "B": bb,
        "C": c,
        "stick": r05["stick"],
        "calls": fit["simulator_calls"] + 2 + len(opt["evaluations"]) + 1,
    }


def scan_points():
    pts = [("default (mu_bar = 1, b = 1.453, tau 40/120 s, k = 1)", [])]
    for mb in [0.5, 1.5, 2.0, 3.0]:
        pts.append((f"mu_bar = {mb}", [f"friction.mu_bar={mb}"]))
    for b in [0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 2.0, 3.0]:
        pts.append((f"b = {b}", [f"friction.b={b}"]))
    for ts, td in [(20, 120), (80, 120), (40, 60), (40, 240), (20, 60), (80, 240)]:
        pts.append(
            (f"tau_swell = {ts} s, tau_deswell = {td} s",
             [f"kinetics.tau_swell={ts}", f"kinetics.tau_deswell={td}"])
        )
    for k in [0.5, 2.0]:
        pts.append(
            (f"p_n x {k} (mu_bar = {k}, b = {1.453 * k:.4g})",
             [f"friction.mu_bar={k}", f"friction.b={1.453 * k:.6g}"])
        )
    for mb in [0.5, 2.0, 3.0]:
        for b in [0.3, 0.5, 1.0, 2.0]:
            pts.append((f"mu_bar = {mb}, b = {b}", [f"friction.mu_bar={mb}", f"friction.b={b}"]))
    return pts


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--gelcrawl", default=os.path.join(ROOT, "target", "release", "gelcrawl"))
    ap.add_argument("--set", action="append", default=[], dest="extra")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--csv", help="also write the rows (and the paper calibration) to this CSV")
    a = ap.parse_args()
    t0 = time.time()
    cal = os.path.join(ROOT, "scenarios", "paper-calibration.fit.toml")
    fit = gelcrawl(a.gelcrawl, ["fit", cal, "--json"] + sets(a.extra))
    p = fit["parameters"][0]
    print(f"# gelcrawl fit-study ({' '.join(a.extra) or 'default friction law'})\n")
    print(
        f"paper calibration: mu_inf = {p['estimate']:.5f} +- {p['standard_error']:.5f} "
        f"(sigma of 0.32 cm: 0.02 cm), model {fit['observations'][0]['model'][0] * 100:.4f} cm, "
        f"{fit['iterations']} iterations, {fit['simulator_calls']} runs, "
        f"condition {fit['condition_number']:.3g}; the default 0.89 is "
        f"{(0.89 - p['estimate']) / p['standard_error']:+.2f} SE away\n"
    )
    with tempfile.TemporaryDirectory() as tmp, concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        futs = [ex.submit(study_point, a.gelcrawl, l, pt, a.extra, tmp) for l, pt in scan_points()]
        rows = []
        for f in futs:
            try:
                rows.append(f.result())
            except RuntimeError as e:
                print(f"failed: {e}", file=sys.stderr)
    stick = {r["stick"] for r in rows}
    print(f"friction stick law of the runs: {', '.join(sorted(stick))}\n")
    print("| variation | fitted mu_inf | step s/w=0.3 [cm] | step s/w=0.5 [cm] | c* | step at c* [cm] | A | B | C |")
    print("|---|---|---|---|---|---|---|---|---|")
    yes = lambda x: "yes" if x else "**no**"
    for r in rows:
        lock = " (locked)" if r["locked_03"] else ""
        print(
            f"| {r['label']} | {r['mu_inf']:.4f} ± {r['se']:.4f} | {r['step_03_cm']:.4f}{lock} | "
            f"{r['step_05_cm']:.4f} | {r['c_star']:.3f} | {r['step_star_cm']:.4f} | "
            f"{yes(r['A'])} | {yes(r['B'])} | {yes(r['C'])} |"
        )
    allok = [r["label"] for r in rows if r["A"] and r["B"] and r["C"]]
    print(f"\npoints satisfying A, B and C together with the 0.32 cm fit: {len(allok)} of {len(rows)}")
    for l in allok:
        print(f"  - {l}")
    print(f"\n{sum(r['calls'] for r in rows)} runs, {time.time() - t0:.0f} s")
    if a.csv:
        write_csv(a.csv, fit, rows)


CSV_COLUMNS = ["label", "stick", "mu_inf", "se", "converged", "iterations", "runs",
               "step_03_cm", "locked_03", "step_05_cm", "mean_step_05_cm", "c_star",
               "step_star_cm", "A", "B", "C"]


def write_csv(path, fit, rows):
    """The paper calibration (label "paper calibration") and every scan point, one row each."""
    p = fit["parameters"][0]
    cal = {
        "label": "paper calibration",
        "stick": rows[0]["stick"] if rows else "",
        "mu_inf": p["estimate"],
        "se": p["standard_error"],
        "converged": fit["converged"],
        "iterations": fit["iterations"],
        "runs": fit["simulator_calls"],
        "mean_step_05_cm": fit["observations"][0]["model"][0] * 100,
    }
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(CSV_COLUMNS)
        for r in [cal] + rows:
            r = dict(r, runs=r.get("runs", r.get("calls", "")))
            w.writerow([fmt(r.get(k, "")) for k in CSV_COLUMNS])


def fmt(x):
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, float):
        return repr(x)
    return str(x)


if __name__ == "__main__":
    main()
