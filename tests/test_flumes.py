"""The wave flumes: geometry, records in HDF5, and short runs of each scene."""

import h5py
import numpy as np
import pytest

from jsph import analysis, runner, scenes
from jsph import wavemaker as wm
from jsph.io import read_series


def test_impact_builds_runs_and_records(tmp_path):
    out = tmp_path / "impact.h5"
    s = scenes.build("impact", {"dx": 0.08, "t_end": 0.2, "snapshot_every": 0.1})
    walls = [w.name for w in s.model.walls.walls]
    assert walls == ["bottom", "piston", "end", "beach"]
    # the beach rises 10.55/14.85 m by the wall; no particle starts under it
    x = np.asarray(s.state.x)
    assert np.all(x[:, 1] >= np.maximum(0.0, (x[:, 0] - 3.95) / 14.85))
    assert s.model.damping is None  # the impact flume has no damping zone
    res = runner.run(s, out=str(out))
    assert res.status == "completed"
    n = res.steps
    with h5py.File(out, "r") as f:
        assert f["gauges/G1"].attrs["x"] == 2.8
        assert sorted(f["probes"]) == ["P1", "P2", "P3"]
        np.testing.assert_allclose(f["probes/P1"].attrs["y"], 10.55 / 14.85 + 0.053)
        assert f["probes/P1"].attrs["average_steps"] == 5
        for path in (
            "gauges/G1/eta",
            "probes/P3/p",
            "probes/P3/p_raw",
            "runup/eta",
            "wall/force",
            "wall/p_max",
            "wall/moment",
        ):
            assert f[path].shape == (n,), path
            assert np.all(np.isfinite(f[path][()])), path
    g = read_series(str(out), "gauges")["G1"]
    # the soliton has not reached the gauge after 0.2 s: the water there is still
    assert np.max(np.abs(g["eta"])) < 0.1 * s.dx
    np.testing.assert_allclose(g["t"], res.diagnostics["t"])


@pytest.fixture(scope="module")
def soliton():
    """h = 0.1 m, a = 0.025 m at 10 particles over the depth (dx = 0.01 m); wall at 2.5 m."""
    s = scenes.build(
        "soliton",
        {
            "dx": 0.01,
            "length": 2.5,
            "t_end": 3.2,
            "cfl": 1.0,
            "snapshot_every": 3.2,
            "gauges": [1.0, 1.5, 2.0, 2.49],
        },
    )
    return s, runner.run(s)


@pytest.mark.slow
def test_soliton_piston_pushes_and_keeps_the_water(soliton):
    s, res = soliton
    assert res.status == "completed"
    x_b = float(np.asarray(s.model.walls.walls[1].motion(res.t, s.params.walls)[0])[0])
    total = 2 * 0.025 / (np.sqrt(3 * 0.025 / (4 * 0.1**3)) * 0.1)  # Goring's total stroke 2a/(k_s h)
    assert abs(x_b - total) / total < 0.01
    assert float(np.min(np.asarray(res.state.x)[:, 0])) > x_b  # no particle behind the piston
    assert res.diagnostics["mass"][-1] == res.diagnostics["mass"][0]


@pytest.mark.slow
def test_soliton_amplitude_and_celerity(soliton):
    s, res = soliton
    o = res.observables
    crests = [analysis.crest(o["t"], o["eta"][:, k]) for k in range(3)]  # before the wall
    a = s.config.a
    assert abs(crests[2][1] - a) / a < 0.10  # the crest 2 m from the piston
    c = analysis.celerity(np.array([1.0, 1.5, 2.0]), np.array([t for t, _ in crests]))
    c16 = float(wm.solitary_celerity(a, 0.1))
    assert abs(c - c16) / c16 < 0.05


@pytest.mark.slow
def test_soliton_runup_at_the_wall(soliton):
    s, res = soliton
    o = res.observables
    a_wall = analysis.crest(o["t"], o["eta"][:, 2])[1]  # the wave as it reaches the wall
    runup = float(o["runup"].max())
    # the run-up of the wave that arrives, to second order (Su & Mirie 1980): at 10
    # particles over the depth that wave has lost about 5 % of a on the way. The highest
    # particle resolves the run-up to half a spacing (measured 1.98 a, 1 mm under theory)
    theory = analysis.runup_theory(a_wall, 0.1)
    assert abs(runup - theory) < 0.5 * s.dx
    assert runup > 1.9 * s.config.a
    # the column at the wall (the gauge next to it, with the wall's image) peaks above 2a
    assert o["eta"][:, 3].max() > 2 * s.config.a


@pytest.mark.slow
def test_resume_gives_the_same_records(tmp_path):
    """A run killed part way and resumed writes what an uninterrupted run writes."""
    cfg = {
        "dtype": "float64",
        "dx": 0.0125,
        "length": 0.8,
        "t_end": 0.06,
        "snapshot_every": 0.02,
        "checkpoint_every": 0.03,
        "gauges": [0.4],
        "probes": [0.02],
        "probe_average": 5,
        "reaction": "end",  # the probes read it too, averaged alike
    }
    whole = tmp_path / "whole.h5"
    runner.run(scenes.build("soliton", cfg), out=str(whole))
    part = tmp_path / "part.h5"

    def kill(t, step, n, sps):
        if t >= 0.04:  # past the checkpoint at 0.03 s: the file holds records after it
            raise RuntimeError("killed")

    with pytest.raises(RuntimeError, match="killed"):
        runner.run(scenes.build("soliton", cfg), out=str(part), progress=kill)
    with h5py.File(part, "r") as f:
        assert f.attrs["status"] == "interrupted"
        assert f["diagnostics/t"][-1] >= 0.04
        assert f["checkpoint"].attrs["t"] < 0.031
    res = runner.resume(str(part))
    assert res.status == "completed"
    with h5py.File(whole, "r") as a, h5py.File(part, "r") as b:
        assert b.attrs["status"] == "completed"
        for path in (
            "diagnostics/t",
            "diagnostics/kinetic_energy",
            "gauges/G1/eta",
            "probes/P1/p",
            "probes/P1/p_reaction",
            "runup/eta",
        ):
            np.testing.assert_allclose(b[path][()], a[path][()], rtol=1e-9, atol=1e-12, err_msg=path)
        assert sorted(a["snapshots"]) == sorted(b["snapshots"])
        last = sorted(a["snapshots"])[-1]
        np.testing.assert_allclose(b[f"snapshots/{last}/x"][()], a[f"snapshots/{last}/x"][()], rtol=1e-9)


def test_a_scene_without_probes_resumes(tmp_path):
    """The dam break has no observables: its checkpoint's probe tail is empty, and resuming
    the killed run finishes it (the tail's reshape failed on an empty array)."""
    cfg = {"dtype": "float64", "dx": 0.1, "t_end": 0.04, "snapshot_every": 0.02, "checkpoint_every": 0.01}
    part = tmp_path / "part.h5"

    def kill(t, step, n, sps):
        if t >= 0.02:
            raise RuntimeError("killed")

    with pytest.raises(RuntimeError, match="killed"):
        runner.run(scenes.build("dam-break", cfg), out=str(part), progress=kill)
    res = runner.resume(str(part))
    assert res.status == "completed"
    with h5py.File(part, "r") as f:
        assert f.attrs["status"] == "completed"
        assert f["diagnostics/t"][-1] == pytest.approx(0.04, abs=1e-3)


@pytest.mark.slow
def test_regular_waves_wavelength_and_damping_zone():
    """f = 1.25 Hz in H = 0.3 m at 10 particles over the depth (dx = 0.03 m), 6 s."""
    f = 1.25
    gauges = [0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 2.8]
    s = scenes.build(
        "regular-waves", {"dx": 0.03, "t_end": 6.0, "cfl": scenes.STABLE_CFL, "snapshot_every": 3.0, "gauges": gauges}
    )
    zone_start = s.model.damping[0] - s.model.damping[1]
    assert abs(s.model.damping[1] - wm.linear_wavelength(1 / f, 0.3)) < 1e-12  # L_t defaults to the wavelength
    res = runner.run(s)
    assert res.status == "completed"
    assert np.all(np.isfinite(np.asarray(res.state.u)))
    o = res.observables
    window = o["t"] > 6.0 - 2.0 / f  # the last two periods: the wave train has passed 1.4 m by 4 s
    fits = [analysis.harmonic_fit(o["t"][window], o["eta"][window, k], f) for k in range(len(gauges))]
    measured = analysis.wavelength(np.array(gauges[:-1]), np.array([p for _, p in fits[:-1]]))
    linear = wm.linear_wavelength(1 / f, 0.3)
    assert abs(measured - linear) / linear < 0.05
    incident = np.mean([a for a, _ in fits[:-1]])
    assert incident > 0.01  # a real wave: the piston theory gives H/2 = 1.66 a = 0.0166 m
    # nothing blows up in the damping zone, and the wave dies there
    assert gauges[-1] > zone_start
    assert fits[-1][0] < 0.2 * incident
    assert res.diagnostics["max_speed"].max() < 0.5
