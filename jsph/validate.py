"""Validation: a catalogue of cases, each run against an independent reference.

``jsph validate [CASE ...] [--tier quick|standard|paper] [--out DIR]`` runs the cases and
writes ``DIR/results.json`` (one row per case, variant and resolution: the measures with
their references and criteria, δx, particle count, steps, wall time, steps per second,
device, dtype), ``DIR/report.md`` and a PNG per case.

A case is a function ``case(tier) -> Case``: it runs what it needs (``tier`` sets the
resolution and duration) and returns its rows and the data of its figure. Every row also
carries the stability checks of the run that made it: it finished (finite, every particle
in the domain, density in band — the runner stops otherwise and says when and where), and
its mass is exactly constant. A measure's ``passed`` is None where it is reported, not
judged (a variant shown for comparison).

Tiers: ``quick`` runs in minutes on 2 CPU cores (coarse, short); ``standard`` is the CPU
evidence (hours); ``paper`` has the paper's resolutions, for a GPU.

References, cited where they are used:
  hydrostatics p = ρ0 g (H - y); Koshizuka & Oka (1996) front_position.csv in
  ../shared/data/dam_break_koshizuka_oka_1996; linear dispersion and third-order Stokes
  (design.md, wave making); the paper's Table 1 wavelengths (Lu et al. 2021, design.md);
  solitary celerity eqs. 15 and 16 of Lu et al.; the run-up R/h = 2ε + ε²/2 (Su & Mirie
  1980, second order) and + 3ε³/4 (third order); the paper's 5.6 % loss after the rebound
  and breaking from a/h = 0.75; the impact's 170 mbar first peak and 50 mbar plateau.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from jsph import analysis, runner, scenes
from jsph import eos as tait
from jsph import wavemaker as wm

TIERS = ("quick", "standard", "paper")
DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
PAPER_WAVELENGTH = {1.25: 0.967, 1.5: 0.697, 1.75: 0.523, 2.0: 0.412}  # m, Lu et al. (2021) Table 1 (design.md)
PAPER_REBOUND_LOSS = 0.056  # amplitude lost after the rebound at a/h = 0.25 (Lu et al. 2021, sec. 3.2)
PAPER_IMPACT = {"first_peak_mbar": 170.0, "plateau_mbar": 50.0}  # measured (Lu et al. 2021, sec. 3.3)


@dataclass
class Measure:
    """One measured number against its reference.

    Attributes:
      name: what is measured.
      value: the measurement.
      reference: the independent value, or None where the measure is a bound.
      unit: its unit ("-" for ratios).
      source: where the reference comes from.
      criterion: the pass condition in words.
      passed: True/False, or None where the measure is reported without a criterion.
    """

    name: str
    value: float
    reference: Optional[float]
    unit: str
    source: str
    criterion: str
    passed: Optional[bool]

    def __post_init__(self):  # plain Python numbers, for JSON
        self.value = float(self.value)
        self.reference = None if self.reference is None else float(self.reference)
        self.passed = None if self.passed is None else bool(self.passed)


@dataclass
class Case:
    """What a case returns: its rows and the data of its figure."""

    name: str
    title: str
    rows: list = field(default_factory=list)
    figure: Optional[Callable[[Any], None]] = None
    command: str = ""
    date: str = ""
    wall_time_s: float = 0.0


def device_name() -> str:
    import jax

    d = jax.devices()[0]
    if d.platform == "cpu":
        return f"cpu ({os.cpu_count()} cores, {platform.processor() or platform.machine()})"
    return f"{d.platform} ({d.device_kind})"


def run_scene(scene: str, cfg: dict, *, keep_snapshots: bool = False):
    """Builds and runs ``scene`` with ``cfg``: (setup, result, row) with the run's figures and
    its stability measures (finished, mass exact).

    A float32 run is built and compiled with x64 off, exactly as ``jsph run`` does it (x64
    on is float32 arithmetic too, but compiles the loops' counters as int64, which changes
    XLA's fused code and so the last bit of some sums); the post-processing around it keeps
    float64."""
    import jax

    with jax.enable_x64(cfg.get("dtype") == "float64"):
        setup = scenes.build(scene, cfg)
        res = runner.run(setup, keep_snapshots=keep_snapshots)
    mass = np.asarray(res.diagnostics["mass"])
    row = {
        "dx": setup.dx,
        "n_particles": int(setup.model.n_fluid),
        "steps": int(res.steps),
        "wall_time_s": float(res.wall_time_s),
        "steps_per_s": float(res.steps / max(res.wall_time_s, 1e-9)),
        "device": device_name(),
        "dtype": setup.config["dtype"],
        "status": res.status,
        "failure": res.failure,
        "measures": [
            Measure(
                "run finished",
                float(res.status == "completed"),
                1.0,
                "-",
                "stability",
                "status completed",
                res.status == "completed",
            ),
            Measure(
                "mass change",
                float(np.max(np.abs(mass - mass[0]))) if len(mass) else 0.0,
                0.0,
                "kg/m",
                "conservation",
                "exactly 0",
                bool(len(mass) == 0 or np.all(mass == mass[0])),
            ),
        ],
    }
    return setup, res, row


def _two_panels(ax) -> tuple:
    """Replaces the report's one axes ``ax`` by two side by side on a wider figure."""
    fig = ax.figure
    ax.remove()
    fig.set_size_inches(10, 3.6)
    left, right = fig.subplots(1, 2)
    return left, right


def _reported(name: str, value: float, reference: Optional[float], unit: str, source: str) -> Measure:
    """A measure reported beside its reference, with no pass criterion."""
    return Measure(name, value, reference, unit, source, "reported", None)


def _row(case: str, variant: str, base: dict, *measures: Measure) -> dict:
    return {"case": case, "variant": variant, **base, "measures": base["measures"] + list(measures)}


# ---------------------------------------------------------------------------------------
# Still water


# The terms whose work the energy budget counts: everything else in a scene (continuity,
# pressure, gravity, the slip walls) conserves kinetic + potential + elastic energy.
NON_CONSERVATIVE = ("rusanov", "rusanov-plain", "delta-sph", "viscosity")


def term_power(setup, snapshots: list) -> np.ndarray:
    """[K] power (W/m) of the scene's non-conservative terms at each snapshot:
    Σ_i m_i (P_i/ρ_i²) D_i for a density diffusion D (the rate of the elastic energy
    Σ m e(ρ), de/dρ = P/ρ²) plus Σ_i m_i u_i·a_i for the artificial viscosity's a."""
    import jax
    import jax.numpy as jnp

    from jsph import solver, terms
    from jsph.neighbours import allocate, neighbour_fns, pairs_of, to_box, update

    m, params = setup.model, setup.params
    chosen = tuple(t for t in m.terms if t.name in NON_CONSERVATIVE)
    if not chosen:
        return np.zeros(len(snapshots))
    n, g = m.n_fluid, m.n_ghosts
    law = tait.Tait(params.physics.rho0, params.physics.c0, params.physics.gamma)

    @jax.jit
    def power(t, state, nbrs):
        nbrs = update(nbrs, to_box(m.neighbours, solver.point_positions(m, t, state.x, params)))
        f, _ = solver.fields(m, t, state, params, nbrs.idx)
        rates = terms.sum_rates(chosen, pairs_of(m.neighbours, nbrs.idx, 0, n, n + g), f, params.physics, m.kernel)
        elastic = jnp.sum(params.mass * tait.pressure(law, state.rho) / state.rho**2 * rates.drho)
        return elastic + jnp.sum(params.mass[:, None] * state.u * rates.du), nbrs

    fns = neighbour_fns(m.neighbours, n, g)
    out, nbrs = [], None
    dtype = setup.state.x.dtype
    for snap in snapshots:
        state = solver.State(*(jnp.asarray(snap[k], dtype) for k in ("x", "u", "rho")))
        t = jnp.asarray(snap["t"], dtype)
        if nbrs is None:
            nbrs = allocate(fns, to_box(m.neighbours, solver.point_positions(m, t, state.x, params)))
        p, new = power(t, state, nbrs)
        if bool(new.did_buffer_overflow):
            nbrs = allocate(fns, to_box(m.neighbours, solver.point_positions(m, t, state.x, params)))
            p, new = power(t, state, nbrs)
        out.append(float(p))
    return np.asarray(out)


def still_water(tier: str) -> Case:
    """A tank at rest, H = 0.5 m, 0.5 m wide: hydrostatic pressure, spurious motion, energy
    drift, with the Δρ term on and off, with/without artificial viscosity, and with no density
    diffusion or δ-SPH's (to see which term makes or takes energy)."""
    H = 0.5
    dx = {"quick": H / 16, "standard": H / 20, "paper": H / 50}[tier]
    t_end = {"quick": 4.0, "standard": 20.0, "paper": 20.0}[tier]
    variants = [
        ("Rusanov + Δρ, viscosity α = 0.02", {"diffusion": "rusanov", "viscosity": True}, True),
        ("Rusanov + Δρ, no viscosity", {"diffusion": "rusanov"}, False),
        ("Rusanov without Δρ, viscosity", {"diffusion": "rusanov-plain", "viscosity": True}, False),
        # where the energy goes: without density diffusion, and with δ-SPH's instead
        ("no density diffusion, viscosity", {"diffusion": "none", "viscosity": True}, False),
        ("δ-SPH, viscosity", {"diffusion": "delta-sph", "viscosity": True}, False),
    ]
    case = Case("still-water", f"Still water, H = {H} m, {t_end:g} s")
    series, energy_t = {}, {}
    for label, extra, judged in variants:
        every = {"quick": 0.05, "standard": 0.1, "paper": 0.1}[tier]
        cfg = {"length": H, "h": H, "dx": dx, "t_end": t_end, "snapshot_every": every, "cfl": 1.0, **extra}
        s, r, base = run_scene("still-water", cfg, keep_snapshots=True)
        if not judged:  # a variant shown for comparison: its instability is a finding, not a failure
            base["measures"][0].passed = None
        x = np.asarray(r.state.x, dtype=float)
        p = np.asarray(tait.pressure(tait.Tait(1000.0, s.c0, 7.0), np.asarray(r.state.rho, dtype=float)))
        below = x[:, 1] < H - 3 * dx
        p_err = float(np.max(np.abs(p[below] - 1000.0 * 9.81 * (H - x[below, 1]))) / (1000.0 * 9.81 * H))
        d = r.diagnostics
        speed = np.asarray(d["max_speed"]) / np.sqrt(9.81 * H)
        m_total = float(np.asarray(d["mass"])[0])
        e = np.asarray(d["kinetic_energy"]) + np.asarray(d["potential_energy"])
        settle = float((e[-1] - e[0]) / (m_total * 9.81 * H))
        # the energy a weakly compressible flow conserves adds the elastic energy Σ m e(ρ):
        # relaxing the lattice trades it against potential energy; only dissipation changes it
        law = tait.Tait(1000.0, s.c0, 7.0)
        mass = np.asarray(s.params.mass, dtype=float)
        e_int = [
            float(np.sum(mass * np.asarray(tait.internal_energy(law, np.asarray(st.rho, dtype=float)))))
            for st in (s.state, r.state)
        ]
        drift = float((e[-1] + e_int[1] - e[0] - e_int[0]) / (m_total * 9.81 * H))
        # the budget: what the diffusion and viscosity did, integrated over the snapshots
        snaps = [sn for sn in r.snapshots if sn["t"] <= r.t + 1e-9]
        t_snap = np.array([sn["t"] for sn in snaps])
        work = term_power(s, snaps)
        made = float(np.trapezoid(work, t_snap) / (m_total * 9.81 * H)) if len(snaps) > 1 else 0.0
        td = np.asarray(d["t"])
        e_snap = np.array(
            [
                np.interp(sn["t"], td, e)
                + float(np.sum(mass * np.asarray(tait.internal_energy(law, np.asarray(sn["rho"], dtype=float)))))
                for sn in snaps
            ]
        )
        cum = np.concatenate([[0.0], np.cumsum(np.diff(t_snap) * 0.5 * (work[1:] + work[:-1]))])
        energy_t[label] = (t_snap, (e_snap - e_snap[0]) / (m_total * 9.81 * H), cum / (m_total * 9.81 * H))
        ke = float(np.max(np.asarray(d["kinetic_energy"])) / (m_total * 9.81 * H))
        quarter = max(1, len(speed) // 4)
        growth = float(np.max(speed[-quarter:]) / max(np.max(speed[quarter : 2 * quarter]), 1e-30))
        src = "hydrostatics p = ρ0 g (H - y)"
        case.rows.append(
            _row(
                case.name,
                label,
                base,
                Measure(
                    "hydrostatic pressure error (max below 3δx, / ρ0 g H)",
                    p_err,
                    0.0,
                    "-",
                    src,
                    "< 0.02",
                    p_err < 0.02 if judged else None,
                ),
                Measure(
                    "max spurious speed / √(gH)",
                    float(np.max(speed)),
                    0.0,
                    "-",
                    "rest",
                    "< 0.02",
                    float(np.max(speed)) < 0.02 if judged else None,
                ),
                _reported("max kinetic energy / (M g H)", ke, 0.0, "-", "rest"),
                _reported("kinetic + potential energy change / (M g H)", settle, 0.0, "-", "the lattice settles"),
                _reported(
                    "total energy change (kinetic + potential + elastic) / (M g H)",
                    drift,
                    0.0,
                    "-",
                    "rest; the Rusanov flux with Δρ makes energy (see the budget)",
                ),
                _reported(
                    "work of diffusion + viscosity, ∫ Σ m (P/ρ² D + u·a_visc) dt / (M g H)",
                    made,
                    0.0,
                    "-",
                    "trapezoid over the snapshots",
                ),
                Measure(
                    "energy budget residual |ΔE - work| / (M g H)",
                    abs(drift - made),
                    0.0,
                    "-",
                    "continuity, pressure, gravity and slip walls conserve the energy",
                    "< 1e-4",
                    abs(drift - made) < 1e-4 if judged else None,
                ),
                _reported("speed growth (last quarter / second quarter)", growth, 1.0, "-", "a slow mode grows if > 1"),
            )
        )
        series[label] = (np.asarray(d["t"]), speed)

    def figure(ax):
        left, right = _two_panels(ax)
        for label, (t, v) in series.items():
            left.semilogy(t, np.maximum(v, 1e-8), label=label)
        left.set_xlabel("t (s)")
        left.set_ylabel("max |u| / √(gH)")
        left.legend(fontsize=6)
        for k, (label, (t, de, work)) in enumerate(energy_t.items()):
            right.plot(t, de, color=f"C{k}", label=label)
            right.plot(t, work, color=f"C{k}", ls=":")
        right.set_yscale("symlog", linthresh=1e-5)
        right.set_xlabel("t (s)")
        right.set_ylabel("ΔE / (M g H): total (—), work of diffusion + viscosity (···)")
        right.yaxis.label.set_fontsize(7)

    case.figure = figure
    return case


# ---------------------------------------------------------------------------------------
# Dam break


def _lab_front():
    path = DATA / "dam_break_koshizuka_oka_1996" / "front_position.csv"
    if not path.exists():
        return None
    return np.loadtxt(path, delimiter=",", skiprows=1)


def dam_break(tier: str) -> Case:
    """Column L = 1 m, 2 m high, tank 4 m: the surge front against Koshizuka & Oka (1996), and
    the run on through the impact on the far wall."""
    dx = {"quick": 0.05, "standard": 0.02, "paper": 0.005}[tier]
    t_end = {"quick": 1.4, "standard": 2.5, "paper": 2.5}[tier]
    case = Case("dam-break", f"Dam break, L = 1 m, δx = {dx} m, {t_end} s")
    cfg = {"dx": dx, "t_end": t_end, "snapshot_every": 0.02, "cfl": 1.0}
    s, r, base = run_scene("dam-break", cfg, keep_snapshots=True)
    k = np.sqrt(2 * 9.81 / 1.0)
    t = np.array([sn["t"] for sn in r.snapshots]) * k
    z = np.array([sn["x"][:, 0].max() + s.dx / 2 for sn in r.snapshots])
    lab = _lab_front()
    measures = []
    src = "Koshizuka & Oka (1996), ../shared/data/dam_break_koshizuka_oka_1996/front_position.csv"
    if lab is not None:
        t_lab, z_lab = lab[:, 0] * k, lab[:, 1]  # the file has t (s) and x_front (m), L = 1 m
        before = z < 3.9
        fit = (t >= 1.5) & (t <= 3.0) & before
        lab_fit = (t_lab >= 1.5) & (t_lab <= 3.0)
        speed = float(np.polyfit(t[fit], z[fit], 1)[0])
        lab_speed = float(np.polyfit(t_lab[lab_fit], z_lab[lab_fit], 1)[0])
        cmp = (t >= 1.0) & before & (t <= t_lab.max())
        dev = float(np.max(np.abs(z[cmp] / np.interp(t[cmp], t_lab, z_lab) - 1.0)))
        measures += [
            Measure(
                "front speed dZ/dT over T = 1.5-3",
                speed,
                lab_speed,
                "-",
                src,
                "within 10 %",
                abs(speed / lab_speed - 1) < 0.10,
            ),
            Measure(
                "largest front deviation, T ≥ 1 before the wall",
                dev,
                0.0,
                "-",
                src,
                "< 0.20 (no gate, no bottom friction in the model)",
                dev < 0.20,
            ),
        ]
    reach = float(max(sn["x"][:, 0].max() for sn in r.snapshots))
    measures.append(
        Measure("front reaches the far wall (x max, m)", reach, 4.0, "m", "geometry", "> 4 - δx", reach > 4.0 - dx)
    )
    d = r.diagnostics
    p0 = 1000.0 * 9.81 * (2.0 - np.asarray(s.state.x[:, 1], dtype=float))
    elastic = float(np.sum(dx**2 * p0**2 / (2 * 1000.0 * s.c0**2)))
    e = np.asarray(d["kinetic_energy"]) + np.asarray(d["potential_energy"])
    measures.append(
        Measure(
            "energy gain max(E) - E_0 (J/m)",
            float(np.max(e) - e[0]),
            elastic,
            "J/m",
            "bound: elastic energy of the initial compression Σ V p²/(2ρ0c0²)",
            "≤ reference",
            float(np.max(e) - e[0]) <= elastic,
        )
    )
    case.rows.append(_row(case.name, "Rusanov + Δρ", base, *measures))

    def figure(ax):
        ax.plot(t, z, "-", label="jsph")
        if lab is not None:
            ax.plot(lab[:, 0] * k, lab[:, 1], "o", label="Koshizuka & Oka (1996)")
        ax.set_xlabel("T = t √(2g/L)")
        ax.set_ylabel("Z = x_front / L")
        ax.legend()

    case.figure = figure
    return case


# ---------------------------------------------------------------------------------------
# Regular waves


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


def regular_waves(tier: str) -> Case:
    """Piston waves in H = 0.3 m: wavelength against linear and third-order theory and the
    paper's Table 1, the wave height along the flume, the reflection from the damping zone."""
    freqs = {"quick": [1.25], "standard": [1.25, 1.5, 1.75, 2.0], "paper": [1.25, 1.5, 1.75, 2.0]}[tier]
    dx = {"quick": 0.03, "standard": 0.015, "paper": 0.006}[tier]
    t_end = {"quick": 6.0, "standard": 10.0, "paper": 10.0}[tier]
    case = Case("regular-waves", f"Regular waves, H = 0.3 m, δx = {dx} m, {t_end:g} s")
    gauges = [round(0.4 + 0.05 * j, 3) for j in range(21)]  # 0.4 … 1.4 m, before the damping zone
    prof = {}
    for f in freqs:
        cfg = {"dx": dx, "t_end": t_end, "f": f, "cfl": 1.0, "snapshot_every": t_end, "gauges": gauges}
        s, r, base = run_scene("regular-waves", cfg)
        o = r.observables
        n_per = 3 if tier != "quick" else 2
        window = o["t"] > t_end - n_per / f
        fits = [analysis.harmonic_fit(o["t"][window], o["eta"][window, j], f) for j in range(len(gauges))]
        amp = np.array([a for a, _ in fits])
        ph = np.array([p for _, p in fits])
        measured, sigma_l = analysis.wavelength_fit(np.array(gauges), ph)
        linear = wm.linear_wavelength(1 / f, 0.3)
        a_h = float(np.mean(amp))
        third = wm.third_order_wavelength(1 / f, 0.3, a_h)
        k = 2 * np.pi / measured
        kr_ls = reflection_least_squares(np.array(gauges), amp, ph, k)
        kr_env = reflection_envelope(amp[np.array(gauges) <= 0.4 + measured / 2 + 1e-9])
        src_t = "linear dispersion L = gT²/2π tanh(2πH/L) (design.md)"
        case.rows.append(
            _row(
                case.name,
                f"f = {f} Hz",
                base,
                Measure(
                    "wavelength (m)",
                    measured,
                    linear,
                    "m",
                    src_t,
                    "within 5 % of linear",
                    abs(measured / linear - 1) < 0.05,
                ),
                _reported(
                    "wavelength: standard error of the phase fit (m)",
                    sigma_l,
                    None,
                    "m",
                    "residuals of φ(x) = kx + φ₀ over the 21 gauges",
                ),
                _reported(
                    "wavelength against third-order Stokes (m)",
                    measured,
                    third,
                    "m",
                    f"third-order Stokes with the measured amplitude {a_h:.4f} m (design.md)",
                ),
                _reported(
                    "wavelength against the paper's SPH (m)",
                    measured,
                    PAPER_WAVELENGTH[f],
                    "m",
                    "Lu et al. (2021) Table 1",
                ),
                Measure(
                    "mean wave amplitude 0.4-1.4 m (m)",
                    a_h,
                    None,
                    "m",
                    "piston theory H/2 ≈ 1.66 a",
                    "> 0.5 a",
                    a_h > 0.5 * s.config["a"],
                ),
                _reported(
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
                    "< 0.10",
                    kr_ls < 0.10,
                ),
                _reported("reflection coefficient, envelope", kr_env, 0.05, "-", "envelope over half a wavelength"),
            )
        )
        prof[f] = amp

    def figure(ax):
        for f, amp in prof.items():
            ax.plot(gauges, amp * 1000, "o-", label=f"f = {f} Hz")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("amplitude (mm)")
        ax.legend(fontsize=7)

    case.figure = figure
    return case


# ---------------------------------------------------------------------------------------
# Solitons


def sech2_profile_error(t: np.ndarray, eta: np.ndarray, a: float, h: float, g: float = 9.81) -> float:
    """RMS of η(t) - a_m sech²(κ c (t - t_c)) over the crest |t - t_c| < 3/(κc), relative to
    the measured crest a_m, with κ = √(3a_m/(4h³)) and c = √(g(h + a_m)) (no fitted width)."""
    tc, am = analysis.crest(t, eta)
    kc = np.sqrt(3 * am / (4 * h**3)) * np.sqrt(g * (h + am))
    sel = np.abs(t - tc) < 3 / kc
    model = am / np.cosh(kc * (t[sel] - tc)) ** 2
    return float(np.sqrt(np.mean((eta[sel] - model) ** 2)) / am)


def _soliton_run(a: float, dx: float, length: float, t_end: float, extra: Optional[dict] = None, keep=False):
    gauges = [g for g in (0.5, 1.0, 1.5, 2.0) if g < length - 0.05] + [length - 0.01]  # the last by the wall
    cfg = {
        "dx": dx,
        "length": length,
        "a": a,
        "h": 0.1,
        "t_end": t_end,
        "cfl": 1.0,
        "snapshot_every": t_end,
        "gauges": gauges,
        "probes": [],
        **(extra or {}),
    }
    if keep:
        cfg["snapshot_every"] = 0.05
    return (*run_scene("soliton", cfg, keep_snapshots=keep), gauges)


def soliton(tier: str) -> Case:
    """Soliton a = 0.025 m on h = 0.1 m down a 2.5 m flume and back: amplitude against distance,
    celerity (eqs. 15, 16), crest profile against sech², run-up, amplitude after the rebound.
    Crest heights and times are those of a sech² fitted over each passage
    (:func:`jsph.analysis.sech2_fit`)."""
    dx = {"quick": 0.0125, "standard": 0.005, "paper": 0.0025}[tier]
    a, h, length = 0.025, 0.1, 2.5
    t_end = 4.4
    case = Case("soliton", f"Soliton a/h = 0.25, δx = {dx} m, 2.5 m flume")
    s, r, base, gauges = _soliton_run(a, dx, length, t_end)
    o = r.observables
    t, eta = o["t"], o["eta"]
    t_wall = wm.goring_crest_time(length, a, h)
    # crest heights and times from a sech² fit over each passage (the highest sample carries
    # the gauge's δx-scale noise; it is reported beside, at 2 m)
    crests = [analysis.sech2_fit(t, eta[:, j], h, before=t_wall) for j in range(4)]
    amps = np.array([c[0] for c in crests]) / a
    peak_2m = analysis.crest(t, eta[:, 3], before=t_wall)[1] / a
    c_meas = analysis.celerity(np.array(gauges[:4]), np.array([c[1] for c in crests]))
    c16, c15 = float(wm.solitary_celerity(a, h)), float(wm.solitary_celerity_higher(a, h))
    prof_err = sech2_profile_error(t[t < t_wall], eta[t < t_wall, 1], a, h)
    a_arrive = crests[3][0]
    runup = float(np.max(o["runup"]))
    r2 = analysis.runup_theory(a_arrive, h)
    # the reflected crest passes the 2 m gauge after the wall: its height against the incident one
    back = analysis.sech2_fit(t, eta[:, 3], h, after=t_wall + 0.2)[0]
    loss = 1.0 - back / a_arrive
    src_c = "Lu et al. (2021) eq. 16, c = √(g(h + a)) (see jsph.wavemaker)"
    case.rows.append(
        _row(
            case.name,
            "Rusanov + Δρ, a/h = 0.25",
            base,
            Measure(
                "crest a(1 m) / a", float(amps[1]), 1.0, "-", "a soliton keeps its amplitude", "> 0.90", amps[1] > 0.90
            ),
            Measure(
                "crest a(2 m) / a", float(amps[3]), 1.0, "-", "a soliton keeps its amplitude", "> 0.85", amps[3] > 0.85
            ),
            _reported("crest a(2 m) / a, highest sample", float(peak_2m), 1.0, "-", "as above"),
            Measure("celerity 0.5-2 m (m/s)", c_meas, c16, "m/s", src_c, "within 5 %", abs(c_meas / c16 - 1) < 0.05),
            _reported("celerity against eq. 15 (m/s)", c_meas, c15, "m/s", "Lu et al. (2021) eq. 15"),
            Measure(
                "crest profile at 1 m: RMS(η - sech²) / a_m",
                prof_err,
                0.0,
                "-",
                "sech² of the measured crest, κ = √(3a/4h³) (no fitted width)",
                "< 0.10",
                prof_err < 0.10,
            ),
            Measure(
                "wall run-up (m)",
                runup,
                r2,
                "m",
                "Su & Mirie (1980) second order, for the arriving crest",
                "within 0.5 δx + 10 %",
                abs(runup - r2) < 0.5 * dx + 0.1 * r2,
            ),
            _reported(
                "amplitude lost after the rebound (at 2 m)",
                float(loss),
                PAPER_REBOUND_LOSS,
                "-",
                "Lu et al. (2021): 5.6 %",
            ),
        )
    )

    def figure(ax):
        ax.plot(gauges[:4], amps, "o-", label="crest / a")
        ax.axhline(1.0, color="k", lw=0.5)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("crest height / a")
        ax.set_ylim(0.7, 1.1)
        ax.legend()

    case.figure = figure
    return case


def rebound(tier: str) -> Case:
    """Maximum run-up at the end wall for a/h from 0.1 to 0.6 against R/h = 2ε + ε²/2 (second
    order, Su & Mirie 1980) and + 3ε³/4 (third order), ε the arriving crest's a/h."""
    ratios = {"quick": [0.1, 0.3], "standard": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], "paper": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]}
    dx = {"quick": 0.0125, "standard": 0.01, "paper": 0.0025}[tier]
    h, length = 0.1, 1.5
    case = Case("rebound", f"Soliton run-up at a wall, δx = {dx} m, 1.5 m flume")
    pts = []
    for e in ratios[tier]:
        a = round(e * h, 12)  # 0.78 * 0.1 is 0.07800000000000001 in floating point
        t_wall = wm.goring_crest_time(length, a, h)
        s, r, base, gauges = _soliton_run(a, dx, length, t_wall + 0.6)
        o = r.observables
        arrive = analysis.sech2_fit(o["t"], o["eta"][:, 1], h, before=t_wall)[0]  # the crest 1 m from the piston
        runup = float(np.max(o["runup"]))
        eps = arrive / h
        r2 = h * (2 * eps + 0.5 * eps**2)
        r3 = r2 + h * 0.75 * eps**3
        case.rows.append(
            _row(
                case.name,
                f"a/h = {e}",
                base,
                # judged against the third order: the second order leaves out 3ε³/4, which at
                # ε = 0.5 is 0.09 h, as large as the 10 % tolerance itself
                Measure(
                    "run-up R (m)",
                    runup,
                    r3,
                    "m",
                    "Su & Mirie (1980), third order R/h = 2ε + ε²/2 + 3ε³/4, arriving crest (sech² fit, 1 m gauge)",
                    "within 0.5 δx + 10 %",
                    abs(runup - r3) < 0.5 * dx + 0.1 * r3,
                ),
                _reported(
                    "run-up against second order (m)",
                    runup,
                    r2,
                    "m",
                    "R/h = 2ε + ε²/2 (Su & Mirie 1980; the issue's reference)",
                ),
                _reported("arriving crest a/h", eps, e, "-", "the wave made"),
            )
        )
        pts.append((e, eps, runup / h))

    def figure(ax):
        ee = np.linspace(0.05, 0.65, 50)
        ax.plot(ee, 2 * ee + 0.5 * ee**2, "k-", label="2ε + ε²/2")
        ax.plot(ee, 2 * ee + 0.5 * ee**2 + 0.75 * ee**3, "k--", label="+ 3ε³/4")
        ax.plot([p[1] for p in pts], [p[2] for p in pts], "o", label="jsph (ε of the arriving crest)")
        ax.set_xlabel("a/h")
        ax.set_ylabel("R/h")
        ax.legend(fontsize=7)

    case.figure = figure
    return case


def breaking(tier: str) -> Case:
    """Large solitons, a/h = 0.6 … 0.78: does the crest break before the wall, and where? A
    crest breaks when a particle outruns it (u_x > c = √(g(h + a)), the kinematic criterion).

    The standard tier runs at δx = h/20: at h/10 the crest is smoothed over too few particles
    and no soliton up to 0.78 breaks (max u_x/c ≈ 0.6, session 11); at h/20 a/h = 0.75 steepens
    on its way and breaks about 0.35 m before the wall (u_x/c from 0.72 at 1 m to 1.1 at 2.1 m,
    session 12)."""
    # a/h stops at the scenes' solitary-wave limit 0.78 (a Goring stroke above it is refused)
    top = scenes.SOLITARY_LIMIT
    ratios = {"quick": [0.75], "standard": [0.6, 0.7, 0.75, top], "paper": [0.6, 0.7, 0.75, top]}[tier]
    dx = {"quick": 0.0125, "standard": 0.005, "paper": 0.0025}[tier]
    h, length = 0.1, 2.5
    case = Case("breaking", f"Breaking limit, δx = {dx} m, 2.5 m flume")
    speed_ratio = {}  # a/h -> (snapshot times, max u_x / c)
    for e in ratios:
        a = round(e * h, 12)  # 0.78 * 0.1 is 0.07800000000000001 in floating point
        c = float(wm.solitary_celerity(a, h))
        t_wall = wm.goring_crest_time(length, a, h)
        s, r, base, gauges = _soliton_run(a, dx, length, t_wall - 0.1, keep=True)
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
        case.rows.append(
            _row(
                case.name,
                f"a/h = {e}",
                base,
                _reported(
                    "breaks before the wall (u_x > c)",
                    float(broke),
                    None,
                    "-",
                    "Lu et al. (2021): breaking from a/h = 0.75",
                ),
                _reported("breaking position x (m)", where[1] if broke else float("nan"), None, "m", "first u_x > c"),
            )
        )

    def figure(ax):
        for e, (ts, ratio) in speed_ratio.items():
            ax.plot(ts, ratio, label=f"a/h = {e}")
        ax.axhline(1.0, color="k", ls=":", lw=0.8, label="u_x = c (breaks)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("max u_x / c")
        ax.legend(fontsize=7)

    case.figure = figure
    return case


# ---------------------------------------------------------------------------------------
# Convergence, stiff and extreme cases


def convergence(tier: str) -> Case:
    """The soliton (a/h = 0.25) at four δx, per formulation: the crest's loss after 1.5 m of
    travel against δx and wall time, in a 2 m flume run until the crest is 0.2 s from the wall.
    The amplitude is that of a sech² fitted to the gauge's record over the crest
    (:func:`jsph.analysis.sech2_fit`); the highest sample is reported beside it. The loss
    against a holds what no δx removes (the Goring wave's own evolution, compressibility),
    so each formulation's amplitude is also compared with its finest run's: the
    self-convergence |A(δx) - A(finest)|/a.

    The standard tier goes from h/10 to h/40: the run's cost grows as δx⁻³ (N × steps), and
    h/40 (2.6·10⁸ particle-steps) takes 21-36 minutes per formulation on 2 CPU cores; the
    paper tier goes to h/80 for a GPU."""
    dxs = {
        "quick": [0.0125, 0.01],
        "standard": [0.01, 0.0067, 0.005, 0.0025],  # h/10, h/15, h/20, h/40
        "paper": [0.005, 0.0033, 0.0025, 0.00125],
    }[tier]
    forms = {
        "Rusanov + Δρ": {"diffusion": "rusanov"},
        "δ-SPH": {"diffusion": "delta-sph"},
        "Rusanov + Δρ + viscosity": {"diffusion": "rusanov", "viscosity": True},
        "δ-SPH + viscosity": {"diffusion": "delta-sph", "viscosity": True},
    }
    if tier == "quick":
        forms = {k: forms[k] for k in ("Rusanov + Δρ", "δ-SPH")}
    a, h, length, x_gauge = 0.025, 0.1, 2.0, 1.5
    case = Case("convergence", f"Soliton convergence: crest loss at {x_gauge} m against δx and wall time")
    curves = {}
    t_wall = wm.goring_crest_time(length, a, h)
    for label, extra in forms.items():
        fitted = []
        for dx in dxs:
            s, r, base, gauges = _soliton_run(a, dx, length, t_wall - 0.2, extra)
            o = r.observables
            record = o["eta"][:, gauges.index(x_gauge)]
            fitted.append(analysis.sech2_fit(o["t"], record, h)[0])
            err = abs(1.0 - fitted[-1] / a)
            peak = abs(1.0 - analysis.crest(o["t"], record)[1] / a)
            case.rows.append(
                _row(
                    case.name,
                    f"{label}, δx = {dx}",
                    base,
                    _reported(
                        f"|1 - A({x_gauge} m)/a|, A of the sech² fit",
                        float(err),
                        0.0,
                        "-",
                        "a soliton keeps its amplitude",
                    ),
                    _reported(
                        f"|1 - a({x_gauge} m)/a|, a the highest sample",
                        float(peak),
                        0.0,
                        "-",
                        "a soliton keeps its amplitude",
                    ),
                )
            )
            curves.setdefault(label, []).append((dx, base["wall_time_s"], err))
        finest = min(dxs)
        reference = fitted[dxs.index(finest)]
        for k, (row, amp) in enumerate(zip(case.rows[-len(dxs) :], fitted)):
            own = float(abs(amp - reference) / a)
            curves[label][k] += (own,)
            row["measures"].append(
                _reported(
                    f"|A - A(δx = {finest})|/a at {x_gauge} m",
                    own,
                    0.0,
                    "-",
                    "self-convergence: the formulation's finest run",
                )
            )

    case.figure = convergence_figure(curves, x_gauge)
    return case


def convergence_figure(curves: dict, x_gauge: float) -> Callable[[Any], None]:
    """The convergence case's figure: the crest loss against δx (left) and against wall time
    (right), one curve per formulation; ``curves[label]`` lists (δx (m), wall time (s), loss)
    or (δx, wall time, loss, self-convergence), the last drawn dashed on the left."""

    def figure(ax):
        left, right = _two_panels(ax)
        for label, pts in curves.items():
            line = left.loglog([p[0] for p in pts], [p[2] for p in pts], "o-", label=label)[0]
            right.loglog([p[1] for p in pts], [p[2] for p in pts], "o-", label=label)
            own = [(p[0], p[3]) for p in pts if len(p) > 3 and p[3] > 0]
            if own:
                left.loglog(*zip(*own), "s--", color=line.get_color(), ms=3)
        left.set_xlabel("δx (m)")
        right.set_xlabel("wall time (s)")
        left.set_ylabel("loss (o-); |A - A(finest)|/a (s--)")
        right.set_ylabel(f"|1 - A({x_gauge} m)/a| (sech² fit)")
        right.legend(fontsize=7)

    return figure


def soliton_width(tier: str) -> Case:
    """What the crest's loss along the flume is: the soliton a/h = 0.25 generated by Goring's
    stroke for the KdV sech² (κ = √(3a/4h³), the paper's) and for Rayleigh's wider one
    (κ = √(3a/(4h²(h + a))), :func:`jsph.wavemaker.goring_kappa`), in the convergence case's
    2 m flume at two δx. A/a and the crest's duration T (of the sech² fit) at 0.5, 1 and 1.5 m;
    T κ_KdV c is 1 for the KdV soliton and √(1 + a/h) = 1.118 for Rayleigh's. If the KdV
    wave's loss were numerical dissipation, the wider wave would lose amplitude too; if it
    is the generated wave reshaping, the two move toward one another, in amplitude and width.
    """
    dxs = {"quick": [0.01], "standard": [0.0067, 0.005], "paper": [0.0025, 0.00125]}[tier]
    a, h, length = 0.025, 0.1, 2.0
    xs = (0.5, 1.0, 1.5)
    case = Case(
        "soliton-width", "Goring's stroke for the KdV and for Rayleigh's sech²: crest height and width along the flume"
    )
    curves = {}  # label -> (x, A/a, T κ_KdV c)
    c = float(wm.solitary_celerity(a, h))
    k_kdv = float(wm.goring_kappa(a, h, "kdv"))
    width_ref = {w: float(k_kdv / wm.goring_kappa(a, h, w)) for w in wm.GORING_WIDTHS}  # 1, √(1 + a/h)
    for width in wm.GORING_WIDTHS:
        t_wall = wm.goring_crest_time(length, a, h, width=width)
        for dx in dxs:
            s, r, base, gauges = _soliton_run(a, dx, length, t_wall - 0.2, {"soliton_width": width})
            o = r.observables
            fits = [analysis.sech2_fit(o["t"], o["eta"][:, gauges.index(x)], h) for x in xs]
            label = f"{width}, δx = {dx}"
            curves[label] = (xs, [f[0] / a for f in fits], [f[2] * k_kdv * c for f in fits])
            measures = []
            for x, (amp, _, dur) in zip(xs, fits):
                measures += [
                    _reported(f"A({x} m)/a - 1 (sech² fit)", amp / a - 1.0, 0.0, "-", "a soliton keeps its amplitude"),
                    _reported(
                        f"T κ_KdV c at {x} m",
                        dur * k_kdv * c,
                        width_ref[width],
                        "-",
                        f"the {width} sech² the stroke is built for",
                    ),
                ]
            case.rows.append(_row(case.name, label, base, *measures))

    def figure(ax):
        left, right = _two_panels(ax)
        for label, (x, amp, dur) in curves.items():
            style = "o-" if label.startswith("kdv") else "s--"
            left.plot(x, amp, style, label=label)
            right.plot(x, dur, style, label=label)
        left.axhline(1.0, color="k", ls=":", lw=0.8)
        for ref in width_ref.values():
            right.axhline(ref, color="k", ls=":", lw=0.8)
        left.set_xlabel("gauge x (m)")
        right.set_xlabel("gauge x (m)")
        left.set_ylabel("A/a (sech² fit)")
        right.set_ylabel("crest duration T κ_KdV c")
        left.legend(fontsize=7)

    case.figure = figure
    return case


def cfl_sweep(tier: str) -> Case:
    """The largest stable CFL = δt c0/ε of RK4 with the truncated Gaussian: a dam break run at
    increasing CFL; stable means it finishes with mass exact."""
    cfls = {
        "quick": [1.0, 1.2, 1.4, 1.6, 2.0],
        "standard": [1.0, 1.2, 1.3, 1.4, 1.5, 1.75, 2.0, 2.5],
        "paper": [1.0, 1.2, 1.3, 1.4, 1.5, 1.75, 2.0, 2.5],
    }[tier]
    dx = {"quick": 0.1, "standard": 0.05, "paper": 0.02}[tier]
    case = Case("cfl", f"CFL sweep, dam break δx = {dx} m to 0.6 s")
    stable, reached = [], []
    for cfl in cfls:
        cfg = {"dx": dx, "t_end": 0.6, "cfl": cfl, "allow_unstable_cfl": True, "snapshot_every": 0.6}
        s, r, base = run_scene("dam-break", cfg)
        ok = r.status == "completed"
        stable.append((cfl, ok))
        reached.append((cfl, r.steps * s.dt))  # simulated time reached (s)
        base["measures"][0].passed = None  # instability is the finding here, not a failure
        case.rows.append(_row(case.name, f"CFL = {cfl}", base, _reported("stable", float(ok), None, "-", "-")))
    largest = max([c for c, ok in stable if ok], default=0.0)

    def figure(ax):
        ax.plot([c for c, _ in reached], [t for _, t in reached], "o-")
        ax.axvline(scenes.STABLE_CFL, color="k", ls=":", lw=0.8, label="run-time limit STABLE_CFL")
        ax.set_xlabel("CFL = δt c0 / ε")
        ax.set_ylabel("simulated time reached (s) of 0.6")
        ax.legend(fontsize=7)

    case.figure = figure
    case.rows.append(
        {
            "case": case.name,
            "variant": "summary",
            "measures": [
                Measure(
                    "largest stable CFL",
                    largest,
                    scenes.STABLE_CFL,
                    "-",
                    "jsph.scenes.STABLE_CFL, the run-time check's limit",
                    "≥ STABLE_CFL",
                    largest >= scenes.STABLE_CFL,
                )
            ],
        }
    )
    return case


def sound_speed(tier: str) -> Case:
    """c0 from 5 to 40 √(gH) (H = 2 m, the column) in the dam break: the compressibility error
    of the flow against its cost. The error of a run is its difference from the stiffest run
    (the incompressible limit) in the kinetic energy and the front at the end, 0.6 s; the
    density excursion max |ρ/ρ0 - 1| is the compressibility itself (≈ gH/c0² + (u/c0)²)."""
    factors = {"quick": [5.0, 10.0, 20.0], "standard": [5.0, 10.0, 20.0, 40.0], "paper": [5.0, 10.0, 20.0, 40.0]}
    dx = {"quick": 0.1, "standard": 0.05, "paper": 0.02}[tier]
    case = Case("sound-speed", f"Sound speed, dam break δx = {dx} m to 0.6 s")
    runs = []
    for fac in factors[tier]:
        cfg = {"dx": dx, "t_end": 0.6, "snapshot_every": 0.6, "cfl": 1.0, "c0_factor": fac}
        s, r, base = run_scene("dam-break", cfg)
        d = r.diagnostics
        excursion = float(
            max(np.max(np.asarray(d["max_rho"])) / 1000.0 - 1.0, 1.0 - np.min(np.asarray(d["min_rho"])) / 1000.0)
        )
        ke = float(np.asarray(d["kinetic_energy"])[-1])
        front = float(np.max(np.asarray(r.state.x)[:, 0]))
        runs.append((fac, base, excursion, ke, front))
    ref_fac, _, _, ke_ref, front_ref = runs[-1]
    pts = []
    for fac, base, excursion, ke, front in runs:
        src = f"the c0 = {ref_fac:g} √(gH) run"
        case.rows.append(
            _row(
                case.name,
                f"c0 = {fac:g} √(gH)",
                base,
                _reported(
                    "largest relative density excursion from ρ0",
                    excursion,
                    9.81 * 2.0 / (fac**2 * 9.81 * 2.0),
                    "-",
                    "hydrostatic gH/c0² = 1/c0_factor²",
                ),
                _reported("kinetic energy at 0.6 s, relative error", abs(ke / ke_ref - 1), 0.0, "-", src),
                _reported("front at 0.6 s (m)", front, front_ref, "m", src),
            )
        )
        pts.append((fac, base["wall_time_s"], abs(ke / ke_ref - 1)))

    def figure(ax):
        sel = [p for p in pts if p[0] != ref_fac]
        ax.loglog([p[1] for p in sel], [max(p[2], 1e-8) for p in sel], "o-")
        for fac, w, e in sel:
            ax.annotate(f"{fac:g}√(gH)", (w, max(e, 1e-8)), fontsize=7)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel(f"|KE/KE({ref_fac:g}√(gH)) - 1| at 0.6 s")

    case.figure = figure
    return case


def precision(tier: str) -> Case:
    """float32 against float64 on the same dam break: the front and the energy."""
    dx = {"quick": 0.1, "standard": 0.05, "paper": 0.02}[tier]
    case = Case("precision", f"float32 against float64, dam break δx = {dx} m to 0.8 s")
    runs = {}
    for dtype in ("float64", "float32"):
        cfg = {"dx": dx, "t_end": 0.8, "cfl": 1.0, "snapshot_every": 0.8, "dtype": dtype}
        s, r, base = run_scene("dam-break", cfg)
        runs[dtype] = (r, base)
    front = {k: float(np.max(np.asarray(r.state.x)[:, 0])) for k, (r, _) in runs.items()}

    def figure(ax):
        for dtype, (r, _) in runs.items():
            d = r.diagnostics
            ax.plot(
                np.asarray(d["t"]), np.asarray(d["kinetic_energy"]), label=dtype, ls="-" if dtype == "float64" else "--"
            )
        ax.set_xlabel("t (s)")
        ax.set_ylabel("kinetic energy (J/m)")
        ax.legend(fontsize=7)

    case.figure = figure
    ke = {k: float(np.asarray(r.diagnostics["kinetic_energy"])[-1]) for k, (r, _) in runs.items()}
    for dtype, (_, base) in runs.items():
        case.rows.append(
            _row(
                case.name,
                dtype,
                base,
                Measure(
                    "front x at 0.8 s (m)",
                    front[dtype],
                    front["float64"],
                    "m",
                    "the float64 run",
                    "within δx/2",
                    abs(front[dtype] - front["float64"]) <= dx / 2,
                ),
                Measure(
                    "kinetic energy at 0.8 s (J/m)",
                    ke[dtype],
                    ke["float64"],
                    "J/m",
                    "the float64 run",
                    "within 1 %",
                    abs(ke[dtype] / ke["float64"] - 1) < 0.01,
                ),
            )
        )
    return case


def impact(tier: str) -> Case:
    """The impact flume (h = 0.713 m, a = 0.0864 m, beach 1:14.85, wall): the gauge at 2.8 m and
    the three wall probes (53, 73, 93 mm above the beach), each read by
    :func:`jsph.analysis.impact_pressure`; the 73 mm probe's first peak and plateau against the
    paper's measured 170 and 50 mbar (its sec. 5.4 compares them at that probe).

    Beyond the quick tier the run has a twin with ρ0 raised by 10⁻⁶ (1000.001 kg/m³, a
    round-off-sized change): how far the two readings differ is how far a reading of this
    breaking-wave impact can be trusted at that δx."""
    dx = {"quick": 0.08, "standard": 0.02, "paper": 0.0025}[tier]
    t_end = {"quick": 2.0, "standard": 12.0, "paper": 12.0}[tier]
    case = Case("impact", f"Wave impact, δx = {dx} m, {t_end:g} s")
    variants = {"Rusanov + Δρ": {}}
    if tier != "quick":
        variants["Rusanov + Δρ, twin: ρ0 × (1 + 10⁻⁶)"] = {"rho0": 1000.001}
    records = {}  # variant -> (t, p [T, probes], t_impact)
    heights = []
    paper = "Lu et al. (2021) sec. 5.4, measured at 73 mm"
    for label, extra in variants.items():
        s, r, base = run_scene("impact", {"dx": dx, "t_end": t_end, "snapshot_every": t_end, "cfl": 1.0, **extra})
        o = r.observables
        t = np.asarray(o["t"])
        g_crest = analysis.crest(t, np.asarray(o["eta"])[:, 0])[1]
        p = np.asarray(o["probes"]).reshape(len(t), -1)  # Pa
        heights = s.config["probes"]
        reads = [analysis.impact_pressure(t, p[:, j]) for j in range(p.shape[1])]
        measures = [_reported("crest at the 2.8 m gauge (m)", g_crest, s.config["a"], "m", "the wave made")]
        for zj, rd in zip(heights, reads):
            at_73 = abs(zj - 0.073) < 1e-9
            mm = f"{zj * 1000:.0f} mm"
            measures += [
                _reported(f"impact time at {mm} (s)", rd["t_impact"], None, "s", "-"),
                _reported(
                    f"first peak at {mm} (mbar)",
                    rd["first_peak"] / 100.0,
                    PAPER_IMPACT["first_peak_mbar"] if at_73 else None,
                    "mbar",
                    paper if at_73 else "-",
                ),
                _reported(
                    f"plateau at {mm} (mbar)",
                    rd["plateau"] / 100.0,
                    PAPER_IMPACT["plateau_mbar"] if at_73 else None,
                    "mbar",
                    paper if at_73 else "-",
                ),
                _reported(f"largest pressure in 50 ms at {mm} (mbar)", rd["max"] / 100.0, None, "mbar", "-"),
                _reported(f"pressure impulse over 50 ms at {mm} (Pa s)", rd["impulse"], None, "Pa s", "-"),
            ]
        case.rows.append(_row(case.name, label, base, *measures))
        ti = next((rd["t_impact"] for rd in reads if np.isfinite(rd["t_impact"])), None)
        records[label] = (t, p, ti)

    def figure(ax):
        if all(ti is None for _, _, ti in records.values()):
            ax.text(0.5, 0.5, "no probe wetted", transform=ax.transAxes, ha="center")
            return
        for k, (t, p, ti) in enumerate(records.values()):
            if ti is None:
                continue
            near = (t > ti - 0.05) & (t < ti + 0.1)
            for j, zj in enumerate(heights):
                ax.plot(
                    t[near] - ti,
                    p[near, j] / 100.0,
                    color=f"C{j}",
                    ls="-" if k == 0 else "--",
                    lw=1.2 if k == 0 else 0.9,
                    label=f"{zj * 1000:.0f} mm" + ("" if k == 0 else ", twin"),
                )
        ax.axhline(PAPER_IMPACT["first_peak_mbar"], color="k", ls=":", lw=0.8, label="measured first peak")
        ax.axhline(PAPER_IMPACT["plateau_mbar"], color="k", ls="-.", lw=0.8, label="measured plateau")
        ax.set_xlabel("t - t_impact (s), each run from its own impact")
        ax.set_ylabel("wall pressure (mbar)")
        ax.legend(fontsize=6, ncol=2)

    case.figure = figure
    return case


CASES: dict[str, Callable[[str], Case]] = {
    "still-water": still_water,
    "dam-break": dam_break,
    "regular-waves": regular_waves,
    "soliton": soliton,
    "rebound": rebound,
    "breaking": breaking,
    "convergence": convergence,
    "soliton-width": soliton_width,
    "impact": impact,
    "cfl": cfl_sweep,
    "sound-speed": sound_speed,
    "precision": precision,
}
QUICK = ("still-water", "dam-break", "regular-waves", "soliton", "cfl", "sound-speed", "precision")


# ---------------------------------------------------------------------------------------
# Report


def _jsonable(row: dict) -> dict:
    out = dict(row)
    out["measures"] = [m.__dict__ for m in row["measures"]]
    return out


def case_passed(case: Case) -> bool:
    return all(m.passed is not False for row in case.rows for m in row["measures"])


def _fmt(v) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        if v != v:
            return "nan"
        return f"{v:.4g}"
    return str(v)


def _table_row(cells) -> str:
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def load_cases(out: Path, tier: str) -> dict:
    """The cases of an earlier report in ``out`` of the same tier, by name (no figure
    functions: their PNGs stay where they are)."""
    path = out / "results.json"
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    if data.get("meta", {}).get("tier") != tier:
        return {}
    meta = data["meta"]
    made = data.get("cases") or [  # a report written before the per-case record
        {
            "name": n,
            "title": n,
            "command": meta.get("command", ""),
            "date": meta.get("date", ""),
            "wall_time_s": sum(r.get("wall_time_s") or 0.0 for r in data["rows"] if r["case"] == n),  # its runs
        }
        for n in dict.fromkeys(r["case"] for r in data["rows"])
    ]
    cases = {c["name"]: Case(c["name"], c["title"], [], None, c["command"], c["date"], c["wall_time_s"]) for c in made}
    for row in data["rows"]:
        if row["case"] in cases:
            cases[row["case"]].rows.append({**row, "measures": [Measure(**m) for m in row["measures"]]})
    return cases


def write_report(cases: list, tier: str, out: Path) -> None:
    """``out``/report.md, results.json and one PNG per case with a figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    rows = [_jsonable(r) for c in cases for r in c.rows]
    meta = {"tier": tier, "device": device_name(), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    made = [
        {"name": c.name, "title": c.title, "command": c.command, "date": c.date, "wall_time_s": c.wall_time_s}
        for c in cases
    ]
    (out / "results.json").write_text(json.dumps({"meta": meta, "cases": made, "rows": rows}, indent=1))
    lines = [
        f"# jsph validation — {tier} tier",
        "",
        f"On {meta['device']}; each case with the command that made it (rerun one case with",
        f"`jsph validate CASE --tier {tier} --out DIR`: the other cases of DIR are kept).",
        "",
        "| case | passed | made by | date | wall (min) |",
        "| --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| [{c.name}](#{c.name}) | {'yes' if case_passed(c) else '**no**'} | `{c.command}` | {c.date} | "
        f"{c.wall_time_s / 60:.1f} |"
        for c in cases
    ]
    for c in cases:
        lines += ["", f"## {c.name}", "", c.title + ".", ""]
        if c.figure is not None:
            fig, ax = plt.subplots(figsize=(5, 3.2))
            c.figure(ax)
            fig.tight_layout()
            fig.savefig(out / f"{c.name}.png", dpi=110)
            plt.close(fig)
        if (out / f"{c.name}.png").exists():
            lines += [f"![{c.name}]({c.name}.png)", ""]
        lines += [
            "| variant | δx (m) | N | steps | wall (s) | steps/s | measure | value | reference | criterion | "
            "pass | source |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for r in c.rows:
            for m in r["measures"]:
                mark = {True: "yes", False: "**no**", None: "–"}[m.passed]
                cells = [r["variant"], *(_fmt(r.get(k)) for k in ("dx", "n_particles", "steps", "wall_time_s"))]
                cells += [_fmt(r.get("steps_per_s")), m.name, _fmt(m.value), _fmt(m.reference), m.criterion, mark]
                lines.append(_table_row([*cells, m.source]))
            if r.get("failure"):
                lines.append(_table_row([r["variant"], "", "", "", "", "", "failure", r["failure"], "", "", "", ""]))
    (out / "report.md").write_text("\n".join(lines) + "\n")


def validate(
    names: Optional[list] = None,
    tier: str = "quick",
    out: str = "validation",
    command: str = "jsph validate",
    progress: Optional[Callable[[str, Case, float], None]] = None,
) -> list:
    """Runs the named cases (default: the tier's catalogue) and writes the report to ``out``."""
    if tier not in TIERS:
        raise ValueError(f"--tier {tier!r}: allowed {', '.join(TIERS)}")
    names = list(names or (QUICK if tier == "quick" else CASES))
    unknown = [n for n in names if n not in CASES]
    if unknown:
        raise ValueError(f"unknown case(s) {unknown}; allowed {', '.join(CASES)}")
    import jax

    jax.config.update("jax_enable_x64", True)  # float64 post-processing; each run sets its own (run_scene)
    done = load_cases(Path(out), tier)
    cases = []
    for name in names:
        t0 = time.perf_counter()
        try:
            case = CASES[name](tier)
        except Exception as e:  # a case that breaks is reported as failed, and the others still run
            case = Case(name, f"{name}: the case raised {type(e).__name__}")
            case.rows.append(
                {
                    "case": name,
                    "variant": "error",
                    "failure": f"{type(e).__name__}: {e}",
                    "measures": [Measure("case ran", 0.0, 1.0, "-", "-", "no exception", False)],
                }
            )
        case.command, case.wall_time_s = command, time.perf_counter() - t0
        case.date = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
        cases.append(case)
        done[name] = case
        if progress:
            progress(name, case, case.wall_time_s)
        order = [n for n in CASES if n in done]
        write_report([done[n] for n in order], tier, Path(out))  # keep what is done, and the earlier cases
    return cases
