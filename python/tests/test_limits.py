"""Issue 22, resource exhaustion through Python: periodic() with a thermal lag beyond any run
built a 2.5 GB schedule (1e10 s: the interpreter was OOM-killed), and read_recording() of a
corrupt MCAP aborted the interpreter (SIGABRT on a 2^61-byte length). Both are a ValueError
now, naming the key or the file (docs/limits.md)."""

import struct
import subprocess
import sys

import pytest

import gelcrawl


def test_periodic_refuses_a_thermal_lag_beyond_any_run():
    for lag in (1e8, 1e10):
        with pytest.raises(ValueError, match=r"kinetics\.thermal_lag = .* expected 0 to 148901 s"):
            gelcrawl.periodic(None, {"kinetics.thermal_lag": lag})


def _chunk_size_field(data):
    """Offset of the first chunk's uncompressed_size field (MCAP: opcode 0x06, then its
    length, start and end times)."""
    pos = 8
    while pos + 9 <= len(data) - 8:
        op, length = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
        if op == 0x06:
            return pos + 9 + 16
        pos += 9 + length
    raise AssertionError("no chunk")


def test_a_corrupt_recording_is_a_value_error_not_an_abort(cli, tmp_path):
    code, _, err = cli("run", "-q", "--set", "schedule.cycles=1", "-o", tmp_path / "r.mcap")
    assert code == 0, err
    data = bytearray((tmp_path / "r.mcap").read_bytes())
    at = _chunk_size_field(data)
    data[at : at + 8] = struct.pack("<Q", 15_000_000_000)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(bytes(data[: len(data) // 2]))
    # in a child interpreter under a 1 GB address-space limit: an abort or an over-allocation
    # would kill it instead of this test run
    script = (
        "import sys, gelcrawl\n"
        "try:\n"
        "    gelcrawl.read_recording(sys.argv[1])\n"
        "except ValueError as e:\n"
        "    print(e)\n"
        "    sys.exit(3)\n"
    )
    for path, words in ((bad, "uncompressed"), (cut, "truncated")):
        p = subprocess.run(
            ["prlimit", "--as=2000000000", "--", sys.executable, "-c", script, str(path)],
            capture_output=True,
            text=True,
        )
        assert p.returncode == 3, (p.returncode, p.stderr)
        assert str(path) in p.stdout and words in p.stdout, p.stdout
