"""Tests run in float64 with rank promotion raising, so a broadcast slip is an error.

They run on one CPU device per process (``JSPH_CPU_DEVICES=1``, before jsph is imported):
pytest-xdist's workers already fill the cores, and on two devices a worker would compute
everything outside the split pair pass twice. The split pass itself is tested against the
one-device pass in ``test_row_split.py`` (five devices, sums and tangents; gradients in the slow set).

Compiled programs are shared through a JAX compilation cache in a temporary folder that
lives as long as the test run (``JAX_COMPILATION_CACHE_DIR``, set before jax is imported,
so the xdist workers, the notebooks' kernels and the subprocesses use it too): the many
tests that build the same scene compile its chunk once. It is removed when the run ends.
"""

import os
import shutil
import tempfile

os.environ.setdefault("JSPH_CPU_DEVICES", "1")
if "JAX_COMPILATION_CACHE_DIR" not in os.environ:
    os.environ["JAX_COMPILATION_CACHE_DIR"] = tempfile.mkdtemp(prefix="jsph-test-jax-cache-")
    os.environ["JSPH_TEST_OWNS_CACHE"] = os.environ["JAX_COMPILATION_CACHE_DIR"]
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")

import jax  # noqa: E402
import pytest  # noqa: E402

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_numpy_rank_promotion", "raise")


@pytest.fixture
def tmp_h5(tmp_path):
    return str(tmp_path / "run.h5")


def pytest_unconfigure(config):
    """The process that made the compilation cache (the xdist controller) removes it."""
    owned = os.environ.get("JSPH_TEST_OWNS_CACHE")
    if owned and owned == os.environ.get("JAX_COMPILATION_CACHE_DIR") and not hasattr(config, "workerinput"):
        shutil.rmtree(owned, ignore_errors=True)
