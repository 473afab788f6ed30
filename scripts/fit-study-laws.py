#!/usr/bin/env python3
"""docs/fit.md "The same study with the exact stick law": how far the two stick laws' runs of
scripts/fit-study.py lie apart over every scan point, from their committed CSVs:

    python3 scripts/fit-study-laws.py docs/results/fit-study-regularised.csv \
        docs/results/fit-study-exact.csv > docs/results/fit-study-laws.csv

One row per column: the largest |regularised - exact| over the scan points (the paper
calibration's row left out), and the labels where the A/B/C verdicts or the lock flag differ.
Standard library only.
"""

import csv
import sys


def rows(path):
    with open(path, newline="") as f:
        return {r["label"]: r for r in csv.DictReader(f) if r["label"] != "paper calibration"}


def main():
    reg, ex = rows(sys.argv[1]), rows(sys.argv[2])
    if reg.keys() != ex.keys():
        sys.exit("the two studies scanned different points")
    w = csv.writer(sys.stdout, lineterminator="\n")
    w.writerow(["column", "max_abs_diff", "differs_at"])
    for col in ["mu_inf", "step_03_cm", "step_05_cm", "c_star", "step_star_cm"]:
        d = max(abs(float(reg[k][col]) - float(ex[k][col])) for k in reg)
        w.writerow([col, repr(d), ""])
    for col in ["A", "B", "C", "locked_03"]:
        at = [k for k in reg if reg[k][col] != ex[k][col]]
        w.writerow([col, len(at), "; ".join(at)])


if __name__ == "__main__":
    main()
