"""Scene files: the shipped TOML files, the Scene object, and what a scene leaves out."""

import numpy as np
import pytest

from jsph import scenes
from jsph.config import ConfigError
from jsph.terms import ArtificialViscosity, DeltaSPHDiffusion


@pytest.mark.parametrize("name", list(scenes.SCENES))
def test_scene_file_round_trips_and_builds_the_same(name, tmp_path):
    sc = scenes.load(name)
    assert (scenes.SCENE_DIR / f"{name}.toml").is_file()
    again = scenes.scene_from_toml(sc.to_toml())
    assert again == sc
    path = tmp_path / f"my-{name}.toml"
    path.write_text(sc.to_toml())
    over = {"dx": 0.1} if name == "dam-break" else {"dx": sc.defaults["h"] / 8}
    a, b = scenes.build(name, over), scenes.build(str(path), over)
    assert a.model.n_fluid == b.model.n_fluid and a.model.n_ghosts == b.model.n_ghosts
    assert [type(t) for t in a.model.terms] == [type(t) for t in b.model.terms]
    assert a.model.damping == b.model.damping and a.model.observers == b.model.observers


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
    mine = scenes.Scene(
        **{**sc.__dict__, "name": "damped", "damping": True, "observables": ("gauges",), "defaults": defaults}
    )
    s = scenes.build(mine, {**small, "damping_length": 0.5})
    assert s.model.damping == (2.0, 0.5)
    assert s.model.observers.runup_wall is None and s.model.observers.probes == ()
    # the diffusion and viscosity keys default to the scene's terms and can be overridden
    v = scenes.build("soliton", {**small, "viscosity": True, "diffusion": "delta-sph"})
    assert any(isinstance(t, ArtificialViscosity) for t in v.model.terms)
    assert any(isinstance(t, DeltaSPHDiffusion) for t in v.model.terms)


@pytest.mark.parametrize(
    "change, words",
    [
        ({"terms": ("continuity", "pressure", "gravity", "magic")}, "magic"),
        ({"terms": ("continuity", "rusanov", "delta-sph", "pressure", "gravity")}, "more than one"),
        ({"walls": ("bottom", "piston")}, "walls"),
        ({"wave_maker": "tsunami"}, "wave_maker"),
        ({"observables": ("gauges", "sonar")}, "sonar"),
        ({"defaults": {"colour": 1.0}}, "colour"),
        ({"defaults": {"a": -1.0}}, "'a'"),
    ],
)
def test_bad_scene_files_name_what_is_wrong(change, words):
    sc = scenes.load("soliton")
    with pytest.raises(ConfigError, match=words):
        scenes.Scene(**{**sc.__dict__, **change})


def test_unknown_scene_and_unknown_file_keys():
    with pytest.raises(ConfigError, match="unknown scene"):
        scenes.load("no-such-scene")
    with pytest.raises(ConfigError, match="unknown keys"):
        scenes.scene_from_toml(scenes.load("soliton").to_toml() + "\n[extra]\nx = 1\n")


def test_a_measured_paddle_signal_drives_the_piston(tmp_path):
    t = np.linspace(0.0, 2.0, 201)
    x = 0.02 * np.sin(np.pi * t) ** 2
    csv = tmp_path / "paddle.csv"
    np.savetxt(csv, np.stack([t, x], axis=1), delimiter=",", header="t,x", comments="")
    sc = scenes.load("regular-waves")
    paddle = scenes.Scene(
        **{
            **sc.__dict__,
            "name": "paddle",
            "wave_maker": "series",
            "defaults": {"dx": 0.03, "h": 0.3, "length": 3.0, "gauges": [1.0]},
        }
    )
    s = scenes.build(paddle, {"stroke_file": str(csv), "damping_length": 0.9})
    piston = s.model.walls.walls[1]
    off, vel = piston.motion(0.5, s.params.walls)
    assert float(off[0]) == pytest.approx(0.02 * np.sin(0.5 * np.pi) ** 2, abs=1e-6)
    assert float(vel[0]) == pytest.approx(0.0, abs=2e-3)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,0\n0,1\n")
    with pytest.raises(ConfigError, match="stroke_file"):
        scenes.build(paddle, {"stroke_file": str(bad), "damping_length": 0.9})
