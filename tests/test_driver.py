"""The driver: the neighbour list's one owner, chunks of steps, overflow redone."""

import ast
from pathlib import Path

import numpy as np
import pytest

from jsph import runner, scenes
from jsph.driver import GROWTH, Driver, neighbour_list

JSPH = Path(__file__).parent.parent / "jsph"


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


@pytest.mark.slow  # the runner's overflow test above goes through a Driver the same way, in the default suite
def test_a_driver_grows_its_list_until_the_chunk_fits_and_goes_on_from_it():
    s = scenes.build("dam-break", {"dx": 0.1, "dtype": "float64", "capacity_multiplier": 0.5})
    d = Driver.start(s.model, s.params, s.dt, s.state, length=10)
    small = d.capacity
    out = d.advance(s.state, 0, 10)
    assert d.redone >= 1 and d.multiplier == 0.5 * GROWTH**d.redone and d.capacity > small
    assert int(out.steps) == 10 and not bool(d.nbrs.did_buffer_overflow)
    again = d.advance(out.state, 10, 5)  # from the list the last chunk left
    assert int(again.steps) == 5
    fresh = neighbour_list(s.model, 0.0, s.state.x, s.params, multiplier=1.25)
    assert not bool(fresh.did_buffer_overflow)


def test_nothing_outside_the_driver_allocates_or_updates_a_neighbour_list():
    """jax-md's own list is timed on its own by ``jsph bench block-jaxmd`` (bench.reference_block):
    that reference is the one other place, and it never touches jsph's lists."""
    offenders = []
    for path in sorted(JSPH.rglob("*.py")):
        if path.name in ("driver.py", "neighbours.py"):
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == "jsph.neighbours":
                bad = [a.name for a in node.names if a.name in ("allocate", "update", "neighbour_fns", "cell_list_fns")]
                if bad:
                    offenders.append(f"{path.name}: imports {bad}")
            if isinstance(node, ast.Attribute) and node.attr in ("allocate", "update") and path.name != "bench.py":
                if isinstance(node.value, ast.Name) and node.value.id in ("fns", "nbrs", "nb"):
                    offenders.append(f"{path.name}:{node.lineno}: {node.value.id}.{node.attr}")
    assert not offenders, offenders
