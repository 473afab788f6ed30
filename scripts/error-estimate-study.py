#!/usr/bin/env python3
"""The conservativeness study of `gelcrawl run --error-estimate` (docs/model.md §11 "Error
estimate"; issue 24): for each stick law, the default scenario at N = 50, 100, 200 and 400
(default rtol) with --error-estimate, against a reference run at N = 1600, rtol 1e-10,
atol 1e-13. Per quantity (steady step, settled step, last cycle's eps_max) it writes the
estimate, the signed differences it sees (Q(N) - Q(N/2), Q(rtol) - Q(10 rtol)) and the actual
error, and whether the estimate is conservative and useful:

    actual <= estimate <= 10 * max(actual, 1e-6 |reference|)

Writes docs/results/error-estimate.csv (`--csv PATH` elsewhere); exits 1 if a row's estimate
is not a bound, or on the default scenario if a row of the default (exact) stick law is more
than 10x its error. The regularised law's rows are reported too; one of them is a known
exception (docs/model.md §11 "Error estimate": its actual error is accidentally small), and so
are the held-out rows more than 10x their errors.
tests/convergence.rs re-checks the criterion on the committed files and re-runs the N = 50
exact row.

Held-out scenarios: `--set KEY=VALUE` (repeatable) applies to every run, the references
included, and `[FILE]` runs a scenario file instead of the embedded default; a quantity a run
does not report (no settled step when the steps never settle) is left out of the CSV.

Usage: scripts/error-estimate-study.py [--bin target/release/gelcrawl] [--csv F]
       [--set KEY=VALUE ...] [FILE]
"""

import argparse
import csv
import json
import subprocess
import sys

GRIDS = [50, 100, 200, 400]
STICKS = ["exact", "regularised"]
REFERENCE = ["numerics.elements=1600", "numerics.rtol=1e-10", "numerics.atol=1e-13"]
QUANTITIES = [
    ("steady_step_m", lambda d: d["mean_step_steady_m"]),
    ("settled_step_m", lambda d: d["settled_step_m"]),
    ("eps_max", lambda d: d["cycles"][-1]["eps_max"]),
]
FLOOR = 1e-6
UPPER = 10.0


def run(binary, scenario, sets, estimate):
    cmd = [binary, "run", "-q", "--json"] + (["--error-estimate"] if estimate else [])
    cmd += [scenario] if scenario else []
    for s in sets:
        cmd += ["--set", s]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="target/release/gelcrawl")
    ap.add_argument("--csv", default="docs/results/error-estimate.csv")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override for every run (repeatable)")
    ap.add_argument("scenario", nargs="?", help="a scenario file (default: the embedded one)")
    a = ap.parse_args()
    rows = []
    for stick in STICKS:
        law = [f"friction.stick={stick}"]
        ref = run(a.bin, a.scenario, a.set + REFERENCE + law, False)
        for n in GRIDS:
            d = run(a.bin, a.scenario, a.set + [f"numerics.elements={n}"] + law, True)
            e = d["error_estimate"]
            for name, pick in QUANTITIES:
                q = e[name]
                r = pick(ref)
                if q is None or r is None:
                    continue
                actual = abs(q["value"] - r)
                upper = UPPER * max(actual, FLOOR * abs(r))
                rows.append({
                    "stick": stick,
                    "elements": n,
                    "quantity": name,
                    "value": repr(q["value"]),
                    "coarse": repr(q["coarse"]),
                    "loose": repr(q["loose"]),
                    "reference": repr(r),
                    "actual_error": f"{actual:.6e}",
                    "estimate": f"{q['total']:.6e}",
                    "space_diff": f"{q['value'] - q['coarse']:+.6e}",
                    "time_diff": f"{q['value'] - q['loose']:+.6e}",
                    "space": f"{q['space']:.6e}",
                    "time": f"{q['time']:.6e}",
                    "ratio": f"{q['total'] / actual:.4g}" if actual > 0 else "inf",
                    "conservative": int(q["total"] >= actual),
                    "useful": int(q["total"] <= upper),
                })
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    # every row must be a bound; on the default scenario every exact-law row also within 10x
    # (held out, more than 10x is reported, not failed: docs/model.md §11 "Error estimate")
    held_out = bool(a.set or a.scenario)
    bad = [r for r in rows if not r["conservative"]
           or (not held_out and not r["useful"] and r["stick"] == "exact")]
    for r in rows:
        print(f"{r['stick']:<12}{r['elements']:>5} {r['quantity']:<15} actual {r['actual_error']} "
              f"estimate {r['estimate']} ratio {r['ratio']}"
              + ("" if r["conservative"] and r["useful"] else "  FAILS"))
    if bad:
        print(f"{len(bad)} rows fail the criterion", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
