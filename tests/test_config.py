import pytest

from jsph import scenes
from jsph.config import ConfigError


@pytest.mark.parametrize(
    "over, words",
    [
        ({"nonsense": 1}, ["unknown config key", "'nonsense'"]),
        ({"dx": "fine"}, ["'dx'", "float in (0, inf)"]),
        ({"dx": -0.01}, ["'dx'", "(0, inf)"]),
        ({"h": 0.0}, ["'h'", "(0, inf)"]),
        ({"dx": 0.1}, ["'dx'", "at least 8 particles", "'h'"]),
        ({"cfl": 3.0}, ["'cfl'", "(0, 1.2]"]),
        ({"cfl": 1.2, "kernel": "wendland"}, ["'cfl'", "(0, 1.0]", "'wendland'"]),
        ({"kernel": "cubic"}, ["'kernel'", "gaussian", "wendland"]),
        ({"viscosity": 1}, ["'viscosity'", "true or false"]),
        ({"chunk_steps": 2.5}, ["'chunk_steps'", "int"]),
    ],
)
def test_bad_input_is_named(over, words):
    with pytest.raises(ConfigError) as e:
        scenes.build("still-water", over)
    for w in words:
        assert w in str(e.value)


def test_unknown_scene():
    with pytest.raises(ConfigError, match="unknown scene 'lake'"):
        scenes.build("lake")


def test_a_built_configuration_is_typed_and_frozen():
    """A setup's configuration has every key of its scene's schema, each of its entry's type,
    read by attribute (or, as a read-only mapping, by key); it cannot be changed in place, and
    a changed copy is checked again."""
    import dataclasses

    from jsph.config import Config

    s = scenes.build("soliton", {"dx": 0.0125, "gauges": "0.5, 1.5"})
    cfg = s.config
    assert isinstance(cfg, Config)
    assert set(cfg) == set(scenes.load("soliton").schema())
    assert cfg.dx == cfg["dx"] == 0.0125 and cfg.gauges == (0.5, 1.5)
    for key, kind in cfg.types().items():
        assert cfg[key] is None or isinstance(cfg[key], kind), key
    with pytest.raises(AttributeError, match="frozen"):
        cfg.dx = 0.01
    with pytest.raises(TypeError):
        cfg["dx"] = 0.01
    with pytest.raises(AttributeError, match="no config key 'dz'"):
        _ = cfg.dz
    assert cfg.replace(dx=0.01).dx == 0.01 and cfg.dx == 0.0125
    with pytest.raises(ConfigError, match="config key 'dx'"):
        cfg.replace(dx=-1.0)
    assert dataclasses.replace(s, config=cfg.replace(t_end=1.0)).config.t_end == 1.0
