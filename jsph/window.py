"""Nested fine windows: one-way coupling of a fine run of [x_c, end] to a coarser run of the
whole flume.

Resolution is spent where the load is made. A coarse run of the whole flume records, at a
gauge at x_c, the elevation η(t) and the horizontal volume flux q(t) through the column
(:func:`jsph.observables.column_flux`); a fine run of the flume cut at x_c (scene key
``window_start``) is driven there by a piston moving with the depth-averaged velocity

    U(t) = q(t) / (d_c + η(t)),    X(t) = ∫ U dt,

d_c the still depth at x_c: a piston that moves with U passes the coarse run's flux through
the section (for a long wave, whose velocity is nearly uniform over the depth; DualSPHysics
drives its SWASH coupling the same way). The window starts at rest when the wave has not
reached x_c yet (``window_t0``: the coarse run's time at the window's t = 0: going back from
the largest |U| to where it was last below 1 % of it, less a margin), and the stroke is written on the coarse
run's clock, so a window of a window (20 mm → 5 mm → 2.5 mm) keeps one clock.

What the window's wall reflects travels back to x_c, where the piston, which replays the
coarse flux, meets it as a wall would: from then on the window is no longer the whole
flume. :func:`reflection_return` gives that time from the still-water depth between x_c and
the wall (shallow-water celerity √(g (d + a))); the run says when it comes.

Usage (one command per level; the coarse run needs a gauge at x_c)::

    jsph run impact --dx 0.02 --set gauges=[2.8,8.0,8.08,8.16,8.24,8.32,8.4,8.48,8.56,8.64,8.72,8.8] --out coarse.h5
    jsph run impact --dx 0.005 --set window_start=8.0 --coarse coarse.h5 --out fine.h5

(the impact flume's window starts at 8 m, where the soliton is a fifth of the depth high: from
11 m, where it steepens towards its break, the piston's uniform velocity over-drives the
impact; docs/wall-loads.md)
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from jsph.config import ConfigError

START_FRACTION = 0.01  # the window starts where |U| first passes this fraction of its largest value
START_MARGIN = 0.1  # s before that
G = 9.81  # m/s², for the celerity the piston's place is corrected by
DOWNSTREAM = 2.0  # m: the coarse gauges this far past x_c give U where the piston stands


class Section(NamedTuple):
    """A coarse run's record at a gauge: times t (s, on the coarse run's clock), elevation η
    (m) and flux q (m²/s), the gauge's x (m), bed (m) and the still-water level h (m)."""

    t: np.ndarray
    eta: np.ndarray
    q: np.ndarray
    x: float
    bed: float
    h: float
    downstream: tuple = ()  # (x (m), η [T] (m), q [T] (m²/s), bed (m)) of the gauges past x, by x


def read_section(path: str, x: float) -> Section:
    """The gauge of run file ``path`` within half its δx of ``x`` (m), on the file's own
    clock (a window's times shifted by its ``window_t0``)."""
    from jsph.io import check_run_file, read_attrs, read_series

    check_run_file(path, "--coarse")
    attrs = read_attrs(path)
    cfg = attrs["config"]
    gauges = read_series(path, "gauges") if _has(path, "gauges") else {}
    near = [(abs(g["attrs"]["x"] - x), name) for name, g in gauges.items()]
    if not near or min(near)[0] > 0.5 * float(attrs["dx"]):
        have = ", ".join(f"{g['attrs']['x']:g}" for g in gauges.values()) or "none"
        raise ConfigError(
            f"--coarse {path}: no gauge at x = {x:g} m (its gauges: {have} m); run the coarse flume "
            f"with --set gauges=[...,{x:g}]"
        )
    g = gauges[min(near)[1]]
    if "q" not in g or len(g["q"]) != len(g["t"]):
        raise ConfigError(f"--coarse {path}: its gauge at x = {x:g} m has no flux record q (a file from before q)")
    shift = float(cfg.get("window_t0") or 0.0)
    x0 = float(g["attrs"]["x"])
    past = sorted(
        (float(o["attrs"]["x"]), o["eta"], o["q"], float(o["attrs"]["bed"]))
        for o in gauges.values()
        if x0 < o["attrs"]["x"] <= x0 + DOWNSTREAM and "q" in o and len(o["q"]) == len(g["t"])
    )
    return Section(g["t"] + shift, g["eta"], g["q"], x0, float(g["attrs"]["bed"]), _level(cfg), tuple(past))


def _has(path: str, group: str) -> bool:
    import h5py

    with h5py.File(path, "r") as f:
        return group in f


def _level(cfg: dict) -> float:
    if "h" not in cfg:
        raise ConfigError("--coarse: the coarse run's scene has no still-water level h")
    return float(cfg["h"])


def piston_stroke(sec: Section, t0: float | None = None) -> tuple[float, np.ndarray, np.ndarray]:
    """(window_t0 (s), t (s), X (m)): the window's start on the coarse clock (``t0``, or where
    the water at x_c was last still before the wave, less a margin) and its piston's stroke
    X(t) = ∫ U dt from there, U = q / (d_c + η)."""
    depth = sec.h - sec.bed
    column = depth + sec.eta
    if np.any(column <= 0.0):
        raise ConfigError(f"--coarse: the gauge at x = {sec.x:g} m runs dry; put window_start where it is always wet")
    u = sec.q / column
    top = int(np.argmax(np.abs(u)))
    if np.abs(u[top]) == 0.0:
        raise ConfigError(f"--coarse: the water at x = {sec.x:g} m never moves")
    # back from the largest velocity to where |U| was last below the fraction: the still
    # water's own settling before the wave comes (a few mm/s) does not count as its arrival
    still = np.flatnonzero(np.abs(u[:top]) < START_FRACTION * np.abs(u[top]))
    t_front = float(sec.t[still[-1]]) if len(still) else float(sec.t[0])
    if t0 is None:
        t0 = max(float(sec.t[0]), t_front - START_MARGIN)
    elif not 0.0 <= t0 < sec.t[-1]:
        raise ConfigError(f"config key 'window_t0' = {t0}: allowed [0, {sec.t[-1]:g}) s (the coarse record)")
    keep = sec.t > t0
    t = np.concatenate([[t0], sec.t[keep]])
    rec_t = np.concatenate([[min(t0, sec.t[0])], sec.t])
    at = [0.0] + [xd - sec.x for xd, *_ in sec.downstream]  # the gauges' places past x_c (m)
    us = [u] + [qd / (sec.h - bd + ed) for _, ed, qd, bd in sec.downstream]
    rec_u = np.stack([np.concatenate([[0.0 if t0 <= sec.t[0] else float(np.interp(t0, sec.t, v))], v]) for v in us])
    # the piston moves with the water at its own place x_c + X: between the gauges, U read off
    # them (linear in x); past the last, for a wave travelling at c, U(x_last + s, t) =
    # U(x_last, t - s / c) (Goring's condition; X reaches a crest's half-width)
    c = float(np.sqrt(G * (depth + max(float(np.max(sec.eta)), 0.0))))

    def speed(xp, tt):
        if xp >= at[-1] or len(at) == 1:  # one gauge: Goring's condition either side of it
            return np.interp(tt - (xp - at[-1]) / c, rec_t, rec_u[-1])
        j = max(0, int(np.searchsorted(at, xp, side="right")) - 1)
        w = (xp - at[j]) / (at[j + 1] - at[j])
        return (1.0 - w) * np.interp(tt, rec_t, rec_u[j]) + w * np.interp(tt, rec_t, rec_u[j + 1])

    x = np.zeros(len(t))
    for k in range(len(t) - 1):  # Heun's method on dX/dt = U(x_c + X, t)
        h = t[k + 1] - t[k]
        v0 = speed(x[k], t[k])
        x[k + 1] = x[k] + 0.5 * h * (v0 + speed(x[k] + h * v0, t[k + 1]))
    return t0, t, x


def write_stroke(path: str, t: np.ndarray, x: np.ndarray) -> str:
    """Writes the stroke as CSV columns t, x (what scene key ``window_stroke`` reads)."""
    Path(path).write_text("t,x\n" + "".join(f"{a:.9g},{b:.9g}\n" for a, b in zip(t, x)))
    return path


def reflection_return(walls: tuple, x_c: float, x_wall: float, h: float, a: float, g: float = 9.81) -> float:
    """Seconds for a wave to run from ``x_c`` to the wall at ``x_wall`` and back (m), at the
    shallow-water celerity √(g (d + a)) over the still-water depth d(x) = h - bed(x) of
    ``walls`` (a: the wave's height, which keeps the celerity finite at the shore)."""
    from jsph.scenes import bed_at

    xs = np.linspace(x_c, x_wall, 401)
    d = np.array([max(h - (bed_at(walls, float(x), h) or 0.0), 0.0) for x in xs])
    slowness = 1.0 / np.sqrt(g * (d + max(a, 1e-6)))
    return float(2.0 * np.sum(0.5 * (slowness[1:] + slowness[:-1]) * np.diff(xs)))


def coupling(coarse: str, x_c: float, stroke_path: str, t0: float | None = None) -> dict:
    """The window's configuration from run file ``coarse``: writes the piston's stroke to
    ``stroke_path`` and returns ``window_stroke``, ``window_t0`` (``t0`` when given, see
    :func:`piston_stroke`) and the coarse run's end on the window's clock (``t_end``), with
    the crest height at x_c (``a``, m) and the time its crest passes (``t_crest``, window clock)."""
    sec = read_section(coarse, x_c)
    t0, t, x = piston_stroke(sec, t0)
    write_stroke(stroke_path, t, x)
    k = int(np.argmax(sec.eta))
    return {
        "window_stroke": stroke_path,
        "window_t0": t0,
        "t_end": float(sec.t[-1]) - t0,
        "a": float(sec.eta[k]),
        "t_crest": float(sec.t[k]) - t0,
    }


def valid_until(setup, a: float, t_crest: float) -> tuple[float, float]:
    """(window time (s) until which the window is the whole flume: the crest's passage at x_c
    plus the run to the far wall and back; the far wall's x (m))."""
    walls = setup.model.walls.walls
    x_c = float(setup.config.window_start)
    x_wall = max(x for w in walls for x, _ in w.vertices)
    back = reflection_return(walls, x_c, x_wall, float(setup.config.get("h", 0.0)), a)
    return t_crest + back, x_wall


def describe(setup, info: dict) -> str:
    """The line a window's run prints: where it starts, its clock, and when the wall's
    reflection reaches its start."""
    until, x_wall = valid_until(setup, info["a"], info["t_crest"])
    t_end = float(setup.t_end)
    line = (
        f"window from x = {setup.config.window_start:g} m (t = 0 is the coarse run's {info['window_t0']:.4g} s; "
        f"crest {info['a']:.4g} m at t = {info['t_crest']:.4g} s): the wall at x = {x_wall:g} m reflects back to "
        f"the window's start by t = {until:.4g} s"
    )
    if t_end > until:
        line += f"; records after it (to {t_end:.4g} s) are not those of the whole flume"
    return line


def mark(path: str, coarse: str, setup, info: dict) -> None:
    """Writes into the window's run file where it came from: root attributes ``coarse_file``,
    ``coarse_dx`` (m) and ``window_valid_until_s`` (window clock, see :func:`valid_until`)."""
    import h5py

    from jsph.io import read_attrs

    until, _ = valid_until(setup, info["a"], info["t_crest"])
    with h5py.File(path, "a") as f:
        f.attrs["coarse_file"] = str(coarse)
        f.attrs["coarse_dx"] = float(read_attrs(coarse)["dx"])
        f.attrs["window_valid_until_s"] = until
