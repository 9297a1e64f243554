"""Dam break (L = 1 m column, 2 m high, 4 m tank, dx = L/20) against Koshizuka & Oka (1996).

The laboratory front starts late behind its gate and is slowed by bottom friction, which a
slip-wall model has neither of, so the computed front runs ahead (about 15 % at
t sqrt(2g/L) = 1, 11 % at 2.9) while its speed matches within 5 %.
"""

import numpy as np
import pytest

from jsph import data, runner, scenes


def _lab():
    return np.loadtxt(data.path("dam_break_koshizuka_oka_1996/front_position.csv"), delimiter=",", skiprows=1)


@pytest.fixture(scope="module")
def dam():
    s = scenes.build("dam-break", {"dx": 0.05, "t_end": 1.4, "snapshot_every": 0.02})
    return s, runner.run(s, keep_snapshots=True)


def test_front_against_laboratory(dam):
    s, r = dam
    lab = _lab()
    k = np.sqrt(2 * 9.81 / 1.0)
    t_lab, z_lab = lab[:, 0] * k, lab[:, 1]
    t = np.array([sn["t"] for sn in r.snapshots]) * k
    z = np.array([sn["x"][:, 0].max() + s.dx / 2 for sn in r.snapshots])
    before_wall = z < 3.9
    fit = (t >= 1.5) & (t <= 3.0) & before_wall
    speed = np.polyfit(t[fit], z[fit], 1)[0]
    lab_fit = (t_lab >= 1.5) & (t_lab <= 3.0)
    lab_speed = np.polyfit(t_lab[lab_fit], z_lab[lab_fit], 1)[0]
    assert abs(speed / lab_speed - 1.0) < 0.10
    cmp = (t >= 1.0) & before_wall & (t <= t_lab.max())
    rel = np.abs(z[cmp] / np.interp(t[cmp], t_lab, z_lab) - 1.0)
    assert cmp.sum() >= 15 and np.max(rel) < 0.20


def test_hits_the_wall_and_stays_stable(dam):
    s, r = dam
    assert r.status == "completed", r.failure
    assert max(sn["x"][:, 0].max() for sn in r.snapshots) > 4.0 - s.dx
    d = r.diagnostics
    assert np.all(d["mass"] == d["mass"][0])
    # energy: kinetic + potential may grow only by the elastic energy stored in the
    # initially compressed column, sum V p² / (2 ρ0 c0²); a slip wall adds none
    p0 = 1000.0 * 9.81 * (2.0 - np.asarray(s.state.x[:, 1]))
    elastic = np.sum(s.dx**2 * p0**2 / (2 * 1000.0 * s.c0**2))
    e = d["kinetic_energy"] + d["potential_energy"]
    assert np.max(e) < e[0] + elastic
    x = np.asarray(r.state.x)
    assert np.all((x[:, 0] >= 0) & (x[:, 0] <= 4.0) & (x[:, 1] >= 0))
