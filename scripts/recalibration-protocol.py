#!/usr/bin/env python3
"""The recalibration under the protocol schedule of docs/validation.md, re-run by one command:

    cargo build --release && python3 scripts/recalibration-protocol.py [--gelcrawl PATH] > docs/results/recalibration-protocol.csv

What mu_inf, mu_bar and chi_hot do under `schedule.mode = "protocol"` (docs/model.md §13: the
cold phase ends at maximum swelling, the hot phase at the return to L0 of eq. 3.9), on the same
datum as today's calibration (`scenarios/paper-calibration.fit.toml`: the 0.32 cm mean step at
c = 0.67, s/w = 0.5, fig. 3a, sigma 0.02 cm):
1. today's calibration (chi_hot = 0.55, mu_inf = 0.89, mu_bar = 1) run under the protocol;
2. mu_inf refitted under the protocol (`gelcrawl fit ... --set schedule.mode=protocol`) at
   chi_hot = 0.55 and across chi_hot (0.45, 0.5, 0.6, 0.7), and at the chi_hot that pins the hot
   equilibrium to L0 (free hot strain 0, found by bisection as in
   scripts/recalibration-study.py): where the protocol cannot run, the row says why; at
   chi_hot = 0.45 also a run at the calibration file's lower bound mu_inf = 0.75; the mu_inf
   refitted at chi_hot = 0.55 run at the other chi_hot (the step's own dependence on chi_hot);
3. mu_bar: with mu_bar fixed at 0.5 (the paper's ordering mu_bar < mu_inf, §4.1) mu_inf is
   refitted; mu_inf and mu_bar fitted together on the one datum (the fit's own verdict);
4. the 16 design points of `gelcrawl validate` (channel radius 0.4 to 0.25 cm, s/w 0 to 0.5)
   under the protocol at the chi_hot = 0.55 refit (label "grid").
Writes one CSV row per case on stdout (SI units and cm as named; full precision; `status` is
"ok" or the reason a case has no value) and the wall time on stderr. Standard library only.
"""

import argparse
import csv
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIT = os.path.join(ROOT, "scenarios", "paper-calibration.fit.toml")
PROTOCOL = ["--set", "schedule.mode=protocol"]
CHI_SCAN = [0.45, 0.5, 0.6, 0.7]
MU_BAR_BELOW = 0.5
GRID_RADII_CM = [0.4, 0.35, 0.3, 0.25]
GRID_S_OVER_W = [0.0, 0.2, 0.3, 0.5]

# the same bisection of the hot-pinning chi_hot as the fixed-schedule study
_spec = importlib.util.spec_from_file_location(
    "recalibration_study", os.path.join(ROOT, "scripts", "recalibration-study.py"))
fixed_study = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fixed_study)


class Failed(Exception):
    pass


def run(exe, args):
    p = subprocess.run([exe] + args, capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        # the library's message, first sentence, without commas (a CSV cell)
        msg = p.stderr.strip().removeprefix("error: ").split("; ")[0]
        raise Failed(msg.replace(",", ";"))
    return p.stdout


COLUMNS = ["label", "status", "channel_radius_cm", "confinement", "s_over_w", "chi_hot", "mu_inf", "mu_inf_se", "mu_inf_at_bound", "mu_bar",
           "mu_plus", "mu_minus", "eps_hot", "l0_cm", "steady_step_cm", "mean_step_cm", "locked",
           "last_cold_s", "last_hot_s", "worst_cycle_end_vs_l0_pct", "min_length_vs_l0_pct"]


def case(exe, label, chi_hot, mu_inf, mu_bar=1.0, fitted=None, status=None, design=(0.3, 0.5)):
    """One protocol run; `design` is (channel radius in cm, s/w), the calibration point's by
    default."""
    row = dict.fromkeys(COLUMNS, "")
    radius_cm, s_over_w = design
    row.update(label=label, chi_hot=chi_hot, mu_bar=mu_bar, channel_radius_cm=radius_cm,
               s_over_w=s_over_w)
    if fitted is not None:
        mu_inf, se, at_bound = fitted
        row.update(mu_inf_se="" if se is None else se, mu_inf_at_bound=at_bound)
    row["mu_inf"] = "" if mu_inf is None else mu_inf
    if status is not None:
        row["status"] = status
        return row
    sets = PROTOCOL + ["--set", f"material.chi_hot={chi_hot!r}",
                       "--set", f"friction.mu_inf={mu_inf!r}", "--set", f"friction.mu_bar={mu_bar!r}",
                       "--set", f"geometry.channel_radius={radius_cm!r} cm",
                       "--set", f"friction.s_over_w={s_over_w!r}"]
    try:
        r = json.loads(run(exe, ["run", "-q", "--json"] + sets))
    except Failed as e:
        row["status"] = str(e)
        return row
    d = r["derived"]
    l0 = d["reference_length_m"]
    ends = [c["length_m"] for c in r["cycles"][1:]]
    last = r["cycles"][-1]
    row.update(
        confinement=d["confinement"],
        status="ok",
        mu_plus=d["mu_plus"],
        mu_minus=d["mu_minus"],
        eps_hot=d["eps_collapsed"],
        l0_cm=l0 * 100,
        steady_step_cm="" if r["mean_step_steady_m"] is None else r["mean_step_steady_m"] * 100,
        mean_step_cm=r["mean_step_m"] * 100,
        locked=r["locked"],
        last_cold_s=last["cold_s"],
        last_hot_s=last["hot_s"],
        worst_cycle_end_vs_l0_pct=max((e / l0 - 1 for e in ends), key=abs) * 100,
        min_length_vs_l0_pct=(min(c["min_length_m"] for c in r["cycles"][1:]) / l0 - 1) * 100,
    )
    return row


def fit(exe, fit_file, sets):
    """(estimate, standard error, at bound) of the first parameter, and the fit's warnings."""
    f = json.loads(run(exe, ["fit", fit_file, "--json"] + PROTOCOL + sets))
    p = f["parameters"][0]
    assert p["key"] == "friction.mu_inf"
    return (p["estimate"], p["standard_error"], p["at_bound"]), f


def refit_row(exe, label, chi_hot, mu_bar=1.0):
    sets = ["--set", f"material.chi_hot={chi_hot!r}", "--set", f"friction.mu_bar={mu_bar!r}"]
    try:
        fitted, _ = fit(exe, FIT, sets)
    except Failed as e:
        return case(exe, label, chi_hot, None, mu_bar, status=f"fit failed: {e}")
    if fitted[2]:
        print(f"warning: {label}: mu_inf {fitted[0]} is on a bound of {FIT}", file=sys.stderr)
    return case(exe, label, chi_hot, None, mu_bar, fitted=fitted)


def both_free(exe, chi_hot):
    """mu_inf and mu_bar fitted together on the one datum: the fit says whether it can."""
    text = open(FIT).read()
    text = text.replace('base = "paper-c0.67-sw0.5.toml"',
                        f'base = {json.dumps(os.path.join(ROOT, "scenarios", "paper-c0.67-sw0.5.toml"))}')
    text = text.replace("[[observation]]", "[[parameter]]\nkey = \"friction.mu_bar\"\nstart = 0.5\n"
                        "min = 0.1\nmax = 1.2\n\n[[observation]]")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "both.fit.toml")
        with open(path, "w") as fh:
            fh.write(text)
        (mu, se, at_bound), f = fit(exe, path, ["--set", f"material.chi_hot={chi_hot!r}"])
    mu_bar = f["parameters"][1]["estimate"]
    warning = "; ".join(f["warnings"]).replace(",", ";")
    return case(exe, "mu_inf and mu_bar both free", chi_hot, mu, mu_bar, fitted=(mu, se, at_bound),
                status=f"not identifiable: {warning}" if se is None else None)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--gelcrawl", default=os.path.join(ROOT, "target", "release", "gelcrawl"))
    exe = ap.parse_args().gelcrawl
    start = time.monotonic()
    today_chi, today_mu = 0.55, 0.89
    rows = [case(exe, "today", today_chi, today_mu),
            refit_row(exe, "refit chi_hot 0.55", today_chi)]
    pinned = fixed_study.pinning_chi(exe)
    rows.append(case(exe, "chi_hot pinned", pinned, today_mu))
    rows.append(refit_row(exe, "refit chi_hot pinned", pinned))
    for chi in CHI_SCAN:
        rows.append(refit_row(exe, f"refit chi_hot {chi}", chi))
    # the step's own dependence on chi_hot: the chi_hot = 0.55 refit run at the other chi_hot
    for chi in CHI_SCAN[1:]:
        rows.append(case(exe, f"chi_hot {chi} at the 0.55 refit", chi, rows[1]["mu_inf"]))
    # near the pinning value the fit's start fails: the lowest mu_inf the calibration file allows
    rows.append(case(exe, f"chi_hot {CHI_SCAN[0]} mu_inf 0.75", CHI_SCAN[0], 0.75))
    rows.append(refit_row(exe, f"refit mu_bar {MU_BAR_BELOW}", today_chi, MU_BAR_BELOW))
    rows.append(both_free(exe, today_chi))
    # the grid of `gelcrawl validate` (CHANNEL_RADII_M x S_OVER_W in src/validate/mod.rs) at the
    # protocol refit: which points the protocol can run, their steps and phase durations
    mu = rows[1]["mu_inf"]
    for radius_cm in GRID_RADII_CM:
        for s_over_w in GRID_S_OVER_W:
            rows.append(case(exe, "grid", today_chi, mu, design=(radius_cm, s_over_w)))
    w = csv.DictWriter(sys.stdout, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    print(f"wall time {time.monotonic() - start:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
