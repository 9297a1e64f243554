"""The lab flume at rest: how far its particles move in 4 s (the free-surface slow mode).

Run from the repository root:  python calibration/diagnostics/still_lab_flume.py ["{'viscosity': True}"]
The full-length composite-beach flume (dx = d/8, 17 m, CFL 1.2, c0 = 6 sqrt(g(h + a)),
no damping zone) with a = 1e-6 m, float32: the largest displacement and speed near the piston,
mid-flume and at the end wall, then per row of the initial lattice. The argument is a dict of
scene overrides. Figures: docs/calibration.md, "The laboratory fit: why the model flume is 8.5 m".
"""

import sys

import numpy as np

from jsph import runner, scenes

extra = eval(sys.argv[1]) if len(sys.argv) > 1 else {}
cfg = {"dx": 0.02725, "length": 17.0, "cfl": 1.2, "c0_factor": 6.0, "a": 1e-6, "h": 0.22196}
cfg = {**cfg, "gauges": [14.06], "probes": [], "t_end": 4.0, "snapshot_every": 4.0, **extra}
length = cfg["length"]
s = scenes.build("soliton", cfg)
r = runner.run(s)
x0, x1, u = np.asarray(s.state.x), np.asarray(r.state.x), np.asarray(r.state.u)
d, sp = np.linalg.norm(x1 - x0, axis=1), np.linalg.norm(u, axis=1)
print(extra, r.status)
for lo, hi in ((0, 0.3), (3, 14), (length - 0.3, length)):
    m = (x0[:, 0] >= lo) & (x0[:, 0] < hi)
    print(f"  x0 in [{lo:.2f},{hi:.2f}): max disp {d[m].max():.4f} m  max speed {sp[m].max():.4f} m/s")
for y0 in np.unique(np.round(x0[:, 1], 4)):
    m = np.abs(x0[:, 1] - y0) < 1e-3
    print(f"    row y0 = {y0:.3f}: max disp {d[m].max():.4f}, max speed {sp[m].max():.4f}")
i = np.argmax(np.where(x0[:, 0] > length - 0.3, d, 0))
print("  worst", i, x0[i], x1[i])
