"""Issue 22: the sampled `stuck` and `wall_shear_pa` arrays under the exact stick law (the
default) in the locked case: stuck is the locking verdict's test (v == 0 exactly), and the wall
shear at the nodes at rest is the static reaction that balances each node (docs/model.md §7-§8).
tests/fields.rs checks every field of the recording under both stick laws."""

import math

import numpy as np

import gelcrawl


def test_locked_run_flags_the_nodes_at_rest_and_their_shear_balances_the_force():
    r = gelcrawl.run(None, {"friction.s_over_w": 0.3})
    assert r.locked
    v = r.velocity_m_s
    at_rest = v == 0
    # issue 22: 2/3 of the node samples of the locked run are at rest
    assert at_rest.mean() > 0.5
    assert r.stuck.dtype == bool
    assert np.array_equal(r.stuck, at_rest)

    d = r.derived
    radius, phi_c = d["channel_radius_m"], d["phi_c"]
    tau = r.wall_shear_pa
    # the static reaction carries the axial force jump where the gel sticks: not zero, except
    # inside the stuck core, whose stretch (uniform since the start of the stroke) gives equal
    # neighbouring forces (tests/fields.rs measures 24 547 of 51 810 nonzero)
    assert (tau[at_rest] != 0).mean() > 0.25
    # inside the friction cone -mu+ p <= tau <= mu- p, p the node's normal pressure (the mean
    # of its elements', an end node its element's)
    pn = r.normal_pressure_pa
    p = np.empty_like(tau)
    p[:, 0], p[:, -1] = pn[:, 0], pn[:, -1]
    p[:, 1:-1] = 0.5 * (pn[:, :-1] + pn[:, 1:])
    scale = np.abs(r.axial_stress_pa).max() * math.pi * radius**2
    # node wall areas a_i = 2 pi R l_i, l_i half of each neighbouring element's current length
    x = r.x_m
    length = np.empty_like(x)
    length[:, 0] = 0.5 * (x[:, 1] - x[:, 0])
    length[:, -1] = 0.5 * (x[:, -1] - x[:, -2])
    length[:, 1:-1] = 0.5 * (x[:, 2:] - x[:, :-2])
    a = 2 * math.pi * radius * length
    # round-off of the active-set solve (its acceptance residual is 1e-11 of the largest force)
    slack = 1e-10 * scale / a
    assert np.all(tau[at_rest] <= (d["mu_minus"] * p + slack)[at_rest])
    assert np.all(tau[at_rest] >= (-d["mu_plus"] * p - slack)[at_rest])

    # the nodal force balance F_i - F_(i-1) + a_i tau_i = 0 with F = S A(phi): A = pi R^2 in
    # contact (phi <= phi_c), pi R_d^2 phi^(-2/3) off the wall, R_d = R phi_c^(1/3) (docs/model.md §2)
    phi = r.phi
    rd = radius * phi_c ** (1 / 3)
    area = np.where(phi <= phi_c, math.pi * radius**2, math.pi * rd**2 * phi ** (-2 / 3))
    force = r.axial_stress_pa * area
    zero = np.zeros((force.shape[0], 1))
    right = np.hstack([force, zero])
    left = np.hstack([zero, force])
    residual = right - left + a * tau
    # 1e-7 of the largest element force: the velocity solve's tolerance (tests/fields.rs)
    assert np.abs(residual).max() <= 1e-7 * scale, np.abs(residual).max() / scale


def test_the_paraview_series_carries_the_same_stuck_and_wall_shear(tmp_path):
    # the VTK point data are filled by the same function: node i's value on the ring at node i
    r = gelcrawl.run(None, {"friction.s_over_w": 0.3, "schedule.cycles": 1}, vtk=tmp_path / "series")
    import xml.etree.ElementTree as ET

    import meshio

    steps = ET.parse(tmp_path / "series" / "run.pvd").getroot().find("Collection").findall("DataSet")
    gel = [s for s in steps if s.get("part") == "0"]
    n = r.strain.shape[1]
    seen_at_rest = 0
    for k in [0, len(gel) // 4, len(gel) // 2, len(gel) - 1]:
        m = meshio.read(tmp_path / "series" / gel[k].get("file"))
        stuck = np.ravel(m.point_data["stuck"]).reshape(n, 2, -1)[:, 0, 0].astype(bool)
        shear = np.ravel(m.point_data["wall_shear_pa"]).reshape(n, 2, -1)[:, 0, 0]
        at_rest = r.velocity_m_s[k][:-1] == 0
        np.testing.assert_array_equal(stuck, at_rest)
        np.testing.assert_array_equal(shear, r.wall_shear_pa[k][:-1])
        seen_at_rest += at_rest.sum()
    assert seen_at_rest > 0
