import numpy as np
from helpers import allocate, perturbed_tank

from jsph import runner, scenes
from jsph.neighbours import pairs_of


def test_list_holds_every_pair_within_the_cut_off():
    s = perturbed_tank("dense")
    m = s.model
    nbrs = allocate(s)
    from jsph.solver import point_positions

    x = np.asarray(point_positions(m, 0.0, s.state.x, s.params))
    n, g = m.n_fluid, m.n_ghosts
    pairs = pairs_of(m.neighbours, nbrs.idx, 0, n, n + g)
    got = {(int(i), int(j)) for i, j, k in zip(np.ravel(pairs.i), np.ravel(pairs.j), np.ravel(pairs.mask)) if k}
    cut = m.neighbours.cutoff
    d = np.linalg.norm(x[:n, None, :] - x[None, : n + g, :], axis=-1)
    want = {(i, j) for i, j in zip(*np.nonzero(d < cut)) if i != j}
    assert want <= got


def test_overflow_is_redone_and_gives_the_same_answer():
    base = {"dtype": "float64", "length": 0.3, "h": 0.2, "dx": 0.025, "t_end": 0.05, "snapshot_every": 0.025}
    ref = runner.run(scenes.build("still-water", base))
    tiny = runner.run(scenes.build("still-water", {**base, "capacity_multiplier": 0.3}))
    assert ref.redone_chunks == 0
    assert tiny.redone_chunks >= 1
    assert tiny.capacity >= ref.capacity * 0.8
    assert tiny.status == ref.status == "completed"
    # the same pairs summed in another slot order: equal to round-off
    np.testing.assert_allclose(np.asarray(tiny.state.x), np.asarray(ref.state.x), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(np.asarray(tiny.state.rho), np.asarray(ref.state.rho), rtol=1e-12)
