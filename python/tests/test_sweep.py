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
