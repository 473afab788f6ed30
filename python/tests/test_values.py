"""Typed values (docs/python.md, "Typed values"): Scenario.get and Scenario.with_values are the
library's Scenario::get and Scenario::with, with no "key=value" text in between; they give the
same scenario, the same run and the same first error as the CLI's --set strings."""

import json

import pytest

import gelcrawl
from conftest import SHORT, SHORT_SET, without_wall_clock


def dotted_keys(toml_text):
    """(dotted key, value) of every key of a resolved scenario's TOML."""
    tomllib = pytest.importorskip("tomllib")
    doc = tomllib.loads(toml_text)
    for k, v in doc.items():
        if isinstance(v, dict):
            for name, x in v.items():
                yield f"{k}.{name}", x
        else:
            yield k, v


@pytest.mark.parametrize("source", ["default", "locked file", "dict"])
def test_get_agrees_with_the_resolved_toml_and_with_values_of_it_is_the_same_scenario(source):
    s = {
        "default": lambda: gelcrawl.Scenario(),
        "locked file": lambda: gelcrawl.Scenario(
            str(__import__("pathlib").Path(__file__).resolve().parents[2] / "scenarios" / "paper-c0.67-sw0.3.toml")
        ),
        "dict": lambda: gelcrawl.Scenario({"schedule": {"waveform": "sine", "period": "6 min"}}),
    }[source]()
    text = s.to_toml()
    keys = list(dotted_keys(text))
    # every section of the schema takes part (a vacuous loop would prove nothing)
    assert {k.split(".")[0] for k, _ in keys} >= {"geometry", "material", "friction", "schedule", "numerics"}
    for key, value in keys:
        got = s.get(key)
        # the resolved TOML writes each number so that it reads back exactly: equal, not close
        assert got == value and type(got) is type(value), (key, got, value)
    again = s.with_values(dict(keys))
    assert again.to_toml() == text
    assert again.values == dict(keys)


def test_a_key_the_scenario_does_not_use_is_none_and_an_unknown_key_is_named():
    s = gelcrawl.Scenario()
    assert s.get("friction.mu_plus") is None  # the ratchet law gives mu+ and mu- from s/w
    assert s.get("schedule.period") is None  # a square wave
    for call in (lambda: s.get("friction.s_over_ww"), lambda: s.with_values({"friction.s_over_ww": 0.3})):
        with pytest.raises(gelcrawl.UnknownKeyError) as e:
            call()
        assert isinstance(e.value, KeyError) and isinstance(e.value, ValueError)
        assert str(e.value).startswith("unknown key `friction.s_over_ww` (did you mean `s_over_w`?)"), e.value
    with pytest.raises(KeyError, match="unknown top-level key `frction`"):
        s.get("frction.s_over_w")


def test_a_unit_string_is_converted_to_si_as_in_a_file():
    s = gelcrawl.Scenario().with_values({"schedule.t_cold": "3 min", "geometry.dry_length": "0.8 cm"})
    assert s.get("schedule.t_cold") == 180.0
    # "x cm" is the decimal x e-2 m exactly (tests/properties.rs), not x / 100
    assert s.get("geometry.dry_length") == float("0.8e-2")
    assert s.values == {"schedule.t_cold": "3 min", "geometry.dry_length": "0.8 cm"}
    assert s.to_toml() == gelcrawl.Scenario(overrides=["schedule.t_cold=3 min", "geometry.dry_length=0.8 cm"]).to_toml()


def test_a_choice_switches_the_variant_as_the_set_string_does():
    # the stick law: the regularised one brings its v_eps
    exact = gelcrawl.Scenario()
    assert exact.get("friction.stick") == "exact"
    reg = exact.with_values({"friction.stick": "regularised"})
    assert reg.get("friction.stick") == "regularised"
    assert reg.to_toml() == gelcrawl.Scenario(overrides=["friction.stick=regularised"]).to_toml()
    assert reg.to_toml() != exact.to_toml()
    # the waveform (on a dict that gives no square-wave keys, which a --set sine would refuse)
    typed = gelcrawl.Scenario({}).with_values({"schedule.waveform": "sine", "schedule.period": "6 min"})
    strings = gelcrawl.Scenario({}, ["schedule.waveform=sine", "schedule.period=6 min"])
    assert typed.get("schedule.waveform") == "sine" and typed.get("schedule.t_cold") is None
    assert typed.get("schedule.period") == 360.0
    assert typed.to_toml() == strings.to_toml()
    # a table: rows in SI units
    rows = [[0.0, 315.15], [120.0, 295.15], [480.0, 315.15]]
    table = gelcrawl.Scenario({}).with_values({"schedule.waveform": "table", "schedule.table": rows})
    assert table.get("schedule.table") == rows
    assert table.to_toml() == gelcrawl.Scenario({}, [
        "schedule.waveform=table", "schedule.table=[[0, 315.15], [120, 295.15], [480, 315.15]]",
    ]).to_toml()
    # one of two exclusive keys replaces the other
    r = gelcrawl.Scenario().with_values({"geometry.channel_radius": "0.25 cm"})
    assert r.get("geometry.confinement") is None and r.get("geometry.channel_radius") == float("0.25e-2")


@pytest.mark.parametrize(
    "key, value, text",
    [
        ("friction.s_over_w", 1.5, "1.5"),
        ("friction.s_over_w", -1, "-1"),
        ("schedule.cycles", 2.5, "2.5"),
        ("schedule.t_cold", "-2 min", "-2 min"),
        ("geometry.dry_length", "0.8 furlong", "0.8 furlong"),
    ],
)
def test_bad_values_are_the_clis_message_naming_key_value_and_range(cli, key, value, text):
    code, _, err = cli("run", "--quiet", "--set", f"{key}={text}")
    assert code == 2
    expected = err.strip().removeprefix("error: ")
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario().with_values({key: value})
    assert str(e.value) == expected
    assert key in str(e.value) and text.split()[0].lstrip("-") in str(e.value)


def test_a_bad_choice_names_key_value_and_the_choices(cli):
    # the typed value is resolved as the --set text is: the CLI's message, word for word
    code, _, err = cli("run", "--quiet", "--set", "numerics.solver=rk4")
    assert code == 2 and '"rk4"' in err and '"bdf", "esdirk34", "tr-bdf2"' in err
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario().with_values({"numerics.solver": "rk4"})
    assert str(e.value) in err and '"bdf", "esdirk34", "tr-bdf2"' in str(e.value)


def test_an_out_of_range_message_names_key_value_and_range():
    with pytest.raises(ValueError) as e:
        gelcrawl.Scenario().with_values({"friction.s_over_w": 1.5})
    assert str(e.value) == "friction.s_over_w = 1.5 is out of range: must be >= 0 and < 1"


@pytest.mark.parametrize(
    "value, found",
    [(True, "bool"), (object(), "object"), ({"a": 1}, "dict"), ([[0.0, "42 degC"]], None), ([1.0, 2.0], None)],
    ids=["bool", "object", "dict", "unit in a table", "flat list"],
)
def test_other_types_are_a_type_error_naming_the_key(value, found):
    with pytest.raises(TypeError) as e:
        gelcrawl.Scenario().with_values({"schedule.table": value})
    assert str(e.value).startswith("schedule.table"), e.value
    if found:
        assert str(e.value).endswith(f"found {found}"), e.value


def test_none_nan_and_inf_name_the_key():
    for v, shown in [(None, "None"), (float("nan"), "nan"), (float("inf"), "inf")]:
        with pytest.raises(ValueError, match=f"friction.s_over_w = {shown}"):
            gelcrawl.Scenario().with_values({"friction.s_over_w": v})


def test_typed_values_equal_set_strings_in_text_and_run(cli_json):
    typed = {**SHORT, "friction.s_over_w": 0.3, "schedule.t_cold": "3 min", "friction.stick": "regularised"}
    strings = SHORT_SET[1::2] + ["friction.s_over_w=0.3", "schedule.t_cold=3 min", "friction.stick=regularised"]
    a = gelcrawl.Scenario().with_values(typed)
    b = gelcrawl.Scenario(overrides=strings)
    c = gelcrawl.Scenario(overrides=typed)  # a dict of overrides is typed values
    assert a.to_toml() == b.to_toml() == c.to_toml()
    assert c.values == typed and c.overrides == []
    ra, rb = (gelcrawl.run(x, samples=False) for x in (a, b))
    assert without_wall_clock(ra.to_dict()) == without_wall_clock(rb.to_dict())
    # and the CLI's --set run, to the last digit
    args = [x for o in strings for x in ("--set", o)]
    assert without_wall_clock(ra.to_dict()) == without_wall_clock(cli_json(*args))
    # the --set texts of the typed values give the same scenario again
    assert gelcrawl.Scenario(overrides=a.set_args()).to_toml() == a.to_toml()


def test_string_overrides_and_typed_values_combine_in_their_order():
    base = gelcrawl.Scenario(overrides=["numerics.elements=30"])
    s = base.with_values({"friction.s_over_w": 0.3}).with_overrides(["schedule.cycles=3"])
    assert s.overrides == ["numerics.elements=30", "schedule.cycles=3"]
    assert s.values == {"friction.s_over_w": 0.3}
    assert s.to_toml() == gelcrawl.Scenario(overrides=["numerics.elements=30", "friction.s_over_w=0.3", "schedule.cycles=3"]).to_toml()
    assert "values [friction.s_over_w = 0.3]" in repr(s)
    # a later string override of a typed key (or of its exclusive partner) would lose to it: refused
    with pytest.raises(ValueError, match="friction.s_over_w is a typed value"):
        s.with_overrides(["friction.s_over_w=0.4"])
    with pytest.raises(ValueError, match="geometry.confinement is a typed value"):
        base.with_values({"geometry.confinement": 0.5}).with_overrides(["geometry.channel_radius=0.3 cm"])
    # ... and so would one of a key that a typed choice drops (t_cold under a typed sine)
    with pytest.raises(ValueError, match="schedule.waveform is a typed value"):
        base.with_values({"schedule.waveform": "sine"}).with_overrides(["schedule.t_cold=3 min"])
    # a later typed value replaces an earlier one
    assert s.with_values({"friction.s_over_w": 0.4}).get("friction.s_over_w") == 0.4


def test_set_args_reproduce_texts_that_are_not_plain_strings():
    # a table given as its TOML text and an empty text (which removes the key: its default)
    # are --set texts as they are, not quoted strings
    typed = {
        "schedule.waveform": "table",
        "schedule.table": "[[0, 295.15], [240, 315.15], [480, 295.15]]",
        "friction.stick": "regularised",
        "friction.v_eps": "",
    }
    a = gelcrawl.Scenario().with_values(typed)
    assert a.get("schedule.table") == [[0.0, 295.15], [240.0, 315.15], [480.0, 295.15]]
    assert a.get("friction.v_eps") == gelcrawl.Scenario(overrides=["friction.stick=regularised"]).get("friction.v_eps")
    assert "friction.v_eps=" in a.set_args()
    assert gelcrawl.Scenario(overrides=a.set_args()).to_toml() == a.to_toml()


def test_compare_takes_a_scenario_with_typed_values():
    typed = gelcrawl.Scenario().with_values({"friction.s_over_w": 0.3})
    strings = gelcrawl.Scenario(overrides=["friction.s_over_w=0.3"])
    axes = {"geometry.confinement": [0.43, 0.67]}
    a = gelcrawl.compare(typed, axes, dynamic=False).summary
    b = gelcrawl.compare(strings, axes, dynamic=False).summary
    assert a == b and a["overrides"] == ["friction.s_over_w=0.3"]
    assert json.dumps(a) == json.dumps(gelcrawl.compare(None, axes, {"friction.s_over_w": 0.3}, dynamic=False).summary)


def test_a_pickled_scenario_keeps_its_overrides_and_typed_values(tmp_path):
    import pickle

    f = tmp_path / "s.toml"
    f.write_text('[friction]\ns_over_w = 0.4\n')
    s = gelcrawl.Scenario(f, ["numerics.elements=30"]).with_values({"schedule.t_cold": "3 min", "friction.s_over_w": 0.3})
    f.write_text('[friction]\ns_over_w = 0.1\n')  # the pickle holds the text it was read from
    t = pickle.loads(pickle.dumps(s))
    assert t.to_toml() == s.to_toml() and t.get("friction.s_over_w") == 0.3
    assert (t.overrides, t.values, t.path, repr(t)) == (s.overrides, s.values, s.path, repr(s))
