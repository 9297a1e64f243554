"""Reading waves off gauge records: harmonic fits, wavelength, crest arrival, celerity.

Plain numpy on recorded series (no JAX): the post-processing that tests, notebooks and
validation share. Times in s, lengths in m.
"""

from __future__ import annotations

import numpy as np


def harmonic_fit(t: np.ndarray, eta: np.ndarray, f: float) -> tuple[float, float]:
    """Least-squares fit η ≈ A cos(2π f t - φ) + mean; returns (A (m), φ (rad))."""
    w = 2.0 * np.pi * f
    basis = np.stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)], axis=1)
    (c, s, _), *_ = np.linalg.lstsq(basis, eta, rcond=None)
    return float(np.hypot(c, s)), float(np.arctan2(s, c))


def wavelength(x: np.ndarray, phases: np.ndarray) -> float:
    """Wavelength (m) of a progressive wave from its phase φ(x) at gauges ``x``: 2π / |dφ/dx|.

    For η = A cos(ωt - kx) the fitted phase is φ = kx; phases are unwrapped along x, so the
    gauges must be closer than half a wavelength.
    """
    order = np.argsort(x)
    ph = np.unwrap(np.asarray(phases)[order])
    k = np.polyfit(np.asarray(x)[order], ph, 1)[0]
    return float(2.0 * np.pi / abs(k))


def crest(t: np.ndarray, eta: np.ndarray, after: float = -np.inf, before: float = np.inf) -> tuple[float, float]:
    """(time (s), height (m)) of the highest point of a record within (after, before), refined
    by a parabola through the top three samples."""
    sel = np.where((t > after) & (t < before))[0]
    if len(sel) == 0:
        raise ValueError(f"no samples between t = {after} and {before} s")
    k = sel[np.argmax(eta[sel])]
    if 0 < k < len(t) - 1:
        y0, y1, y2 = eta[k - 1], eta[k], eta[k + 1]
        den = y0 - 2 * y1 + y2
        if den < 0:
            s = 0.5 * (y0 - y2) / den
            dt = 0.5 * (t[k + 1] - t[k - 1])
            return float(t[k] + s * dt), float(y1 - 0.25 * (y0 - y2) * s)
    return float(t[k]), float(eta[k])


def celerity(x: np.ndarray, t_crest: np.ndarray) -> float:
    """Speed (m/s) of a crest from its arrival times at gauges ``x``: a straight-line fit."""
    return float(np.polyfit(np.asarray(t_crest), np.asarray(x), 1)[0])


def runup_theory(a: float, h: float) -> float:
    """Maximum run-up (m) of a solitary wave on a vertical wall to second order,
    R/h = 2 (a/h) + (a/h)²/2 (Su & Mirie 1980)."""
    e = a / h
    return h * (2.0 * e + 0.5 * e**2)
