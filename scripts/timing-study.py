#!/usr/bin/env python3
"""The timing study of docs/periodic.md and docs/studies.md, re-run by one command:

    cargo build --release && python3 scripts/timing-study.py [--from DIR] > docs/results/timing-study.csv

Runs the sweeps scenarios/timing.sweep.toml, timing-refine, timing-lag, timing-period and
timing-tau (about 2800 points, a few minutes on 2 cores) into a temporary directory, or reads
their CSVs (NAME.csv) from --from DIR, plus the paper's 2 min / 6 min schedule with the same
2 s ramps and settle criterion at each thermal lag, and prints every number the docs quote as
one CSV of `quantity,value` rows (speeds in cm/min, times in s; docs/testing.md, "Quoted
numbers", checks the docs against the committed file). Standard library only.
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SWEEPS = ["timing", "timing-refine", "timing-lag", "timing-period", "timing-tau"]
LAGS = [0, 11, 60]


def seconds(cell):
    """A sweep CSV's axis cell ("6 s", "4.7179778363 s", or a bare number) in seconds."""
    v = cell.strip()
    return float(v[:-2]) if v.endswith(" s") else float(v)


def rows(path):
    with open(path, newline="") as f:
        out = []
        for r in csv.DictReader(f):
            if r["status"] == "ok" and r["settled_speed_m_per_s"]:
                r["speed"] = float(r["settled_speed_m_per_s"]) * 6000  # m/s to cm/min
                out.append(r)
        return out


def lag_of(r):
    return seconds(r["kinetics.thermal_lag"]) if "kinetics.thermal_lag" in r else 0.0


def best(rs):
    return max(rs, key=lambda r: r["speed"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--gelcrawl", default=os.path.join(ROOT, "target", "release", "gelcrawl"))
    ap.add_argument("--from", dest="src", help="read NAME.csv of the five sweeps from here")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        src = a.src or tmp
        if not a.src:
            for name in SWEEPS:
                sweep = os.path.join(ROOT, "scenarios", f"{name}.sweep.toml")
                subprocess.run([a.gelcrawl, "sweep", sweep, "-q", "-o",
                                os.path.join(tmp, f"{name}.csv")], check=True)
        data = {n: rows(os.path.join(src, f"{n}.csv")) for n in SWEEPS}
    out = []

    def put(q, v):
        out.append((q, v))

    coarse = data["timing"] + data["timing-lag"]
    every = data["timing"]
    put("coarse_points", len(every))
    cycles = [int(r["cycles_run"]) for r in every]
    put("coarse_mean_cycles", sum(cycles) / len(cycles))
    put("coarse_max_cycles", max(cycles))
    for lag in LAGS:
        paper = json.loads(subprocess.run(
            [a.gelcrawl, "run", "-q", "--json",
             "--set", "schedule.t_ramp=2 s", "--set", "schedule.cycles=120",
             "--set", "schedule.settle_rtol=1e-3", "--set", f"kinetics.thermal_lag={lag} s"],
            check=True, capture_output=True, text=True).stdout)
        v_paper = paper["settled_speed_m_per_s"] * 6000
        put(f"lag{lag}_paper_speed", v_paper)
        g = [r for r in coarse if lag_of(r) == lag]
        b = best(g)
        put(f"lag{lag}_coarse_t_cold", seconds(b["schedule.t_cold"]))
        put(f"lag{lag}_coarse_t_hot", seconds(b["schedule.t_hot"]))
        put(f"lag{lag}_coarse_speed", b["speed"])
        # the flat ridge: the t_cold values with some t_hot within 1 % of the optimum
        ridge = sorted({seconds(r["schedule.t_cold"]) for r in g if r["speed"] >= 0.99 * b["speed"]})
        put(f"lag{lag}_ridge1pct_t_cold_min", ridge[0])
        put(f"lag{lag}_ridge1pct_t_cold_max", ridge[-1])
        ref = [r for r in data["timing-refine"] if lag_of(r) == lag]
        if ref:  # the refined grid's optimum, or the coarse one where none was run
            b = best(ref)
        tc, th = seconds(b["schedule.t_cold"]), seconds(b["schedule.t_hot"])
        put(f"lag{lag}_opt_t_cold", tc)
        put(f"lag{lag}_opt_t_hot", th)
        put(f"lag{lag}_opt_period", tc + th)
        put(f"lag{lag}_opt_cold_fraction_pct", 100 * tc / (tc + th))
        put(f"lag{lag}_opt_speed", b["speed"])
        put(f"lag{lag}_opt_vs_paper_pct", 100 * (b["speed"] / v_paper - 1))
        per = [r for r in data["timing-period"] if lag_of(r) == lag]
        bp = best(per)
        put(f"lag{lag}_duty13_best_period",
            seconds(bp["schedule.t_cold"]) + seconds(bp["schedule.t_hot"]))
        put(f"lag{lag}_duty13_best_speed", bp["speed"])
        # where the 1 : 3 curve has collapsed: the longest period below the best with a
        # settled speed under a tenth of the best
        low = [seconds(r["schedule.t_cold"]) + seconds(r["schedule.t_hot"]) for r in per
               if r["speed"] < 0.1 * bp["speed"]
               and seconds(r["schedule.t_cold"]) < seconds(bp["schedule.t_cold"])]
        put(f"lag{lag}_duty13_collapsed_below_period", max(low) if low else 0.0)
    tau = data["timing-tau"]
    for ts in [20, 40, 80]:
        for td in [60, 120, 240]:
            g = [r for r in tau if seconds(r["kinetics.tau_swell"]) == ts
                 and seconds(r["kinetics.tau_deswell"]) == td]
            b = best(g)
            put(f"tau{ts}_{td}_speed", b["speed"])
            put(f"tau{ts}_{td}_t_cold", seconds(b["schedule.t_cold"]))
            put(f"tau{ts}_{td}_t_hot", seconds(b["schedule.t_hot"]))
    put("tau_swell_x4_cost_pct",
        100 * (1 - dict(out)["tau80_60_speed"] / dict(out)["tau20_60_speed"]))
    w = csv.writer(sys.stdout, lineterminator="\n")
    w.writerow(["quantity", "value"])
    for q, v in out:
        w.writerow([q, repr(v) if isinstance(v, float) else v])


if __name__ == "__main__":
    main()
