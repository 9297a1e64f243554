"""Nested windows: the flume cut at x_c, the piston there replaying a coarser run's flux."""

import h5py
import numpy as np
import pytest

from jsph import scenes
from jsph import window as win
from jsph.config import ConfigError


def assert_is_the_flume_past(full, cut, x_c):
    """Every particle of the window ``cut`` is one of the whole flume's past x_c (but the
    corner's few, nearer than the walls allow to the new piston), at the same c0 and δt."""
    x_full, x_cut = np.asarray(full.state.x), np.asarray(cut.state.x)
    beyond = x_full[x_full[:, 0] > x_c]
    assert 0 <= len(beyond) - len(x_cut) <= 3
    d = np.min(np.linalg.norm(beyond[:, None, :] - x_cut[None, :, :], axis=-1), axis=0)
    assert np.max(d) < 1e-6
    assert cut.dt == full.dt


@pytest.mark.parametrize(
    "dx, x_c",
    [
        (0.02, 11.0),
        # 14.5 m is no whole number of 0.04 m: the whole flume's columns are 14.5 / 362 m apart
        (0.04, 200 * 14.5 / 362),
    ],
)
def test_a_window_is_the_flume_from_its_start_on(tmp_path, dx, x_c):
    """The impact flume cut at x_c: the piston stands there down to the beach, the bed
    before it is gone, and the fluid is the whole flume's from x_c on, particle for particle
    (but the corner's few, nearer than the walls allow to the new piston), also where the
    whole flume's columns are not δx apart (a window filled over its own length would put
    its columns off the whole flume's by up to half a column)."""
    stroke = win.write_stroke(str(tmp_path / "s.csv"), np.array([0.0, 1.0, 9.0]), np.array([0.0, 0.01, 0.01]))
    full = scenes.build("impact", {"dx": dx})
    cut = scenes.build("impact", {"dx": dx, "window_start": x_c, "window_stroke": stroke, "gauges": [12.0]})
    walls = {w.name: w for w in cut.model.walls.walls}
    assert "bottom" not in walls
    toe = 14.5 - 10.55
    assert walls["piston"].vertices == ((x_c, 2.139), (x_c, pytest.approx((x_c - toe) / 14.85)))
    assert walls["beach"].vertices[0] == walls["piston"].vertices[1]
    assert_is_the_flume_past(full, cut, x_c)
    # its piston follows the stroke file
    off, _ = walls["piston"].motion(0.5, cut.params.walls)
    assert float(off[0]) == pytest.approx(0.005, rel=1e-5)


def test_a_window_over_a_beach_is_the_flume_from_its_start_on(tmp_path):
    """The composite beach cut at its slope's toe, at a depth that is no whole number of rows
    (0.2041 m at 0.024 m: 8.5 rows; its columns over the slopes filled to their own depth):
    the piston stands on the bed at x_c and every particle past x_c is the whole flume's."""
    stroke = win.write_stroke(str(tmp_path / "s.csv"), np.array([0.0, 1.0, 9.0]), np.array([0.0, 0.01, 0.01]))
    dx = 0.024
    spacing = 23.23 / round(23.23 / dx)
    x_c = round(15.04 / spacing) * spacing  # the lattice line nearest the toe, just past it
    full = scenes.build("composite-beach", {"dx": dx, "h": 0.2041})
    cut = scenes.build(
        "composite-beach",
        {"dx": dx, "h": 0.2041, "window_start": x_c, "window_stroke": stroke, "gauges": [17.22]},
    )
    walls = {w.name: w for w in cut.model.walls.walls}
    assert walls["piston"].vertices == ((x_c, pytest.approx(0.4082)), (x_c, pytest.approx((x_c - 15.04) / 53)))
    assert walls["bed"].vertices[0] == walls["piston"].vertices[1]
    assert_is_the_flume_past(full, cut, x_c)


@pytest.mark.parametrize(
    "over, match",
    [
        ({"window_start": 11.01}, "whole number of the whole flume's lattice spacing 0.02 m"),
        ({"window_start": 15.0}, "the far end 14.5 m"),
        ({"window_start": 11.0, "window_stroke": None}, "window_stroke"),
    ],
)
def test_a_bad_window_is_named(tmp_path, over, match):
    stroke = win.write_stroke(str(tmp_path / "s.csv"), np.array([0.0, 1.0]), np.array([0.0, 0.0]))
    with pytest.raises(ConfigError, match=match):
        scenes.build("impact", {"dx": 0.02, "window_stroke": stroke, **over})


def test_the_start_a_bad_window_is_offered_is_taken(tmp_path):
    """A start off the lattice is refused with the nearest line's x; that x, as printed, and
    the same x written to 8 digits (1.2·10⁻⁵ of a spacing off) are taken."""
    stroke = win.write_stroke(str(tmp_path / "s.csv"), np.array([0.0, 1.0]), np.array([0.0, 0.0]))
    cfg = {"dx": 0.04, "window_stroke": stroke, "gauges": [12.0]}
    with pytest.raises(ConfigError) as refused:
        scenes.build("impact", {**cfg, "window_start": 11.0})
    offered = float(str(refused.value).rsplit("e.g. ", 1)[1].rstrip(")"))
    assert offered == pytest.approx(275 * 14.5 / 362, abs=1e-9)
    for start in (offered, float(f"{offered:.8g}")):
        assert scenes.build("impact", {**cfg, "window_start": start}).config.window_start == start


def test_the_piston_moves_with_the_depth_averaged_velocity():
    """A uniform stream U = 0.2 m/s from t = 1 s under η = 0: the stroke is U (t - 1); the
    window starts START_MARGIN before the water moves."""
    t = np.linspace(0.0, 3.0, 301)
    u = np.where(t >= 1.0, 0.2, 0.0)
    sec = win.Section(t, np.zeros_like(t), u * 0.5, 5.0, 0.0, 0.5)  # d_c = 0.5 m
    t0, ts, xs = win.piston_stroke(sec)
    assert t0 == pytest.approx(1.0 - win.START_MARGIN, abs=0.011)
    np.testing.assert_allclose(np.interp(3.0, ts, xs), 0.2 * 2.0, atol=0.2 * 0.011)


def test_a_piston_behind_its_only_gauge_follows_it():
    """A window started with the flume from its only gauge: the still water's settling first
    draws the piston back behind x_c (U = -2 mm/s for 1 s), then the stream U = 0.2 m/s
    pushes it on; with no gauge past x_c the water behind it is the gauge's, delayed by
    Goring's condition (X < 0: earlier), so the stroke is ∫ U dt to within that delay."""
    t = np.linspace(0.0, 3.0, 3001)
    u = np.where(t < 1.0, -0.002, np.where(t >= 1.5, 0.2, 0.0))
    sec = win.Section(t, np.zeros_like(t), u * 0.5, 5.0, 0.0, 0.5)  # d_c = 0.5 m, c = 2.2 m/s
    t0, ts, xs = win.piston_stroke(sec, 0.0)
    assert t0 == 0.0
    assert np.interp(1.0, ts, xs) == pytest.approx(-0.002, rel=0.01)
    # the stream reaches the piston 2 mm behind x_c 1 ms early: 0.2 mm more stroke
    np.testing.assert_allclose(np.interp(3.0, ts, xs), -0.002 + 0.2 * 1.5, atol=0.2 * 0.002)


def test_the_piston_follows_the_water_at_its_own_place():
    """A wave of permanent form, U(x, t) = U0 sech²(k (x - x_c - c (t - 2))): the stroke read
    off the record at x_c is the path of a piston moving with the water where it stands,
    dX/dt = U(x_c + X, t) (integrated here directly), not ∫ U(x_c, t) dt."""
    d, a, u0, k = 0.24, 0.09, 0.5, 2.2
    c = np.sqrt(9.81 * (d + a))
    t = np.linspace(0.0, 5.0, 5001)

    def speed(x, tt):
        return u0 / np.cosh(k * (x - c * (tt - 2.0))) ** 2

    def gauge(x):  # (x, η, q, bed) of a gauge x m past x_c
        eta = a * speed(x, t) / u0
        return 11.0 + x, eta, speed(x, t) * (d + eta), 0.713 - d

    _, eta, q, bed = gauge(0.0)
    alone = win.Section(t, eta, q, 11.0, bed, 0.713)  # U past x_c from the delay
    array = alone._replace(downstream=tuple(gauge(x) for x in np.arange(1, 11) * 0.05))  # and read off
    strokes = [win.piston_stroke(sec, 0.0)[1:] for sec in (alone, array)]
    x, path = 0.0, [0.0]
    for t0, t1 in zip(t[:-1], t[1:]):  # RK4 on the true piston path
        h = t1 - t0
        k1 = speed(x, t0)
        k2 = speed(x + h * k1 / 2, t0 + h / 2)
        k3 = speed(x + h * k2 / 2, t0 + h / 2)
        k4 = speed(x + h * k3, t1)
        x += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        path.append(x)
    for ts, xs in strokes:
        np.testing.assert_allclose(np.interp(t, ts, xs), path, atol=2e-3 * path[-1])
    naive = np.concatenate([[0.0], np.cumsum(0.5 * (speed(0.0, t)[1:] + speed(0.0, t)[:-1]) * np.diff(t))])
    assert np.max(np.abs(naive - np.array(path))) > 0.05 * path[-1]  # what the correction is for


def test_the_reflection_returns_after_the_shallow_water_travel_time():
    """Over a flat bed of depth d the run out to the wall and back takes 2 L / √(g (d + a))."""
    s = scenes.build("soliton", {"dx": 0.0125, "length": 2.0, "gauges": [1.0]})
    back = win.reflection_return(s.model.walls.walls, 0.5, 2.0, 0.1, 0.02)
    assert back == pytest.approx(2 * 1.5 / np.sqrt(9.81 * 0.12), rel=1e-3)


def test_a_coarse_file_without_the_gauge_is_refused(tmp_path):
    path = tmp_path / "c.h5"
    with h5py.File(path, "w") as f:
        f.attrs["scene"] = "impact"
        f.attrs["config"] = '{"h": 0.713}'
        f.attrs["dx"] = 0.02
        g = f.create_group("gauges/G1")
        g.attrs["x"], g.attrs["bed"] = 2.8, 0.0
        g["t"], g["eta"], g["q"] = np.zeros(3), np.zeros(3), np.zeros(3)
    with pytest.raises(ConfigError, match="no gauge at x = 11 m .its gauges: 2.8 m."):
        win.read_section(str(path), 11.0)
