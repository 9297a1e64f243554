"""How far a fit moves between round-off twins: the model's own error in the fitted values.

A fit's standard errors cover the trace's noise, not the model. Its round-off twins (the same
flume with ρ0 × (1 + k 10⁻⁶), k = 0 … N - 1: :func:`jsph.ensemble.twins`) run the same wave
and differ only by the growth of round-off; each would fit to slightly different values.
Measured here to first order: at the fit's values θ*, the Jacobian J of the base flume's
residuals (forward mode, as the fit computes it), and each twin's residuals r_k there; the
twin's fit is one Gauss–Newton step away, θ_k = θ* - (JᵀJ)⁻¹ Jᵀ r_k (in the fit's free
coordinates, then mapped back). k = 0 is the fit's own flume: its step is the distance left
to the fit's minimum. The spread (standard deviation over the twins) is the error bar the
model's round-off alone puts on the fit.

Run from the repository root:
    python calibration/composite_beach/twins.py calibration/composite_beach/full_flume_0.02725_viscosity-True.json [N]
    python calibration/composite_beach/twins.py calibration/composite_beach/result_0.0218.json [N]
(N default 4): a finished fit of ``full_flume.py`` or of ``run.py`` (the model flume, a, h and
t0). Writes the fit's name with ``_twins`` (.json) beside it.
"""

import json
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from jsph import calibrate as cal
from jsph import data, ensemble, provenance


def main():
    if len(sys.argv) < 2:
        raise SystemExit("usage: python calibration/composite_beach/twins.py FIT.json [N]")
    fit_path = Path(sys.argv[1])
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 4
    fit = json.loads(fit_path.read_text())
    if fit.get("status", "done") != "done" or "params" not in fit:  # run.py writes its result when done
        raise SystemExit(f"{fit_path}: a finished fit is needed (status {fit.get('status')!r})")
    names = tuple(fit.get("fit") or fit["params"])
    theta = {**fit["init"], **fit["params"]}
    path = Path(fit["trace"])  # a path from the repository's root; older fits named the data's first home
    path = path if path.exists() else data.path(f"composite_beach_incident/{path.name}")
    trace = cal.read_trace(str(path)).window(*fit["window"])
    t_end = cal.simulated_time([trace], theta["t0"])  # as the fit ran it
    z = cal.to_free({k: jnp.asarray(v) for k, v in theta.items()})
    rows = []
    J = None
    for cfg in ensemble.twins(fit["config"], n):
        start = time.perf_counter()
        fm = cal.forward_model(fit.get("scene", "composite-beach"), fit["gauge_x"], t_end, theta, cfg)
        zv = jnp.asarray([z[name] for name in names], fm.setup.state.x.dtype)
        if J is None:  # the base flume's Jacobian, as the fit's last iteration had it
            r, J, bad = jax.jit(cal.forward_jacobian_fn(fm, trace, names, theta))(zv)
            J = np.asarray(J, float)
        else:
            r, bad = jax.jit(cal.residual_fn(fm, trace, names, theta))(zv)
        r = np.asarray(r, float)
        dz = -np.linalg.solve(J.T @ J, J.T @ r)
        moved = cal.from_free({**z, **dict(zip(names, zv + jnp.asarray(dz, zv.dtype)))})
        rows.append(
            {
                "rho0": cfg.get("rho0", 1000.0),
                "failed": bool(bad),
                "rms_residual_m": float(np.sqrt(np.mean(r**2))),
                "fit": {name: float(moved[name]) for name in names},
                "wall_time_s": time.perf_counter() - start,
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    twins = rows[1:]
    spread = {name: float(np.std([row["fit"][name] for row in rows], ddof=1)) for name in names}
    out = {
        "fit_file": str(fit_path),
        "fitted": {name: fit["params"][name] for name in names},
        "stderr": fit.get("stderr"),
        "stderr_correlated": fit.get("stderr_correlated"),
        "method": "one Gauss-Newton step from the fitted values with each twin's residuals (first: the fit's flume)",
        "twins": rows,
        "spread_over_twins": spread,
        "largest_shift_from_fitted": {
            name: float(max(abs(row["fit"][name] - fit["params"][name]) for row in twins)) if twins else None
            for name in names
        },
        "provenance": provenance.record(),
    }
    out_path = fit_path.with_name(fit_path.stem + "_twins.json")
    out_path.write_text(json.dumps(out, indent=1))
    print(json.dumps({k: out[k] for k in ("fitted", "stderr_correlated", "spread_over_twins")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
