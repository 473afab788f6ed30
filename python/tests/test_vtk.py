"""The ParaView series read back by an independent reader (meshio; the .pvd by ElementTree)."""

import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

import gelcrawl
from conftest import SHORT, SHORT_SET

SEGMENTS = 16  # points around each ring (src/record/vtk.rs)


@pytest.fixture(scope="module")
def series(tmp_path_factory):
    d = tmp_path_factory.mktemp("vtk") / "series"
    r = gelcrawl.run(overrides=SHORT, vtk=d)
    return r, d


def collection(d):
    steps = ET.parse(d / "run.pvd").getroot().find("Collection").findall("DataSet")
    gel = [s for s in steps if s.get("part") == "0"]
    wall = [s for s in steps if s.get("part") == "1"]
    return gel, wall


def test_times_counts_and_fields_equal_the_run(series):
    r, d = series
    gel, wall = collection(d)
    assert [float(s.get("timestep")) for s in gel] == list(r.time_s)
    assert [float(s.get("timestep")) for s in wall] == list(r.time_s)
    assert r.vtk["samples"] == len(r.time_s)
    n = r.strain.shape[1]
    for k in [0, len(gel) // 3, len(gel) - 1]:
        m = meshio.read(d / gel[k].get("file"))
        assert len(m.points) == 2 * n * SEGMENTS
        quads = m.cells_dict["quad"]
        assert quads.shape == (n * SEGMENTS, 4)
        for name in ["strain", "phi", "axial_stress_pa", "normal_pressure_pa"]:
            cell = np.ravel(m.cell_data[name][0])
            np.testing.assert_array_equal(cell, np.repeat(getattr(r, name)[k], SEGMENTS), err_msg=name)
        # point data: node i's value on the rings at node i
        v = np.ravel(m.point_data["velocity_m_s"]).reshape(n, 2, SEGMENTS)
        np.testing.assert_array_equal(v[:, 0, 0], r.velocity_m_s[k][:-1])
        np.testing.assert_array_equal(v[:, 1, 0], r.velocity_m_s[k][1:])
        stuck = np.ravel(m.point_data["stuck"]).reshape(n, 2, SEGMENTS)
        np.testing.assert_array_equal(stuck[:, 0, 0].astype(bool), r.stuck[k][:-1])
        # the rings sit at the node positions along the channel
        x = m.points[:, 0].reshape(n, 2, SEGMENTS)
        np.testing.assert_array_equal(x[:, 0, :], np.repeat(r.x_m[k][:-1, None], SEGMENTS, axis=1))
        np.testing.assert_array_equal(x[:, 1, :], np.repeat(r.x_m[k][1:, None], SEGMENTS, axis=1))


def test_ring_radii_are_the_model_radius(tmp_path):
    # a loose channel (c = 0.05) and a deeper collapse (chi_hot = 0.6): parts of the hot gel
    # leave the wall (phi > phi_c), so both radius laws show
    loose = dict(SHORT, **{"geometry.confinement": 0.05, "material.chi_hot": 0.6})
    d = tmp_path / "loose"
    r = gelcrawl.run(overrides=loose, vtk=d)
    derived = gelcrawl.Scenario(overrides=loose).check()
    big_r, phi_c = derived["channel_radius_m"], derived["phi_c"]
    gel, _ = collection(d)
    n = r.strain.shape[1]
    contact_seen = set()
    for k in range(len(gel)):
        m = meshio.read(d / gel[k].get("file"))
        radius = np.hypot(m.points[:, 1], m.points[:, 2]).reshape(n, 2 * SEGMENTS)
        phi = r.phi[k]
        # in contact (phi <= phi_c) the channel radius R; off the wall the free cross-section,
        # R_d phi^(-1/3) = R (phi_c / phi)^(1/3) since phi_c = (R_d/R)^3 (appendix A, (A3))
        model = np.where(phi <= phi_c, big_r, big_r * np.cbrt(phi_c / phi))
        np.testing.assert_allclose(radius, np.repeat(model[:, None], 2 * SEGMENTS, axis=1), rtol=1e-12)
        contact_seen |= set(phi <= phi_c)
    # the run has elements both on and off the wall (else the test would not tell)
    assert contact_seen == {True, False}


def test_wall_block_and_cli_writes_the_same_files(series, cli, tmp_path):
    r, d = series
    w = meshio.read(d / "wall.vtu")
    radius = np.hypot(w.points[:, 1], w.points[:, 2])
    big_r = gelcrawl.Scenario(overrides=SHORT).check()["channel_radius_m"]
    # ridge tips at R, valleys at R + 0.8 mm (paper §2.1)
    assert radius.min() == pytest.approx(big_r, rel=1e-12)
    assert radius.max() == pytest.approx(big_r + 0.8e-3, rel=1e-12)
    assert w.points[:, 0].min() < r.x_m.min() and w.points[:, 0].max() > r.x_m.max()
    out = tmp_path / "cli"
    code, _, err = cli("run", "--quiet", *SHORT_SET, "--vtk", out)
    assert code == 0, err
    names = sorted(p.name for p in d.iterdir())
    assert names == sorted(p.name for p in out.iterdir())
    for name in names:
        assert (out / name).read_bytes() == (d / name).read_bytes(), name


def test_refuses_a_directory_it_did_not_write(cli, tmp_path):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "notes.txt").write_text("keep me")
    code, _, err = cli("run", "--quiet", *SHORT_SET, "--vtk", d)
    assert code == 2 and "notes.txt" in err
    with pytest.raises(ValueError, match="notes.txt"):
        gelcrawl.run(overrides=SHORT, vtk=d)
    assert (d / "notes.txt").read_text() == "keep me"


def test_a_failed_run_leaves_no_series(tmp_path):
    d = tmp_path / "series"
    with pytest.raises(gelcrawl.SolverError):
        gelcrawl.run(overrides=dict(SHORT, **{"numerics.max_steps": 50}), vtk=d)
    # nothing in place, no temporary directory left beside it
    assert list(tmp_path.iterdir()) == []
