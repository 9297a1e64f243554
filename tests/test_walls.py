import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import allocate

from jsph import runner, scenes, solver
from jsph import walls as wl

BOX = (
    wl.wall("bottom", [(0.0, 0.0), (2.0, 0.0)]),
    wl.wall("left", [(0.0, 1.0), (0.0, 0.0)]),
    wl.wall("right", [(2.0, 0.0), (2.0, 1.0)]),
)


def _at_rest(walls, dtype=jnp.float64):
    ws = wl.make_wall_set(walls, [], 0.1)
    zeros = jnp.zeros((len(walls), 2), dtype)
    geo = wl.geometry(ws.boundary, zeros, zeros)
    return ws, wl.WallState(geo, None, None, None, None)


def test_projection_mirrors_across_walls_and_corners():
    ws, st = _at_rest(BOX)
    x = jnp.asarray([[1.0, -0.3], [-0.2, 0.5], [-0.1, -0.2], [2.3, -0.1], [1.0, 0.5]])
    q, outside = wl.nearest(ws.boundary, st.geometry, x)
    np.testing.assert_allclose(q[:4], [[1.0, 0.0], [0.0, 0.5], [0.0, 0.0], [2.0, 0.0]], atol=1e-12)
    assert list(np.asarray(outside)) == [True, True, True, True, False]


def test_projection_onto_an_inclined_beach():
    beach = (wl.wall("bottom", [(0.0, 0.0), (1.0, 0.0)]), wl.wall("beach", [(1.0, 0.0), (5.0, 0.4)]))
    ws, st = _at_rest(beach)
    x = jnp.asarray([[3.0, 0.0]])  # below the beach (y = 0.1 (x - 1) = 0.2 there)
    q = np.asarray(wl.nearest(ws.boundary, st.geometry, x)[0])[0]
    assert abs(q[1] - 0.1 * (q[0] - 1.0)) < 1e-12  # on the beach line
    assert abs(np.dot(q - np.array([3.0, 0.0]), [1.0, 0.1])) < 1e-12  # moved along the normal


def test_a_reflex_corner_projects_onto_its_vertex_and_keeps_the_fluid_above_it_inside():
    """A step up (bed, riser, tread): the tread's edge is a reflex corner of the fluid. A point
    above and right of the edge is fluid; one inside the step is mirrored to the nearest face;
    one below the tread's line left of the riser is fluid (a half-plane model called it solid)."""
    step = (wl.wall("bed", [(0.0, 0.0), (1.0, 0.0), (1.0, 0.2), (2.0, 0.2)]),)
    ws, st = _at_rest(step)
    x = jnp.asarray([[1.05, 0.25], [1.5, 0.15], [1.02, 0.1], [0.5, 0.1], [0.95, 0.25], [1.1, -0.05]])
    q, outside = wl.nearest(ws.boundary, st.geometry, x)
    assert list(np.asarray(outside)) == [False, True, True, False, False, True]
    np.testing.assert_allclose(q[1], [1.5, 0.2], atol=1e-12)  # up to the tread
    np.testing.assert_allclose(q[2], [1.0, 0.1], atol=1e-12)  # back through the riser
    np.testing.assert_allclose(q[4], [1.0, 0.2], atol=1e-12)  # the edge itself
    np.testing.assert_allclose(q[5], [1.0, 0.0], atol=1e-12)  # the step's foot


def test_ghost_lattice_fills_the_band_once():
    dx, depth = 0.1, 0.3
    ((pts, owner),) = wl.ghost_lattice(BOX, dx, depth, (-0.5, -0.5), (2.5, 1.0))
    assert len(np.unique(np.round(pts / dx, 6), axis=0)) == len(pts)
    assert np.all(wl.host_nearest(BOX, pts)[1])
    # bottom: 20 columns x 3 rows; each side wall: 3 columns x 10 rows; each corner: the 8 of
    # the 3 x 3 points at (0.05, 0.15, 0.25) m from both walls that lie within 0.3 m of the corner
    assert len(pts) == 20 * 3 + 2 * 3 * 10 + 2 * 8


def test_ghosts_hold_still_water_exactly():
    s = scenes.build("still-water", {"dtype": "float64", "length": 0.4, "h": 0.3, "dx": 0.025})
    nbrs = allocate(s)
    f, _ = solver.fields(s.model, 0.0, s.state, s.params, nbrs.idx)
    n = s.model.n_fluid
    wet = np.asarray(f.vol[n:]) > 0.99 * s.dx**2
    y_g = np.asarray(f.x[n:, 1])
    assert wet.sum() > 100
    np.testing.assert_allclose(np.asarray(f.p[n:])[wet], 1000.0 * 9.81 * (0.3 - y_g[wet]), rtol=1e-8)
    np.testing.assert_allclose(np.asarray(f.u[n:]), 0.0, atol=1e-12)
    # ghosts above the water are dry and take no part
    assert np.all(np.asarray(f.vol[n:])[y_g > 0.3 + 1.5 * s.dx] == 0.0)


def test_moving_wall_mirrors_normal_velocity_relative_to_the_wall():
    def piston(t, params):
        return jnp.asarray([0.1 * t, 0.0]), jnp.asarray([0.1, 0.0])

    walls = (wl.wall("bottom", [(0.0, 0.0), (3.0, 0.0)]), wl.wall("piston", [(0.0, 1.0), (0.0, 0.0)], piston))
    fixed, ghosts = wl.ghost_lattice(walls, 0.1, 0.3, (-0.35, -0.35), (3.0, 1.0))
    assert set(np.asarray(ghosts[1]).tolist()) == {1} and len(ghosts[0]) == 3 * 10  # 3 columns behind it
    ws = wl.make_wall_set(walls, [ghosts], 0.1)
    st = wl.wall_state(ws, jnp.asarray(1.0), None, jnp.float64)
    np.testing.assert_allclose(st.x_ghost, ghosts[0] + np.array([0.1, 0.0]), atol=1e-12)
    np.testing.assert_allclose(st.x_mirror[:, 0] + st.x_ghost[:, 0], 0.2, atol=1e-12)  # mirrored about x = 0.1
    # a fluid at rest seen from a piston moving at +0.1 m/s: the ghost moves at +0.2 m/s
    u_m = jnp.zeros_like(st.u_wall)
    un = jnp.sum((u_m - st.u_wall) * st.normal, axis=-1, keepdims=True)
    np.testing.assert_allclose(u_m - 2 * un * st.normal, np.tile([0.2, 0.0], (len(ghosts[0]), 1)), atol=1e-12)


def test_reflection_puts_particles_back():
    ws, st = _at_rest(BOX)
    x = jnp.asarray([[1.0, -0.01], [-0.02, -0.03], [1.0, 0.5]])
    u = jnp.asarray([[1.0, -2.0], [-1.0, -1.0], [0.0, -1.0]])
    x2, u2, hit = wl.reflect_into_domain(ws, st, x, u)
    np.testing.assert_allclose(x2, [[1.0, 0.01], [0.02, 0.03], [1.0, 0.5]], atol=1e-12)
    np.testing.assert_allclose(u2, [[1.0, 2.0], [1.0, 1.0], [0.0, -1.0]], atol=1e-12)
    assert list(np.asarray(hit)) == [True, True, False]


def test_contact_force_is_smooth_zero_beyond_its_reach_and_stops_an_approach():
    dx, c0 = 0.02, 10.0
    ws, st = _at_rest(BOX)
    ws = ws._replace(dx=dx)
    a_max = wl.CONTACT_STIFFNESS * c0**2 / dx
    reach = wl.CONTACT_REACH * dx
    # on the lattice (first row dx/2 from each wall), at its reach and beyond: no force
    x = jnp.asarray([[1.0, 0.5 * dx], [reach, 0.3], [1.0, 0.5]])
    np.testing.assert_array_equal(wl.contact_acceleration(ws, st, x, c0), 0.0)
    # closer: along the wall's normal, (1 - d/reach)³ of the maximum
    x = jnp.asarray([[1.0, 0.5 * reach], [2.0 - 0.2 * reach, 0.3]])
    want = [[0.0, a_max / 8], [-a_max * 0.8**3, 0.0]]
    np.testing.assert_allclose(wl.contact_acceleration(ws, st, x, c0), want, rtol=1e-6, atol=1e-9 * a_max)

    def a_of(d):
        return float(wl.contact_acceleration(ws, st, jnp.asarray([[1.0, d]]), c0)[0, 1])

    # C²: its slope vanishes at the reach (a one-sided difference from inside is O(h²))
    h = 1e-3 * reach
    assert abs(a_of(reach - h) - a_of(reach)) / h < 1e-5 * a_max / reach
    # a particle heading into the bottom at 0.07 c0 from the reach turns round before it
    # (the potential A reach/4 = 0.005 c0² stops up to 0.1 c0)
    y, v, dt = reach, -0.07 * c0, 1e-5
    lowest = y
    for _ in range(2000):
        v += dt * a_of(y)
        y += dt * v
        lowest = min(lowest, y)
    assert 0.0 < lowest < reach and v > 0.0


def test_projection_of_a_moved_wall_survives_float32_round_off():
    """A ghost behind a piston that has moved a little mirrors across the piston, not
    through the corner with the bottom (a float32 round-off once sent it there)."""
    walls = (wl.wall("bottom", [(0.0, 0.0), (3.0, 0.0)]), wl.wall("piston", [(0.0, 1.0), (0.0, 0.0)], lambda t, p: 0))
    ws = wl.make_wall_set(walls, [], 0.01)
    offsets = jnp.asarray([[0.0, 0.0], [3.0713865e-05, 0.0]], jnp.float32)
    geo = wl.geometry(ws.boundary, offsets, jnp.zeros_like(offsets))
    x = jnp.asarray([[-0.105 + 3.0713865e-05, 0.015], [-0.015 + 3.0713865e-05, 0.255]], jnp.float32)
    proj, _ = wl.nearest(ws.boundary, geo, x)
    np.testing.assert_allclose(np.asarray(proj), [[3.0713865e-05, 0.015], [3.0713865e-05, 0.255]], atol=1e-7)


def test_corner_of_a_moving_piston_slides_with_it():
    points = jnp.asarray([[0.0, 0.0], [0.05, 0.0]])
    normals = jnp.asarray([[0.0, 1.0], [1.0, 0.0]])
    velocity = jnp.asarray([[0.0, 0.0], [0.2, 0.0]])
    proj = jnp.asarray([[0.05, 0.0], [0.3, 0.0], [0.05, 0.07]])  # the corner, the bottom, the piston
    owner = jnp.asarray([[0.0, 0.0], [0.0, 0.0], [0.2, 0.0]])
    v = wl.mirror_velocity(points, normals, velocity, proj, owner, 0.01)
    np.testing.assert_allclose(np.asarray(v[0]), [0.2, 0.0], atol=1e-3 * 0.2)
    np.testing.assert_allclose(np.asarray(v[1]), [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.asarray(v[2]), [0.2, 0.0], atol=1e-12)


@pytest.mark.parametrize("scene", ["still-water", "soliton"])
def test_ghosts_mirror_the_fluid_when_the_walls_are_not_a_whole_number_of_dx_apart(scene):
    # 0.49 m / 0.03 m = 16.3 cells and 0.29 m / 0.03 m = 9.7 rows: the fluid's lattice is
    # stretched to whole cells, and the ghosts behind each wall must be its mirror image
    extra = {"gauges": [0.2], "probes": []} if scene == "soliton" else {}
    s = scenes.build(scene, {"dtype": "float64", "length": 0.49, "h": 0.29, "dx": 0.03, **extra})
    x = np.asarray(s.state.x)
    g = np.asarray(s.model.walls.ghost_base)
    for axis, at in ((0, 0.0), (0, 0.49), (1, 0.0)):
        other = 1 - axis
        behind = (np.abs(g[:, axis] - at) < 0.05) & (g[:, other] > 0.0) & (g[:, other] < (0.49 if axis else 0.29))
        behind &= (g[:, axis] - at) * (1.0 if at > 0.0 else -1.0) > 0.0
        mirror = g[behind].copy()
        mirror[:, axis] = 2.0 * at - mirror[:, axis]
        gap = np.min(np.linalg.norm(mirror[:, None, :] - x[None, :, :], axis=-1), axis=1)
        assert behind.sum() >= 8 and np.max(gap) < 1e-9, (axis, at)
    assert abs(s.model.walls.dx**2 - s.params.mass[0] / s.state.rho[0]) < 1e-12  # a ghost's volume is the cell's


def test_still_flume_stays_still_when_its_length_is_not_a_whole_number_of_dx():
    # the soliton flume at rest (a → 0), 2 m / 0.012 m = 166.7 cells: with the ghost lattice
    # not aligned with the end wall, the fluid there circulated at 0.17 m/s within 0.9 s (this
    # 0.994 m flume: 0.083 m/s at 0.5 s); the bound is test_still_water's float64 one
    cfg = {"dx": 0.012, "length": 0.994, "h": 0.097, "a": 1e-6, "cfl": 1.0, "dtype": "float64"}
    s = scenes.build("soliton", {**cfg, "gauges": [0.5], "probes": [], "t_end": 0.5, "snapshot_every": 0.5})
    r = runner.run(s)
    assert r.status == "completed"
    x0, x1 = np.asarray(s.state.x), np.asarray(r.state.x)
    near_end = x0[:, 0] > 0.994 - 0.1
    below_surface = x0[:, 1] < 0.097 - 0.02  # the surface corner's ghosts fade (see walls.ghost_values)
    speed = np.linalg.norm(np.asarray(r.state.u), axis=1)
    assert np.max(speed[near_end & below_surface]) < 0.01 * np.sqrt(9.81 * 0.097)
    # the lattice settles by a fraction of a cell (1.2 mm here); a circulation carries particles cells away
    assert np.max(np.linalg.norm(x1 - x0, axis=1)[near_end & below_surface]) < 0.25 * 0.012


def test_the_fixed_walls_ghosts_stay_put_whichever_wall_is_listed_first():
    """The composite beach lists its piston first. With the piston pushed 0.158 m in (its
    recorded stroke at t = 3.3 s), only the ghosts that move with it move: every ghost of the
    bed and the end wall stays where it was, with no wall velocity (they moved with the
    piston, and had its velocity where their foot was off a line by round-off, when the fixed
    walls' ghosts were owned by wall 0)."""
    s = scenes.build("composite-beach", {"dx": 0.0272})
    ws = s.model.walls
    assert ws.walls[0].motion is not None and ws.walls[wl.fixed_owner(ws.walls)].motion is None
    rest = wl.wall_state(ws, jnp.asarray(0.0), s.params.walls, jnp.float32)
    moved = wl.wall_state(ws, jnp.asarray(3.3), s.params.walls, jnp.float32)
    offset, _ = wl.wall_motion(ws.walls, jnp.asarray(3.3), s.params.walls, jnp.float32)
    assert float(offset[0, 0]) > 0.15
    fixed = np.array([ws.walls[o].motion is None for o in ws.ghost_owner])
    assert fixed.sum() > 0.9 * len(fixed)
    np.testing.assert_array_equal(np.asarray(moved.x_ghost)[fixed], np.asarray(rest.x_ghost)[fixed])
    far = np.asarray(rest.x_ghost)[:, 0] > 1.0  # beyond the piston's stroke and reach
    np.testing.assert_array_equal(np.asarray(moved.x_mirror)[far], np.asarray(rest.x_mirror)[far])
    assert float(np.abs(np.asarray(moved.u_wall)[far]).max()) == 0.0


def test_walls_at_rest_are_computed_once_and_equal_their_moving_computation():
    """Where no wall moves (the dam break) the wall state is computed once, in float64, and
    each time's is that one: it equals the time-dependent computation at any time to float64
    round-off, and in float32 to its round-off over the ghost-to-mirror distance (the
    normal of a ghost δx/2 from the wall carries 10⁻⁷ m / 10⁻² m there). A scene with a
    piston has none and computes its walls at each time."""
    s = scenes.build("dam-break", {"dx": 0.05})
    ws = s.model.walls
    assert ws.at_rest is not None
    for t, dtype in ((0.0, jnp.float64), (0.37, jnp.float64), (0.37, jnp.float32)):
        once = wl.wall_state(ws, t, s.params.walls, dtype)
        moving = jax.jit(lambda tt, d=dtype: wl._wall_state_at(ws, tt, s.params.walls, d))(jnp.asarray(t, dtype))
        tol = 1e-12 if dtype == jnp.float64 else 2e-5
        for a, b in zip(jax.tree_util.tree_leaves(once), jax.tree_util.tree_leaves(moving)):
            assert a.dtype == b.dtype == dtype
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=0, atol=tol)
    assert scenes.build("impact", {"dx": 0.08}).model.walls.at_rest is None


def test_kernel_completeness_is_one_on_the_lattice_and_falls_as_the_fluid_leaves_the_wall():
    """A uniform pressure P held by the fluid and its ghosts pushes the wall with G P per
    metre: G = 1 with the particles on their lattice (to the kernel's 10⁻⁴ truncation), and
    with the fluid a gap δ further off, the continuum's erfc(δ/ε) for the Gaussian kernel
    (its deficit 1 - G within 15 %: the lattice's sum over 1.33 particles per ε, 11 % at
    δ = 0.05 δx); the end wall of the soliton flume, over its depth's middle."""
    import math

    dx = 0.01
    cfg = {"dx": dx, "length": 2.5, "a": 0.001, "h": 0.1, "t_end": 0.1, "gauges": [0.5], "probes": []}
    s = scenes.build("soliton", cfg)
    ws, eps = s.model.walls, float(s.params.physics.eps)
    x, vol = np.asarray(s.state.x, float), np.asarray(s.params.mass / s.state.rho, float)

    def completeness(gap):
        return wl.kernel_completeness(ws, ws.index("end"), x - [gap, 0.0], vol, s.model.kernel, eps, (0.02, 0.07))

    assert completeness(0.0) == pytest.approx(1.0, abs=3e-4)
    for gap in (0.05 * dx, 0.1 * dx):
        continuum = 1.0 - math.erfc(gap / eps)
        assert 1.0 - completeness(gap) == pytest.approx(continuum, rel=0.15)


def test_kernel_completeness_refuses_a_wall_that_is_not_straight():
    ws = wl.make_wall_set((wl.wall("bed", [(0.0, 0.0), (1.0, 0.0), (2.0, 0.5)]),), [], 0.1)
    with pytest.raises(ValueError, match="'bed'.*straight wall"):
        wl.kernel_completeness(ws, 0, [[0.5, 0.1]], [0.01], None, 0.1, (0.0, 1.0))


def test_the_host_sides_nearest_points_are_the_traced_ones():
    """The set-up's nearest wall points (:func:`jsph.walls.host_nearest`, numpy) are those the
    same function gives traced by jit in float64 — to 10⁻¹² m, and the same points outside —
    for points scattered about the impact flume's piston, bed, beach and wall."""
    walls = scenes.build("impact", {"dx": 0.08}).model.walls.walls
    x = np.random.default_rng(7).uniform([-0.3, -0.3], [14.8, 1.2], size=(3000, 2))
    proj, outside = wl.host_nearest(walls, x)
    bd = wl.boundary(walls)
    zeros = jnp.zeros((len(walls), 2), jnp.float64)
    traced = jax.jit(lambda xx: wl.nearest(bd, wl.geometry(bd, zeros, zeros), xx))(jnp.asarray(x))
    assert 100 < int(np.sum(outside)) < len(x) - 100  # both kinds of point are there
    np.testing.assert_array_equal(np.asarray(traced[1]), outside)
    np.testing.assert_allclose(np.asarray(traced[0]), proj, rtol=0, atol=1e-12)
