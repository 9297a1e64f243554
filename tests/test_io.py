"""jsph.io: a run file's layout written and read back, its provenance, and the one-line
errors of a file that is not a run file."""

import json

import h5py
import numpy as np
import pytest

from jsph import io, runner, scenes
from jsph.cli import main
from jsph.config import ConfigError


def test_run_file_round_trip(tmp_path):
    path = str(tmp_path / "r.h5")
    with io.RunFile(path, {"scene": "still-water", "config": {"dx": 0.1}, "dx": 0.1}) as f:
        values = {"t": np.array([0.0, 0.1])} | {n: np.array([1.0, 2.0]) for n in io.NAMES}
        f.append_diagnostics(values)
        f.append_diagnostics({k: v + 10 for k, v in values.items()})
        f.snapshot(0.1, np.ones((3, 2)), np.zeros((3, 2)), np.full(3, 1000.0), np.zeros(3))
        f.set_attrs(status="completed")
        with pytest.raises(ValueError, match="status"):
            f.set_attrs(status="done")
    a = io.read_attrs(path)
    assert a["scene"] == "still-water" and a["config"] == {"dx": 0.1} and a["status"] == "completed"
    made = json.loads(a["provenance"])
    assert {"commit", "dirty", "jsph", "jax", "jaxlib", "command", "date", "device"} <= set(made)
    d = io.read_diagnostics(path)
    np.testing.assert_array_equal(d["t"], [0.0, 0.1, 10.0, 10.1])
    (snap,) = io.read_snapshots(path)
    assert snap["t"] == 0.1 and snap["x"].shape == (3, 2)
    io.check_run_file(path, "jsph plot")  # a run file passes


def test_a_file_that_is_not_a_run_file_gets_one_line(tmp_path, capsys):
    text = tmp_path / "notes.h5"
    text.write_text("not hdf5")
    with pytest.raises(ConfigError, match="not an HDF5 file"):
        io.check_run_file(str(text), "jsph plot")
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.arange(3)
    with pytest.raises(ConfigError, match="not a jsph run file"):
        io.check_run_file(str(other), "--resume")
    with pytest.raises(ConfigError, match="no such file"):
        io.check_run_file(str(tmp_path / "missing.h5"), "jsph plot")
    assert main(["plot", str(text)]) == 2
    assert main(["run", "--resume", str(other)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "Traceback" not in "".join(err)
    assert "not an HDF5 file" in err[0] and "not a jsph run file" in err[1]


def test_file_layout(tmp_h5):
    cfg = {"length": 0.3, "h": 0.2, "dx": 0.025, "t_end": 0.02, "snapshot_every": 0.01}
    s = scenes.build("still-water", cfg)
    r = runner.run(s, out=tmp_h5)
    with h5py.File(tmp_h5) as f:
        for k in (
            "scene",
            "config",
            "jsph_version",
            "jax_version",
            "provenance",
            "dtype",
            "dx",
            "dt",
            "c0",
            "n_particles",
        ):
            assert k in f.attrs
        assert f.attrs["status"] == "completed" and f.attrs["wall_time_s"] > 0
        for k in ("t", "mass", "kinetic_energy", "potential_energy", "max_speed", "min_rho", "max_rho"):
            assert f["diagnostics"][k].shape == (r.steps,)
        snap = f["snapshots"]["000000"]
        n = s.model.n_fluid
        assert snap["x"].shape == (n, 2) and snap["u"].shape == (n, 2) and snap["rho"].shape == (n,)
        assert snap["p"].shape == (n,) and snap.attrs["t"] == 0.0
    assert io.read_attrs(tmp_h5)["config"]["dx"] == 0.025


def test_snapshots_start_at_snapshot_start_and_follow_every_snapshot_every(tmp_h5):
    """Close snapshots about one moment only: the initial one, then from ``snapshot_start``
    every ``snapshot_every``, and the last step's."""
    cfg = {"length": 0.3, "h": 0.2, "dx": 0.025, "t_end": 0.02, "snapshot_every": 0.004, "snapshot_start": 0.012}
    s = scenes.build("still-water", cfg)
    runner.run(s, out=tmp_h5)
    with h5py.File(tmp_h5) as f:
        times = sorted(float(g.attrs["t"]) for g in f["snapshots"].values())
    dt = s.dt
    expected = [0.0] + [k * dt for k in range(int(round(0.012 / dt)), int(round(0.02 / dt)), int(round(0.004 / dt)))]
    expected.append(int(round(0.02 / dt)) * dt)
    np.testing.assert_allclose(times, sorted(set(np.round(expected, 12))), atol=1e-9)
    assert times[1] == pytest.approx(0.012, abs=dt)
