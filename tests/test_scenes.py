"""Scenes: the shipped scene files, what a file builds, a user's own geometry, and bad files."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from jsph import eos, runner, scene_file, scenes
from jsph import walls as wl
from jsph.config import ConfigError
from jsph.terms import ArtificialViscosity, DeltaSPHDiffusion

LEGACY = Path(__file__).parent / "data" / "legacy_scenes"
SMALL = {
    "still-water": {"dx": 0.0625},
    "dam-break": {"dx": 0.1},
    "dam-break-wall": {"dx": 0.06},
    "regular-waves": {"dx": 0.0375},
    "soliton": {"dx": 0.0125},
    "impact": {"dx": 0.08},
    "composite-beach": {"dx": 0.0272},
}


@pytest.mark.parametrize("name", list(scenes.SCENES))
def test_scene_file_round_trips_and_builds_the_same(name, tmp_path):
    sc = scenes.load(name)
    assert (scenes.SCENE_DIR / f"{name}.toml").is_file()
    assert scenes.scene_from_toml(sc.to_toml()) == sc
    path = tmp_path / f"my-{name}.toml"
    path.write_text(sc.to_toml())
    a, b = scenes.build(name, SMALL[name]), scenes.build(str(path), SMALL[name])
    assert a.model.n_fluid == b.model.n_fluid and a.model.n_ghosts == b.model.n_ghosts
    assert np.array_equal(np.asarray(a.state.x), np.asarray(b.state.x))
    assert [type(t) for t in a.model.terms] == [type(t) for t in b.model.terms]
    assert a.model.damping == b.model.damping and a.model.observers == b.model.observers


@pytest.mark.parametrize("path", sorted(LEGACY.glob("*.toml")), ids=lambda p: p.stem)
def test_an_older_scene_file_builds_what_its_data_file_builds_bit_for_bit(path):
    """The five scenes as they were written before walls were data (geometry = "flume" ...):
    the shipped data files build the very same particles, ghosts, masses and observers."""
    old = scenes.scene_from_toml(path.read_text(), str(path))
    over = SMALL[path.stem]
    a, b = scenes.build(old, over), scenes.build(path.stem, over)
    for u, v in ((a.state.x, b.state.x), (a.params.mass, b.params.mass), (a.state.rho, b.state.rho)):
        assert np.array_equal(np.asarray(u), np.asarray(v))
    assert np.array_equal(a.model.walls.ghost_base, b.model.walls.ghost_base)
    assert a.model.observers == b.model.observers and a.dt == b.dt and a.c0 == b.c0


def test_a_scene_compiles_only_what_it_names():
    small = {"dx": 0.0125, "length": 2.0, "gauges": [1.0]}
    soliton = scenes.build("soliton", small)
    assert soliton.model.damping is None
    assert not any(isinstance(t, (ArtificialViscosity, DeltaSPHDiffusion)) for t in soliton.model.terms)
    waves = scenes.build("regular-waves", {"dx": 0.03, "gauges": [1.0]})
    assert waves.model.damping is not None
    assert waves.model.observers.runup_wall is None and waves.model.observers.wall_line is None
    assert waves.model.observers.probes == ()
    # a scene file that names a damping zone and no wall observables gets exactly that
    sc = scenes.load("soliton")
    defaults = {k: v for k, v in sc.defaults.items() if k != "probes"}
    mine = dataclasses.replace(
        sc, name="damped", damping={"end": "length"}, probes=None, runup=None, load=None, defaults=defaults
    )
    s = scenes.build(mine, {**small, "damping_length": 0.5})
    assert s.model.damping == (2.0, 0.5)
    assert s.model.observers.runup_wall is None and s.model.observers.probes == ()
    # the diffusion and viscosity keys default to the scene's terms and can be overridden
    v = scenes.build("soliton", {**small, "viscosity": True, "diffusion": "delta-sph"})
    assert any(isinstance(t, ArtificialViscosity) for t in v.model.terms)
    assert any(isinstance(t, DeltaSPHDiffusion) for t in v.model.terms)


def test_term_coefficients_in_the_file_are_the_defaults_of_their_keys():
    sc = scenes.load("dam-break")
    terms = {
        "continuity": {},
        "delta-sph": {"delta": 0.05},
        "pressure": {},
        "gravity": {},
        "viscosity": {"alpha": 0.01},
    }
    mine = dataclasses.replace(sc, name="mine", terms=terms)
    schema = mine.schema()
    assert schema["diffusion"].default == "delta-sph" and schema["delta"].default == 0.05
    assert schema["viscosity"].default is True and schema["alpha"].default == 0.01
    s = scenes.build(mine, {"dx": 0.1})
    assert float(s.params.physics.delta) == pytest.approx(0.05) and float(s.params.physics.alpha) == pytest.approx(0.01)
    assert scenes.scene_from_toml(mine.to_toml()) == mine
    weak = dataclasses.replace(sc, name="weak", terms={**sc.terms, "rusanov": {"beta": 0.25}})
    assert weak.schema()["beta"].default == 0.25 and sc.schema()["beta"].default == 1.0
    assert float(scenes.build(weak, {"dx": 0.1}).params.physics.beta) == pytest.approx(0.25)
    assert scenes.scene_from_toml(weak.to_toml()) == weak
    remap = dataclasses.replace(sc, name="remap", terms={**sc.terms, "shifting": {"shift": 1.5, "shift_ale": True}})
    assert remap.schema()["shifting"].default is True and remap.schema()["shift_ale"].default is True
    (shifting,) = [t for t in scenes.build(remap, {"dx": 0.1}).model.terms if t.name == "shifting"]
    assert (
        shifting.ale
        and not [t for t in scenes.build(sc, {"dx": 0.1, "shifting": True}).model.terms if t.name == "shifting"][0].ale
    )
    assert scenes.scene_from_toml(remap.to_toml()) == remap


BAR = """
name = "bar"
description = "a submerged rectangular bar in a tank"

[parameters.h]
default = 0.3
unit = "m"
doc = "water depth"
min = 0.0
min_open = true

[defaults]
dx = 0.03
t_end = 0.5
snapshot_every = 0.25

[terms.continuity]
[terms.rusanov]
[terms.pressure]
[terms.gravity]

[[walls]]
name = "left"
points = [[0.0, 0.6], [0.0, 0.0]]

[[walls]]
name = "bed"
points = [[0.0, 0.0], [0.99, 0.0], [0.99, 0.15], [1.41, 0.15], [1.41, 0.0], [3.0, 0.0]]

[[walls]]
name = "right"
points = [[3.0, 0.0], [3.0, 0.6]]

[[fluid]]
below = "h"

[domain]
top = 0.9

[gauges]
x = [0.5, 1.2, 2.0]

[probes]
wall = "right"
heights = [0.05]
"""


def test_a_users_scene_file_with_a_submerged_bar_runs_still(tmp_path):
    """The bar's faces and tread lie on lattice lines (0.99 m = 33 δx): the fluid over and
    around it stays at rest (the still-water bound of tests/test_still_water.py, 0.5 s), the
    gauges read the still level over each bed, and the probe on the far wall hydrostatics."""
    path = tmp_path / "bar.toml"
    path.write_text(BAR)
    s = scenes.build(str(path), {"dtype": "float64", "viscosity": True})
    obs = s.model.observers
    assert [g.bed for g in obs.gauges] == [0.0, 0.15, 0.0]
    x = np.asarray(s.state.x)
    assert not np.any((x[:, 0] > 0.99) & (x[:, 0] < 1.41) & (x[:, 1] < 0.15))  # none inside the bar
    r = runner.run(s)
    assert r.status == "completed" and np.sum(r.diagnostics["wall_reflections"]) == 0
    assert np.max(r.diagnostics["max_speed"]) < 0.01 * np.sqrt(9.81 * 0.3)
    np.testing.assert_allclose(r.observables["eta"][-1], 0.0, atol=0.1 * 0.03)
    p_hydro = 1000.0 * 9.81 * (0.3 - 0.05)
    assert abs(r.observables["probes"][-1, 0] - p_hydro) < 0.02 * 1000.0 * 9.81 * 0.3


def test_a_wall_between_lattice_lines_says_so(tmp_path, caplog):
    path = tmp_path / "bar.toml"
    path.write_text(BAR.replace("0.99", "1.0"))
    with caplog.at_level("WARNING"):
        scenes.build(str(path))
    assert "between the lattice lines" in caplog.text and "'bed'" in caplog.text


@pytest.mark.parametrize(
    "edit, words",
    [
        (("[1.41, 0.0], [3.0, 0.0]]", "[1.41, 0.0], [0.5, 0.0]]"), "cross or overlap"),
        (("[1.41, 0.15], [1.41, 0.0]", "[1.41, 0.15], [0.9, 0.16]"), "folds back"),
        (('below = "h"', "box = [[2.0, 0.0], [3.5, 0.2]]"), "outside the walls"),
        (("heights = [0.05]", "heights = [0.7]"), "'probes'"),
        (('wall = "right"\nheights', 'wall = "bed"\nheights'), "is not a straight wall"),
        (("top = 0.9", 'top = "hh * 3"'), "unknown name 'hh'"),
        (("x = [0.5, 1.2, 2.0]", "x = [0.5, 3.5]"), "'gauges'"),
        (("[[fluid]]", "[[fluid]]\nlevel = 3"), "unknown keys"),
    ],
)
def test_bad_geometry_gets_a_one_line_error_naming_it(edit, words, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAR.replace(*edit))
    with pytest.raises(ConfigError, match=words) as e:
        scenes.build(str(path))
    assert "\n" not in str(e.value)


def test_a_bed_profile_from_csv_and_a_bad_row(tmp_path):
    csv = tmp_path / "bed.csv"
    csv.write_text("x,y\n0,0\n0.99,0\n0.99,0.15\n1.41,0.15\n1.41,0\n3,0\n")
    text = BAR.replace(
        "points = [[0.0, 0.0], [0.99, 0.0], [0.99, 0.15], [1.41, 0.15], [1.41, 0.0], [3.0, 0.0]]",
        f"profile = {str(csv)!r}",
    )
    path = tmp_path / "profile.toml"
    path.write_text(text)
    a = scenes.build(str(path))
    inline = tmp_path / "inline.toml"
    inline.write_text(BAR)
    assert np.array_equal(np.asarray(a.state.x), np.asarray(scenes.build(str(inline)).state.x))
    csv.write_text("x,y\n0,0\n0.99,zero\n3,0\n")
    with pytest.raises(ConfigError, match="row 2"):
        scenes.build(str(path))


@pytest.mark.parametrize(
    "change, words",
    [
        ({"terms": {"continuity": {}, "pressure": {}, "gravity": {}, "magic": {}}}, "magic"),
        ({"terms": {"continuity": {}, "rusanov": {}, "delta-sph": {}, "pressure": {}, "gravity": {}}}, "more than one"),
        ({"terms": {"continuity": {}, "pressure": {}, "gravity": {}, "viscosity": {"beta": 1.0}}}, "beta"),
        ({"wave_maker": {"kind": "tsunami", "wall": "piston"}}, "tsunami"),
        ({"wave_maker": {"kind": "goring", "wall": "door"}}, "door"),
        ({"probes": {"wall": "window"}}, "window"),
        ({"defaults": {"colour": 1.0}}, "colour"),
        ({"defaults": {"a": -1.0}}, "'a'"),
    ],
)
def test_bad_scene_files_name_what_is_wrong(change, words):
    sc = scenes.load("soliton")
    with pytest.raises(ConfigError, match=words):
        dataclasses.replace(sc, **change)


def test_unknown_scene_and_unknown_file_keys():
    with pytest.raises(ConfigError, match="unknown scene"):
        scenes.load("no-such-scene")
    with pytest.raises(ConfigError, match="unknown keys"):
        scenes.scene_from_toml(scenes.load("soliton").to_toml() + "\n[extra]\nx = 1\n")


def test_a_new_file_beside_the_shipped_ones_is_listed_and_a_broken_one_reported(tmp_path, monkeypatch):
    for name in ("soliton", "dam-break"):
        (tmp_path / f"{name}.toml").write_text((scenes.SCENE_DIR / f"{name}.toml").read_text())
    (tmp_path / "my-tank.toml").write_text(BAR.replace('"bar"', '"my-tank"'))
    (tmp_path / "broken.toml").write_text("name = 'broken'\n")
    monkeypatch.setattr(scene_file, "SCENE_DIR", tmp_path)
    assert scene_file.scene_names() == ["dam-break", "soliton", "broken", "my-tank"]
    good, bad = scene_file.load_all()
    assert list(good) == ["dam-break", "soliton", "my-tank"] and list(bad) == ["broken"]
    assert "missing keys" in bad["broken"]


def test_describe_says_what_a_scene_builds():
    lines = scenes.describe("composite-beach", {"dx": 0.0272})
    text = "\n".join(lines)
    assert "walls: piston, bed, wall" in text and "series piston on wall 'piston'" in text
    assert "particles" in lines[-1]


def test_a_measured_paddle_signal_drives_the_piston(tmp_path):
    t = np.linspace(0.0, 2.0, 201)
    x = 0.02 * np.sin(np.pi * t) ** 2
    csv = tmp_path / "paddle.csv"
    np.savetxt(csv, np.stack([t + 100.0, x], axis=1), delimiter=",", header="t,x", comments="")
    sc = scenes.load("regular-waves")
    paddle = dataclasses.replace(
        sc,
        name="paddle",
        wave_maker={"kind": "series", "wall": "piston"},
        defaults={"dx": 0.03, "h": 0.3, "length": 3.0, "gauges": [1.0]},
    )
    s = scenes.build(paddle, {"stroke_file": str(csv), "damping_length": 0.9})  # t = 0 at the first sample
    piston = s.model.walls.walls[1]
    off, vel = piston.motion(0.5, s.params.walls)
    assert float(off[0]) == pytest.approx(0.02 * np.sin(0.5 * np.pi) ** 2, abs=1e-6)
    assert float(vel[0]) == pytest.approx(0.0, abs=2e-3)
    later = scenes.build(paddle, {"stroke_file": str(csv), "damping_length": 0.9, "stroke_t0": 99.5})
    off, _ = later.model.walls.walls[1].motion(1.0, later.params.walls)
    assert float(off[0]) == pytest.approx(0.02 * np.sin(0.5 * np.pi) ** 2, abs=1e-6)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,0\n0,1\n")
    with pytest.raises(ConfigError, match="stroke_file"):
        scenes.build(paddle, {"stroke_file": str(bad), "damping_length": 0.9})


def test_the_composite_beach_drives_its_piston_by_the_laboratory_paddle():
    s = scenes.build("composite-beach", {"dx": 0.0272})
    piston = s.model.walls.walls[0]
    start, _ = piston.motion(0.0, s.params.walls)
    end, _ = piston.motion(10.0, s.params.walls)  # 268 s on the laboratory clock: the stroke is over
    assert float(start[0]) == 0.0
    assert float(end[0]) == pytest.approx(0.1119 + 0.1448, abs=1e-6)  # case b: from -0.1448 m to 0.1119 m
    assert [round(g.x, 2) for g in s.model.observers.gauges] == [14.06, 15.04, 17.22, 19.4, 20.86, 22.33, 22.8]
    beds = [g.bed for g in s.model.observers.gauges]
    assert beds[0] == 0.0 and beds[3] == pytest.approx(4.36 / 53) and beds[-1] > beds[-2] > beds[-3]


COMPOSITE = """
name = "composite-still"
description = "still water over the USACE composite bed, its flat part shortened to 1 m"

[parameters.h]
default = 0.218
unit = "m"
doc = "depth over the flat part"

[defaults]
dx = 0.02725
t_end = 1.0
snapshot_every = 1.0

[terms.continuity]
[terms.rusanov]
[terms.pressure]
[terms.gravity]

[[walls]]
name = "left"
points = [[0.0, 0.5], [0.0, 0.0]]

[[walls]]
name = "bed"
points = [[0.0, 0.0], [1.0, 0.0], [5.36, "4.36 / 53"], [8.29, "4.36 / 53 + 2.93 / 150"],
          [9.19, "4.36 / 53 + 2.93 / 150 + 0.9 / 13"]]

[[walls]]
name = "wall"
points = [[9.19, "4.36 / 53 + 2.93 / 150 + 0.9 / 13"], [9.19, 0.5]]

[[fluid]]
below = "h"
fill = "columns"

[domain]
top = 0.6
lattice = { x = [0.0, 9.19], y = [0.0, "h"] }
"""


@pytest.fixture(scope="module")
def composite_still(tmp_path_factory):
    path = tmp_path_factory.mktemp("composite") / "composite.toml"
    path.write_text(COMPOSITE)
    s = scenes.build(str(path), {"viscosity": True, "cfl": 1.0})
    r = runner.run(s)
    h = 0.218
    x = np.asarray(r.state.x, dtype=float)
    p = np.asarray(eos.pressure(eos.Tait(1000.0, s.c0, 7.0), np.asarray(r.state.rho, dtype=float)))
    below = x[:, 1] < h - 3 * s.dx
    p_err = np.max(np.abs(p[below] - 1000.0 * 9.81 * (h - x[below, 1]))) / (1000.0 * 9.81 * h)
    speed = np.max(r.diagnostics["max_speed"]) / np.sqrt(9.81 * h)
    return s, r, p_err, speed


def test_still_water_over_a_composite_bed_holds_its_walls_and_a_column_fill_keeps_it_near_rest(composite_still):
    """Flat, 1:53, 1:150 (a reflex kink of the fluid), 1:13 and a vertical wall, at h/8, 1 s in
    float32 with the viscosity on. Filled on the horizontal lattice (gaps of up to 1.4 δx over
    the slopes) the largest speed reached 0.54 √(gH) and the pressure 13 % of ρ0 g H off
    hydrostatics."""
    s, r, p_err, speed = composite_still
    assert s.model.walls.boundary.convex.count(False) == 1  # the 1:53 -> 1:150 kink
    assert r.status == "completed" and np.sum(r.diagnostics["wall_reflections"]) == 0
    assert speed < 0.054 and p_err < 0.05


def test_still_water_over_a_composite_bed_is_as_still_as_the_flat_tank(composite_still):
    """The still-water tank's bounds (tests/test_still_water.py): pressure within 2 % of ρ0 g H of
    hydrostatics below 3 δx, the largest speed under 2 % of √(gH). Measured: 1.2 % and 0.015
    (1.1 % and 0.015 with the top row's cell alone taking what is left, 0.021 with cells up to
    9δx/8 tall in the top four).
    With each column's rows spread evenly over its depth (every row shifted where the row
    count changes) it was 2.9 % and 0.037."""
    _, _, p_err, speed = composite_still
    assert p_err < 0.02 and speed < 0.02


def test_a_column_fill_keeps_its_rows_a_cell_apart_from_the_bed_up():
    """Each column: the lowest particle half a cell above the bed, the rows δx apart, what is
    left of the depth over whole rows shared equally by the top four rows (all but the lowest
    in a shallower column), their cells between 3δx/4 and δx five rows deep and more, δx/2 and
    δx shallower (none taller than δx); the cells fill the column to the level exactly, and the
    ghosts under it continue it, the first the lowest particle's mirror image through the bed.
    A column under 1.5 δx deep is one cell; one a round-off deeper than whole rows is whole rows."""
    dx, level = 0.05, 0.3
    walls = (
        wl.wall("left", [[0.0, 0.5], [0.0, 0.0]]),
        wl.wall("bed", [[0.0, 0.0], [1.0, 0.0], [3.0, 0.2]]),
        wl.wall("right", [[3.0, 0.2], [3.0, 0.5]]),
    )
    pts, hx, rows, columns = scenes._columns(walls, 0.0, 3.0, level, dx)
    assert hx == pytest.approx(dx) and len(columns) == 60
    counts = set()
    for xc, bed, _, lowest in columns:
        mine = np.abs(pts[:, 0] - xc) < 1e-9
        y, h = pts[mine, 1], rows[mine]
        n = len(y)
        top = min(4, n - 1)
        assert bed == pytest.approx(0.0 if xc < 1.0 else 0.1 * (xc - 1.0))
        assert y[0] - bed == pytest.approx(dx / 2) and lowest == pytest.approx(dx / 2)
        assert np.allclose(h[:-top], dx) and np.allclose(h[-top:], h[-1])
        assert (0.75 * dx if n >= 5 else 0.5 * dx) - 1e-12 <= h[-1] <= dx + 1e-12
        assert bed + np.sum(h) == pytest.approx(level) and y[-1] == pytest.approx(level - h[-1] / 2)
        counts.add(n)
    assert counts == {3, 4, 5, 6}  # the depth 0.3 m to 0.1025 m: 6 to 2.05 δx
    assert np.allclose(scenes._column_rows(1.4 * dx, dx), [1.4 * dx])
    assert len(scenes._column_rows(9 * dx * (1 + 1e-6), dx)) == 9
    ghosts, owners = scenes._column_ghosts(walls, (np.zeros((0, 2)), np.zeros(0, np.int32)), columns, 3 * dx, dx)
    xc, bed = columns[30][0], columns[30][1]
    below = np.sort(ghosts[np.abs(ghosts[:, 0] - xc) < 1e-9, 1])[::-1]
    assert below[0] == pytest.approx(bed - columns[30][3]) and np.allclose(-np.diff(below), dx)


def test_still_water_in_the_impact_flume_stays_level_over_its_beach():
    """The impact flume at δx = 0.08 m (9 particles over the 0.713 m depth), the wave maker
    still, 2 s: the column fill keeps the level within 1.5 mm at 6 and 9 m (over the beach,
    which starts at 3.95 m) and the pressure within 2 % of ρ0 g h of hydrostatics. Filled on
    the horizontal lattice the beach's ghosts under the gaps were dry: the level fell 37 and
    56 mm and the pressure was 11 % off. (Nearer the wall, 2 δx deep and less, the water's
    edge slides up the beach and draws the level down: 11 mm at 11 m.)"""
    still = {"dx": 0.08, "a": 1e-5, "t_end": 2.0, "snapshot_every": 2.0, "gauges": [6.0, 9.0], "cfl": 1.0}
    s = scenes.build("impact", still)
    r = runner.run(s)
    h = 0.713
    assert r.status == "completed"
    assert np.max(np.abs(r.observables["eta"])) < 0.0015
    x = np.asarray(r.state.x, dtype=float)
    p = np.asarray(eos.pressure(eos.Tait(1000.0, s.c0, 7.0), np.asarray(r.state.rho, dtype=float)))
    below = x[:, 1] < h - 3 * s.dx
    assert np.max(np.abs(p[below] - 1000.0 * 9.81 * (h - x[below, 1]))) / (1000.0 * 9.81 * h) < 0.02
