"""Reading waves off gauge records: harmonic fits, wavelength, crest arrival and sech² fit, celerity.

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
    return wavelength_fit(x, phases)[0]


def wavelength_fit(x: np.ndarray, phases: np.ndarray) -> tuple[float, float]:
    """(wavelength L (m), its standard error (m)) from the straight-line fit of the unwrapped
    phase φ(x) (:func:`wavelength`): σ_L = L σ_k / k, σ_k the slope's standard error from the
    fit's residuals (NaN for two gauges)."""
    order = np.argsort(x)
    xs, ph = np.asarray(x, float)[order], np.unwrap(np.asarray(phases, float)[order])
    k, phi0 = np.polyfit(xs, ph, 1)
    resid = ph - (k * xs + phi0)
    dof = len(xs) - 2
    sigma_k = np.sqrt(np.sum(resid**2) / dof / np.sum((xs - xs.mean()) ** 2)) if dof > 0 else np.nan
    length = 2.0 * np.pi / abs(k)
    return float(length), float(length * sigma_k / abs(k))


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


def sech2_fit(
    t: np.ndarray,
    eta: np.ndarray,
    h: float,
    before: float = np.inf,
    g: float = 9.81,
    span: float = 1.5,
    after: float = -np.inf,
) -> tuple[float, float, float]:
    """(amplitude A (m), crest time t_c (s), time scale T (s)) of the least-squares fit
    η(t) ≈ A sech²((t - t_c)/T) to a soliton's passage at a gauge, on still depth ``h`` (m).

    The fit uses the samples within ``span`` T₀ of the highest one in (``after``, ``before``), with
    T₀ = 1/(κ c) of the first-order soliton of that height (κ = √(3a/4h³), c = √(g(h + a)));
    span 1.5 keeps the part of the crest above 0.18 a (the trailing dispersive tail is left
    out). A, t_c and T are then fitted by Gauss-Newton. The highest sample alone carries the gauge's particle noise
    (δx-scale); the fit averages it over the crest.
    """
    tc, a0 = crest(t, eta, after=after, before=before)
    if a0 <= 0:
        raise ValueError(f"no crest above the still level between t = {after} and {before} s")
    t0 = 1.0 / (np.sqrt(3 * a0 / (4 * h**3)) * np.sqrt(g * (h + a0)))
    sel = (np.abs(t - tc) < span * t0) & (t < before) & (t > after)
    ts, ys = np.asarray(t, float)[sel], np.asarray(eta, float)[sel]
    if len(ts) < 6:
        raise ValueError(f"{len(ts)} samples over the crest: too few for a sech² fit (need 6)")
    p = np.array([a0, tc, t0])
    for _ in range(50):
        z = np.clip((ts - p[1]) / p[2], -300.0, 300.0)  # sech² 300 = 1e-260: 0 to the fit, and no overflow
        s, th = 1.0 / np.cosh(z) ** 2, np.tanh(z)
        jac = np.stack([s, 2 * p[0] * s * th / p[2], 2 * p[0] * s * th * z / p[2]], axis=1)
        step = np.linalg.lstsq(jac, ys - p[0] * s, rcond=None)[0]
        p = p + step
        if np.all(np.abs(step) <= 1e-10 * np.abs(p)):
            break
    return float(p[0]), float(p[1]), float(abs(p[2]))


def shape_error(t, measured, t_model, eta_model, max_shift: float = 0.6, step: float = 0.005) -> dict:
    """The smallest RMS difference (m) over the samples ``t`` (s) of ``measured`` (m) when the
    model's record ``eta_model`` at ``t_model`` is shifted in time (by up to ±``max_shift`` s,
    in ``step`` s) and multiplied by a factor (its least-squares value at each shift): what no
    fit of a clock offset and an amplitude can remove, the model's wave shape against the
    measured one. ``{"rms_incident_best_m", "best_shift_s", "best_scale"}``; the model's
    record shifted by s reads at t what it recorded at t - s."""
    best = (np.inf, 0.0, 1.0)
    for shift in np.arange(-max_shift, max_shift + 1e-9, step):
        m = np.interp(t - shift, t_model, eta_model)
        scale = float(m @ measured / (m @ m)) if m @ m > 0 else 1.0
        rms = float(np.sqrt(np.mean((scale * m - measured) ** 2)))
        if rms < best[0]:
            best = (rms, float(shift), scale)
    return {"rms_incident_best_m": best[0], "best_shift_s": best[1], "best_scale": best[2]}


def celerity(x: np.ndarray, t_crest: np.ndarray) -> float:
    """Speed (m/s) of a crest from its arrival times at gauges ``x``: a straight-line fit."""
    return float(np.polyfit(np.asarray(t_crest), np.asarray(x), 1)[0])


def runup_theory(a: float, h: float) -> float:
    """Maximum run-up (m) of a solitary wave on a vertical wall to second order,
    R/h = 2 (a/h) + (a/h)²/2 (Su & Mirie 1980)."""
    e = a / h
    return h * (2.0 * e + 0.5 * e**2)


def trailing_mean(raw: np.ndarray, tail: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Moving average over the last ``n`` samples of ``raw`` [K, ...], continuing from the
    ``tail`` of earlier samples (fewer than n at the start). Returns (mean [K, ...], new tail)."""
    if n <= 1:
        return raw, tail[:0]
    both = np.concatenate([tail, raw], axis=0)
    c = np.concatenate([np.zeros((1,) + both.shape[1:]), np.cumsum(both, axis=0)], axis=0)
    idx = np.arange(len(tail), len(both))
    lo = np.maximum(idx + 1 - n, 0)
    mean = (c[idx + 1] - c[lo]) / (idx + 1 - lo).reshape((-1,) + (1,) * (both.ndim - 1))
    return mean, both[-(n - 1) :]


def sensor_average(raw: np.ndarray, dt: float, window: float) -> np.ndarray:
    """What a sensor that averages over ``window`` (s) reads of the raw record ``raw`` [K, ...]
    sampled every ``dt`` (s): its trailing mean over the nearest whole number of samples, at
    least one (a window shorter than a step reads the raw record). A probe's averaging is so
    a time, the same at every δx."""
    raw = np.asarray(raw, float)
    return trailing_mean(raw, raw[:0], max(1, int(round(window / dt))))[0]


def spread(values) -> dict:
    """Over an ensemble: ``mean``, ``sd`` (n - 1; 0 for one value), ``min``, ``max`` and ``n`` of
    the finite ``values`` (all None and n = 0 when there is none)."""
    v = np.asarray([x for x in values if np.isfinite(x)], float)
    if not v.size:
        return {"mean": None, "sd": None, "min": None, "max": None, "n": 0}
    sd = float(v.std(ddof=1)) if v.size > 1 else 0.0
    return {"mean": float(v.mean()), "sd": sd, "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


def impacts(t: np.ndarray, p: np.ndarray, names, wet: float = 1000.0) -> dict:
    """Each probe's impact, :func:`impact_pressure`, in the record ``p`` [T, P] (Pa) of the
    probes ``names`` at times ``t`` (s): ``{name: reading}``, a quantity the record does not
    give (a probe never wetted) None. A probe that reads above ``wet`` at the record's first
    time stands under still water and has no impact to read: it is left out."""
    p = np.asarray(p, float).reshape(len(t), -1)
    out = {}
    for j, name in enumerate(names):
        if len(t) and p[0, j] > wet:
            continue
        reading = impact_pressure(t, p[:, j], wet=wet)
        out[name] = {k: (float(v) if np.isfinite(v) else None) for k, v in reading.items()}
    return out


def band(traces: list, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The ensemble band of records ``traces`` [(t, p), ...] on the times ``grid``: (the grid's
    times some record covers, the least, the mean and the largest of the records covering
    each, linearly interpolated)."""
    p = np.array([np.interp(grid, t, v, left=np.nan, right=np.nan) for t, v in traces])
    seen = ~np.all(np.isnan(p), axis=0)
    p = p[:, seen]
    return grid[seen], np.nanmin(p, axis=0), np.nanmean(p, axis=0), np.nanmax(p, axis=0)


IMPACT_QUANTITIES = ("t_impact", "first_peak", "t_peak", "plateau", "max", "impulse")  # what impact_pressure gives


def impact_pressure(
    t: np.ndarray,
    p: np.ndarray,
    *,
    wet: float = 1000.0,
    peak_window: float = 0.005,
    plateau: tuple[float, float] = (0.005, 0.025),
    impulse_window: float = 0.05,
) -> dict:
    """The first peak and the plateau of a wall-pressure record, read as Lu et al. (2021,
    sec. 5.3–5.4) read theirs.

    The impact starts at ``t_i``, the first sample where the pressure exceeds ``wet`` (Pa;
    the probes sit above the still water, so they read 0 before the wave arrives). The first
    peak is the largest pressure in [t_i, t_i + ``peak_window``]; the plateau is the median
    pressure over [t_i + plateau[0], t_i + plateau[1]] (the paper's 0.005–0.025 s after the
    first impact, when the water spike's dynamic pressure ρV² acts). Over [t_i, t_i +
    ``impulse_window``] it also gives the largest pressure and the pressure impulse ∫p dt
    (trapezoids): an impact's peaks scatter from one realisation to the next, its impulse much
    less (Bagnold 1939; Peregrine 2003). Returns a dict with ``t_impact`` (s), ``first_peak``
    (Pa), ``t_peak`` (s), ``plateau`` (Pa), ``max`` (Pa), ``impulse`` (Pa s), or NaNs where the
    record never exceeds ``wet``.
    """
    t, p = np.asarray(t, float), np.asarray(p, float)
    above = np.where(p > wet)[0]
    if len(above) == 0:
        return {k: np.nan for k in IMPACT_QUANTITIES}
    ti = t[above[0]]
    first = (t >= ti) & (t <= ti + peak_window)
    k = np.where(first)[0][np.argmax(p[first])]
    flat = (t >= ti + plateau[0]) & (t <= ti + plateau[1])
    plateau_p = float(np.median(p[flat])) if flat.any() else np.nan
    event = (t >= ti) & (t <= ti + impulse_window)
    te, pe = t[event], p[event]
    impulse = float(np.sum(0.5 * (pe[1:] + pe[:-1]) * np.diff(te)))
    return {
        "t_impact": float(ti),
        "first_peak": float(p[k]),
        "t_peak": float(t[k]),
        "plateau": plateau_p,
        "max": float(np.max(pe)),
        "impulse": impulse,
    }
