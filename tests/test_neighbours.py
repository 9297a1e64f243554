import numpy as np
import pytest
from helpers import allocate, perturbed_tank

from jsph import runner, scenes
from jsph.neighbours import pairs_of


@pytest.mark.parametrize("fmt", ["cells", "dense"])
def test_list_holds_every_pair_within_the_cut_off(fmt):
    s = perturbed_tank(fmt)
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
    # mirror rows (their own, narrower table in the cell list) hold every fluid sender within the cut-off
    pairs = pairs_of(m.neighbours, nbrs.idx, n + g, n + 2 * g, n)
    got = {(int(i), int(j)) for i, j, k in zip(np.ravel(pairs.i), np.ravel(pairs.j), np.ravel(pairs.mask)) if k}
    d = np.linalg.norm(x[n + g :, None, :] - x[None, :n, :], axis=-1)
    want = {(i + n + g, j) for i, j in zip(*np.nonzero(d < cut))}
    assert want and want <= got


def test_overflow_is_redone_and_gives_the_same_answer():
    base = {"dtype": "float64", "length": 0.3, "h": 0.2, "dx": 0.025, "t_end": 0.05, "snapshot_every": 0.025}
    ref = runner.run(scenes.build("still-water", base))
    tiny = runner.run(scenes.build("still-water", {**base, "capacity_multiplier": 0.7}))
    assert ref.redone_chunks == 0
    assert tiny.redone_chunks >= 1
    assert tiny.capacity >= ref.capacity * 0.8
    assert tiny.status == ref.status == "completed"
    # the same pairs summed in another slot order: equal to round-off
    np.testing.assert_allclose(np.asarray(tiny.state.x), np.asarray(ref.state.x), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(np.asarray(tiny.state.rho), np.asarray(ref.state.rho), rtol=1e-12)


def test_cell_list_rebuilds_past_half_the_skin_and_flags_overflow():
    s = perturbed_tank("cells")
    m = s.model
    nbrs = allocate(s)
    from jsph.neighbours import to_box, update
    from jsph.solver import point_positions

    x = to_box(m.neighbours, point_positions(m, 0.0, s.state.x, s.params))
    small = x.at[0, 0].add(0.4 * m.neighbours.skin)  # under half the skin: the list is kept
    assert np.array_equal(np.asarray(update(nbrs, small).reference_position), np.asarray(x))
    big = x.at[0, 0].add(0.6 * m.neighbours.skin)  # past it: rebuilt from the new positions
    assert np.array_equal(np.asarray(update(nbrs, big).reference_position), np.asarray(big))
    assert not bool(update(nbrs, big).did_buffer_overflow)
    # every fluid particle on one spot: that row has more senders than its capacity
    assert m.n_fluid > nbrs.spec.capacity
    crowd = big.at[: m.n_fluid].set(big[0])
    assert bool(update(nbrs, crowd).did_buffer_overflow)
