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
