#!/usr/bin/env python3
"""The convergence table of docs/model.md §11 "Convergence table" (issue 24): the default
scenario (8 cycles), both stick laws, errors of the steady step, the settled step, the last
cycle's eps_max, alpha_swell and alpha_deswell.

Space: N = 25..800 at rtol 1e-10, atol 1e-13, against N = 1600 at the same tolerances.
Time:  N = 100 at rtol 1e-4..1e-9 (atol = rtol / 1000), against rtol 1e-10.

Writes docs/results/convergence.csv (one row per stick, axis, grid value; signed errors
value - reference) and prints the fitted orders (space: over N = 25..800 and over the
asymptotic range N = 100..800 alone). `--markdown` instead prints the tables of
docs/model.md from the committed CSV, each number with its quoted-number tag. Usage:
    scripts/convergence-table.py [--bin target/release/gelcrawl] [--csv F] [--markdown]
"""

import argparse
import csv
import json
import math
import subprocess
from concurrent.futures import ThreadPoolExecutor

STICKS = ["exact", "regularised"]
SPACE = [25, 50, 100, 200, 400, 800]
TIME = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
TIGHT = 1e-10
FINE_FROM = 100
QUANTITIES = {
    "steady_step_m": lambda d: d["mean_step_steady_m"],
    "settled_step_m": lambda d: d["settled_step_m"],
    "eps_max": lambda d: d["cycles"][-1]["eps_max"],
    "alpha_swell": lambda d: d["cycles"][-1]["alpha_swell"],
    "alpha_deswell": lambda d: d["cycles"][-1]["alpha_deswell"],
}


def run(binary, stick, n, rtol):
    cmd = [binary, "run", "-q", "--json", "--set", f"friction.stick={stick}",
           "--set", f"numerics.elements={n}", "--set", f"numerics.rtol={rtol:g}",
           "--set", f"numerics.atol={rtol / 1000:g}"]
    d = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    return {k: f(d) for k, f in QUANTITIES.items()}


def order(xs, es):
    """Least-squares slope of ln|e| against ln x."""
    pts = [(math.log(x), math.log(abs(e))) for x, e in zip(xs, es) if e != 0]
    k = len(pts)
    mx = sum(p[0] for p in pts) / k
    my = sum(p[1] for p in pts) / k
    sxy = sum((p[0] - mx) * (p[1] - my) for p in pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sxy / sxx


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="target/release/gelcrawl")
    ap.add_argument("--csv", default="docs/results/convergence.csv")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args()
    if a.markdown:
        markdown(a.csv)
        return
    jobs = []
    for stick in STICKS:
        jobs.append((stick, "reference-space", 1600, TIGHT))
        jobs.append((stick, "reference-time", 100, TIGHT))
        jobs += [(stick, "space", n, TIGHT) for n in SPACE]
        jobs += [(stick, "time", 100, r) for r in TIME]
    with ThreadPoolExecutor(a.jobs) as ex:
        results = list(ex.map(lambda j: run(a.bin, j[0], j[2], j[3]), jobs))
    byjob = dict(zip(jobs, results))
    rows = []
    for stick in STICKS:
        for axis, grid, ref in (("space", SPACE, (stick, "reference-space", 1600, TIGHT)),
                                ("time", TIME, (stick, "reference-time", 100, TIGHT))):
            r0 = byjob[ref]
            for g in grid:
                job = (stick, axis, g, TIGHT) if axis == "space" else (stick, axis, 100, g)
                v = byjob[job]
                row = {"stick": stick, "axis": axis,
                       "elements": g if axis == "space" else 100,
                       "rtol": f"{TIGHT:g}" if axis == "space" else f"{g:g}"}
                for k in QUANTITIES:
                    row[k] = f"{v[k] - r0[k]:+.3e}"
                rows.append(row)
            for k in QUANTITIES:
                row = {"stick": stick, "axis": axis + "-reference", "elements": ref[2],
                       "rtol": f"{TIGHT:g}"}
                for q in QUANTITIES:
                    row[q] = repr(r0[q])
            rows.append(row)
            xs = grid if axis == "space" else TIME
            es = {k: [float(r[k]) for r in rows if r["stick"] == stick and r["axis"] == axis]
                  for k in QUANTITIES}
            orow = {"stick": stick, "axis": axis + "-order",
                    "elements": "", "rtol": ""}
            for k in QUANTITIES:
                o = order(xs, es[k])
                orow[k] = f"{-o:.2f}" if axis == "space" else f"{o:.2f}"
            rows.append(orow)
            print(stick, axis, "fitted order", {k: orow[k] for k in QUANTITIES})
            if axis == "space":
                # the asymptotic range alone: N = 25 and 50 are pre-asymptotic for some columns
                fine = [i for i, n in enumerate(grid) if n >= FINE_FROM]
                frow = {"stick": stick, "axis": "space-order-fine", "elements": "", "rtol": ""}
                for k in QUANTITIES:
                    frow[k] = f"{-order([grid[i] for i in fine], [es[k][i] for i in fine]):.2f}"
                rows.append(frow)
                print(stick, axis, f"fitted order N >= {FINE_FROM}",
                      {k: frow[k] for k in QUANTITIES})
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def markdown(path):
    rows = list(csv.DictReader(open(path)))
    names = {"steady_step_m": "steady step [m]", "settled_step_m": "settled step [m]",
             "eps_max": "eps_max", "alpha_swell": "alpha_swell", "alpha_deswell": "alpha_deswell"}
    cols = [(q, st) for q in QUANTITIES for st in STICKS]
    for axis, key in (("space", "elements"), ("time", "rtol")):
        head = "N" if axis == "space" else "rtol (N = 100)"
        print(f"| {head} | " + " | ".join(f"{names[q]}, {st[:3]}." for q, st in cols) + " |")
        print("|---" * (len(cols) + 1) + "|")
        for r in rows:
            if r["stick"] != "exact" or r["axis"] != axis:
                continue
            cells = []
            for q, st in cols:
                sel = f"[stick={st};axis={axis};{key}={r[key]}]{q}"
                v = next(x for x in rows if x["stick"] == st and x["axis"] == axis
                         and x[key] == r[key])[q]
                cells.append(f"{float(v):+.1e}".replace("e-0", "e-")
                             + f"<!--q:file/{path} {sel}-->")
            print(f"| {r[key]} | " + " | ".join(cells) + " |")
        cells = []
        for q, st in cols:
            v = next(x for x in rows if x["stick"] == st and x["axis"] == axis + "-order")[q]
            cells.append(v + f"<!--q:file/{path} [stick={st};axis={axis}-order]{q}-->")
        print("| fitted order | " + " | ".join(cells) + " |")
        if axis == "space":
            cells = []
            for q, st in cols:
                v = next(x for x in rows if x["stick"] == st and x["axis"] == "space-order-fine")[q]
                cells.append(v + f"<!--q:file/{path} [stick={st};axis=space-order-fine]{q}-->")
            print(f"| fitted order, N = {FINE_FROM}–{SPACE[-1]} | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main()
