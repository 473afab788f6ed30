"""A sweep from Python is the CLI's sweep: the same CSV."""

import pandas as pd

import gelcrawl
from conftest import ROOT


def test_python_sweep_equals_cli_sweep_csv(cli, tmp_path):
    spec = tmp_path / "small.sweep.toml"
    spec.write_text(
        f'base = "{ROOT / "scenarios" / "paper-c0.67-sw0.5.toml"}"\n'
        "[set]\nnumerics.elements = 20\nschedule.cycles = 2\n"
        '[[axis]]\nkey = "friction.s_over_w"\nvalues = [0.2, 0.5]\n'
        '[[axis]]\nkey = "geometry.confinement"\nvalues = [0.43, 0.67]\n'
    )
    code, _, err = cli("sweep", "--quiet", spec, "-o", tmp_path / "cli.csv")
    assert code == 0, err
    df, summary = gelcrawl.sweep(spec, jobs=2, summary=True)
    cli_df = pd.read_csv(tmp_path / "cli.csv")
    pd.testing.assert_frame_equal(df, cli_df, check_exact=True)
    assert summary["ok"] == 4 and summary["failed"] == 0
    # and the same text, byte for byte
    gelcrawl.sweep(spec, tmp_path / "py.csv", jobs=1)
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()


def test_compare_matches_cli(cli):
    import json

    code, out, err = cli("compare", "--json", "--no-dynamic", "--axis", "geometry.confinement=0.43,0.67")
    assert code == 0, err
    c = gelcrawl.compare(axes=["geometry.confinement=0.43,0.67"], dynamic=False)
    assert c.summary == json.loads(out)
    assert len(c.points) == 2


def test_compare_paper_literal_reading(cli):
    """compare(reading="paper-literal") is `compare --reading paper-literal`; its closed-form
    step is the corrected one times (1 + c)^-2 (appendix A's L0 against (3.9)'s, docs/model.md
    §9), to 1e-12 relative (a few roundings); a bad reading is a ValueError naming it."""
    import json

    import pytest

    axis = ["geometry.confinement=0.25,0.43,0.67"]
    code, out, err = cli("compare", "--json", "--no-dynamic", "--reading", "paper-literal", "--axis", axis[0])
    assert code == 0, err
    lit = gelcrawl.compare(axes=axis, dynamic=False, reading="paper-literal")
    assert lit.summary == json.loads(out)
    assert lit.summary["reading"] == "paper-literal"
    cor = gelcrawl.compare(axes=axis, dynamic=False)
    assert "reading" not in cor.summary
    for p, q in zip(lit.summary["points"], cor.summary["points"], strict=True):
        c = q["confinement"]
        ratio = p["closed_form_step_m"] / q["closed_form_step_m"]
        assert abs(ratio * (1 + c) ** 2 - 1) < 1e-12
    with pytest.raises(ValueError, match="paper_literal"):
        gelcrawl.compare(dynamic=False, reading="paper_literal")
