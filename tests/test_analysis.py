"""jsph.analysis: harmonic and sech² fits, wavelength, celerity and impact readings against
synthetic records whose answers are known."""

import numpy as np
import pytest

from jsph import analysis


def test_analysis_recovers_known_waves():
    t = np.linspace(0.0, 4.0, 2001)
    f, k = 1.25, 2 * np.pi / 0.96
    xs = np.array([0.4, 0.6, 0.8, 1.0])
    fits = [analysis.harmonic_fit(t, 0.015 * np.cos(2 * np.pi * f * t - k * x) + 0.001, f) for x in xs]
    assert all(abs(a - 0.015) < 1e-12 for a, _ in fits)
    assert abs(analysis.wavelength(xs, np.array([p for _, p in fits])) - 0.96) < 1e-9
    c = 1.1
    arrivals = [analysis.crest(t, 0.02 / np.cosh(4.0 * (x - c * t)) ** 2)[0] for x in (1.0, 2.0, 3.0)]
    assert abs(analysis.celerity(np.array([1.0, 2.0, 3.0]), np.array(arrivals)) - c) < 1e-4
    assert abs(analysis.crest(t, 0.02 / np.cosh(4.0 * (2.0 - c * t)) ** 2)[1] - 0.02) < 1e-6


def test_sech2_fit_reads_a_noisy_crest():
    """The fitted amplitude of a sech² passage: exact on a clean record, and within 0.3 % of
    a on a record with 1 % white noise, where the highest sample is off by ~3 %
    (the noise's maximum over the crest's ~600 samples, 2.5-3.5 σ)."""
    a, h, tc, T = 0.025, 0.1, 1.7, 0.21
    t = np.arange(0.0, 3.0, 1e-3)
    clean = a / np.cosh((t - tc) / T) ** 2 - 0.002 * np.exp(-(((t - tc - 0.6) / 0.1) ** 2))  # with a trailing dip
    A, tc_fit, T_fit = analysis.sech2_fit(t, clean, h)
    assert abs(A - a) < 1e-6 * a and abs(tc_fit - tc) < 1e-6 and abs(T_fit - T) < 1e-4
    noisy = clean + 0.01 * a * np.random.default_rng(0).standard_normal(t.size)
    assert abs(analysis.crest(t, noisy)[1] / a - 1) > 0.015
    assert abs(analysis.sech2_fit(t, noisy, h)[0] / a - 1) < 0.003
    with pytest.raises(ValueError, match="no crest"):
        analysis.sech2_fit(t, np.full_like(t, -0.001), h)
    # a second, lower crest 1.2 s later (a reflection): read after the first has passed; the
    # first crest's tail under the second's window is < 0.1 % of a
    twice = a / np.cosh((t - tc) / T) ** 2 + 0.6 * a / np.cosh((t - tc - 1.2) / T) ** 2
    assert abs(analysis.sech2_fit(t, twice, h, after=tc + 0.6)[0] / (0.6 * a) - 1) < 2e-3


def test_shape_error_takes_out_a_clock_offset_and_an_amplitude_and_nothing_else():
    """A model's record that is the measured one 0.9 times as high and 0.1 s early has no
    shape error; one 20 % wider keeps one (at its best shift and factor, here 3 % of a)."""
    a, T = 0.05, 0.3
    t = np.arange(-2.0, 2.0, 0.05)
    t_model = np.arange(-3.0, 3.0, 0.001)
    measured = a / np.cosh(t / T) ** 2
    early = analysis.shape_error(t, measured, t_model, 0.9 * a / np.cosh((t_model + 0.1) / T) ** 2)
    assert early["rms_incident_best_m"] < 1e-4 * a
    assert abs(early["best_shift_s"] - 0.1) < 1e-9 and abs(early["best_scale"] - 1 / 0.9) < 1e-3
    wide = analysis.shape_error(t, measured, t_model, a / np.cosh(t_model / (1.2 * T)) ** 2)
    assert wide["rms_incident_best_m"] > 0.03 * a and abs(wide["best_shift_s"]) < 1e-9


def test_wavelength_error_is_the_spread_of_the_fit():
    """σ_L of analysis.wavelength_fit against the scatter of L over 4000 records whose
    phases carry 0.05 rad of white noise at 21 gauges: the mean reported σ_L and the
    standard deviation of L agree within 5 % (the sampling error of 4000 draws is ~1 %),
    and a clean record has σ_L = 0."""
    xs = 0.4 + 0.05 * np.arange(21)
    k = 2 * np.pi / 0.39
    length, err = analysis.wavelength_fit(xs, k * xs + 0.3)
    assert abs(length - 0.39) < 1e-12 and err < 1e-12
    rng = np.random.default_rng(1)
    fits = np.array([analysis.wavelength_fit(xs, k * xs + 0.05 * rng.standard_normal(xs.size)) for _ in range(4000)])
    assert abs(fits[:, 1].mean() / fits[:, 0].std() - 1) < 0.05
    assert np.isnan(analysis.wavelength_fit(xs[:2], k * xs[:2])[1])


def test_impact_pressure_reads_first_peak_and_plateau_of_a_synthetic_record():
    """A dry probe (0 Pa), then at t = 1 s a 5 kPa plateau lasting 30 ms with a 2 ms sine
    spike to 17 kPa on it from 1.001 s, then dry again: the reading gives back those numbers."""
    t = np.arange(0.0, 1.2, 1e-4)
    p = np.where((t >= 1.0) & (t < 1.03), 5000.0, 0.0)
    p = p + np.where((t >= 1.001) & (t < 1.003), 12000.0 * np.sin(np.pi * (t - 1.001) / 0.002), 0.0)
    rd = analysis.impact_pressure(t, p)
    assert abs(rd["t_impact"] - 1.0) < 1e-4 + 1e-12
    assert abs(rd["first_peak"] - 17000.0) < 1.0  # the sine's top falls on a sample to 1e-4 s
    assert abs(rd["t_peak"] - 1.002) < 1e-4
    assert rd["plateau"] == 5000.0
    assert rd["max"] == rd["first_peak"]
    # ∫p dt = 5 kPa × 30 ms + 12 kPa × 2 ms × 2/π = 165.28 Pa s; the trapezoids lose half a
    # sample (1e-4 s) of the 5 kPa step where the plateau ends (0.25 Pa s) and sum the sine's
    # 20 intervals to 12 kPa × 1e-4 s × cot(π/40) (0.03 Pa s short of its integral)
    assert abs(rd["impulse"] - (150.0 - 0.25 + 1.2 / np.tan(np.pi / 40))) < 1e-6
    assert np.isnan(analysis.impact_pressure(t, 0.0 * p)["first_peak"])  # never wetted
