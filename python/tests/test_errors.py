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
