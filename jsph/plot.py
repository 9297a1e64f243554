"""Pictures of a run file: particles coloured by pressure at chosen times (matplotlib)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from jsph.io import read_attrs, read_snapshots  # noqa: E402


def plot_snapshots(
    path: str,
    times: Optional[Sequence[float]] = None,
    out_dir: Optional[str] = None,
    *,
    exaggerate: float = 1.0,
    xlim: Optional[Sequence[float]] = None,
) -> list[str]:
    """Writes one PNG per chosen time (the nearest snapshot), particles coloured by pressure.

    ``times`` defaults to four snapshots spread over the run. ``exaggerate`` stretches the
    vertical axis by that factor (a 14.5 m flume 0.7 m deep is a thin strip at true aspect);
    ``xlim`` = (x0, x1) (m) draws only that window of the flume. Returns the PNG paths.
    """
    snaps = read_snapshots(path)
    if not snaps:
        raise ValueError(f"{path}: no snapshots")
    attrs = read_attrs(path)
    ts = np.array([s["t"] for s in snaps])
    if times is None:
        picks = sorted(set(np.linspace(0, len(snaps) - 1, min(4, len(snaps))).round().astype(int)))
    else:
        picks = sorted({int(np.argmin(np.abs(ts - t))) for t in times})
    out_dir = out_dir or os.path.dirname(os.path.abspath(path))
    stem = os.path.splitext(os.path.basename(path))[0]
    dx = float(attrs.get("dx", 0.01))
    pmax = max(float(np.percentile(snaps[k]["p"], 99.5)) for k in picks) or 1.0
    written = []
    for k in picks:
        s = snaps[k]
        x, p = s["x"], s["p"]
        if xlim is not None:
            inside = (x[:, 0] >= xlim[0]) & (x[:, 0] <= xlim[1])
            x, p = x[inside], p[inside]
        if len(x) == 0:
            raise ValueError(f"{path}: no particle in x = {xlim[0]} to {xlim[1]} m at t = {s['t']:.3f} s")
        span = np.ptp(x, axis=0) + 4 * dx
        tall = exaggerate * span[1] / max(span[0], 1e-9)
        fig, ax = plt.subplots(figsize=(8, min(max(2.5, 8 * tall), 16)), dpi=110)
        size = max(0.5, (72 * 8 * dx / max(span[0], 1e-9)) ** 2 * max(exaggerate, 1.0))
        sc = ax.scatter(x[:, 0], x[:, 1], c=p, s=size, cmap="viridis", vmin=0.0, vmax=pmax, linewidths=0)
        ax.set_aspect(exaggerate)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)" + (f", exaggerated {exaggerate:g}×" if exaggerate != 1.0 else ""))
        ax.set_title(f"{attrs.get('scene', '')}  t = {s['t']:.3f} s  ({attrs.get('status', '')})")
        fig.colorbar(sc, ax=ax, label="p (Pa)", shrink=0.8)
        name = os.path.join(out_dir, f"{stem}_t{s['t']:.3f}.png")
        fig.savefig(name, bbox_inches="tight")
        plt.close(fig)
        written.append(name)
    return written


def plot_series(path: str, out_dir: Optional[str] = None) -> list[str]:
    """Writes PNGs of the recorded time series: gauges (η), probes (p), run-up, wall load,
    the walls' reaction.

    Only the groups the run file has are drawn. Returns the PNG paths.
    """
    import h5py

    out_dir = out_dir or os.path.dirname(os.path.abspath(path))
    stem = os.path.splitext(os.path.basename(path))[0]
    written = []

    def save(fig, what):
        name = os.path.join(out_dir, f"{stem}_{what}.png")
        fig.savefig(name, bbox_inches="tight")
        plt.close(fig)
        written.append(name)

    with h5py.File(path, "r") as f:
        scene = f.attrs.get("scene", "")
        for group, key, label, scale in (("gauges", "eta", "η (m)", 1.0), ("probes", "p", "p (mbar)", 0.01)):
            if group not in f or not len(f[group]):
                continue
            fig, ax = plt.subplots(figsize=(8, 3.5), dpi=110)
            for name in f[group]:
                g = f[group][name]
                where = f"x = {g.attrs['x']:g} m" if group == "gauges" else f"y = {g.attrs['y']:.4g} m"
                ax.plot(g["t"][()], g[key][()] * scale, lw=1, label=f"{name} ({where})")
            ax.set_xlabel("t (s)")
            ax.set_ylabel(label)
            ax.set_title(f"{scene}: {group}")
            ax.legend(fontsize=8)
            save(fig, group)
        if "gauges" in f and len(f["gauges"]) >= 3:
            names = sorted(f["gauges"], key=lambda k: f["gauges"][k].attrs["x"])
            xs = np.array([f["gauges"][k].attrs["x"] for k in names])
            t = f["gauges"][names[0]]["t"][()]
            eta = np.stack([f["gauges"][k]["eta"][()] for k in names], axis=1)
            fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
            lim = float(np.max(np.abs(eta))) or 1.0
            mesh = ax.pcolormesh(xs, t, eta, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("t (s)")
            ax.set_title(f"{scene}: η over x and t")
            fig.colorbar(mesh, ax=ax, label="η (m)")
            save(fig, "space_time")
        if "runup" in f or "wall" in f:
            rows = [k for k in ("runup", "wall") if k in f]
            fig, axes = plt.subplots(len(rows), 1, figsize=(8, 3 * len(rows)), dpi=110, squeeze=False)
            for ax, k in zip(axes[:, 0], rows):
                g = f[k]
                if k == "runup":
                    ax.plot(g["t"][()], g["eta"][()], lw=1)
                    ax.set_ylabel("run-up (m)")
                else:
                    ax.plot(g["t"][()], g["force"][()], lw=1)
                    ax.set_ylabel("force (N/m)")
                ax.set_xlabel("t (s)")
            axes[0, 0].set_title(f"{scene}: end wall")
            save(fig, "wall")
        if "reaction" in f and len(f["reaction"]):
            fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), dpi=110, sharex=True)
            for k, name in enumerate(f["reaction"]):
                g = f["reaction"][name]
                t = g["t"][()]
                top.plot(t, g["fx"][()], color=f"C{k}", lw=1, label=f"{name}: fx")
                top.plot(t, g["fy"][()], color=f"C{k}", lw=1, ls="--", label=f"{name}: fy")
                bottom.plot(t, g["moment"][()], color=f"C{k}", lw=1, label=name)
            top.set_ylabel("force on the wall (N/m)")
            bottom.set_ylabel("moment about its foot (N m/m)")
            bottom.set_xlabel("t (s)")
            top.set_title(f"{scene}: the walls' reaction")
            top.legend(fontsize=8)
            bottom.legend(fontsize=8)
            save(fig, "reaction")
    return written
