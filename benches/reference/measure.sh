#!/usr/bin/env bash
# Measure the Python reference and the Rust binary on the same cases, 3 runs each.
# Usage (from the repository root): benches/reference/measure.sh [PYTHON] [OUTDIR]
# PYTHON defaults to /tmp/ref-venv/bin/python, OUTDIR to /tmp/refbench.
set -euo pipefail
PY=${1:-/tmp/ref-venv/bin/python}
OUT=${2:-/tmp/refbench}
mkdir -p "$OUT"
uptime | tee "$OUT/uptime-start.txt"
for n in 100 400; do
  for k in 1 2 3; do
    ./target/release/gelcrawl run --json --set numerics.elements=$n > "$OUT/rust-$n-$k.json"
    "$PY" benches/reference/crawler.py --elements $n --cycles 8 > "$OUT/py-$n-$k.json"
    uptime | tee -a "$OUT/uptime-runs.txt"
  done
done
uptime | tee "$OUT/uptime-end.txt"
