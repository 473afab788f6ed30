#!/usr/bin/env python3
"""The protocol recording's switches against the run's own event times, for check-foxglove.sh.

Under `schedule.mode = "protocol"` the phases end at events (docs/model.md §13), so the switch
times are outputs, not inputs. This reads the decoder's JSON of a recording (expected.py's
output) and the `gelcrawl run --json` of the same run, and checks that
- every "<phase> phase begins at t = X min (cycle k/n)" log line is at the run's event time
  (cycle start + cold_s for the hot phase, the previous cycle's end_s for the cold one) to the
  0.01 min the message prints, and there is one per switch (cycle 1's swell phase is announced
  by the "run started" line);
- the `phase` field of the /crawler/state samples changes only across an event: each sample
  before cycle k's cold-phase end says "swell" and each after it (until end_s) "deswell".

Usage: protocol.py DECODED.json RUN.json   (exit 0 when every check passed, 1 otherwise)
"""

import json
import re
import sys


def main(decoded_path, run_path):
    decoded = json.load(open(decoded_path))
    cycles = json.load(open(run_path))["cycles"]
    failures = []
    switches = []  # (t_s, phase, cycle index)
    start = 0.0
    for c in cycles:
        switches.append((start, "swell", c["index"]))
        switches.append((start + c["cold_s"], "deswell", c["index"]))
        start = c["end_s"]
    begins = []
    for log in decoded["logs"]:
        m = re.match(r"(swell|deswell) phase begins at t = ([0-9.]+) min \(cycle (\d+)/", log["message"])
        if m:
            begins.append((float(m.group(2)), m.group(1), int(m.group(3))))
    # the first phase is announced by the "run started: ... swell phase (cycle 1/n)" line
    if not decoded["logs"] or "swell phase (cycle 1/" not in decoded["logs"][0]["message"]:
        failures.append("the first log line does not announce cycle 1's swell phase")
    if len(begins) != len(switches) - 1:
        failures.append(f"{len(begins)} phase-begin log lines for {len(switches) - 1} switches")
    for (t, phase, k), (tl, pl, kl) in zip(switches[1:], begins):
        if (phase, k) != (pl, kl) or abs(t / 60 - tl) > 0.005 + 1e-9:
            failures.append(f"log says {pl} of cycle {kl} at {tl} min; the run's event: {phase} of cycle {k} at {t / 60:.4f} min")
    wrong = 0
    for s in decoded["states"]:
        m = s["message"]
        if m.get("record") != "sample":
            continue
        t = m["t_s"]
        expect = None
        for (t0, phase, _k), nxt in zip(switches, switches[1:] + [(float("inf"), None, None)]):
            # a sample exactly at an event may carry either label
            if t0 + 1e-6 < t < nxt[0] - 1e-6:
                expect = phase
        if expect is not None and m["phase"] != expect:
            wrong += 1
            if wrong <= 3:
                failures.append(f"sample at t = {t} s says {m['phase']}, the events say {expect}")
    checked = sum(1 for s in decoded["states"] if s["message"].get("record") == "sample")
    for f in failures:
        print(f"FAIL protocol switches: {f}")
    if not failures:
        print(f"ok   protocol switches: {len(begins)} log lines at the run's {len(switches) - 1} event times; "
              f"{checked} samples labelled by the events")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
