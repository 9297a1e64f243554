"""Tests run in float64 with rank promotion raising, so a broadcast slip is an error."""

import jax
import pytest

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_numpy_rank_promotion", "raise")


@pytest.fixture
def tmp_h5(tmp_path):
    return str(tmp_path / "run.h5")
