"""Precision: float32 against float64 on the same dam break: the front within δx/2 and the
kinetic energy within 1 % of the float64 run's, at 0.8 s."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph.validate.core import Case, Measure, register, reported, row, run_scene


@register("precision")
def precision(tier: str) -> Case:
    """The dam break in float64 and in float32."""
    dx = {"smoke": 0.1, "quick": 0.1, "standard": 0.05, "paper": 0.02}[tier]
    case = Case("precision", f"float32 against float64, dam break δx = {dx} m to 0.8 s")
    runs = {}
    for dtype in ("float64", "float32"):
        cfg = {"dx": dx, "t_end": 0.8, "cfl": 1.0, "snapshot_every": 0.8, "dtype": dtype}
        s, r, base = run_scene("dam-break", cfg)
        runs[dtype] = (r, base)
    front = {k: float(np.max(np.asarray(r.state.x)[:, 0])) for k, (r, _) in runs.items()}
    ke = {k: float(np.asarray(r.diagnostics["kinetic_energy"])[-1]) for k, (r, _) in runs.items()}
    r64, base64 = runs["float64"]
    case.rows.append(
        row(
            case.name,
            "float64",
            base64,
            reported("front x at 0.8 s (m)", front["float64"], None, "m", "the reference"),
            reported("kinetic energy at 0.8 s (J/m)", ke["float64"], None, "J/m", "the reference"),
        )
    )
    case.rows.append(
        row(
            case.name,
            "float32",
            runs["float32"][1],
            Measure(
                "front x at 0.8 s (m)",
                front["float32"],
                front["float64"],
                "m",
                "the float64 run",
                "within δx/2",
                abs(front["float32"] - front["float64"]) <= dx / 2,
            ),
            Measure(
                "kinetic energy at 0.8 s (J/m)",
                ke["float32"],
                ke["float64"],
                "J/m",
                "the float64 run",
                "within 1 %",
                abs(ke["float32"] / ke["float64"] - 1) < 0.01,
            ),
        )
    )
    series = {k: tuple(np.asarray(r.diagnostics[n]) for n in ("t", "kinetic_energy")) for k, (r, _) in runs.items()}
    case.figure = partial(plot, series=series)
    return case


def plot(ax, series: dict) -> None:
    """The kinetic energy against time in both precisions."""
    for dtype, (t, ke) in series.items():
        ax.plot(t, ke, label=dtype, ls="-" if dtype == "float64" else "--")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("kinetic energy (J/m)")
    ax.legend(fontsize=7)
