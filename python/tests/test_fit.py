"""gelcrawl.fit and gelcrawl.optimize return the documents of `gelcrawl fit --json` and
`gelcrawl optimize --json` (docs/fit.md), equal to the last digit apart from the wall-clock
fields; bad input raises ValueError with the CLI's message."""

import json
from pathlib import Path

import pytest

import gelcrawl

ROOT = Path(__file__).resolve().parents[2]
CALIBRATION = ROOT / "scenarios" / "paper-calibration.fit.toml"
# coarse runs: the comparison is of the documents, not of the physics
COARSE = ["numerics.elements=20"]
FAST = {"numerics.elements": 20, "schedule.cycles": 3}
FAST_SET = [a for k, v in FAST.items() for a in ("--set", f"{k}={v}")]


def without_wall_clock(doc):
    """The document without its wall-clock fields (the top level's and its run's)."""
    doc = json.loads(json.dumps(doc))
    assert doc.pop("wall_time_s") > 0
    if "run" in doc:
        assert doc["run"]["solver"].pop("wall_time_s") > 0
    return doc


def test_fit_equals_cli_json_to_the_last_digit(cli):
    code, out, err = cli("fit", CALIBRATION, "--json", "--check-gradient", "--set", COARSE[0])
    assert code == 0, err
    expected = without_wall_clock(json.loads(out))
    got = gelcrawl.fit(CALIBRATION, COARSE, check_gradient=True)
    assert without_wall_clock(got) == expected
    # mu_inf fitted to the 0.32 cm step within its standard error, a converged fit
    (p,) = got["parameters"]
    assert p["key"] == "friction.mu_inf" and got["converged"]
    assert 0 < p["standard_error"] < 0.05 * p["estimate"]
    assert abs(got["observations"][0]["normalised_residual"][0]) < 1e-3
    assert set(got["gradient_check"]) == {"relative_difference", "forward_calls", "central_calls"}
    # dict overrides are the same --set strings
    assert without_wall_clock(gelcrawl.fit(str(CALIBRATION), {"numerics.elements": 20}, check_gradient=True)) == expected


def test_optimize_equals_cli_json_to_the_last_digit(cli):
    code, out, err = cli(
        "optimize", "--json", "--grid", "3", "--max-local", "6",
        "--vary", "geometry.confinement=0.2:0.8", *FAST_SET,
    )
    assert code == 0, err
    expected = without_wall_clock(json.loads(out))
    got = gelcrawl.optimize({"geometry.confinement": (0.2, 0.8)}, overrides=FAST, grid=3, max_local=6)
    assert without_wall_clock(got) == expected
    assert 0.2 <= got["optimum"][0] <= 0.8 and got["value"] > 0
    assert got["value"] == max(e["value"] for e in got["evaluations"] if e["stage"] != "fall-off")
    # the same with the CLI's strings and a Scenario
    s = gelcrawl.Scenario(overrides=FAST)
    again = gelcrawl.optimize(["geometry.confinement=0.2:0.8"], s, grid=3, max_local=6)
    assert without_wall_clock(again) == expected


def test_optimize_on_the_periodic_orbit_equals_cli_json(cli):
    code, out, err = cli(
        "optimize", "--json", "--grid", "3", "--max-local", "4", "--steady", "periodic",
        "--vary", "geometry.confinement=0.2:0.8", *FAST_SET,
    )
    assert code == 0, err
    expected = without_wall_clock(json.loads(out))
    got = gelcrawl.optimize(
        {"geometry.confinement": (0.2, 0.8)}, overrides=FAST, steady="periodic", grid=3, max_local=4
    )
    assert without_wall_clock(got) == expected
    assert got["steady"] == "periodic" and got["value"] > 0
    with pytest.raises(ValueError, match='steady = "orbit" is not a steady state'):
        gelcrawl.optimize({"geometry.confinement": (0.2, 0.8)}, steady="orbit")


BAD_FIT = {
    "missing file": lambda tmp: ([tmp / "none.fit.toml"], []),
    "unknown override": lambda tmp: ([CALIBRATION], ["friction.mu_infinity=1"]),
}


@pytest.mark.parametrize("case", list(BAD_FIT), ids=list(BAD_FIT))
def test_fit_bad_input_is_a_value_error_with_the_cli_message(cli, tmp_path, case):
    (file,), overrides = BAD_FIT[case](tmp_path)
    args = [a for o in overrides for a in ("--set", o)]
    code, _, err = cli("fit", file, *args)
    assert code == 2
    with pytest.raises(ValueError) as e:
        gelcrawl.fit(file, overrides)
    assert f"error: {e.value}" == err.strip()


@pytest.mark.parametrize(
    "vary",
    [["geometry.confinement=-1:1"], ["geometry.confinement"], ["geometry.confinement=0.8:0.2"],
     ["schedule.t_cold=1 cm:3 cm"]],
)
def test_optimize_bad_input_is_a_value_error_with_the_cli_message(cli, vary):
    code, _, err = cli("optimize", *[a for v in vary for a in ("--vary", v)])
    assert code == 2
    with pytest.raises(ValueError) as e:
        gelcrawl.optimize(vary)
    assert f"error: {e.value}" == err.strip()
    with pytest.raises(ValueError, match="goal"):
        gelcrawl.optimize({"geometry.confinement": (0.2, 0.8)}, goal="distance")


def test_ctrl_c_interrupts_a_fit():
    # Ctrl-C (SIGINT, simulated by interrupt_main) 0.3 s into a fit of about 5 s on one thread
    # (39 runs and the gradient check's 3) raises KeyboardInterrupt within a few runs
    import _thread
    import threading
    import time

    threading.Timer(0.3, _thread.interrupt_main).start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        gelcrawl.fit(CALIBRATION, check_gradient=True, jobs=1)
    assert time.monotonic() - t0 < 2.5


def test_optimize_with_every_run_failing_is_a_solver_error(cli):
    # a budget of 20 steps per cycle ends every grid run in cycle 1: exit 1 / SolverError
    args = ["--vary", "geometry.confinement=0.2:0.8", "--grid", "3"]
    code, _, err = cli("optimize", "--set", "numerics.max_steps=20", *args)
    assert code == 1
    with pytest.raises(gelcrawl.SolverError) as e:
        gelcrawl.optimize(["geometry.confinement=0.2:0.8"], overrides=["numerics.max_steps=20"], grid=3)
    assert f"error: {e.value}" == err.strip()
