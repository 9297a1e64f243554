"""jsph: a JAX-vectorised, differentiable weakly compressible SPH solver for water waves.

On the CPU, jsph's pair passes split their receiver rows over several host devices, one per
core (:func:`jsph.pairs.pair_sum`): XLA's CPU code runs a pass over a few ten thousand rows
on one core only. Importing jsph therefore asks JAX for one CPU device per core available
to the process, before JAX starts its backends; ``JSPH_CPU_DEVICES=n`` in the environment
asks for n instead (1 keeps JAX's single CPU device). Nothing changes when JAX has already
started (the devices it has are used) or when the default backend is a GPU.
"""

import os

__version__ = "0.2.0"


def _cpu_devices() -> int:
    """CPU devices to ask JAX for: ``JSPH_CPU_DEVICES``, else the cores this process may use."""
    wanted = os.environ.get("JSPH_CPU_DEVICES", "").strip()
    if wanted:
        if not wanted.isdigit() or int(wanted) < 1:
            raise ValueError(f"JSPH_CPU_DEVICES={wanted!r}: allowed a whole number >= 1")
        return int(wanted)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _ask_for_cpu_devices() -> None:
    import jax

    if "xla_force_host_platform_device_count" in os.environ.get("XLA_FLAGS", ""):
        return  # the caller chose
    try:
        jax.config.update("jax_num_cpu_devices", _cpu_devices())
    except RuntimeError:  # the backends have started: keep what they have
        pass


_ask_for_cpu_devices()
