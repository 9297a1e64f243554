"""Gauges, probes and wall load against known surfaces and hydrostatics."""

import jax.numpy as jnp
import numpy as np
import pytest

from jsph import observables as ob
from jsph import runner, scenes, solver
from jsph.config import ConfigError
from jsph.kernels import truncated_gaussian


def columns(length, depth_of, dx, ny=10):
    """Particles in columns of spacing dx, each stretched to the local depth (m)."""
    xc = (np.arange(round(length / dx)) + 0.5) * dx
    d = depth_of(xc)
    x = np.repeat(xc, ny)
    frac = np.tile((np.arange(ny) + 0.5) / ny, len(xc))
    y = frac * np.repeat(d, ny)
    vol = dx * np.repeat(d, ny) / ny
    return np.stack([x, y], axis=1), vol


def test_column_kernel_integrates_to_one():
    eps = 0.0133
    r = np.linspace(-0.05, 0.05, 20001)
    w = ob.column_kernel(jnp.asarray(r), eps)
    assert abs(float(np.trapezoid(w, r)) - 1.0) < 1e-9


def test_gauge_flat_surface_within_a_tenth_of_dx():
    dx, h, length = 0.01, 0.1, 1.0
    x, vol = columns(length, lambda xc: np.full_like(xc, h), dx)
    xg = jnp.asarray([0.001, 0.013, 0.5, 0.7777, 0.999])
    # images across both end walls keep the gauges next to them exact
    eta = ob.column_height(xg, jnp.asarray(x), jnp.asarray(vol), 1.33 * dx, jnp.asarray([0.0, length])) - h
    assert float(jnp.max(jnp.abs(eta))) < 0.1 * dx
    # in fact exact to the lattice sum, whose ripple comes from the cut at 3 eps: of the
    # order of the kernel's jump there, e^-9 = 1.2e-4 of the depth
    assert float(jnp.max(jnp.abs(eta))) < 1.2e-4 * h


def test_gauge_sinusoidal_surface_within_a_tenth_of_dx():
    dx, h, amp, wavelength = 0.01, 0.1, 0.02, 0.4
    k = 2 * np.pi / wavelength
    x, vol = columns(2.0, lambda xc: h + amp * np.sin(k * xc), dx)
    xg = np.linspace(0.3, 1.7, 57)
    eta = ob.column_height(jnp.asarray(xg), jnp.asarray(x), jnp.asarray(vol), 1.33 * dx, jnp.zeros(0)) - h
    err = np.abs(np.asarray(eta) - amp * np.sin(k * xg))
    assert err.max() < 0.1 * dx
    # the only error is the kernel's smoothing, a factor exp(-(k eps)²/4) on the wave
    assert err.max() < 1.2 * amp * (1 - np.exp(-((k * 1.33 * dx) ** 2) / 4)) + 1e-6


def test_gauge_flux_of_a_uniform_stream():
    """A layer of depth h moving at U: the flux through a column is U h to the lattice sum's
    accuracy, and a wall's image (carrying -U) cancels it at the wall."""
    dx, h, length, speed = 0.01, 0.1, 1.0, 0.3
    x, vol = columns(length, lambda xc: np.full_like(xc, h), dx)
    u = np.full(len(x), speed)
    xg = jnp.asarray([0.3, 0.5, 0.7])
    q = ob.column_flux(xg, jnp.asarray(x), jnp.asarray(u), jnp.asarray(vol), 1.33 * dx, jnp.zeros(0))
    np.testing.assert_allclose(q, speed * h, rtol=1.2e-4)
    at_wall = ob.column_flux(
        jnp.asarray([0.0]), jnp.asarray(x), jnp.asarray(u), jnp.asarray(vol), 1.33 * dx, jnp.asarray([0.0])
    )
    assert abs(float(at_wall[0])) < 1e-12


def test_probes_and_wall_load_in_still_water():
    h, dx = 0.1, 0.01
    heights = [0.0, 0.02, 0.05, 0.09, 0.11]
    s = scenes.build("soliton", {"dx": dx, "dtype": "float64", "length": 1.0, "gauges": [0.5], "probes": heights})
    o = solver.observables(s.model, jnp.asarray(0.0), s.state, s.params)
    hydro = 1000 * 9.81 * (h - np.asarray(heights))
    p = np.asarray(o["probes"])
    # linear MLS is exact for the hydrostatic (linear) field, bed and wall cutting the kernel or not
    np.testing.assert_allclose(p[:4], hydro[:4], rtol=1e-6)
    assert p[4] == 0.0  # dry above the surface
    force = 0.5 * 1000 * 9.81 * h**2
    # midpoint rule over the wall's dx cells; only the surface cell, faded to dry, is off
    assert abs(float(o["force"]) - force) / force < 0.01
    moment = 1000 * 9.81 * h**3 / 6  # about the wall's foot
    assert abs(float(o["moment"]) - moment) / moment < 0.01
    assert abs(float(o["p_max"]) - 1000 * 9.81 * (h - dx / 2)) < 1.0
    assert abs(float(o["runup"])) < 1e-12
    assert abs(float(o["eta"][0])) < 1.2e-4 * h


def test_a_sensor_reads_the_mean_over_its_face():
    """A probe with a size averages the fitted pressure over its face: on the hydrostatic
    (linear) field that is the value at its centre; a sensor straddling the surface reads
    the mean of its wet part's pressure and of 0 over its dry part."""
    h, dx = 0.1, 0.01
    cfg = {"dx": dx, "dtype": "float64", "length": 1.0, "gauges": [0.5], "probes": [0.03, 0.06, 0.1]}
    point = scenes.build("soliton", cfg)
    sensor = scenes.build("soliton", {**cfg, "probe_size": 0.02})
    assert [pr.size for pr in sensor.model.observers.probes] == [0.02] * 3
    assert len(ob.Probe("P", 0.0, 0.0, 0.02).offsets(dx)) == 8  # δx/4 apart
    read = [
        np.asarray(solver.observables(s.model, jnp.asarray(0.0), s.state, s.params)["probes"]) for s in (point, sensor)
    ]
    np.testing.assert_allclose(read[1][:2], 1000 * 9.81 * (h - np.asarray([0.03, 0.06])), rtol=1e-6)
    np.testing.assert_allclose(read[1][:2], read[0][:2], rtol=1e-6)
    # at the surface: the wet half's mean pressure over the whole face, ρg (0.01/2) / 2 where the
    # fit is exact, lowered by the fade to dry within a kernel of the surface (0.85 of it);
    # the point probe there has faded to 0
    assert read[0][2] < 0.5 * read[1][2]
    assert 0.7 < read[1][2] / (1000 * 9.81 * 0.005 / 2) < 1.0


def test_a_probe_window_in_seconds_sets_the_average():
    cfg = {"dx": 0.01, "length": 1.0, "gauges": [0.5], "probes": [0.03]}
    s = scenes.build("soliton", {**cfg, "probe_window": 0.005})
    assert s.model.observers.probe_average == max(1, round(0.005 / s.dt))
    assert scenes.build("soliton", {**cfg, "probe_average": 7}).model.observers.probe_average == 7
    with pytest.raises(ConfigError, match="probe_window"):
        scenes.build("soliton", {**cfg, "probe_window": -1.0})


def test_wall_readings_sum_only_the_particles_in_reach():
    """The probes and the wall load sum the particles within the kernel's reach of the wall
    (a table of `capacity` of them): the same readings as the sum over every particle, and
    the same gradient; with too small a table they fall back to every particle."""
    import jax

    kern = truncated_gaussian()
    dx, eps = 0.01, 0.0133
    rng = np.random.default_rng(3)
    x = np.stack([rng.uniform(0.0, 1.0, 4000), rng.uniform(0.0, 0.3, 4000)], axis=1)
    x, p, vol = jnp.asarray(x), jnp.asarray(1e3 * (0.3 - x[:, 1]) + rng.normal(0, 50, 4000)), jnp.full(4000, dx**2)
    ys = jnp.asarray(np.linspace(0.0, 0.3, 30))
    pts = jnp.stack([jnp.full_like(ys, 1.0), ys], axis=1)
    dense = ob.wall_pressure(pts, x, p, vol, kern, eps)
    in_reach = int(np.sum(np.asarray(x[:, 0]) > 1.0 - 3 * eps))
    assert 100 < in_reach < 1000
    for capacity in (in_reach, 1000, in_reach - 1, 0):  # exact fit, room, too small, off
        near = ob.wall_readings(pts, x, p, vol, kern, eps, capacity)
        np.testing.assert_allclose(near, dense, rtol=1e-12, atol=1e-9)
    # points along an inclined line (a beach): the box they span holds every particle in reach
    slope = jnp.stack([0.5 + ys, 0.1 * ys], axis=1)
    np.testing.assert_allclose(
        ob.wall_readings(slope, x, p, vol, kern, eps, 2000), ob.wall_pressure(slope, x, p, vol, kern, eps), atol=1e-9
    )

    def force(x, capacity):
        return jnp.sum(ob.wall_readings(pts, x, p, vol, kern, eps, capacity))

    g_near, g_all = jax.grad(force)(x, 1000), jax.grad(force)(x, 0)
    np.testing.assert_allclose(g_near, g_all, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(g_all))))
    assert float(jnp.max(jnp.abs(g_all))) > 0.0
    # the scene's table at H/40: its wall's neighbourhood, well below the 3200 particles
    s = scenes.build("dam-break-wall", {"dx": 0.015})
    assert 0 < s.model.observers.near_wall_capacity(s.model.n_fluid) < s.model.n_fluid


def test_wall_pressure_fades_to_zero_when_dry():
    kern = truncated_gaussian()
    x = jnp.asarray([[0.0, 0.0]])
    vol = jnp.asarray([1e-4])
    pts = jnp.asarray([[0.5, 0.5]])
    assert float(ob.wall_pressure(pts, x, jnp.asarray([1e4]), vol, kern, 0.0133)[0]) == 0.0


@pytest.mark.parametrize(
    "scene, over, key",
    [
        ("soliton", {"a": -0.01}, "'a'"),
        ("soliton", {"a": 0.08}, "'a'"),  # a/h = 0.8 > 0.78
        ("soliton", {"gauges": [6.0]}, "'gauges'"),
        ("soliton", {"probes": [0.5]}, "'probes'"),
        ("soliton", {"gauges": "1,x"}, "'gauges'"),
        ("impact", {"beach_length": 20.0}, "'beach_length'"),
        ("regular-waves", {"f": 0.0}, "'f'"),
        ("regular-waves", {"damping_length": 5.0}, "'damping_length'"),
    ],
)
def test_flume_bad_input(scene, over, key):
    with pytest.raises(ConfigError, match=key):
        scenes.build(scene, {"dx": 0.05 if scene == "impact" else 0.01, **over})


def test_gauges_from_text():
    s = scenes.build("soliton", {"dx": 0.01, "gauges": "1.5, 2.5"})
    assert [g.x for g in s.model.observers.gauges] == [1.5, 2.5]
    assert [g.name for g in s.model.observers.gauges] == ["G1", "G2"]


def test_trailing_mean_continues_across_chunks():
    from jsph.observables import trailing_mean

    raw = np.arange(20.0)[:, None] ** 2
    whole, _ = trailing_mean(raw, np.zeros((0, 1)), 5)
    a, tail = trailing_mean(raw[:7], np.zeros((0, 1)), 5)
    b, _ = trailing_mean(raw[7:], tail, 5)
    np.testing.assert_allclose(np.concatenate([a, b]), whole)
    np.testing.assert_allclose(whole[10, 0], np.mean(raw[6:11, 0]))
    np.testing.assert_allclose(whole[1, 0], np.mean(raw[:2, 0]))


def test_probes_on_a_sloping_and_on_a_level_wall_read_still_waters_pressure():
    """Probes placed along a 1:14.85 beach (the impact flume's, shortened to 3 m of beach)
    and along a tank's level bed, by distance from the wall's first vertex, the water at
    rest: after 0.1 s each reads ρ0 g (h - y) at its point within 0.01 ρ0 g h, the
    still-water criterion of a vertical wall's probes (`jsph validate still-water-wall`).
    A probe's face lies along its wall; heights above the foot are along the slope."""
    import dataclasses

    runs = (
        ("impact", "beach", [1.0, 2.5], {"length": 5.0, "beach_length": 3.0, "dx": 0.04}, 0.713),
        ("still-water", "bottom", [0.5], {"dx": 0.05}, 0.5),
    )
    for scene, wall, along, over, h in runs:
        sc = dataclasses.replace(scenes.load(scene), probes={"wall": wall, "along": along}, load=None)
        s = scenes.build(sc, {**over, "t_end": 0.1, "snapshot_every": 0.1, "probe_size": 0.02})
        probes = s.model.observers.probes
        p = runner.run(s).observables["probes"][-1]
        want = 1000.0 * 9.81 * (h - np.array([pr.y for pr in probes]))
        assert np.max(np.abs(p - want)) < 0.01 * 1000.0 * 9.81 * h, (wall, p, want)
    # the beach's probes by height: their points on the slope, their faces along it
    base, short = scenes.load("impact"), runs[0][3]
    sc = dataclasses.replace(base, probes={"wall": "beach", "heights": [0.1]}, load=None)
    (probe,) = scenes.build(sc, short).model.observers.probes
    assert probe.y == pytest.approx(0.1) and probe.x == pytest.approx(5.0 - 3.0 + 0.1 * 14.85)
    assert probe.tangent[1] / probe.tangent[0] == pytest.approx(1 / 14.85)
    with pytest.raises(ConfigError, match="config key 'along': along = 4 m is off the wall"):
        scenes.build(dataclasses.replace(base, probes={"wall": "beach", "along": [4.0]}, load=None), short)
    with pytest.raises(ConfigError, match="level wall 'bottom' need along"):
        scenes.build(dataclasses.replace(base, probes={"wall": "bottom"}, load=None), short)
    with pytest.raises(ConfigError, match=r"\[runup\] wall 'bottom' is not a straight wall that rises"):
        scenes.build(dataclasses.replace(base, runup={"wall": "bottom"}), short)


def test_wall_load_on_a_sloping_and_on_a_level_wall_in_still_water():
    """[load] on a straight wall that is not vertical, the water at rest (the fitted pressure
    of the initial, hydrostatic state, float64): along a slope of angle θ from its foot, the
    normal force ρ g (h L - L² sin θ / 2) and the moment about the foot ρ g (h L² / 2 - L³
    sin θ / 3) over its submerged length L, within 1 % as on a vertical wall; on a level bed
    the weight of the water over it, ρ g h ℓ (moment about its first vertex ρ g h ℓ² / 2); the
    force acts along the normal from the fluid into the wall (the ``normal`` attribute)."""
    import dataclasses

    rho_g = 1000.0 * 9.81
    for slope, dx, length in ((2.5, 0.03, 0.713 * np.hypot(1, 2.5)), (14.85, 0.04, np.hypot(2.0, 2.0 / 14.85))):
        # the impact flume cut to 3 m, its beach from x = 1 m: 1:2.5 rises out of the water, 1:14.85 does not
        sc = dataclasses.replace(
            scenes.load("impact"), load={"wall": "beach"}, probes={"wall": "beach", "along": [0.5]}
        )
        s = scenes.build(sc, {"length": 3.0, "beach_length": 2.0, "beach_slope": slope, "dx": dx, "dtype": "float64"})
        obs = s.model.observers
        assert obs.wall_segment[0] == (1.0, 0.0) and obs.wall_normal == pytest.approx(
            (1 / np.hypot(1, slope), -slope / np.hypot(1, slope))
        )
        o = solver.observables(s.model, jnp.asarray(0.0), s.state, s.params)
        sin, h = 1 / np.hypot(1, slope), 0.713
        force = rho_g * (h * length - length**2 * sin / 2)
        moment = rho_g * (h * length**2 / 2 - sin * length**3 / 3)
        assert abs(float(o["force"]) / force - 1) < 0.01, (slope, float(o["force"]), force)
        assert abs(float(o["moment"]) / moment - 1) < 0.01, (slope, float(o["moment"]), moment)
    sc = dataclasses.replace(
        scenes.load("still-water"), load={"wall": "bottom"}, probes={"wall": "bottom", "along": [0.5]}
    )
    s = scenes.build(sc, {"dx": 0.05, "dtype": "float64"})
    assert s.model.observers.wall_normal == (0.0, -1.0)
    o = solver.observables(s.model, jnp.asarray(0.0), s.state, s.params)
    assert float(o["force"]) == pytest.approx(rho_g * 0.5 * 1.0, rel=1e-6)
    assert float(o["moment"]) == pytest.approx(rho_g * 0.5 * 1.0**2 / 2, rel=1e-6)
    with pytest.raises(ConfigError, match=r"\[probes\] and \[load\] must be on the same wall"):
        scenes.build(dataclasses.replace(scenes.load("impact"), probes={"wall": "beach", "along": [0.5]}), {"dx": 0.08})


def test_runup_on_a_slope_is_the_highest_water_touching_it():
    """Still water h = 0.3 m over a 1:10 slope from (0, 0) (particles on the δx lattice above
    the slope): the run-up is within δx/2 of 0; a droplet on the slope above the water raises
    it to the droplet's cell top; one as high but 3 δx off the slope does not count; with no
    water on the slope it is the wall's foot less h."""
    dx, h = 0.01, 0.3
    xs, ys = np.meshgrid((np.arange(500) + 0.5) * dx, (np.arange(30) + 0.5) * dx)
    x = np.stack([xs.ravel(), ys.ravel()], axis=1)
    x = x[x[:, 1] > x[:, 0] / 10 + 0.5 * dx / np.cos(np.arctan(0.1))]  # a half cell clear of the slope
    ends = ((0.0, 0.0), (5.0, 0.5))
    still = float(ob.runup_on_segment(jnp.asarray(x), ends, dx, 0.0, h))
    assert abs(still) <= 0.5 * dx
    normal = np.array([-0.1, 1.0]) / np.hypot(0.1, 1.0)
    on_slope = np.array([[4.0, 0.4]]) + 0.5 * dx * normal  # a droplet touching the slope at y = 0.4
    off_slope = np.array([[3.5, 0.35]]) + 3.0 * dx * normal
    wet = float(ob.runup_on_segment(jnp.asarray(np.concatenate([x, on_slope])), ends, dx, 0.0, h))
    assert wet == pytest.approx(on_slope[0, 1] + 0.5 * dx - h)
    dry = float(ob.runup_on_segment(jnp.asarray(np.concatenate([x, off_slope])), ends, dx, 0.0, h))
    assert dry == still
    assert float(ob.runup_on_segment(jnp.asarray(x + [0.0, 1.0]), ends, dx, 0.0, h)) == -h
    # a flume's beach that rises out of the water (the impact flume, 2 m of a 1:2.5 beach):
    # its still shoreline, as the scene fills it, reads within δx of 0
    import dataclasses

    sc = dataclasses.replace(scenes.load("impact"), runup={"wall": "beach"})
    s = scenes.build(sc, {"length": 3.0, "beach_length": 2.0, "beach_slope": 2.5, "dx": 0.06})
    assert s.model.observers.runup_segment == ((1.0, 0.0), (3.0, pytest.approx(0.8)))
    at_rest = float(solver.observables(s.model, jnp.asarray(0.0), s.state, s.params)["runup"])
    assert abs(at_rest) < 0.06, at_rest


def test_a_new_kind_of_record_is_one_registered_object(tmp_path):
    """A kind of record registered from outside the package — here the fluid's centroid, a
    function of the state — is measured in the compiled chunk, kept, written to its own HDF5
    group and drawn, with nothing else changed; the shipped kinds' groups are as before."""
    import h5py

    from jsph import plot

    class Centroid(ob.Observable):
        name = "centroid"

        def present(self, obs):
            return True

        def measure(self, obs, fields):
            return {"centroid": jnp.sum(fields.vol[:, None] * fields.x, axis=0) / jnp.sum(fields.vol)}

        def series(self, obs, dt):
            return [ob.Series("centroid", {"of": "fluid"}, (("x", "centroid", (0,)), ("y", "centroid", (1,))))]

        def panels(self, f):
            t, y = f["centroid/t"][()], f["centroid/y"][()]
            return [ob.Panel("centroid", lambda fig, ax: ax.plot(t, y), 3.0, "centroid")]

    ob.register(Centroid)
    try:
        s = scenes.build("still-water", {"dx": 0.05, "t_end": 0.01, "snapshot_every": 0.005, "reaction": "right"})
        res = runner.run(s, out=str(tmp_path / "c.h5"))
        pngs = plot.plot_series(str(tmp_path / "c.h5"))
    finally:
        del ob.OBSERVABLES["centroid"]
    assert res.status == "completed"
    vol = np.asarray(s.params.mass) / np.asarray(res.state.rho)
    expected = (vol[:, None] * np.asarray(res.state.x)).sum(axis=0) / vol.sum()
    np.testing.assert_allclose(res.observables["centroid"][-1], expected, rtol=1e-6)
    with h5py.File(tmp_path / "c.h5", "r") as f:
        assert sorted(f["centroid"]) == ["t", "x", "y"] and f["centroid"].attrs["of"] == "fluid"
        np.testing.assert_array_equal(f["centroid/y"][()], res.observables["centroid"][:, 1])
        np.testing.assert_array_equal(f["centroid/t"][()], f["reaction/right/t"][()])
        assert sorted(f["reaction/right"]) == ["fx", "fy", "moment", "t"]
    assert str(tmp_path / "c_centroid.png") in pngs and str(tmp_path / "c_reaction.png") in pngs
    assert list(ob.OBSERVABLES) == ["gauges", "runup", "probes", "wall", "reaction"]


def test_the_reaction_reading_spreads_each_load_along_the_wall_and_keeps_it_on_the_wall():
    """:func:`jsph.observables.probes.reaction_reading` on made-up loads by a wall 1 m long:
    faces 5 cm across tiling the wall read, summed over their size, the whole load (none
    leaves the wall: the spread is reflected at its ends), one load far from the ends reads
    its normal density spread over the face, and a moved wall carries the reading with it."""
    from math import erf

    from jsph.observables import Observers, Probe
    from jsph.observables.probes import reaction_reading

    size = 0.05
    probes = tuple(Probe(f"P{k}", 2.0, (k + 0.5) * size, size) for k in range(20))
    obs = Observers(h=0.5, dx=0.01, probes=probes, probe_wall=0, probe_wall_ends=((2.0, 0.0), (2.0, 1.0)))
    rng = np.random.default_rng(0)
    x = np.stack([np.full(200, 1.99), rng.uniform(0.0, 1.0, 200)], axis=1)
    load = rng.uniform(0.0, 100.0, 200)
    eps = 0.013
    p = np.asarray(reaction_reading(obs, jnp.asarray(x), jnp.asarray(load), eps, jnp.zeros(2)), float)
    assert np.sum(p) * size == pytest.approx(load.sum(), rel=1e-5)
    one = np.asarray(reaction_reading(obs, jnp.asarray([[1.99, 0.5]]), jnp.asarray([1.0]), eps, jnp.zeros(2)), float)
    sigma = eps / np.sqrt(2.0)
    want = [
        (erf((0.5 - a) / (sigma * np.sqrt(2))) - erf((0.5 - a - size) / (sigma * np.sqrt(2)))) / (2 * size)
        for a in np.arange(20) * size
    ]
    np.testing.assert_allclose(one, want, atol=1e-4)
    moved = reaction_reading(obs, jnp.asarray([[2.29, 0.6]]), jnp.asarray([1.0]), eps, jnp.asarray([0.3, 0.1]))
    np.testing.assert_allclose(np.asarray(moved), one, atol=1e-6)
