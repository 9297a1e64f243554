"""Tests run in float64 with rank promotion raising, so a broadcast slip is an error.

They run on one CPU device per process (``JSPH_CPU_DEVICES=1``, before jsph is imported):
pytest-xdist's workers already fill the cores, and on two devices a worker would compute
everything outside the split pair pass twice. The split pass itself is tested against the
one-device pass in ``test_row_split.py`` (five devices, sums and derivatives).
"""

import os

os.environ.setdefault("JSPH_CPU_DEVICES", "1")

import jax  # noqa: E402
import pytest  # noqa: E402

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_numpy_rank_promotion", "raise")


@pytest.fixture
def tmp_h5(tmp_path):
    return str(tmp_path / "run.h5")
