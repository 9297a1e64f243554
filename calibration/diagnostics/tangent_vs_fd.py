"""Forward-mode tangents of a calibration's gauge against central differences (float64).

Run from the repository root:  python calibration/diagnostics/tangent_vs_fd.py [twin|lab] [STEP]
Prints dη/dh and dη/da by jax.jvp and by central differences (STEP, default 1e-5) and their largest
difference over three time ranges, at
- twin (default): the twin's start point (a = 0.033 m, h = 0.097 m, dx = 0.012 m, 2 m flume,
  gauge at 1 m, 2 s);
- lab: the composite-beach fit's analytic guess (a = 0.05772 m, h = 0.22196 m) in its model
  flume (calibration/composite_beach/flume.toml: dx = d/8, gauge at 4 m, 7 s).
Figures: calibration/README.md.
"""

import sys
import time

import jax
import numpy as np

from jsph import calibrate as cal

jax.config.update("jax_enable_x64", True)

which = sys.argv[1] if len(sys.argv) > 1 else "twin"
if which == "twin":
    scene, gauge, t_end, A, H = "soliton", 1.0, 2.0, 0.033, 0.097
    SCENE = {"dx": 0.012, "length": 2.0, "cfl": 1.0, "dtype": "float64"}
else:
    scene, gauge, t_end, A, H = "calibration/composite_beach/flume.toml", 4.0, 7.0, 0.05772, 0.22196
    SCENE = {"dtype": "float64"}
STEP = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-5
fm = cal.forward_model(scene, gauge, t_end, {"a": A, "h": H}, SCENE)
f = jax.jit(lambda a, h: cal.simulate(fm, a, h)[0])
t0 = time.perf_counter()
eta, deta_h = jax.jvp(lambda h: f(A, h), (H,), (1.0,))
_, deta_a = jax.jvp(lambda a: f(a, H), (A,), (1.0,))
fd_h = (f(A, H + STEP) - f(A, H - STEP)) / (2 * STEP)
fd_a = (f(A + STEP, H) - f(A - STEP, H)) / (2 * STEP)
print("time", time.perf_counter() - t0)
t = fm.t
for tt in np.linspace(t_end / 8, t_end, 8):
    k = min(int(round(tt / fm.setup.dt)) - 1, len(t) - 1)
    print(
        f"t {t[k]:.2f} eta {eta[k]:.5f} d/dh jvp {deta_h[k]: .5e} fd {fd_h[k]: .5e}"
        f" | d/da jvp {deta_a[k]: .5e} fd {fd_a[k]: .5e}"
    )
for lo, hi in ((0, t_end / 2), (t_end / 2, 0.75 * t_end), (0.75 * t_end, t_end + 0.01)):
    m = (t >= lo) & (t < hi)
    print(
        f"[{lo},{hi}) max|jvp-fd| h {np.max(np.abs(deta_h - fd_h)[m]):.3e} (max|fd| {np.max(np.abs(fd_h)[m]):.3e})"
        f"  a {np.max(np.abs(deta_a - fd_a)[m]):.3e}"
    )
