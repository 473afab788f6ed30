"""Shared fixtures: the gelcrawl CLI binary the Python results are compared with."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs the gelcrawl binary ($GELCRAWL_BIN, else target/release/gelcrawl): returns
    (exit code, stdout, stderr)."""
    binary = os.environ.get("GELCRAWL_BIN", str(ROOT / "target" / "release" / "gelcrawl"))
    if not Path(binary).exists():
        pytest.fail(f"the gelcrawl binary {binary} is missing: cargo build --release first, or set GELCRAWL_BIN")

    def call(*args, cwd=None):
        p = subprocess.run([binary, *map(str, args)], capture_output=True, text=True, cwd=cwd)
        return p.returncode, p.stdout, p.stderr

    return call


@pytest.fixture(scope="session")
def cli_json(cli):
    def call(*args):
        code, out, err = cli("run", "--quiet", "--json", *args)
        assert code == 0, err
        return json.loads(out)

    return call


def without_wall_clock(doc):
    """The run document without its one wall-clock field (solver.wall_time_s)."""
    doc = json.loads(json.dumps(doc))
    wall = doc["solver"].pop("wall_time_s")
    assert wall > 0
    return doc


# a short, coarse scenario for the tests that do not compare the default run
SHORT = {"numerics.elements": 20, "schedule.cycles": 2}
SHORT_SET = [a for k, v in SHORT.items() for a in ("--set", f"{k}={v}")]
