"""A wall's load read two ways from one run: the pressure line (``/wall/force``, Σ p δy over
MLS readings every δx up the wall) against the wall's reaction (``/reaction/WALL/fx``, the
force its ghosts exert on the fluid), and their moments about the wall's foot.

    jsph run dam-break-wall --set reaction=right --out run.h5
    python benchmarks/reaction_vs_line.py run.h5 [--wall right] [--window 0.002]

Prints, for both, the largest force and moment (through a ``--window`` s moving average),
when they come, and the impulse ∫F dt over the run, and the RMS of their difference.
"""

import argparse

import h5py
import numpy as np


def moving_average(x: np.ndarray, n: int) -> np.ndarray:
    return np.convolve(x, np.ones(n) / n, mode="same") if n > 1 else x


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--wall", default="right")
    ap.add_argument("--window", type=float, default=0.002, help="moving average (s)")
    args = ap.parse_args()
    with h5py.File(args.run, "r") as f:
        t = f["wall/t"][()]
        line = {"force": f["wall/force"][()], "moment": f["wall/moment"][()]}
        g = f[f"reaction/{args.wall}"]
        assert np.array_equal(g["t"][()], t)
        # the reaction's moment is anticlockwise positive: a right-hand wall pushed outwards reads < 0
        sign = -1.0 if float(np.median(g["fx"][()])) >= 0.0 else 1.0
        reaction = {"force": np.abs(g["fx"][()]), "moment": sign * g["moment"][()]}
        scene, dx = f.attrs.get("scene", ""), float(f.attrs.get("dx", 0.0))
    n = max(1, int(round(args.window / float(np.median(np.diff(t))))))
    print(f"{args.run}: {scene}, dx = {dx:g} m, {len(t)} steps to t = {t[-1]:.4f} s, average {args.window * 1e3:g} ms")
    for what, unit in (("force", "N/m"), ("moment", "N m/m")):
        a, b = moving_average(line[what], n), moving_average(reaction[what], n)
        ia, ib = int(np.argmax(a)), int(np.argmax(b))
        rms = float(np.sqrt(np.mean((a - b) ** 2)))
        ja, jb = np.trapezoid(line[what], t), np.trapezoid(reaction[what], t)
        print(
            f"{what}: largest {a[ia]:.1f} (line, t = {t[ia]:.4f} s) vs {b[ib]:.1f} {unit} "
            f"(reaction, t = {t[ib]:.4f} s), ratio {a[ia] / b[ib]:.4f}; impulse {ja:.3f} vs {jb:.3f} "
            f"{unit} s, ratio {ja / jb:.4f}; RMS difference {rms:.2f} {unit} ({rms / b[ib]:.3f} of the largest)"
        )


if __name__ == "__main__":
    main()
