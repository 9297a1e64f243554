"""Forward-mode tangents of the twin's gauge against central differences (float64).

Run from the repository root:  python calibration/diagnostics/tangent_vs_fd.py [LENGTH]
Prints dη/dh and dη/da by jax.jvp and by central differences (step 1e-5) at the twin's
start point (a = 0.033 m, h = 0.097 m, dx = 0.012 m, 2 s, LENGTH m flume, default 2), and
their largest difference over three time ranges. Session 6 figures: calibration/README.md.
"""

import sys
import time

import jax
import numpy as np

from jsph import calibrate as cal

jax.config.update("jax_enable_x64", True)

length = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
SCENE = {"dx": 0.012, "length": length, "cfl": 1.0, "dtype": "float64"}
A, H, STEP = 0.033, 0.097, 1e-5
fm = cal.forward_model("soliton", 1.0, 2.0, {"a": A, "h": H}, SCENE)
f = jax.jit(lambda a, h: cal.simulate(fm, a, h)[0])
t0 = time.perf_counter()
eta, deta_h = jax.jvp(lambda h: f(A, h), (H,), (1.0,))
_, deta_a = jax.jvp(lambda a: f(a, H), (A,), (1.0,))
fd_h = (f(A, H + STEP) - f(A, H - STEP)) / (2 * STEP)
fd_a = (f(A + STEP, H) - f(A - STEP, H)) / (2 * STEP)
print("time", time.perf_counter() - t0)
t = fm.t
for tt in (0.5, 0.7, 0.85, 1.0, 1.13, 1.3, 1.5, 1.7, 2.0):
    k = min(int(round(tt / fm.setup.dt)) - 1, len(t) - 1)
    print(
        f"t {t[k]:.2f} eta {eta[k]:.5f} d/dh jvp {deta_h[k]: .5e} fd {fd_h[k]: .5e}"
        f" | d/da jvp {deta_a[k]: .5e} fd {fd_a[k]: .5e}"
    )
for lo, hi in ((0, 1.0), (1.0, 1.5), (1.5, 2.01)):
    m = (t >= lo) & (t < hi)
    print(
        f"[{lo},{hi}) max|jvp-fd| h {np.max(np.abs(deta_h - fd_h)[m]):.3e} (max|fd| {np.max(np.abs(fd_h)[m]):.3e})"
        f"  a {np.max(np.abs(deta_a - fd_a)[m]):.3e}"
    )
