"""A soliton's tangents at a gauge against central differences, with and without viscosity.

The ``soliton`` scene as the composite beach's case b in its flat part: h = 0.218 m,
a = 0.0576 m, dx = h/8, CFL 0.5, c0 = 10 √(1.3 g h), a 6 m flume, the gauge at 4 m, 5 s
(the crest passes at 3.6 s), in the dtype a fit runs (float32 unless the case says):
∂η/∂a and ∂η/∂h by forward mode (``jax.jvp``, as the fit computes its Jacobian) against
central differences with a relative step of 10⁻³. Per case, over the wave's passage (η above
a tenth of its crest, and 0.5 s after) and before it: the largest difference and its RMS
against the differences' RMS.

Run from the repository root:
    python calibration/diagnostics/soliton_tangent_vs_fd.py [CASE ...]
CASE: a name below (default: all). Writes calibration/diagnostics/soliton_tangent_vs_fd.json
(one entry per case, with provenance) and its figure docs/figures/soliton_tangent_vs_fd.png.
"""

import json
import sys
import time
from pathlib import Path

import jax
import numpy as np
from cases import run_cases

CASES = {
    "rusanov": {},
    "viscosity 0.02": {"viscosity": True, "alpha": 0.02},
    "viscosity 0.02, float64": {"viscosity": True, "alpha": 0.02, "dtype": "float64"},
}
H, A, DX, LENGTH, GAUGE, T_END, STEP = 0.218, 0.0576, 0.218 / 8, 6.0, 4.0, 5.0, 1e-3
HERE = Path(__file__).parent
OUT = HERE / "soliton_tangent_vs_fd.json"


def measure(extra: dict) -> dict:
    import jax.numpy as jnp

    from jsph import calibrate as cal

    cfg = {"dx": DX, "length": LENGTH, "cfl": 0.5, "c0_factor": 10 * 1.3**0.5, **extra}
    fm = cal.forward_model("soliton", [GAUGE], T_END, {"a": A, "h": H}, cfg)
    dtype = fm.setup.state.x.dtype

    def gauge(a, h):
        return cal.simulate_gauges(fm, a, h)[0][:, 0]

    start = time.perf_counter()
    tangents = jax.jit(
        lambda a, h: jax.vmap(lambda v: jax.jvp(gauge, (a, h), (v[0], v[1])), out_axes=(None, 0))(
            jnp.eye(2, dtype=dtype)
        )
    )
    eta, d_eta = jax.block_until_ready(tangents(jnp.asarray(A, dtype), jnp.asarray(H, dtype)))
    t_tangent = time.perf_counter() - start
    plain = jax.jit(gauge)

    def central(da, dh, size):
        up = plain(jnp.asarray(A + da, dtype), jnp.asarray(H + dh, dtype))
        down = plain(jnp.asarray(A - da, dtype), jnp.asarray(H - dh, dtype))
        return (np.asarray(up, float) - np.asarray(down, float)) / (2 * size)

    start = time.perf_counter()
    fd = {"a": central(STEP * A, 0.0, STEP * A), "h": central(0.0, STEP * H, STEP * H)}
    t_fd = time.perf_counter() - start
    eta = np.asarray(eta, float)
    jvp = {"a": np.asarray(d_eta[0], float), "h": np.asarray(d_eta[1], float)}
    t = fm.t
    wet = t[eta > 0.1 * eta.max()]
    parts = {"before the wave": t < wet[0], "the wave": (t >= wet[0]) & (t <= wet[-1] + 0.5)}
    summary = {}
    for p in ("a", "h"):
        for name, m in parts.items():
            diff = jvp[p][m] - fd[p][m]
            summary[f"{p}, {name}"] = {
                "max_abs_fd": float(np.abs(fd[p][m]).max()),
                "max_abs_jvp": float(np.abs(jvp[p][m]).max()),
                "max_abs_jvp_minus_fd": float(np.abs(diff).max()),
                "rms_jvp_minus_fd_over_rms_fd": float(np.sqrt(np.mean(diff**2) / np.mean(fd[p][m] ** 2))),
            }
    return {
        "config": cfg,
        "particles": int(fm.setup.state.x.shape[0]),
        "steps": fm.n_steps,
        "wall_time_s": {"tangents": t_tangent, "differences": t_fd},
        "crest_m": float(eta.max()),
        "crest_t_s": float(t[np.argmax(eta)]),
        "summary": summary,
        "series_every_10_steps": {
            "t": t[::10].tolist(),
            "eta": eta[::10].tolist(),
            **{f"jvp_{p}": jvp[p][::10].tolist() for p in jvp},
            **{f"fd_{p}": fd[p][::10].tolist() for p in fd},
        },
    }


def figure(record: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = list(record["cases"])
    fig, axes = plt.subplots(2, len(cases), figsize=(3.6 * len(cases), 5), sharex=True, squeeze=False)
    for col, name in enumerate(cases):
        s = record["cases"][name]["series_every_10_steps"]
        for row, (p, unit) in enumerate((("a", "m/m"), ("h", "m/m"))):
            ax = axes[row, col]
            ax.plot(s["t"], s[f"fd_{p}"], "C1-", lw=1.4, label=f"central differences, step {STEP:g}")
            ax.plot(s["t"], s[f"jvp_{p}"], "C0-", lw=0.8, label="forward-mode tangent")
            ax.set_xlim(2.0, T_END)
            if col == 0:
                ax.set_ylabel(f"∂η/∂{p} at {GAUGE:g} m ({unit})")
            if row == 0:
                ax.set_title(name, fontsize=9)
            if row == 1:
                ax.set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE.parents[1] / "docs" / "figures" / "soliton_tangent_vs_fd.png", dpi=110)


def main() -> int:
    def describe(name, entry):
        return f"{name}: crest {entry['crest_m'] * 1e3:.2f} mm, " + json.dumps(entry["summary"])

    record = run_cases(CASES, OUT, measure, describe, sys.argv[1:])
    if record is None:
        return 2
    figure(record)
    return 0


if __name__ == "__main__":
    sys.exit(main())
