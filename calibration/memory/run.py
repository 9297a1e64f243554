"""Memory of one reverse-mode gradient over the whole run, with and without checkpointing.

For two run lengths of the small float64 soliton flume of the tests (h = 0.1 m, a = 0.03 m,
dx = 0.0125 m, 1 m flume, gauge at 0.3 m), the gradient of the least-squares loss in (a, h)
is compiled three ways and XLA's own memory analysis of the compiled program is read
(temporary buffers: what the tape costs; nothing is run):

- reverse mode, no checkpoint: the scan stores every step's intermediates;
- reverse mode with ``checkpoint=True``: each chunk of ``CHUNK`` steps under
  ``jax.checkpoint`` and each step inside it too: the chunk ends and one chunk's step states
  are stored, and one step's intermediates at a time;
- forward mode (``jax.jacfwd``, the default): no tape.

Run from the repository root:  python calibration/memory/run.py   (writes result.json here)
"""

import json
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp

jax.config.update("jax_enable_x64", True)

from jsph import calibrate as cal  # noqa: E402
from jsph import provenance  # noqa: E402

HERE = Path(__file__).parent
CHUNK = 20
SMALL = {"dx": 0.0125, "length": 1.0, "dtype": "float64", "cfl": 1.0}


def temp_mb(fn, z) -> float:
    compiled = jax.jit(fn).lower(z).compile()
    return compiled.memory_analysis().temp_size_in_bytes / 2**20


def main():
    rows = []
    for t_end in (0.1, 0.2):
        fm = cal.forward_model("soliton", 0.3, t_end, {"a": 0.03, "h": 0.1}, SMALL, chunk_steps=CHUNK)
        z = jnp.stack([cal.to_free({"a": 0.03, "h": 0.1})[k] for k in ("a", "h")])

        def loss(z, checkpoint, fm=fm):
            theta = cal.from_free({"a": z[0], "h": z[1]})
            eta, _ = cal.simulate(fm, theta["a"], theta["h"], checkpoint=checkpoint)
            return 0.5 * jnp.sum(eta**2)

        t0 = time.perf_counter()
        row = {
            "t_end_s": t_end,
            "steps": fm.n_steps,
            "chunk_steps": CHUNK,
            "n_particles": fm.setup.model.n_fluid,
            "reverse_no_checkpoint_mb": temp_mb(jax.grad(lambda z: loss(z, False)), z),
            "reverse_checkpointed_mb": temp_mb(jax.grad(lambda z: loss(z, True)), z),
            "forward_mb": temp_mb(jax.jacfwd(lambda z: loss(z, False)), z),
            "primal_mb": temp_mb(lambda z: loss(z, False), z),
        }
        row["compile_s"] = time.perf_counter() - t0
        print(json.dumps(row), flush=True)
        rows.append(row)
    (HERE / "result.json").write_text(
        json.dumps({"device": str(jax.devices()[0]), "rows": rows, "provenance": provenance.record()}, indent=1)
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
