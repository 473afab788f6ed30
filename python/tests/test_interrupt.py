"""Ctrl-C (a real SIGINT to a Python process) stops every call that simulates within a second,
sweep() and compare() with the rows that finished in ``e.partial``; a failed point is a row with
its error, never a reason to drop the others."""

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import pandas as pd
import pytest

import gelcrawl
from conftest import ROOT, SHORT, SHORT_SET

# the interrupt is polled every 0.1 s and the running points stop at their next solver step
# (~0.1 ms at 20 elements): 1 s is the promise (docs/python.md), with room for a loaded machine
WITHIN_S = 1.0
# 9000 cycles at 20 elements take over a minute (~7 ms a cycle): a slow point never ends within a test
SLOW_CYCLES = 9000


class Child:
    """A Python process running `body` (after `import gelcrawl`), its stdout read line by line:
    it prints "start" before the call, and one JSON line with what the call raised."""

    def __init__(self, body):
        script = "import json, sys, time\nimport gelcrawl\n" + textwrap.dedent(body)
        self.p = subprocess.Popen(
            [sys.executable, "-c", script],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            cwd=ROOT / "python" / "tests",
        )
        # the bytes read from the pipe but not yet returned as lines: the pipe is read with
        # os.read, never through a buffered file, so a line that arrived in one chunk with the
        # one before it is not hidden from the wait below
        self.pending = b""

    def line(self, timeout):
        """The child's next stdout line, or a failure after `timeout` seconds."""
        import selectors

        deadline = time.monotonic() + timeout
        fd = self.p.stdout.fileno()
        sel = selectors.DefaultSelector()
        sel.register(fd, selectors.EVENT_READ)
        while b"\n" not in self.pending:
            left = deadline - time.monotonic()
            if left <= 0 or not sel.select(left):
                self.p.kill()
                _, err = self.p.communicate()
                pytest.fail(f"no output from the child within {timeout} s; stderr: {err.decode()}")
            chunk = os.read(fd, 65536)
            if not chunk:
                _, err = self.p.communicate()
                pytest.fail(f"the child ended early (exit {self.p.returncode}): {err.decode()}")
            self.pending += chunk
        line, self.pending = self.pending.split(b"\n", 1)
        return line.decode().strip()

    def interrupt(self):
        """Sends SIGINT; returns (seconds until the child reported, its report)."""
        t0 = time.monotonic()
        os.kill(self.p.pid, signal.SIGINT)
        report = self.line(timeout=30)
        elapsed = time.monotonic() - t0
        self.p.wait(timeout=30)
        print(f"KeyboardInterrupt check: reported {elapsed:.3f} s after SIGINT")
        return elapsed, json.loads(report)


# the report line of a child: the exception's type, message and partial rows
REPORT = """
def report(e):
    partial = getattr(e, "partial", None)
    rows = None if partial is None else partial.to_dict("records")
    print(json.dumps({"type": type(e).__name__, "message": str(e), "partial": rows}, default=str), flush=True)
"""


def missing(v):
    """An absent value of a table (None, or NaN in a float column)."""
    return v is None or (isinstance(v, float) and math.isnan(v))


def sweep_spec(tmp_path, cycles):
    spec = tmp_path / "slow.sweep.toml"
    spec.write_text(
        f'base = "{ROOT / "scenarios" / "paper-c0.67-sw0.5.toml"}"\n'
        "[set]\nnumerics.elements = 20\n"
        f'[[axis]]\nkey = "schedule.cycles"\nvalues = {cycles}\n'
    )
    return spec


def interrupted_sweep(tmp_path, output):
    """A sweep in a child Python, interrupted once its two fast points are recorded."""
    # points 0 and 1 (2 and 3 cycles) finish in well under a second; points 2 and 3 run for
    # over a minute on the two worker threads when SIGINT arrives (today: only a point's end was
    # looked at, so the call ran on until a slow point ended)
    spec = sweep_spec(tmp_path, [2, 3, SLOW_CYCLES, SLOW_CYCLES + 1])
    child = Child(
        REPORT
        + f"""
def progress(done, total):
    print(f"done {{done}}", flush=True)
try:
    gelcrawl.sweep({str(spec)!r}, {None if output is None else str(output)!r}, jobs=2, progress=progress)
    print(json.dumps({{"type": "returned"}}), flush=True)
except BaseException as e:
    report(e)
"""
    )
    assert child.line(timeout=60) == "done 0"  # started: 4 points
    assert child.line(timeout=60) == "done 1"
    assert child.line(timeout=60) == "done 2"
    time.sleep(0.5)  # the slow points are running
    return child.interrupt()


@pytest.mark.parametrize("output", [True, False], ids=["output", "no output"])
def test_ctrl_c_stops_a_sweep_within_a_second_with_the_finished_rows(tmp_path, output):
    elapsed, r = interrupted_sweep(tmp_path, tmp_path / "out.csv" if output else None)
    assert r["type"] == "KeyboardInterrupt", r
    assert elapsed < WITHIN_S, f"KeyboardInterrupt {elapsed:.2f} s after SIGINT"
    rows = r["partial"]
    assert [row["point"] for row in rows] == [0, 1]
    assert [row["schedule.cycles"] for row in rows] == [2, 3]
    assert all(row["status"] == "ok" for row in rows)
    if output:
        assert "2 of 4 points are recorded in" in r["message"]
        # the partial rows are the CSV's, which a rerun resumes
        csv = pd.read_csv(tmp_path / "out.csv").sort_values("point")
        assert list(csv["point"]) == [0, 1]
        assert list(csv["steady_step_m"]) == [row["steady_step_m"] for row in rows]
    else:
        # no CSV is kept: the message does not name the removed temporary one
        assert r["message"] == "interrupted: 2 of 4 points finished: they are in e.partial (with output= a rerun resumes)"


def test_ctrl_c_stops_a_comparison_within_a_second_with_the_finished_rows():
    # as the sweep: two fast points (done within 3 s), two slow ones running on two threads
    axes = {"schedule.cycles": [2, 3, SLOW_CYCLES, SLOW_CYCLES + 1]}
    child = Child(
        REPORT
        + f"""
print("start", flush=True)
try:
    gelcrawl.compare(axes={axes!r}, overrides={{"numerics.elements": 20}}, jobs=2)
    print(json.dumps({{"type": "returned"}}), flush=True)
except BaseException as e:
    report(e)
"""
    )
    assert child.line(timeout=60) == "start"
    time.sleep(3.0)
    elapsed, r = child.interrupt()
    assert r["type"] == "KeyboardInterrupt", r
    assert elapsed < WITHIN_S, f"KeyboardInterrupt {elapsed:.2f} s after SIGINT"
    assert "2 of 4 grid points finished" in r["message"]
    rows = r["partial"]
    assert [row["schedule.cycles"] for row in rows] == ["2", "3"]
    # finished rows are whole: the dynamic step of the 3-cycle point (mean over cycles 2..3)
    # is a number and no point reports an error
    assert all(missing(row["dynamic_error"]) for row in rows)
    assert rows[1]["dynamic_step_m"] > 0


CALLS = {
    "run": f"gelcrawl.run(None, {{'numerics.elements': 20, 'schedule.cycles': {SLOW_CYCLES}}}, samples=False)",
    "run with samples": f"gelcrawl.run(None, {{'numerics.elements': 20, 'schedule.cycles': {SLOW_CYCLES}}})",
    # N = 3000 alone solves in 1.6 s on an idle core since the velocity-solve speed-ups, less
    # than the 1.5 s sleep plus start-up on a fast machine; rtol 1e-9 takes ~9 s
    "periodic": "gelcrawl.periodic(None, {'numerics.elements': 3000, 'numerics.rtol': 1e-9})",
    "fit": f"gelcrawl.fit({str(ROOT / 'scenarios' / 'paper-calibration.fit.toml')!r}, "
    f"{{'schedule.cycles': {SLOW_CYCLES}}}, jobs=2)",
    "optimize": "gelcrawl.optimize({'geometry.confinement': (0.2, 0.8)}, None, "
    f"{{'numerics.elements': 20, 'schedule.cycles': {SLOW_CYCLES}}}, grid=3, jobs=2)",
}


@pytest.mark.parametrize("call", list(CALLS.values()), ids=list(CALLS.keys()))
def test_ctrl_c_stops_every_simulating_call_within_a_second(call):
    child = Child(
        REPORT
        + f"""
print("start", flush=True)
try:
    {call}
    print(json.dumps({{"type": "returned"}}), flush=True)
except BaseException as e:
    report(e)
"""
    )
    assert child.line(timeout=60) == "start"
    time.sleep(1.5)  # well into the call (each takes over 5 s)
    elapsed, r = child.interrupt()
    assert r["type"] == "KeyboardInterrupt", r
    assert elapsed < WITHIN_S, f"KeyboardInterrupt {elapsed:.2f} s after SIGINT"


def failing_sweep(tmp_path):
    # numerics.max_steps = 20 ends point 0 in cycle 1 (a cycle takes ~190 steps); point 1 runs
    spec = tmp_path / "fail.sweep.toml"
    spec.write_text(
        f'base = "{ROOT / "scenarios" / "paper-c0.67-sw0.5.toml"}"\n'
        "[set]\nnumerics.elements = 20\nschedule.cycles = 2\n"
        '[[axis]]\nkey = "numerics.max_steps"\nvalues = [20, 100000]\n'
    )
    return spec


def test_a_failed_sweep_point_is_a_row_and_the_others_are_returned(cli, tmp_path):
    spec = failing_sweep(tmp_path)
    code, _, err = cli("sweep", "--quiet", spec, "-o", tmp_path / "cli.csv")
    assert code == 1, err  # the CLI writes every row and exits 1
    with pytest.warns(gelcrawl.PointsFailedWarning) as w:
        df, summary = gelcrawl.sweep(spec, jobs=2, summary=True)
    # today: SolverError and no table
    pd.testing.assert_frame_equal(df, pd.read_csv(tmp_path / "cli.csv"), check_exact=True)
    assert list(df["status"]) == ["failed", "ok"]
    assert "max_steps" in df["message"][0]
    assert df["steady_step_m"][1] > 0
    assert summary["ok"] == 1 and summary["failed"] == 1
    # the warning is the CLI's message (its error line, less the CLI's hint on resuming)
    assert len(w) == 1 and err.strip().splitlines()[-1].startswith(f"error: {w[0].message} (")


def test_a_failed_comparison_point_is_a_row_and_warns(cli):
    code, out, err = cli("compare", "--json", *SHORT_SET, "--axis", "numerics.max_steps=20,100000")
    assert code == 1, err
    with pytest.warns(gelcrawl.PointsFailedWarning) as w:
        c = gelcrawl.compare(axes={"numerics.max_steps": [20, 100000]}, overrides=SHORT)
    assert c.summary == json.loads(out)
    assert len(c.points) == 2
    assert "max_steps" in c.points["dynamic_error"][0]
    assert c.points["dynamic_error"].isna()[1] and c.points["dynamic_step_m"][1] > 0
    assert len(w) == 1 and f"error: {w[0].message}" == err.strip().splitlines()[-1]
