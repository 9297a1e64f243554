"""The benchmark harness returns its contract's keys with sane figures (tiny sizes)."""

import math

import numpy as np
import pytest

from jsph import bench


def _check(rec):
    for key in bench.KEYS:
        assert key in rec, key
    assert rec["s_per_step"] > 0 and rec["compile_s"] >= 0
    assert math.isclose(rec["particle_steps_per_s"], rec["n_particles"] / rec["s_per_step"], rel_tol=1e-9)
    assert not rec["overflowed"]


@pytest.mark.slow  # the dam break's timed run below checks the same keys in the default suite
def test_block_and_its_jax_md_reference_report_every_key():
    ours = bench.measure("block", 400, None, 2, "cells")
    ref = bench.reference_block(400, 2)
    _check(ours)
    _check(ref)
    assert ours["n_particles"] == ref["n_particles"] == 400
    # both count the ordered pairs inside cutoff + skin = (3 · 1.33 + 0.5) δx: the reference
    # exactly the lattice's (brute force), jsph's those and the walls' ghosts as senders
    lattice = np.stack(np.meshgrid(np.arange(20), np.arange(20), indexing="ij"), -1).reshape(-1, 2)
    d = np.linalg.norm(lattice[:, None, :] - lattice[None, :, :], axis=-1)
    brute = int(np.sum((d > 0) & (d < 3 * 1.33 + 0.5)))
    pairs_ref = ref["pair_interactions_per_s"] * ref["s_per_step"] / 4
    pairs_ours = ours["pair_interactions_per_s"] * ours["s_per_step"] / 4
    assert round(pairs_ref) == brute
    assert pairs_ours > brute


def test_a_timed_run_counts_the_rebuilds_it_did():
    rec = bench.measure("dam-break", None, 0.1, 25, "cells", sim_time=0.2)
    _check(rec)
    assert rec["sim_time"] == 0.2
    steps = round(0.2 / (rec["s_per_step"] / rec["wall_s_per_sim_s"]))
    assert math.isclose(rec["rebuild_every"], steps / rec["rebuilds"], rel_tol=1e-9)
    # the column's top corner falls and its foot runs out: by 0.2 s the fastest particle has
    # moved ≥ 0.1 m, four half-skins (δx/4 = 0.025 m), so the list was rebuilt at least 4 times
    assert 4 <= rec["rebuilds"] <= steps


def test_the_soliton_run_reports_its_crest_and_celerity():
    """Read off records of an exact sech² crest travelling at √(g(h + a)): crest 1.000 a at
    2 m and no celerity error; a gauge the crest has not reached by the end is left out."""
    from types import SimpleNamespace

    from jsph import wavemaker as wm

    a, h = 0.025, 0.1
    setup = SimpleNamespace(config=SimpleNamespace(a=a, h=h, length=5.0, soliton_width="kdv"))
    c = float(wm.solitary_celerity(a, h))
    kc = math.sqrt(3 * a / (4 * h**3)) * c
    t = np.arange(0.0, 3.5, 2e-3)
    arrive = [wm.goring_crest_time(x, a, h) for x in bench.SOLITON_GAUGES]
    eta = np.stack([a / np.cosh(kc * (t - ta)) ** 2 for ta in arrive], axis=1)
    got = bench.soliton_accuracy(setup, [(t[:900], eta[:900]), (t[900:], eta[900:])])
    assert abs(got["crest_2m_over_a"] - 1.0) < 1e-3
    assert abs(got["celerity_error"]) < 1e-3
    assert got["celerity_gauges_m"] == list(bench.SOLITON_GAUGES)
    early = bench.soliton_accuracy(setup, [(t[t < 2.0], eta[t < 2.0])])
    assert early["crest_2m_over_a"] is None and 2.0 not in early["celerity_gauges_m"]


def test_a_case_with_a_bad_spacing_says_why_in_one_line(capsys):
    """The soliton flume (h = 0.1 m) at dx = 0.02 m has 5 particles over the depth: the
    case's subprocess fails, and the table names the key and its limit, no traceback."""
    assert bench.main(["soliton"], dx=0.02, steps=1, formats=("cells",)) == []
    out = capsys.readouterr().out
    assert "soliton cells N=None: failed: config key 'dx' = 0.02: needs at least 8 particles" in out
    assert "Traceback" not in out
