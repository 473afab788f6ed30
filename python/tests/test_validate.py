"""gelcrawl.validate returns the claims of `gelcrawl validate --json` (docs/validation.md), equal
to the last digit; bad input raises ValueError with the CLI's message."""

import json

import pytest

import gelcrawl

# coarse runs: the comparison is of the documents, not of the physics
COARSE = ["numerics.elements=25"]


def test_validate_equals_cli_json_to_the_last_digit(cli):
    code, out, err = cli("validate", "--json", "--set", COARSE[0])
    assert code == 0, err
    expected = json.loads(out)["claims"]
    got = gelcrawl.validate(None, COARSE)
    assert got == expected
    # typed overrides resolve as the same --set
    assert gelcrawl.validate(None, {"numerics.elements": 25}) == expected
    ids = [c["id"] for c in got]
    assert "step-c0.67-sw0.5" in ids and "cstar-decreases" in ids
    for c in got:
        assert c["verdict"] in ("agrees", "disagrees", "not_testable")
        assert c["verdict"] == c["model"][0]["verdict"]
    # the durations are the fixed schedule's inputs: not testable there
    (d,) = [c for c in got if c["id"] == "durations"]
    (fixed,) = [m for m in d["model"] if m["mode"] == "fixed"]
    assert fixed["verdict"] == "not_testable"


def test_validate_bad_input_is_the_clis_message(cli):
    code, _, err = cli("validate", "--set", "schedule.cycles=1")
    assert code == 2
    with pytest.raises(ValueError) as e:
        gelcrawl.validate(None, ["schedule.cycles=1"])
    assert str(e.value) in err
