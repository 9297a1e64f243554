"""How fast the depth's tangent grows in still water, by numerical model.

A flat flume at rest (the ``soliton`` scene: 3 m, h = 0.218 m as the composite beach's,
dx = h/8, CFL 0.5, c0 = 10 √(1.3 g h) as the ``composite-beach`` scene's, a = 10⁻⁶ m), run
8 s with the tangent of every particle's position in h (``jax.jvp`` through the
calibration's column stretch, as a fit computes ∂η/∂h). Still water has no physical
response to h beyond the stretch itself, so every growth of |∂x/∂h| is the model's own
instability: its rate is the largest Lyapunov exponent that a fit's tangents meet before
any wave arrives. Per case: |∂x/∂h| (largest and median over the particles) and the
particles' largest displacement every 0.1 s, the growth rate fitted over 2-8 s.

Run from the repository root:
    python calibration/diagnostics/still_tangent_growth.py [CASE ...]
CASE: a name below (default: all). Writes calibration/diagnostics/still_tangent_growth.json
(one entry per case run, with provenance).
"""

import sys
import time
from pathlib import Path

import jax
import numpy as np
from cases import run_cases

CASES = {
    "rusanov": {},
    "rusanov, float64": {"dtype": "float64"},
    "viscosity 0.02": {"viscosity": True, "alpha": 0.02},
    "viscosity 0.1": {"viscosity": True, "alpha": 0.1},
    "delta-SPH": {"diffusion": "delta-sph"},
    "delta-SPH + viscosity 0.02": {"diffusion": "delta-sph", "viscosity": True, "alpha": 0.02},
    "shifting": {"shifting": True},
}
H, DX, LENGTH, T_END = 0.218, 0.218 / 8, 3.0, 8.0
HERE = Path(__file__).parent
OUT = HERE / "still_tangent_growth.json"


def measure(extra: dict) -> dict:
    import jax.numpy as jnp

    from jsph import calibrate as cal

    cfg = {"dx": DX, "length": LENGTH, "cfl": 0.5, "c0_factor": 10 * 1.3**0.5, **extra}
    fm = cal.forward_model("soliton", [LENGTH / 2], T_END, {"a": 1e-6, "h": H}, cfg)
    s = fm.setup
    dtype = s.state.x.dtype
    n_chunks = -(-fm.n_steps // fm.chunk_steps)

    def run(h):
        state, mass = cal.initial_state(fm, h)
        params = s.params._replace(
            mass=mass, walls={"a": jnp.asarray(1e-6, dtype), "h": h}, physics=s.params.physics._replace(level=h)
        )

        def body(carry, k):
            state, nbrs = carry
            out = fm._chunk(state, nbrs, k * fm.chunk_steps * jnp.asarray(s.dt, dtype), fm.chunk_steps, params)
            return (out.state, out.nbrs), out.state.x

        return jax.lax.scan(body, (state, fm.nbrs), jnp.arange(n_chunks))[1]

    start = time.perf_counter()
    h = jnp.asarray(H, dtype)
    xs, dxs = jax.block_until_ready(jax.jit(lambda h: jax.jvp(run, (h,), (jnp.ones_like(h),)))(h))
    wall = time.perf_counter() - start
    x0, xs, dxs = np.asarray(s.state.x, float), np.asarray(xs, float), np.asarray(dxs, float)
    t = (np.arange(n_chunks) + 1) * fm.chunk_steps * s.dt
    size = np.linalg.norm(dxs, axis=2)
    largest, median = size.max(axis=1), np.median(size, axis=1)
    moved = np.linalg.norm(xs - x0, axis=2).max(axis=1)
    late = (t >= 2.0) & np.isfinite(largest)
    rate = float(np.polyfit(t[late], np.log(largest[late]), 1)[0]) if late.sum() > 2 else float("nan")
    worst = int(np.argmax(np.where(np.isfinite(size[-1]), size[-1], -1.0)))
    return {
        "config": cfg,
        "particles": int(x0.shape[0]),
        "steps": fm.n_steps,
        "wall_time_s": wall,
        "finite": bool(np.all(np.isfinite(size))),
        "growth_rate_per_s": rate,
        "largest_at_end": float(largest[-1]),
        "median_at_end": float(median[-1]),
        "largest_at_end_from": [float(v) for v in x0[worst]],
        "displacement_at_end_m": float(moved[-1]),
        "series": {"t": t.tolist(), "largest": largest.tolist(), "median": median.tolist(), "moved_m": moved.tolist()},
    }


def main() -> int:
    def describe(name, entry):
        return (
            f"{name:18s} growth {entry['growth_rate_per_s']:6.2f} /s  |dx/dh| largest {entry['largest_at_end']:9.3g} "
            f"median {entry['median_at_end']:8.3g}  moved {entry['displacement_at_end_m']:.4f} m  "
            f"({entry['wall_time_s']:.0f} s)"
        )

    return 0 if run_cases(CASES, OUT, measure, describe, sys.argv[1:]) is not None else 2


if __name__ == "__main__":
    sys.exit(main())
