"""Bad input raises ValueError with the CLI's message; a failed solve raises SolverError."""

import pytest

import gelcrawl

BAD = {
    "unknown key": ["friction.s_over_ww=0.3"],
    "out of range": ["numerics.elements=1"],
    "bad unit": ["schedule.t_cold=3 parsecs"],
    "wrong type": ["numerics.elements=many"],
    "not key=value": ["friction.s_over_w"],
    "exclusive pair": ["friction.mu_plus=0.5"],
}


@pytest.mark.parametrize("overrides", list(BAD.values()), ids=list(BAD.keys()))
def test_bad_input_is_a_value_error_with_the_cli_message(cli, overrides):
    args = [a for o in overrides for a in ("--set", o)]
    code, _, err = cli("check", *args)
    if code == 0:
        # a valid combination on the CLI is valid here too
        gelcrawl.Scenario(overrides=overrides)
        return
    assert code == 2
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario(overrides=overrides)
    assert f"error: {e.value}" == err.strip()


def test_missing_file_and_bad_dict(cli, tmp_path):
    missing = tmp_path / "none.toml"
    code, _, err = cli("check", missing)
    assert code == 2
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario(missing)
    assert f"error: {e.value}" == err.strip()
    with pytest.raises(ValueError, match="friction"):
        gelcrawl.Scenario({"friction": {"s_over_w": "half"}})
    # a dict scenario equals the file it spells (unset keys: the built-in defaults)
    d = gelcrawl.Scenario({"friction": {"s_over_w": 0.3}, "schedule": {"t_cold": "3 min"}})
    f = tmp_path / "same.toml"
    f.write_text('[friction]\ns_over_w = 0.3\n[schedule]\nt_cold = "3 min"\n')
    assert d.to_toml() == gelcrawl.Scenario(f).to_toml()
    assert d.check() == gelcrawl.Scenario(f).check()


def test_solver_failure_says_where(cli):
    # a budget of 20 steps per cycle (160 in all) ends within the first cycle (~190 steps)
    overrides = ["numerics.max_steps=20"]
    code, _, err = cli("run", "--quiet", "--set", overrides[0])
    assert code == 1
    with pytest.raises(gelcrawl.SolverError) as e:
        gelcrawl.run(gelcrawl.Scenario(overrides=overrides), samples=False)
    assert f"error: {e.value}" == err.strip()
    assert e.value.cycle == 1 and e.value.phase.split()[0] in ("swell", "deswell")
    assert 0 <= e.value.t_min < 8 and e.value.t_s == pytest.approx(60 * e.value.t_min)
    assert "max_steps" in e.value.reason and e.value.hint


# a value Python can hold but a scenario cannot: the message names the key and the value
NOT_A_VALUE = {"nan": float("nan"), "inf": float("inf"), "-inf": float("-inf"), "None": None}


@pytest.mark.parametrize("value", list(NOT_A_VALUE.values()), ids=list(NOT_A_VALUE.keys()))
def test_nan_inf_and_none_name_the_key_and_the_value(value):
    # today: "expected value at line 1 column 27" (the JSON parser's) for the dict scenario
    expected = f"friction.s_over_w = {value!r}: expected a"
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario({"friction": {"s_over_w": value}})
    assert str(e.value).startswith(expected), e.value
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario(overrides={"friction.s_over_w": value})
    assert str(e.value).startswith(expected), e.value
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario().with_overrides({"friction.s_over_w": value})
    assert str(e.value).startswith(expected), e.value
    with pytest.raises(ValueError, match=r"vary\['geometry.confinement'\]\[1\] = "):
        gelcrawl.optimize({"geometry.confinement": (0.2, value)})
    with pytest.raises(ValueError, match=r"axes\['geometry.confinement'\]\[1\] = "):
        gelcrawl.compare(axes={"geometry.confinement": [0.43, value]}, dynamic=False)


def test_numpy_scalars_are_numbers():
    import numpy as np

    # today: TypeError (json cannot encode int64) for every numpy type but float64
    plain_d = gelcrawl.Scenario({"numerics": {"elements": 24}, "friction": {"s_over_w": 0.25}})
    plain_o = gelcrawl.Scenario(overrides={"numerics.elements": 24, "friction.s_over_w": 0.25})
    for to_int, to_float in [(np.int64, np.float64), (np.int32, np.float32), (np.uint16, np.float16)]:
        d = gelcrawl.Scenario({"numerics": {"elements": to_int(24)}, "friction": {"s_over_w": to_float(0.25)}})
        o = gelcrawl.Scenario(overrides={"numerics.elements": to_int(24), "friction.s_over_w": to_float(0.25)})
        # 0.25 is exact in every float type, so each spells the scenario of the Python numbers
        assert d.to_toml() == plain_d.to_toml()
        assert o.to_toml() == plain_o.to_toml() and o.values == plain_o.values
        assert all(type(v) in (int, float) for v in o.values.values()), o.values
    # a 0-d array is its element; a float32 keeps its own value (0.3f32 is not 0.3)
    o = gelcrawl.Scenario(overrides={"friction.s_over_w": np.array(np.float32(0.3))})
    assert o.values == {"friction.s_over_w": float(np.float32(0.3))}
    # a numpy bool is a bool: not a number of a scenario
    with pytest.raises(TypeError, match="^friction.s_over_w: expected a number"):
        gelcrawl.Scenario(overrides={"friction.s_over_w": np.bool_(True)})
    assert gelcrawl._vary({"geometry.confinement": (np.float32(0.25), np.int64(1))}) == [("geometry.confinement", (0.25, 1))]
    assert all(type(b) in (int, float) for b in gelcrawl._vary({"k": (np.float32(0.25), np.int64(1))})[0][1])


def test_axis_values_as_lists_tuples_and_arrays():
    import numpy as np

    # today: a list became the text "[0.43, 0.67]", refused quoting "[0.43"
    text = gelcrawl.compare(axes={"geometry.confinement": "0.43,0.67"}, dynamic=False).summary
    for values in ([0.43, 0.67], (0.43, 0.67), np.array([0.43, 0.67])):
        c = gelcrawl.compare(axes={"geometry.confinement": values}, dynamic=False)
        assert c.summary == text
    # unit strings in a list, and a single value
    c = gelcrawl.compare(axes={"schedule.t_cold": ["2 min", "3 min"]}, dynamic=False)
    assert c.summary["axes"] == [["schedule.t_cold", ["2 min", "3 min"]]]
    c = gelcrawl.compare(axes={"geometry.confinement": 0.5}, dynamic=False)
    assert c.summary["axes"] == [["geometry.confinement", ["0.5"]]]
    with pytest.raises(ValueError, match=r"axes\['geometry.confinement'\] is empty"):
        gelcrawl.compare(axes={"geometry.confinement": []}, dynamic=False)
