"""The walls' reaction: the force and moment the fluid exerts on each wall through its ghosts.

Checked against two independent things: Newton's third law over the whole fluid (the walls'
reactions and the weight are the fluid's momentum change, step by step), and hydrostatics
(the force and moment of still water on a vertical wall, ρ g h²/2 and ρ g h³/6)."""

import dataclasses

import h5py
import numpy as np
import pytest
from helpers import perturbed_tank

from jsph import ensemble, plot, runner, scenes
from jsph import walls as wl
from jsph.config import ConfigError
from jsph.driver import Driver


def momentum_balance(s, driver, state, first: int, steps: int) -> float:
    """The largest |ΔP/δt - (M g - Σ_w R_w)| over ``steps`` single steps of ``driver`` from
    ``state`` at step ``first``, over M g: the fluid's momentum change P = Σ m u against
    the walls' reactions and the weight."""
    m = np.asarray(s.params.mass, float)
    weight = np.array([0.0, -m.sum() * float(s.params.physics.g)])
    worst = 0.0
    for k in range(first, first + steps):
        out = driver.advance(state, k, 1)
        assert int(out.steps) == 1
        dp = (m[:, None] * (np.asarray(out.state.u, float) - np.asarray(state.u, float))).sum(0) / s.dt
        reaction = np.asarray(out.obs["reaction"])[0]
        worst = max(worst, float(np.max(np.abs(dp - (weight - reaction[:, :2].sum(0))))) / -weight[1])
        state = out.state
    return worst


def test_the_walls_reactions_and_the_weight_are_the_fluids_momentum_change():
    # a float64 tank with jittered particles and random velocities (pressure and viscosity
    # forces of every direction), every wall recorded: Newton's third law holds pair by pair
    # (m_i a_ij = -m_j a_ji), so what is left is the ghosts' and the contact force, to round-off
    s = perturbed_tank(viscosity=True, reaction="bottom,left,right")
    driver = Driver.start(s.model, s.params, s.dt, s.state, length=3)
    assert momentum_balance(s, driver, s.state, 0, 3) < 1e-9
    # the reaction is an extra output of the same pass: without it the steps are the same
    plain = perturbed_tank(viscosity=True)
    a = Driver.start(plain.model, plain.params, plain.dt, plain.state, length=3).advance(plain.state, 0, 3).state
    b = driver.advance(s.state, 0, 3).state
    for x, y in zip(a, b):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


def test_a_moving_pistons_reaction_keeps_the_balance():
    # the soliton flume while its piston moves: the piston's ghosts move with it and are its.
    # The fluid starts at rest with the piston at the place and speed of a later time (1.6 mm
    # in, at 7 % of its top speed): a state the identity holds for as for any other
    # (float32, as runs are: the balance holds to the velocities' rounding, measured 5e-8 of
    # the weight; 1e-5 leaves two orders of margin)
    cfg = {"dx": 0.0125, "length": 1.2, "cfl": 1.0, "gauges": [0.5], "probes": [], "reaction": "bottom,piston,end"}
    s = scenes.build("soliton", cfg)
    piston = s.model.walls.walls[1]
    t = next(t for t in np.arange(0.05, 1.0, 0.05) if float(np.asarray(piston.motion(t, s.params.walls)[1])[0]) > 0.01)
    offset = float(np.asarray(piston.motion(t, s.params.walls)[0])[0])
    assert 0.0 < offset < 0.25 * s.dx  # inside the contact force's reach: no particle behind it
    steps = int(round(t / s.dt))
    driver = Driver.start(s.model, s.params, s.dt, s.state, steps * s.dt, length=2)
    assert momentum_balance(s, driver, s.state, steps, 2) < 1e-5


def hydrostatic_reaction(dx: float) -> tuple[float, float, float]:
    """(fx / (ρ g h²/2), -moment / (ρ g h³/6), fx_left / fx_right) of the right wall of a still
    tank 1 m long, h = 0.5 m, after 20 steps at ``dx`` (m)."""
    s = scenes.build("still-water", {"dx": dx, "h": 0.5, "length": 1.0, "reaction": "left,right"})
    out = Driver.start(s.model, s.params, s.dt, s.state, length=20).advance(s.state, 0, 20)
    r = np.asarray(out.obs["reaction"])[-1]
    rho_g = float(s.params.physics.rho0) * float(s.params.physics.g)
    return r[1, 0] / (0.5 * rho_g * 0.5**2), -r[1, 2] / (rho_g * 0.5**3 / 6.0), r[0, 0] / r[1, 0]


def test_still_water_pushes_a_wall_with_its_hydrostatic_force_and_moment():
    # ρ g h²/2 and ρ g h³/6 about the foot; measured 0.26 % / 0.35 % high at h/20
    fine = hydrostatic_reaction(0.025)
    assert abs(fine[0] - 1.0) < 0.005 and abs(fine[1] - 1.0) < 0.005
    assert fine[2] == pytest.approx(-1.0, abs=1e-4)  # the left wall: the mirror image


@pytest.mark.slow
def test_the_hydrostatic_wall_force_converges_at_second_order():
    # measured 1.03 % / 1.8 % high at h/10 and 0.26 % / 0.35 % at h/20 (the corner's ghosts
    # split along the two walls' normals; half each gave 2.3 % and 1.4 % low, first order)
    coarse, fine = hydrostatic_reaction(0.05), hydrostatic_reaction(0.025)
    for k in (0, 1):
        assert abs(coarse[k] - 1.0) > 3.0 * abs(fine[k] - 1.0)  # second order: 4× per halving


def test_a_corner_ghost_is_split_along_the_two_walls_normals():
    # the wall's foot on the impact flume's 1:14.85 beach: a free-slip wall pushes along its
    # normal only, so of a corner ghost's force the end wall (normal -x) takes no y
    s = scenes.build("impact", {"dx": 0.04})
    gg = wl.ghost_groups(s.model.walls)
    names = [w.name for w in s.model.walls.walls]
    corners = {tuple(names[w] for w in ws): gg.parts[q] for q, ws in enumerate(gg.walls) if len(ws) == 2}
    assert ("end", "beach") in corners  # the toe's wedge (3.9°) holds no ghost at this δx
    for (a, _), parts in corners.items():
        np.testing.assert_allclose(parts.sum(0), np.eye(2), atol=1e-12)  # the parts make the whole
        np.testing.assert_allclose(parts[0] @ parts[0], parts[0], atol=1e-12)  # each a projection
        np.testing.assert_allclose(parts[0] @ parts[1], 0.0, atol=1e-12)  # onto its own wall's normal
        if a == "end":
            np.testing.assert_allclose(parts[0][1], 0.0, atol=1e-12)
        assert np.abs(parts[0]).max() > 0.5
    assert set(np.unique(gg.group)) == set(range(len(gg.walls)))


def test_the_reaction_is_recorded_and_a_bad_wall_is_named(tmp_path):
    with pytest.raises(ConfigError, match="config key 'reaction': no wall 'roof'; allowed walls bottom, left, right"):
        scenes.build("still-water", {"dx": 0.05, "reaction": "right,roof"})
    s = scenes.build("still-water", {"dx": 0.05, "t_end": 0.01, "snapshot_every": 0.005, "reaction": "right"})
    res = runner.run(s, out=str(tmp_path / "r.h5"))
    assert res.status == "completed"
    assert res.observables["reaction"].shape == (res.steps, 1, 3)
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert f["reaction/right"].attrs["wall"] == "right"
        for name in ("t", "fx", "fy", "moment"):
            assert f[f"reaction/right/{name}"].shape == (res.steps,)
        np.testing.assert_allclose(f["reaction/right/fx"][:], res.observables["reaction"][:, 0, 0])
    assert str(tmp_path / "r_reaction.png") in plot.plot_series(str(tmp_path / "r.h5"))
    # an ensemble member's summary names the wall and the component, by the largest magnitude
    maxima = ensemble.summary(0, {}, res, "r.h5", ("right",))["maxima"]
    moment = res.observables["reaction"][:, 0, 2]
    assert maxima["reaction/right/moment"]["max"] == float(moment[np.argmax(np.abs(moment))])
    assert set(maxima) >= {"reaction/right/fx", "reaction/right/fy"}
    # a scene file's [reaction] table records the same
    sc = dataclasses.replace(scenes.load("still-water"), reaction={"walls": ["right"]})
    assert scenes.build(sc, {"dx": 0.05}).model.observers.reaction_walls == (2,)
    with pytest.raises(ConfigError, match=r"\[reaction\] walls"):
        dataclasses.replace(scenes.load("still-water"), reaction={"walls": ["right", "right"]})


def reflected_hydrostatics(y: np.ndarray, h: float, sigma: float) -> np.ndarray:
    """What a point probe at height ``y`` (m) of a vertical wall reads of still water's
    reaction (over ρ g h) when the load, ρ g (h - y) per metre of height, is spread by a normal
    distribution of deviation ``sigma`` (m) reflected at the wall's foot: the load's even
    extension (h - |u|)/h against the normal density about y, integrated numerically (far
    below the surface)."""
    u = np.linspace(-8.0 * sigma, h, 200001)
    out = []
    for yk in np.atleast_1d(y):
        density = np.exp(-0.5 * ((u - yk) / sigma) ** 2) / (np.sqrt(2.0 * np.pi) * sigma)
        out.append(np.trapezoid((h - np.abs(u)) / h * density, u))
    return np.asarray(out)


def test_the_probes_read_the_reaction_of_still_water_as_hydrostatics_spread_along_the_wall():
    """Point probes on the right wall of the dam-break-wall tank, 2H long, filled and at rest (H/20),
    reading the wall's reaction (``reaction_probes``): after 20 steps, each reads ρ g (H - y)
    spread by the kernel's deviation along a line, σ = ε/√2, reflected at the foot
    (:func:`reflected_hydrostatics`) within 0.005 ρ g H (the whole reaction is 0.2 % above
    ρ g H²/2 at H/20, 0.5 % at H/10, where the readings' excess reaches 0.0044); and probes
    every σ/2 up the wall, summed over their spacing, give the wall's normal reaction to
    float32's round-off (10⁻⁵)."""
    H, dx = 0.6, 0.03
    spacing = 0.5 * (1.33 * dx) / np.sqrt(2.0)
    heights = list(np.arange(0.5, 1.6 / spacing) * spacing)
    s = scenes.build(
        "dam-break-wall",
        {"length": 2.0 * H, "width": 2.0 * H, "dx": dx, "probes": heights, "probe_size": 0.0, "reaction": "right"},
    )
    obs = s.model.observers
    assert obs.reads_reaction and obs.probe_columns == 2 * len(heights)
    sigma = float(s.params.physics.eps) / np.sqrt(2.0)
    assert sigma == pytest.approx(2.0 * spacing, rel=1e-3)
    out = Driver.start(s.model, s.params, s.dt, s.state, length=20).advance(s.state, 0, 20)
    rho_g = float(s.params.physics.rho0) * float(s.params.physics.g)
    p = np.asarray(out.obs["reaction_probes"])[-1] / (rho_g * H)
    fx = float(np.asarray(out.obs["reaction"])[-1, 0, 0])
    assert abs(np.sum(p) * spacing * rho_g * H / fx - 1.0) < 1e-5  # float32 sums
    y = np.asarray(heights)
    below = y < H - 3.0 * sigma
    err = p[below] - reflected_hydrostatics(y[below], H, sigma)
    assert np.max(np.abs(err)) < 0.005, err
