"""Python results against the CLI's --json, bit for bit (the same library in-process)."""

import json
import threading
import time

import numpy as np
import pytest

import gelcrawl
from conftest import SHORT, SHORT_SET, without_wall_clock


@pytest.mark.parametrize(
    "overrides",
    [[], ["friction.s_over_w=0.3"]],
    ids=["default", "locked-sw0.3"],
)
def test_run_equals_cli_json_to_the_last_digit(cli_json, overrides):
    args = [a for o in overrides for a in ("--set", o)]
    expected = without_wall_clock(cli_json(*args))
    # samples=False runs exactly what `gelcrawl run` runs (no sampling)
    r = gelcrawl.run(gelcrawl.Scenario(overrides=overrides), samples=False)
    assert without_wall_clock(r.to_dict()) == expected
    # the attributes are the document's numbers
    assert r.steady_step_m == expected["mean_step_steady_m"]
    assert r.locked == expected["locked"]
    assert list(r.cycles["step_m"]) == [c["step_m"] for c in expected["cycles"]]
    if overrides:
        # s/w = 0.3 at c = 0.67 locks (docs/model.md §8): the verdict and its evidence
        assert r.locked and r.locking["stuck_fraction"] >= 0.05
    else:
        assert not r.locked


def test_sampled_run_equals_the_recorded_run(cli_json, tmp_path):
    # with samples, the run is the one `run -o` records (sampling adds velocity solves)
    expected = without_wall_clock(cli_json(*SHORT_SET, "-o", tmp_path / "r.mcap"))
    r = gelcrawl.run(overrides=SHORT)
    assert without_wall_clock(r.to_dict()) == expected


def test_recording_reads_back_into_the_same_arrays(cli, tmp_path):
    rec = tmp_path / "r.mcap"
    code, _, err = cli("run", "--quiet", *SHORT_SET, "-o", rec)
    assert code == 0, err
    back = gelcrawl.read_recording(rec)
    r = gelcrawl.run(overrides=SHORT)
    for name in ["time_s", "x_m", "velocity_m_s", "stuck", "strain", "phi", "axial_stress_pa",
                 "normal_pressure_pa", "centre_m", "length_m", "cycle"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(r, name), err_msg=name)
    assert list(back.phase) == list(r.phase)
    np.testing.assert_array_equal(np.asarray(back.cycles["step_m"]), np.asarray(r.cycles["step_m"]))


def test_a_python_thread_runs_while_the_simulation_does():
    s = gelcrawl.Scenario(overrides={"numerics.elements": 200})
    done = threading.Event()
    out = {"runs": 0}

    def work():
        # runs until at least a second of simulation has passed
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 1.0:
            gelcrawl.run(s, samples=False)
            out["runs"] += 1
        out["wall"] = time.perf_counter() - t0
        done.set()

    t = threading.Thread(target=work)
    t.start()
    # this thread counts while the runs hold no GIL; if a run held it, this loop would stop for
    # the whole run (the extension runs no Python bytecode that could let it switch)
    count, last, max_gap = 0, time.perf_counter(), 0.0
    while not done.is_set():
        now = time.perf_counter()
        max_gap = max(max_gap, now - last)
        last = now
        count += 1
    t.join()
    per_run = out["wall"] / out["runs"]
    assert count > 10_000, count
    assert max_gap < 0.5 * per_run, (max_gap, per_run)


def test_sampled_arrays_have_the_documented_shapes_and_units():
    r = gelcrawl.run(overrides=SHORT)
    s = gelcrawl.Scenario(overrides=SHORT)
    n = 20
    dt = s.sample_interval_s
    samples = int(np.floor(s.duration_s / dt * (1 + 1e-12))) + 1
    assert r.time_s.shape == (samples,)
    np.testing.assert_allclose(r.time_s, np.arange(samples) * dt, rtol=1e-12, atol=1e-9)
    for name in ["x_m", "velocity_m_s", "stuck", "wall_shear_pa"]:
        assert getattr(r, name).shape == (samples, n + 1), name
    for name in ["strain", "phi", "axial_stress_pa", "normal_pressure_pa"]:
        assert getattr(r, name).shape == (samples, n), name
    assert r.stuck.dtype == np.bool_
    assert r.reference_x_m.shape == (n + 1,) and r.element_x_m.shape == (n,)
    l0 = s.check()["reference_length_m"]
    # metres: the reference chain spans L0, and the strain is the stretch of each element
    assert r.reference_x_m[-1] == pytest.approx(l0, rel=1e-12)
    strain = np.diff(r.x_m, axis=1) / (l0 / n) - 1
    np.testing.assert_allclose(strain, r.strain, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.x_m[:, -1] - r.x_m[:, 0], r.length_m, rtol=1e-12)
    # starts in the reference state at x = 0 (docs/model.md §8)
    assert r.x_m[0, 0] == 0.0 and np.all(np.abs(r.strain[0]) < 1e-12)
    assert set(r.phase) <= {"swell", "deswell"} and set(r.cycle) == {1, 2}
    # kelvin: the bath swings between 22 and 42 degC
    assert r.bath_temperature_k.min() == pytest.approx(295.15) and r.bath_temperature_k.max() == pytest.approx(315.15)
    ap = r.anchor_points
    assert len(ap["alpha"]) > 0 and np.all(np.abs(np.asarray(ap["alpha"])) <= 1)
    assert len(r.cycles["step_m"]) == 2 and np.all(np.isfinite(np.asarray(r.cycles["step_m"])))


def test_periodic_equals_cli_json_to_the_last_digit(cli):
    # the periodic steady state (docs/periodic.md) from Python is `run --periodic --json`'s
    # document; N = 25 keeps the shooting's period integrations short
    code, out, err = cli("run", "--quiet", "--periodic", "--json", "--set", "numerics.elements=25")
    assert code == 0, err
    expected = without_wall_clock(json.loads(out))
    got = gelcrawl.periodic(overrides={"numerics.elements": 25})
    assert without_wall_clock(got) == expected
    # a forward orbit step below a centimetre, reached within the tolerance it reports
    assert got["converged"] and 0 < got["step_m"] < 0.01
    assert got["cycle_residual"] <= got["tol"]


def test_error_estimate_equals_cli_json_to_the_last_digit(cli_json):
    # run(..., error_estimate=True) carries `run --error-estimate --json`'s error_estimate
    # object (docs/model.md §11 "Error estimate"); N = 20 keeps the three runs short
    expected = cli_json("--error-estimate", *SHORT_SET)["error_estimate"]
    r = gelcrawl.run(overrides=SHORT, samples=False, error_estimate=True)
    assert r.error_estimate == expected
    assert gelcrawl.run(overrides=SHORT, samples=False).error_estimate is None
    # each part of each estimate non-negative, and the total their sum
    for q in ("steady_step_m", "eps_max"):
        e = r.error_estimate[q]
        assert e["space"] >= 0 and e["time"] >= 0 and e["total"] == e["space"] + e["time"]
    # a mesh that cannot be halved is bad input naming the key
    with pytest.raises(ValueError, match="numerics.elements = 7"):
        gelcrawl.run(overrides={"numerics.elements": 7}, samples=False, error_estimate=True)


def test_protocol_run_equals_cli_json_and_reports_the_phase_durations(cli_json):
    # schedule.mode = "protocol" (docs/model.md §13): the new cycle fields reach Python's
    # results, and every cycle ends its hot phase at L0 to the event tolerance (1e-6 s times
    # |dL/dt| < 1e-3 m/s: 1e-9 m)
    overrides = {"schedule.mode": "protocol", "schedule.cycles": 3}
    expected = without_wall_clock(cli_json(*[a for k, v in overrides.items() for a in ("--set", f"{k}={v}")]))
    r = gelcrawl.run(gelcrawl.Scenario(overrides=overrides), samples=False)
    assert without_wall_clock(r.to_dict()) == expected
    l0 = expected["derived"]["reference_length_m"]
    assert len(r.cycles["cold_s"]) == 3
    assert np.all(r.cycles["cold_s"] > 5.0) and np.all(r.cycles["hot_s"] > 5.0)
    assert np.all(np.abs(r.cycles["length_m"] - l0) <= 1e-9)
    assert np.all(r.cycles["min_length_m"] <= r.cycles["length_m"])
    ends = np.cumsum(r.cycles["cold_s"] + r.cycles["hot_s"])
    assert np.allclose(ends, r.cycles["end_s"], rtol=1e-12)


def test_protocol_phase_that_times_out_switches_and_is_flagged():
    # schedule.on_timeout = "switch" (docs/model.md §13): at c = 0.25, s/w = 0 the gel never
    # returns to L0 (symmetric friction holds it), so each hot phase ends at schedule.max_phase
    # (here 10 min, to keep the test short), flagged; "fail" (the default) raises SolverError
    base = {"schedule.mode": "protocol", "geometry.confinement": 0.25, "friction.s_over_w": 0,
            "schedule.cycles": 2, "schedule.max_phase": "10 min"}
    r = gelcrawl.run(gelcrawl.Scenario(overrides={**base, "schedule.on_timeout": "switch"}), samples=False)
    assert list(r.cycles["timed_out"]) == [True, True]
    assert np.allclose(r.cycles["hot_s"], 600.0, rtol=0, atol=1e-6)
    assert np.all(r.cycles["cold_s"] < 600.0)
    with pytest.raises(gelcrawl.SolverError, match="schedule.max_phase"):
        gelcrawl.run(gelcrawl.Scenario(overrides=base), samples=False)
    with pytest.raises(ValueError, match="schedule.on_timeout"):
        gelcrawl.Scenario(overrides={**base, "schedule.on_timeout": "wait"})


def test_periodic_orbit_under_the_protocol_with_a_thermal_lag():
    # the lagging gel's temperature at the cycle start is part of the periodic state
    # (docs/periodic.md, "The protocol's period map"): the orbit reports it, between the cold
    # and the hot bath, and its cycle is the sum of its phase durations
    d = gelcrawl.periodic(overrides={"schedule.mode": "protocol", "kinetics.thermal_lag": "11 s"})
    assert d["converged"]
    s = gelcrawl.Scenario()
    assert s.get("schedule.temp_cold") < d["gel_temperature_k"] < s.get("schedule.temp_hot")
    assert abs(d["cold_s"] + d["hot_s"] - d["period_s"]) <= 1e-9 * d["period_s"]


def test_heat_conduction_run_equals_cli_json_and_times_each_phase(cli_json):
    # kinetics.heat = "conduction" (docs/model.md §4): the gel's mean temperature follows the
    # radial modes of gel + wall + bath, so the gel lags the bath; the run reaches Python as the
    # CLI's document, and every cycle's swell and deswell times (docs/model.md §8) lie inside
    # their phases
    overrides = {"kinetics.heat": "conduction", "schedule.cycles": 3}
    expected = without_wall_clock(cli_json(*[a for k, v in overrides.items() for a in ("--set", f"{k}={v}")]))
    r = gelcrawl.run(gelcrawl.Scenario(overrides=overrides), samples=False)
    assert without_wall_clock(r.to_dict()) == expected
    c = r.cycles
    assert np.all((c["swell_time_s"] > 0) & (c["swell_time_s"] < c["cold_s"]))
    assert np.all((c["deswell_time_s"] > 0) & (c["deswell_time_s"] < c["hot_s"]))
    with pytest.raises(ValueError, match="kinetics.wall_thickness"):
        gelcrawl.Scenario(overrides={"kinetics.heat": "conduction", "kinetics.wall_thickness": 0})
