"""jsph.runner: the driver's chunking changes no number, and a run that goes unstable stops
and keeps everything it computed."""

import numpy as np

from jsph import io, runner, scenes


def test_chunk_length_changes_no_number():
    """The same dam break run in chunks of 3 and of 40 steps (the neighbour list rebuilt at
    other steps) ends bit for bit in the same state, with the same diagnostics."""
    cfg = {"dx": 0.1, "t_end": 0.3, "snapshot_every": 0.3, "cfl": 1.0}
    runs = [runner.run(scenes.build("dam-break", {**cfg, "chunk_steps": n})) for n in (3, 40)]
    assert all(r.status == "completed" for r in runs) and runs[0].steps == runs[1].steps > 40
    for name in ("x", "u", "rho"):
        np.testing.assert_array_equal(
            np.asarray(getattr(runs[0].state, name)), np.asarray(getattr(runs[1].state, name))
        )
    np.testing.assert_array_equal(runs[0].diagnostics["kinetic_energy"], runs[1].diagnostics["kinetic_energy"])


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
