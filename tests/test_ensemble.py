"""Ensembles over processes: the members' records do not depend on how many processes ran them."""

import json
import os
import socket
import subprocess
import sys

import h5py
import numpy as np
import pytest

from jsph import ensemble
from jsph.config import ConfigError

# a dam break on a wall, coarse and short: two members, a few dozen steps each
ARGS = ["ensemble", "dam-break-wall", "--twins", "2", "--dx", "0.06", "--t-end", "0.06", "--snapshot-every", "0.03"]
CONFIG = {"dx": 0.06, "t_end": 0.06, "snapshot_every": 0.03}  # the same, as the command line reads it


def test_twins_and_sweeps_are_the_members_asked_for():
    members = ensemble.twins({"dx": 0.01}, 3)
    assert members[0] == {"dx": 0.01}
    assert [m["rho0"] for m in members[1:]] == [1000.0 * (1 + 1e-6), 1000.0 * (1 + 2e-6)]
    assert [m["a"] for m in ensemble.sweep({"h": 0.1}, "a", [0.02, 0.03])] == [0.02, 0.03]
    with pytest.raises(ConfigError, match="--twins 0"):
        ensemble.twins({}, 0)
    spread = ensemble.spread([{"maxima": {"force": {"max": v, "t": 0.0}}} for v in (1.0, 2.0, 3.0)])
    assert spread["force"] == {"mean": 2.0, "sd": 1.0, "min": 1.0, "max": 3.0, "members": 3}
    a = {"t": np.arange(3.0), "force": np.ones(3)}
    assert ensemble.digest(a) == ensemble.digest(dict(a)) != ensemble.digest({**a, "force": np.zeros(3)})


def test_each_dry_probes_impact_is_read_and_spread_over_the_members():
    """Two members' probe records, 0.1 ms apart: P1 dry, then a spike of 200 mbar for 1 ms and
    a plateau of 50 mbar; P2 under still water from the start (no impact: left out); P3 never
    wetted (its readings None). The readings are :func:`jsph.analysis.impact_pressure`'s, their
    spread over the members :func:`jsph.analysis.spread`'s, and the command line prints them."""
    from jsph import analysis, cli

    t = np.arange(0.0, 0.2, 1e-4)

    def record(t_wet, peak):
        p1 = np.where(t >= t_wet, 5000.0, 0.0) + np.where((t >= t_wet) & (t < t_wet + 1e-3), peak - 5000.0, 0.0)
        return np.stack([p1, np.full_like(t, 3000.0), np.zeros_like(t)], axis=1)

    members = []
    for t_wet, peak in ((0.05, 20000.0), (0.06, 30000.0)):
        found = analysis.impacts(t, record(t_wet, peak), ("P1", "P2", "P3"))
        assert set(found) == {"P1", "P3"} and all(v is None for v in found["P3"].values())
        direct = analysis.impact_pressure(t, record(t_wet, peak)[:, 0])
        assert found["P1"] == pytest.approx(direct)
        assert found["P1"]["first_peak"] == peak and found["P1"]["plateau"] == 5000.0
        assert found["P1"]["t_impact"] == pytest.approx(t_wet, abs=1e-9)
        members.append({"impacts": {f"probes/{k}": v for k, v in found.items()}})
    # a member's summary reads them from its run's records, both readings of the probes
    from types import SimpleNamespace
    from typing import NamedTuple

    class State(NamedTuple):
        x: np.ndarray

    obs = {"t": t, "probes": record(0.05, 20000.0), "reaction_probes": record(0.05, 25000.0)}
    res = SimpleNamespace(observables=obs, diagnostics={}, state=State(np.zeros(2)), status="completed", t=0.2,
                          steps=len(t), wall_time_s=1.0)  # fmt: skip
    got = ensemble.summary(0, {}, res, "member_000.h5", probes=("P1", "P2", "P3"))["impacts"]
    assert sorted(got) == ["probes/P1", "probes/P3", "reaction_probes/P1", "reaction_probes/P3"]
    assert got["probes/P1"] == members[0]["impacts"]["probes/P1"] and got["reaction_probes/P1"]["first_peak"] == 25000.0
    spread = ensemble.impact_spread(members)
    assert spread["probes/P1"]["first_peak"] == analysis.spread([20000.0, 30000.0])
    assert spread["probes/P3"]["first_peak"]["n"] == 0
    assert cli._impact_line(spread["probes/P1"]).startswith("first peak 250 ± 70.7 mbar, plateau 50 ± 0 mbar")
    assert cli._impact_line(spread["probes/P3"]) == "not wetted in any member"


def test_a_sweep_reads_its_values_as_set_does(tmp_path, monkeypatch):
    from jsph import cli

    seen = {}

    def run(scene, configs, out_dir, progress, resume=False):  # the members, not their runs
        seen["configs"] = configs
        return {"processes": 1, "spread": {}, "members": []}

    monkeypatch.setattr(ensemble, "run", run)
    assert cli.main(["ensemble", "soliton", "--sweep", "a=0.02,0.03", "--out-dir", str(tmp_path)]) == 0
    assert [c["a"] for c in seen["configs"]] == [0.02, 0.03]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_processes_give_the_records_of_one(tmp_path):
    """The twins run as one process, and as two processes joined by jax.distributed (member k
    in process k mod 2, the summaries all-gathered over Gloo): the same records, bit for bit;
    and the single process's ensemble run again with ``--resume`` reads them back."""
    env = {**os.environ, "JSPH_CPU_DEVICES": "1", "JAX_PLATFORMS": "cpu"}
    cmd = [sys.executable, "-m", "jsph.cli", *ARGS]
    one, two = tmp_path / "one", tmp_path / "two"
    port = _free_port()
    procs = [
        subprocess.Popen(
            [
                *cmd,
                "--out-dir",
                str(two),
                "--processes",
                "2",
                "--process-id",
                str(i),
                "--coordinator",
                f"127.0.0.1:{port}",
            ],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for i in (0, 1)
    ]
    outs = [p.communicate(timeout=600)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], "\n".join(o[-2000:] for o in outs)
    single = subprocess.run([*cmd, "--out-dir", str(one)], env=env, capture_output=True, text=True, timeout=600)
    assert single.returncode == 0, single.stdout[-2000:] + single.stderr[-2000:]
    rec1, rec2 = (json.loads((d / "ensemble.json").read_text()) for d in (one, two))
    assert rec2["processes"] == 2 and rec1["processes"] == 1
    assert [m["member"] for m in rec2["members"]] == [0, 1]
    assert [m["varied"] for m in rec2["members"]] == [{}, {"rho0": 1000.0 * (1 + 1e-6)}]
    assert all(m["status"] == "completed" and m["steps"] > 10 for m in rec2["members"])
    assert [m["digest"] for m in rec1["members"]] == [m["digest"] for m in rec2["members"]]
    assert rec1["spread"] == rec2["spread"]
    # resumed, the finished members are read back from their files, with the digests they had
    # (in this process: the members the command line made, run by the function it calls)
    configs = ensemble.twins(CONFIG, 2)
    ensemble.run("dam-break-wall", configs, str(one), resume=True)
    rec3 = json.loads((one / "ensemble.json").read_text())
    assert [m["run"] for m in rec1["members"]] == ["ran", "ran"]
    assert [m["run"] for m in rec3["members"]] == ["read", "read"]
    assert [m["digest"] for m in rec3["members"]] == [m["digest"] for m in rec1["members"]]
    assert [m["wall_time_s"] for m in rec3["members"]] == [m["wall_time_s"] for m in rec1["members"]]
    # the twins are two runs (their ρ0 differs), and each member's file holds its records
    assert rec2["members"][0]["digest"] != rec2["members"][1]["digest"]
    for k in (0, 1):
        with h5py.File(one / f"member_{k:03d}.h5") as a, h5py.File(two / f"member_{k:03d}.h5") as b:
            np.testing.assert_array_equal(a["wall/force"][()], b["wall/force"][()])
            np.testing.assert_array_equal(a["probes/P1/p"][()], b["probes/P1/p"][()])


def test_a_resumed_ensemble_continues_an_interrupted_member_and_refuses_another_configuration(tmp_path):
    """``resume``: a member interrupted after its first chunk goes on from its checkpoint to the
    run's end, its maxima those of the uninterrupted run to float32 round-off; a file of another
    configuration is refused, naming the key, and left as it was. (A member read back whole:
    :func:`test_two_processes_give_the_records_of_one`.)"""
    from jsph import runner, scenes

    configs = ensemble.twins(CONFIG, 2)
    whole = ensemble.run("dam-break-wall", configs[:1], str(tmp_path / "whole"))
    part = tmp_path / "part"
    part.mkdir()

    def stop(t, step, n, sps):  # Ctrl-C after the first chunk (to the first snapshot)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        runner.run(scenes.build("dam-break-wall", configs[0]), out=str(part / "member_000.h5"), progress=stop)
    resumed = ensemble.run("dam-break-wall", configs[:1], str(part), resume=True)
    a, b = whole["members"][0], resumed["members"][0]
    assert a["run"] == "ran" and b["run"] == "continued"
    assert b["status"] == "completed" and b["steps"] == a["steps"]
    for label, m in a["maxima"].items():
        assert b["maxima"][label]["max"] == pytest.approx(m["max"], rel=1e-4, abs=1e-3), label

    before = (part / "member_000.h5").read_bytes()  # member 0 of an ensemble whose first member has ρ0 changed
    with pytest.raises(ConfigError, match=r"--resume: .*member_000.h5 holds a run of another configuration \(rho0"):
        ensemble.run("dam-break-wall", configs[1:], str(part), resume=True)
    assert (part / "member_000.h5").read_bytes() == before
