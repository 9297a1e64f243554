import h5py
import numpy as np
import pytest

from jsph import io, runner, scenes
from jsph.config import ConfigError


@pytest.mark.parametrize(
    "over, words",
    [
        ({"nonsense": 1}, ["unknown config key", "'nonsense'"]),
        ({"dx": "fine"}, ["'dx'", "float in (0, inf)"]),
        ({"dx": -0.01}, ["'dx'", "(0, inf)"]),
        ({"h": 0.0}, ["'h'", "(0, inf)"]),
        ({"dx": 0.1}, ["'dx'", "at least 8 particles", "'h'"]),
        ({"cfl": 3.0}, ["'cfl'", "(0, 1.2]"]),
        ({"kernel": "cubic"}, ["'kernel'", "gaussian", "wendland"]),
        ({"viscosity": 1}, ["'viscosity'", "true or false"]),
        ({"chunk_steps": 2.5}, ["'chunk_steps'", "int"]),
    ],
)
def test_bad_input_is_named(over, words):
    with pytest.raises(ConfigError) as e:
        scenes.build("still-water", over)
    for w in words:
        assert w in str(e.value)


def test_unknown_scene():
    with pytest.raises(ConfigError, match="unknown scene 'lake'"):
        scenes.build("lake")


def test_unstable_run_stops_and_keeps_its_file(tmp_h5):
    cfg = {"length": 0.3, "h": 0.2, "dx": 0.02, "cfl": 3.0, "allow_unstable_cfl": True, "t_end": 1.0}
    cfg["snapshot_every"] = 0.01
    r = runner.run(scenes.build("still-water", cfg), out=tmp_h5)
    assert r.status == "unstable"
    assert "unstable at t =" in r.failure and "particle" in r.failure
    a = io.read_attrs(tmp_h5)
    assert a["status"] == "unstable" and "unstable at t" in a["failure"]
    d = io.read_diagnostics(tmp_h5)
    assert len(d["t"]) == r.steps and np.all(np.isfinite(d["kinetic_energy"]))
    snaps = io.read_snapshots(tmp_h5)
    assert len(snaps) >= 2 and np.all(np.isfinite(snaps[-1]["x"]))


def test_file_layout(tmp_h5):
    cfg = {"length": 0.3, "h": 0.2, "dx": 0.025, "t_end": 0.02, "snapshot_every": 0.01}
    s = scenes.build("still-water", cfg)
    r = runner.run(s, out=tmp_h5)
    with h5py.File(tmp_h5) as f:
        for k in ("scene", "config", "jsph_version", "jax_version", "dtype", "dx", "dt", "c0", "n_particles"):
            assert k in f.attrs
        assert f.attrs["status"] == "completed" and f.attrs["wall_time_s"] > 0
        for k in ("t", "mass", "kinetic_energy", "potential_energy", "max_speed", "min_rho", "max_rho"):
            assert f["diagnostics"][k].shape == (r.steps,)
        snap = f["snapshots"]["000000"]
        n = s.model.n_fluid
        assert snap["x"].shape == (n, 2) and snap["u"].shape == (n, 2) and snap["rho"].shape == (n,)
        assert snap["p"].shape == (n,) and snap.attrs["t"] == 0.0
    assert io.read_attrs(tmp_h5)["config"]["dx"] == 0.025
