#!/usr/bin/env python3
"""The fixed-schedule recalibration study of docs/validation.md, re-run by one command:

    cargo build --release && python3 scripts/recalibration-study.py [--gelcrawl PATH] > docs/results/recalibration-fixed.csv

What mu_inf, mu_bar and chi_hot do under today's fixed 2 min / 6 min schedule:
1. today's calibration (chi_hot = 0.55, a free choice; mu_inf = 0.89, mu_bar = 1.0): the hot gel
   ends each cycle below its reference length L0 (eq. 3.9); `gelcrawl fit
   scenarios/paper-calibration.fit.toml` reproduces mu_inf;
2. chi_hot pinning the hot equilibrium to L0 (free hot strain 0, `derived.eps_collapsed` of
   `gelcrawl run --json`, by bisection to 1e-7 in chi_hot): with mu_inf = 0.89 the calibration point locks;
3. mu_inf refitted at that chi_hot with the same calibration file (`gelcrawl fit ... --set
   material.chi_hot=...`).
Writes one CSV row per case on stdout (SI units and cm as named; full precision). Standard
library only.
"""

import argparse
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIT = os.path.join(ROOT, "scenarios", "paper-calibration.fit.toml")


def run(exe, args):
    p = subprocess.run([exe] + args, capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        raise RuntimeError(f"gelcrawl {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def hot_strain(exe, chi_hot):
    """The free hot equilibrium strain (`derived.eps_collapsed` of `run --json`; the run
    itself is made short and coarse, the derived quantities do not depend on it)."""
    out = run(exe, ["run", "-q", "--json", "--set", f"material.chi_hot={chi_hot!r}",
                    "--set", "schedule.cycles=1", "--set", "numerics.elements=10"])
    return json.loads(out)["derived"]["eps_collapsed"]


def pinning_chi(exe, lo=0.3, hi=0.55, tol=1e-7):
    """chi_hot where the hot equilibrium strain is 0 (it falls as chi_hot rises)."""
    if not (hot_strain(exe, lo) > 0 > hot_strain(exe, hi)):
        raise RuntimeError(f"the hot strain does not change sign on [{lo}, {hi}]")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if hot_strain(exe, mid) > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def case(exe, label, chi_hot, mu_inf, fit_se=None):
    sets = ["--set", f"material.chi_hot={chi_hot!r}", "--set", f"friction.mu_inf={mu_inf!r}"]
    r = json.loads(run(exe, ["run", "-q", "--json"] + sets))
    d = r["derived"]
    l0 = d["reference_length_m"]
    ends = [c["length_m"] for c in r["cycles"][1:]]
    return {
        "label": label,
        "chi_hot": chi_hot,
        "mu_inf": mu_inf,
        "mu_inf_se": "" if fit_se is None else fit_se,
        "mu_bar": 1.0,
        "mu_plus": d["mu_plus"],
        "mu_minus": d["mu_minus"],
        "eps_hot": d["eps_collapsed"],
        "l0_cm": l0 * 100,
        "last_cycle_end_length_cm": r["cycles"][-1]["length_m"] * 100,
        "worst_cycle_end_vs_l0_pct": max((e / l0 - 1 for e in ends), key=abs) * 100,
        "steady_step_cm": "" if r["mean_step_steady_m"] is None else r["mean_step_steady_m"] * 100,
        "mean_step_cm": r["mean_step_m"] * 100,
        "locked": r["locked"],
    }


def fit(exe, chi_hot):
    f = json.loads(run(exe, ["fit", FIT, "--json", "--set", f"material.chi_hot={chi_hot!r}"]))
    p = f["parameters"][0]
    assert p["key"] == "friction.mu_inf"
    return p["estimate"], p["standard_error"], p["at_bound"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--gelcrawl", default=os.path.join(ROOT, "target", "release", "gelcrawl"))
    exe = ap.parse_args().gelcrawl
    today_chi, today_mu = 0.55, 0.89
    rows = [case(exe, "today", today_chi, today_mu)]
    mu, se, at_bound = fit(exe, today_chi)
    rows.append(case(exe, "today refit", today_chi, mu, se))
    chi = pinning_chi(exe)
    rows.append(case(exe, "chi_hot pinned", chi, today_mu))
    mu, se, at_bound = fit(exe, chi)
    rows.append(case(exe, "chi_hot pinned refit", chi, mu, se))
    if at_bound:
        print(f"warning: the refit mu_inf {mu} is on a bound of {FIT}", file=sys.stderr)
    w = csv.DictWriter(sys.stdout, fieldnames=list(rows[0].keys()), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)


if __name__ == "__main__":
    main()
