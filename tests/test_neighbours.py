import jax.numpy as jnp
import numpy as np
import pytest
from helpers import allocate, perturbed_tank

from jsph import scenes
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


def test_displacement_spread_bounds_every_relative_displacement():
    """The bound is at least the largest |d_i - d_j| (brute force) and at most the smaller of
    2 max |d_i| and that largest one over cos(π/16): random sets, a translation, one point."""
    from jsph.neighbours import displacement_spread

    rng = np.random.default_rng(0)
    for scale in (rng.normal(size=(300, 2)), rng.normal(size=(300, 2)) * [1.0, 0.05] + [3.0, -2.0]):
        d = jnp.asarray(scale, jnp.float32)
        largest = np.max(np.linalg.norm(scale[:, None] - scale[None], axis=-1))
        bound = float(displacement_spread(d))
        upper = min(2 * np.max(np.linalg.norm(scale, axis=-1)), largest / np.cos(np.pi / 16))
        assert largest * (1 - 1e-6) <= bound <= upper * (1 + 1e-6)
    assert float(displacement_spread(jnp.ones((50, 2)))) == 0.0  # a translation: nothing nears anything
    one = jnp.zeros((50, 2)).at[7].set(jnp.asarray([0.3, 0.4]))
    assert float(displacement_spread(one)) == pytest.approx(0.5, rel=0.02)  # one point alone: its own move


def test_cell_list_rebuilds_once_a_pair_may_have_come_within_the_cut_off_and_flags_overflow():
    """A point moved alone by 0.9 of the skin, or every point by three skins together, keeps
    the list, and it still holds every pair within the cut-off; 1.1 skins alone rebuild it."""
    s = perturbed_tank("cells")
    m = s.model
    nbrs = allocate(s)
    from jsph.neighbours import to_box, update
    from jsph.solver import point_positions

    skin, cut, n, g = m.neighbours.skin, m.neighbours.cutoff, m.n_fluid, m.n_ghosts
    x = to_box(m.neighbours, point_positions(m, 0.0, s.state.x, s.params))
    centre = int(np.argmin(np.linalg.norm(np.asarray(x[:n]) - np.asarray(x[:n]).mean(0), axis=-1)))
    for moved in (x.at[centre, 0].add(0.9 * skin), x + 3.0 * skin):
        kept = update(nbrs, moved)
        assert np.array_equal(np.asarray(kept.reference_position), np.asarray(x))
        pairs = pairs_of(m.neighbours, kept.idx, 0, n, n + g)
        got = {(int(i), int(j)) for i, j, k in zip(np.ravel(pairs.i), np.ravel(pairs.j), np.ravel(pairs.mask)) if k}
        y = np.asarray(moved)
        d = np.linalg.norm(y[:n, None, :] - y[None, : n + g, :], axis=-1)
        want = {(i, j) for i, j in zip(*np.nonzero(d < cut)) if i != j}
        assert want <= got
    big = x.at[centre, 0].add(1.1 * skin)  # past a skin: rebuilt from the new positions
    assert np.array_equal(np.asarray(update(nbrs, big).reference_position), np.asarray(big))
    assert not bool(update(nbrs, big).did_buffer_overflow)
    # every fluid particle on one spot: that row has more senders than its capacity
    assert m.n_fluid > nbrs.spec.capacity
    crowd = big.at[: m.n_fluid].set(big[0])
    assert bool(update(nbrs, crowd).did_buffer_overflow)


def test_cell_list_puts_the_mirror_points_with_fluid_in_reach_first():
    s = scenes.build("dam-break", {"dx": 0.1, "dtype": "float64"})
    m = s.model
    nbrs = allocate(s)
    from jsph.neighbours import to_box, update
    from jsph.solver import point_positions

    x = np.asarray(point_positions(m, 0.0, s.state.x, s.params))
    n, g = m.n_fluid, m.n_ghosts
    rows, wet = np.asarray(nbrs.idx.mirror_rows), int(nbrs.idx.mirror_wet)
    assert sorted(rows.tolist()) == list(range(g))
    assert 0 < wet < g / 2  # the walls above and beside the column are dry
    d = np.linalg.norm(x[n + g :, None, :] - x[None, :n, :], axis=-1)
    assert set(np.nonzero((d < m.neighbours.cutoff).any(axis=1))[0].tolist()) <= set(rows[:wet].tolist())
    pairs = pairs_of(m.neighbours, nbrs.idx, n + g, n + 2 * g, n)
    got = {(int(i), int(j)) for i, j, k in zip(np.ravel(pairs.i), np.ravel(pairs.j), np.ravel(pairs.mask)) if k}
    assert {(i + n + g, j) for i, j in zip(*np.nonzero(d < m.neighbours.cutoff))} <= got
    assert not np.any(np.asarray(pairs.mask)[wet:])
    # the column spread over the whole bottom wets more of them
    xb = np.array(to_box(m.neighbours, x))
    lo = xb[:n].min(axis=0, keepdims=True)
    xb[:n] = lo + (xb[:n] - lo) * np.array([[3.9, 1 / 3.9]])
    assert int(update(nbrs, jnp.asarray(xb)).idx.mirror_wet) > 1.25 * wet


def test_pair_sum_over_the_used_rows_only(monkeypatch):
    """A table whose rows past `used` are empty sums the same over a few static row counts
    (blocks of one row at least here; a table of fewer than 2 MIN_BLOCK_ROWS rows is summed whole)."""
    import jax

    from jsph import pairs as pairs_module
    from jsph.kernels import truncated_gaussian
    from jsph.pairs import pair_sum, sorted_pairs

    monkeypatch.setattr(pairs_module, "MIN_BLOCK_ROWS", 1)

    rng = np.random.default_rng(1)
    n_rows, n_send, k = 10, 30, 6
    senders = {"x": jnp.asarray(rng.uniform(0, 1, n_send)), "y": jnp.asarray(rng.uniform(0, 1, n_send))}
    receivers = {"x": jnp.asarray(rng.uniform(0, 1, n_rows)), "y": jnp.asarray(rng.uniform(0, 1, n_rows))}
    table = rng.integers(0, n_send, (n_rows, k))
    kernel = truncated_gaussian()
    for used in (0, 1, 3, 7, 10):
        t = np.where(np.arange(n_rows)[:, None] < used, table, n_send)
        pairs = sorted_pairs(jnp.asarray(t), jnp.arange(n_rows), None, 0, n_send)
        want = pair_sum(pairs, receivers, senders, kernel, 0.5, lambda v: v.w)
        got = jax.jit(lambda u, p=pairs: pair_sum(p._replace(used=u), receivers, senders, kernel, 0.5, lambda v: v.w))(
            jnp.int32(used)
        )
        np.testing.assert_allclose(np.asarray(got), np.asarray(want), rtol=1e-14, atol=0)
        assert np.all(np.asarray(got)[used:] == 0) and (used == 0 or np.any(np.asarray(got)[:used] > 0))


def test_a_run_with_jsphs_own_list_does_not_import_jax_md():
    """jax-md is imported only where one of its lists is asked for (its import takes seconds
    of every process): a run with the default cell list, in a fresh process, has not."""
    import subprocess
    import sys

    code = (
        "import sys; from jsph import runner, scenes; "
        "r = runner.run(scenes.build('still-water', {'dx': 0.0625, 't_end': 0.002})); "
        "print(r.status, 'jax_md' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split()[-2:] == ["completed", "False"], out
