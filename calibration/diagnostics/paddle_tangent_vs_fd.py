"""The recorded paddle's gain tangent against finite differences in the laboratory's whole flume.

The shipped ``composite-beach`` scene (23.23 m, the case-b paddle record, the beach and the
wall) at DX (default d/8 = 0.02725 m), float32 as a fit runs it, to 13.8 s (the incident
crest's window at G4 ends at 13.5 s on the run's clock): ∂η/∂gain at G4 (14.06 m) by forward
mode (``jax.jvp``, tangents of gain and h in one program, as the fit computes them) against
central differences of the same gauge with a relative step STEP (default 10⁻³) in the gain
and in h.

Run from the repository root:
    python calibration/diagnostics/paddle_tangent_vs_fd.py [DX] [STEP] [KEY=VALUE ...]
KEY=VALUE are scene keys as ``--set`` takes them (e.g. ``viscosity=true``). Writes
calibration/diagnostics/paddle_tangent_vs_fd_DX[_KEY-VALUE...].json (the largest differences
over the times before the crest arrives and over the window, the series every 20 steps) and
its figure of the same name, docs/figures/NAME.png.
"""

import json
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from jsph import calibrate as cal
from jsph import provenance
from jsph.config import parse_assignment

HERE = Path(__file__).parent
_numbers = [a for a in sys.argv[1:] if "=" not in a]
DX = float(_numbers[0]) if _numbers else 0.218 / 8
STEP = float(_numbers[1]) if len(_numbers) > 1 else 1e-3
SETS = dict(parse_assignment(a) for a in sys.argv[1:] if "=" in a)
NAME = f"paddle_tangent_vs_fd_{DX:g}" + "".join(f"_{k}-{v}" for k, v in SETS.items())
GAUGE_X, T_END, H = 14.06, 13.8, 0.218
WINDOW = (10.5, 13.5)  # s, run clock: the fit's 268.5-271.5 s on the laboratory's


def main():
    fm = cal.forward_model("composite-beach", GAUGE_X, T_END, {"gain": 1.0, "h": H}, {"dx": DX, **SETS})

    def gauge(gain, h):
        eta, bad = cal.simulate_gauges(fm, None, h, gain=gain)
        return eta[:, 0], bad

    start = time.perf_counter()
    tangents = jax.jit(
        lambda g, h: jax.vmap(lambda v: jax.jvp(gauge, (g, h), (v[0], v[1])), out_axes=(None, 0))(jnp.eye(2))
    )
    (eta, bad), (d_eta, _) = jax.block_until_ready(tangents(jnp.float32(1.0), jnp.float32(H)))
    eta, jvp_gain, jvp_h = np.asarray(eta), np.asarray(d_eta[0]), np.asarray(d_eta[1])
    t_tangent = time.perf_counter() - start
    plain = jax.jit(lambda g: gauge(g, jnp.float32(H)))
    start = time.perf_counter()
    up, bad_up = plain(jnp.float32(1.0 + STEP))
    down, bad_down = plain(jnp.float32(1.0 - STEP))
    fd_gain = (np.asarray(up, float) - np.asarray(down, float)) / (2 * STEP)
    plain_h = jax.jit(lambda h: gauge(jnp.float32(1.0), h))
    h_up, bad_h_up = plain_h(jnp.float32(H * (1 + STEP)))
    h_down, bad_h_down = plain_h(jnp.float32(H * (1 - STEP)))
    fd_h = (np.asarray(h_up, float) - np.asarray(h_down, float)) / (2 * STEP * H)
    t_fd = time.perf_counter() - start
    t = np.asarray(fm.t)
    parts = {"before the window": t < WINDOW[0], "the window": (t >= WINDOW[0]) & (t <= WINDOW[1])}
    summary = {}
    for name, m in parts.items():
        scale = float(np.max(np.abs(fd_gain[m])))
        scale_h = float(np.max(np.abs(fd_h[m])))
        summary[name] = {
            "max_abs_fd_m": scale,
            "max_abs_jvp_minus_fd_m": float(np.max(np.abs(jvp_gain[m] - fd_gain[m]))),
            "relative": float(np.max(np.abs(jvp_gain[m] - fd_gain[m])) / scale) if scale > 0 else None,
            "max_abs_jvp_h_m_per_m": float(np.max(np.abs(jvp_h[m]))),
            "max_abs_fd_h_m_per_m": scale_h,
            "max_abs_jvp_minus_fd_h_m_per_m": float(np.max(np.abs(jvp_h[m] - fd_h[m]))),
            "crest_m": float(np.max(eta[m])),
        }
    record = {
        "scene": "composite-beach",
        "config": {"dx": DX, "t_end": T_END, "gauge_x": GAUGE_X, "gain": 1.0, "h": H, "step": STEP, **SETS},
        "failed": bool(bad) or bool(bad_up) or bool(bad_down) or bool(bad_h_up) or bool(bad_h_down),
        "particles": int(fm.setup.state.x.shape[0]),
        "steps": fm.n_steps,
        "wall_time_s": {"tangents": t_tangent, "differences": t_fd},
        "summary": summary,
        "series_every_20_steps": {
            "t": t[::20].tolist(),
            "eta": eta[::20].tolist(),
            "jvp_gain": jvp_gain[::20].tolist(),
            "fd_gain": fd_gain[::20].tolist(),
            "jvp_h": jvp_h[::20].tolist(),
            "fd_h": fd_h[::20].tolist(),
        },
        "provenance": provenance.record(),
    }
    (HERE / f"{NAME}.json").write_text(json.dumps(record, indent=1))
    print(json.dumps({k: record[k] for k in ("failed", "particles", "steps", "wall_time_s", "summary")}, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom, low) = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    top.plot(t, eta, "k-", lw=0.8)
    top.set_ylabel("η at G4 (m)")
    bottom.plot(t, fd_gain, "C1-", lw=1.5, label=f"central differences, step {STEP:g}")
    bottom.plot(t, jvp_gain, "C0-", lw=0.8, label="forward-mode tangent")
    bottom.axvspan(*WINDOW, color="0.9")
    bottom.set_ylabel("∂η/∂gain (m)")
    bottom.legend(fontsize=8)
    low.plot(t, fd_h, "C1-", lw=1.5)
    low.plot(t, jvp_h, "C0-", lw=0.8)
    low.axvspan(*WINDOW, color="0.9")
    low.set_ylabel("∂η/∂h (m/m)")
    low.set_xlabel("t (s, run clock; laboratory's = t + 258 s)")
    fig.tight_layout()
    fig.savefig(HERE.parents[1] / "docs" / "figures" / f"{NAME}.png", dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
