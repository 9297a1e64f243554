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
    """Writes PNGs of the recorded time series, one per figure that the registered
    observables (:mod:`jsph.observables`) draw from the file: gauges (η) and η over x and t,
    run-up and wall load, probes (p), the walls' reaction.

    Only the groups the run file has are drawn. Returns the PNG paths.
    """
    import h5py

    from jsph.observables import OBSERVABLES

    out_dir = out_dir or os.path.dirname(os.path.abspath(path))
    stem = os.path.splitext(os.path.basename(path))[0]
    written = []
    with h5py.File(path, "r") as f:
        scene = f.attrs.get("scene", "")
        figures: dict[str, list] = {}
        for kind in OBSERVABLES.values():
            for panel in kind.panels(f):
                figures.setdefault(panel.figure, []).append(panel)
        for what, panels in figures.items():
            height = sum(p.height for p in panels)
            fig, axes = plt.subplots(len(panels), 1, figsize=(8, height), dpi=110, squeeze=False, sharex=True)
            for ax, panel in zip(axes[:, 0], panels):
                panel.draw(fig, ax)
            axes[0, 0].set_title(f"{scene}: {panels[0].title}")
            axes[-1, 0].set_xlabel(panels[-1].xlabel)
            name = os.path.join(out_dir, f"{stem}_{what}.png")
            fig.savefig(name, bbox_inches="tight")
            plt.close(fig)
            written.append(name)
    return written
