"""Regular waves: piston waves in H = 0.3 m, the paper's first flume: the wavelength against
linear and third-order theory and the paper's Table 1, the wave height against piston
wave-maker theory, the reflection from the damping zone."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph import analysis
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row, run_scene, within

# Lu et al. (2021) Table 1: the wavelengths of the paper's SPH (m), against linear theory
PAPER_WAVELENGTH = {1.25: 0.967, 1.5: 0.697, 1.75: 0.523, 2.0: 0.412}
DEPTH = 0.3


def reflection_least_squares(x: np.ndarray, amp: np.ndarray, phase: np.ndarray, k: float) -> float:
    """Reflection coefficient |A_R| / |A_I| from complex amplitudes at three or more gauges,
    after Mansard & Funke (1980): B_j = A_I e^{-i k x_j} + A_R e^{i k x_j}, least squares."""
    b = amp * np.exp(1j * phase)  # η = Re(B e^{-iωt}) with η = A cos(ωt - φ)
    basis = np.stack([np.exp(1j * k * x), np.exp(-1j * k * x)], axis=1)
    (a_i, a_r), *_ = np.linalg.lstsq(basis, b, rcond=None)
    return float(abs(a_r) / abs(a_i))


def reflection_envelope(amp: np.ndarray) -> float:
    """Reflection coefficient from the partial standing wave's envelope along the flume:
    (H_max - H_min) / (H_max + H_min) of the amplitudes at gauges spanning half a wavelength."""
    return float((amp.max() - amp.min()) / (amp.max() + amp.min()))


def paper_wavelength_error(f: float) -> float:
    """The paper's own wavelength error against linear theory at ``f`` (Hz): the criterion's
    tolerance, so that passing is beating (or matching) the paper."""
    linear = wm.linear_wavelength(1 / f, DEPTH)
    return abs(PAPER_WAVELENGTH[f] / linear - 1)


@register("regular-waves")
def regular_waves(tier: str) -> Case:
    """Wavelength within the paper's own error against linear theory at each frequency (Table
    1), the amplitude at the first gauge within 10 % of piston theory, reflection under the
    paper's 5 %."""
    four = [1.25, 1.5, 1.75, 2.0]
    freqs = {"smoke": [1.25], "quick": [1.25], "standard": four, "paper": four}[tier]
    dx = {"smoke": 0.0375, "quick": 0.03, "standard": 0.015, "paper": 0.006}[tier]
    t_end = {"smoke": 2.0, "quick": 6.0, "standard": 10.0, "paper": 10.0}[tier]
    case = Case("regular-waves", f"Regular waves, H = {DEPTH} m, δx = {dx} m, {t_end:g} s")
    gauges = [round(0.4 + 0.05 * j, 3) for j in range(21)]  # 0.4 … 1.4 m, before the damping zone
    prof = {}
    for f in freqs:
        cfg = {"dx": dx, "t_end": t_end, "f": f, "cfl": 1.0, "snapshot_every": t_end, "gauges": gauges}
        s, r, base = run_scene("regular-waves", cfg)
        o = r.observables
        n_per = 2 if tier in ("smoke", "quick") else 3
        window = o["t"] > t_end - n_per / f
        fits = [analysis.harmonic_fit(o["t"][window], o["eta"][window, j], f) for j in range(len(gauges))]
        amp = np.array([a for a, _ in fits])
        ph = np.array([p for _, p in fits])
        measured, sigma_l = analysis.wavelength_fit(np.array(gauges), ph)
        linear = wm.linear_wavelength(1 / f, DEPTH)
        a_h = float(np.mean(amp))
        third = wm.third_order_wavelength(1 / f, DEPTH, a_h)
        k = 2 * np.pi / measured
        kr_ls = reflection_least_squares(np.array(gauges), amp, ph, k)
        kr_env = reflection_envelope(amp[np.array(gauges) <= 0.4 + measured / 2 + 1e-9])
        piston = s.config.a * wm.piston_transfer(linear, DEPTH)
        per_wave = linear / dx
        coarse = f"{per_wave:.0f} particles per wavelength, {amp[0] / dx:.2f} δx of amplitude"
        tol = paper_wavelength_error(f)
        case.rows.append(
            row(
                case.name,
                f"f = {f} Hz",
                base,
                within(
                    "wavelength (m)",
                    measured,
                    linear,
                    "m",
                    f"linear dispersion; tolerance the paper's SPH error {PAPER_WAVELENGTH[f]} m (Table 1)",
                    tol,
                    note=f"{coarse}: the phase speed is resolution-limited",
                ),
                reported(
                    "wavelength: standard error of the phase fit (m)",
                    sigma_l,
                    None,
                    "m",
                    "residuals of φ(x) = kx + φ₀ over the 21 gauges",
                ),
                reported(
                    "wavelength against third-order Stokes (m)",
                    measured,
                    third,
                    "m",
                    f"third-order Stokes with the measured amplitude {a_h:.4f} m (design.md)",
                ),
                reported("wavelength against the paper's SPH (m)", measured, PAPER_WAVELENGTH[f], "m", "Table 1"),
                within(
                    "wave amplitude at the first gauge, 0.4 m (m)",
                    float(amp[0]),
                    piston,
                    "m",
                    "piston theory a H/S, H/S = 2(cosh 2kh - 1)/(sinh 2kh + 2kh) (Biésel & Suquet 1951)",
                    0.10,
                    note=f"{coarse}: the wave loses height from the piston on",
                ),
                reported("mean wave amplitude 0.4-1.4 m (m)", a_h, piston, "m", "piston theory, as above"),
                reported(
                    "amplitude spread along the flume (max/min - 1)",
                    float(amp.max() / amp.min() - 1),
                    0.0,
                    "-",
                    "a progressive wave keeps its height",
                ),
                Measure(
                    "reflection coefficient, three-gauge least squares",
                    kr_ls,
                    0.05,
                    "-",
                    "Mansard & Funke (1980); the paper reports < 5 %",
                    "< 0.05",
                    kr_ls < 0.05,
                ),
                reported("reflection coefficient, envelope", kr_env, 0.05, "-", "envelope over half a wavelength"),
            )
        )
        prof[f] = amp
    case.figure = partial(plot, gauges=gauges, prof=prof)
    return case


def plot(ax, gauges: list, prof: dict) -> None:
    """The fitted amplitude along the flume, one curve per frequency."""
    for f, amp in prof.items():
        ax.plot(gauges, amp * 1000, "o-", label=f"f = {f} Hz")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("amplitude (mm)")
    ax.legend(fontsize=7)
