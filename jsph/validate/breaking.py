"""Breaking: large solitons, a/h = 0.6 … 0.78, in a 2.5 m flume: does the crest break before
the wall, and where? A crest breaks when a particle outruns it (u_x > c = √(g(h + a)), the
kinematic criterion). Lu et al. (2021) put the limit "most likely between ≈ 0.70 and 0.75".

At δx = h/10 the crest is smoothed over too few particles and no soliton up to 0.78 breaks
(max u_x/c ≈ 0.6); from h/20 a/h = 0.75 steepens on its way and breaks before the wall. The
threshold is judged where the tier resolves it (δx ≤ h/20) and reported, unjudged, with the
resolution that cannot resolve it, where it does not."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph import scenes
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row
from jsph.validate.soliton import soliton_run

RESOLVES = 20  # particles over the depth from which the breaking crest is resolved
PAPER = "Lu et al. (2021): breaking between a/h ≈ 0.70 and 0.75"


@register("breaking")
def breaking(tier: str) -> Case:
    """a/h = 0.70 reaches the wall unbroken and 0.75 breaks before it (δx ≤ h/20)."""
    # a/h stops at the scenes' solitary-wave limit 0.78 (a Goring stroke above it is refused)
    top = scenes.SOLITARY_LIMIT
    ratios = {"smoke": [0.75], "quick": [0.75], "standard": [0.6, 0.7, 0.75, top], "paper": [0.6, 0.7, 0.75, top]}[tier]
    dx = {"smoke": 0.0125, "quick": 0.0125, "standard": 0.005, "paper": 0.0025}[tier]
    h, length = 0.1, (1.1 if tier == "smoke" else 2.5)
    resolved = h / dx >= RESOLVES - 1e-9
    case = Case("breaking", f"Breaking limit, δx = {dx} m, {length:g} m flume")
    speed_ratio = {}  # a/h -> (snapshot times, max u_x / c)
    for e in ratios:
        a = round(e * h, 12)  # 0.78 * 0.1 is 0.07800000000000001 in floating point
        c = float(wm.solitary_celerity(a, h))
        t_wall = wm.goring_crest_time(length, a, h)
        s, r, base, gauges = soliton_run(a, dx, length, t_wall - 0.1, keep=True)
        where = None
        for sn in r.snapshots:
            fast = sn["u"][:, 0] > c
            if np.any(fast):
                where = (float(sn["t"]), float(np.max(sn["x"][fast, 0])))
                break
        broke = where is not None
        speed_ratio[e] = (
            [float(sn["t"]) for sn in r.snapshots],
            [float(np.max(sn["u"][:, 0])) / c for sn in r.snapshots],
        )
        expected = e >= 0.75  # the paper's limit: 0.70 does not break, 0.75 does
        if resolved and e in (0.7, 0.75):
            judged = Measure(
                "breaks before the wall (u_x > c)",
                float(broke),
                float(expected),
                "-",
                PAPER,
                "breaks" if expected else "does not break",
                broke == expected,
            )
        else:
            judged = reported("breaks before the wall (u_x > c)", float(broke), None, "-", PAPER)
            if not resolved:
                judged.criterion = f"not judged: δx = h/{h / dx:.0f} does not resolve breaking (needs h/{RESOLVES})"
        case.rows.append(
            row(
                case.name,
                f"a/h = {e}",
                base,
                judged,
                reported("breaking position x (m)", where[1] if broke else float("nan"), None, "m", "first u_x > c"),
                reported("largest u_x / c before the wall", float(max(speed_ratio[e][1])), 1.0, "-", "breaks at 1"),
            )
        )
    case.figure = partial(plot, speed_ratio=speed_ratio)
    return case


def plot(ax, speed_ratio: dict) -> None:
    """The largest u_x/c against time for each a/h; above 1 the crest breaks."""
    for e, (ts, ratio) in speed_ratio.items():
        ax.plot(ts, ratio, label=f"a/h = {e}")
    ax.axhline(1.0, color="k", ls=":", lw=0.8, label="u_x = c (breaks)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max u_x / c")
    ax.legend(fontsize=7)
