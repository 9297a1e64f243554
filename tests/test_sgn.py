"""jsph.sgn, the Serre–Green–Naghdi reference for a solitary wave at a wall: its exact
solitary wave travels unchanged, momentum is conserved through the reflection (the wall's
impulse is twice the wave's momentum), the run-up of a small wave is Su & Mirie's third
order, the result does not change with the spacing, and its force peaks are read as such;
a piston paddle driven by Goring's stroke makes Rayleigh's wave, conserving the water."""

from functools import lru_cache

import numpy as np
import pytest

from jsph import sgn
from jsph import wavemaker as wm

H, G = 0.1, 9.81


@lru_cache
def reflection(eps: float) -> sgn.Reflection:
    """The default reflection of a wave a/h = ``eps`` over h = 0.1 m (computed once)."""
    return sgn.reflect(eps * H, H)


def test_rayleigh_solitary_wave_travels_unchanged():
    """Rayleigh's wave is SGN's exact solitary wave: after 12 h of travel (well before the
    wall) its crest is within 0.1 % of a and where c = √(g(h + a)) puts it, to 0.2 Δ."""
    a, start, travel = 0.3 * H, 3.0, 1.2
    c = np.sqrt(G * (H + a))
    r = sgn.reflect(a, H, start=start, length=2 * start, duration=travel / c)
    eta = r.depth_end - H
    k = int(np.argmax(eta))
    # the crest's position from a parabola through the three highest nodes
    d = r.x[1] - r.x[0]
    x_crest = r.x[k] + 0.5 * d * (eta[k - 1] - eta[k + 1]) / (eta[k - 1] - 2 * eta[k] + eta[k + 1])
    assert abs(eta.max() / a - 1) < 1e-3
    assert abs(x_crest - (start - c * r.t[-1])) < 0.2 * d
    assert np.all(np.abs(r.runup) < 1e-4 * a)  # the wave has not reached the wall


@pytest.mark.parametrize("eps", [0.1, 0.4])
def test_the_walls_impulse_is_twice_the_waves_momentum(eps):
    """Momentum conservation through the reflection: ∫(F/ρ - g h²/2) dt = 2 |∫ H u dx| of the
    incoming wave, to 0.5 % (the reflected wave's dispersive tail still at the wall at the
    end carries the rest: 1.5·10⁻⁵ at a/h = 0.1, 0.1 % at 0.4)."""
    r = reflection(eps)
    impulse = np.trapezoid(r.force - 0.5 * G * H**2, r.t)
    assert r.momentum[0] < 0  # towards the wall at x = 0
    assert abs(impulse / (-2 * r.momentum[0]) - 1) < 5e-3
    # and the reflected wave carries the momentum back out, as a soliton of nearly the height
    assert abs(r.momentum[-1] / -r.momentum[0] - 1) < 5e-3
    assert abs((r.depth_end.max() - H) / (eps * H) - 1) < 0.05


def test_small_wave_runs_up_as_su_and_mirie_third_order():
    """R/h = 2ε + ε²/2 + 3ε³/4 + O(ε⁴) (Su & Mirie 1980): at ε = 0.1 the fourth order is
    ~10⁻⁴; SGN's run-up is within 5·10⁻⁴ h of the third order and 4·10⁻³ h above the first."""
    eps = 0.1
    r = reflection(eps)
    runup = r.runup.max() / H
    assert abs(runup - (2 * eps + eps**2 / 2 + 0.75 * eps**3)) < 5e-4
    assert runup - 2 * eps > 4e-3


def test_the_reference_is_converged_in_the_spacing():
    """h/20 against h/40: the largest force and the foot pressure's peaks within 0.05 %."""
    coarse, fine = reflection(0.5), sgn.reflect(0.5 * H, H, spacing=H / 40)
    f_c, f_f = (np.max(r.force) for r in (coarse, fine))
    assert abs(f_c / f_f - 1) < 5e-4
    p_c, p_f = (sgn.peaks(r.t, r.pressure(0.0) - G * H) for r in (coarse, fine))
    assert len(p_c) == len(p_f) == 2
    assert all(abs(a[1] / b[1] - 1) < 5e-4 for a, b in zip(p_c, p_f))


def test_large_waves_foot_pressure_has_two_peaks_and_a_small_waves_one():
    """At the run-up's top the water at the wall decelerates and the foot pressure dips: at
    a/h = 0.4 it rises again by under 1 % of its peak (one peak, read with 5 % dips), at 0.6
    by 14 % (two peaks, one each side of the run-up's top)."""
    small, large = reflection(0.4), reflection(0.6)
    assert len(sgn.peaks(small.t, small.pressure(0.0) - G * H)) == 1
    two = sgn.peaks(large.t, large.pressure(0.0) - G * H)
    assert len(two) == 2 and two[0][0] < large.t[np.argmax(large.runup)] < two[1][0]


def test_peaks_ignores_noise_smaller_than_the_dip():
    t = np.linspace(0.0, 1.0, 2001)
    two = np.exp(-(((t - 0.4) / 0.05) ** 2)) + 0.8 * np.exp(-(((t - 0.6) / 0.05) ** 2))
    noise = 0.01 * np.sin(2 * np.pi * 200 * t)
    found = sgn.peaks(t, two + noise)
    assert len(found) == 2
    assert abs(found[0][0] - 0.4) < 0.01 and abs(found[1][0] - 0.6) < 0.01
    assert len(sgn.peaks(t, np.exp(-(((t - 0.5) / 0.1) ** 2)) + noise)) == 1


def test_reflect_refuses_a_breaking_wave():
    with pytest.raises(ValueError, match="a/h = 0.8: allowed 0 < a/h ≤ 0.7"):
        sgn.reflect(0.08, 0.1)
    assert sgn.reflect(0.07, 0.1, duration=0.01).t[-1] > 0  # 0.07 / 0.1 = 0.7000000000000001: the bound itself


def test_a_paddle_driven_by_gorings_stroke_makes_rayleighs_wave():
    """A piston moving as Goring's law for Rayleigh's sech² (u = c η/(h + η) at the paddle,
    given as a series sampled every 10 ms, as a recorded paddle is) makes SGN's exact solitary
    wave: at 10, 20 and 30 h its crest is within 0.3 % of a and passes within 10 ms of when
    Goring's law puts it (the records are 7 ms apart); the water between the moving paddle and
    the far wall keeps its volume to round-off (the scheme conserves it exactly)."""
    a = 0.3 * H
    t = np.arange(0.0, 4.0, 0.01)
    x, _ = wm.goring_stroke(t, a, H, width="rayleigh")
    positions = [1.0, 2.0, 3.0]
    r = sgn.paddle(t, np.asarray(x), H, positions, length=6.0, duration=3.9)
    assert np.all(np.abs(r.eta.max(axis=0) / a - 1) < 3e-3)
    arrival = r.t[np.argmax(r.eta, axis=0)]
    expected = [wm.goring_crest_time(p, a, H, width="rayleigh") for p in positions]
    assert np.all(np.abs(arrival - expected) < 0.01)
    assert np.max(np.abs(r.volume_error)) < 1e-12
    assert abs(r.paddle[-1] - 2 * float(wm.goring_constants(a, H, width="rayleigh")[3])) < 1e-3 * r.paddle[-1]


def test_paddle_refuses_a_gauge_outside_the_flume():
    with pytest.raises(ValueError, match="positions: allowed 0 < x < length = 2 m"):
        sgn.paddle([0.0, 1.0], [0.0, 0.0], H, [2.5], length=2.0, duration=0.1)
