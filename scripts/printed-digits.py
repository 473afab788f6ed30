#!/usr/bin/env python3
"""The errors behind the text report's digits (docs/model.md §11 "Printed digits", issue 24):
the default scenario at N = 100 and default tolerances against N = 1600, rtol 1e-10, atol
1e-13 (exact stick). Per reported quantity, the largest error over cycles 2-8 (cycle columns)
or the error of the summary value, in the report's unit (cm for lengths, cm/min for speeds),
and the decimals a last digit is printed to (error at most half its unit). Writes
docs/results/printed-digits.csv. Usage: scripts/printed-digits.py [--bin B] [--csv F]
"""

import argparse
import csv
import json
import math
import subprocess


def run(binary, sets):
    cmd = [binary, "run", "-q", "--json"]
    for s in sets:
        cmd += ["--set", s]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def decimals(err):
    return max(0, math.floor(-math.log10(2 * err))) if err > 0 else 12


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="target/release/gelcrawl")
    ap.add_argument("--csv", default="docs/results/printed-digits.csv")
    a = ap.parse_args()
    n100 = run(a.bin, [])
    ref = run(a.bin, ["numerics.elements=1600", "numerics.rtol=1e-10", "numerics.atol=1e-13"])
    rows = []
    cycle = [("step_m", 100), ("centre_m", 100), ("length_m", 100), ("alpha_swell", 1),
             ("alpha_deswell", 1), ("eps_max", 1), ("eps_ap", 1)]
    for k, scale in cycle:
        e = max(abs(x[k] - y[k]) * scale for x, y in zip(n100["cycles"][1:], ref["cycles"][1:]))
        rows.append({"quantity": "cycles." + k, "error": f"{e:.3e}", "decimals": decimals(e)})
    for k, scale in [("mean_step_m", 100), ("mean_step_steady_m", 100),
                     ("speed_m_per_s", 6000), ("settled_step_m", 100),
                     ("settled_speed_m_per_s", 6000)]:
        e = abs(n100[k] - ref[k]) * scale
        rows.append({"quantity": k, "error": f"{e:.3e}", "decimals": decimals(e)})
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
