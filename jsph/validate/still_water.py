"""Still water: a tank at rest, H = 0.5 m, 0.5 m wide: hydrostatic pressure, spurious
motion and the energy budget, with the Δρ term on and off, with and without artificial
viscosity, and with no density diffusion or δ-SPH's (which term makes or takes energy).
Reference: hydrostatics p = ρ0 g (H - y) and rest."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph import eos as tait
from jsph.validate.core import Case, Measure, register, reported, row, run_scene, two_panels

NON_CONSERVATIVE = ("rusanov", "rusanov-plain", "delta-sph", "viscosity")


def term_power(setup, snapshots: list) -> np.ndarray:
    """[K] power (W/m) of the scene's non-conservative terms at each snapshot:
    Σ_i m_i (P_i/ρ_i²) D_i for a density diffusion D (the rate of the elastic energy
    Σ m e(ρ), de/dρ = P/ρ²) plus Σ_i m_i u_i·a_i for the artificial viscosity's a."""
    import jax
    import jax.numpy as jnp

    from jsph import solver, terms
    from jsph.driver import neighbour_list, updated_list
    from jsph.neighbours import pairs_of

    m, params = setup.model, setup.params
    chosen = tuple(t for t in m.terms if t.name in NON_CONSERVATIVE)
    if not chosen:
        return np.zeros(len(snapshots))
    n, g = m.n_fluid, m.n_ghosts
    law = tait.Tait(params.physics.rho0, params.physics.c0, params.physics.gamma)

    @jax.jit
    def power(t, state, nbrs):
        nbrs = updated_list(m, nbrs, t, state.x, params)
        f, _ = solver.fields(m, t, state, params, nbrs.idx)
        rates = terms.sum_rates(chosen, pairs_of(m.neighbours, nbrs.idx, 0, n, n + g), f, params.physics, m.kernel)
        elastic = jnp.sum(params.mass * tait.pressure(law, state.rho) / state.rho**2 * rates.drho)
        return elastic + jnp.sum(params.mass[:, None] * state.u * rates.du), nbrs

    out, nbrs = [], None
    dtype = setup.state.x.dtype
    for snap in snapshots:
        state = solver.State(*(jnp.asarray(snap[k], dtype) for k in ("x", "u", "rho")))
        t = jnp.asarray(snap["t"], dtype)
        if nbrs is None:
            nbrs = neighbour_list(m, t, state.x, params)
        p, new = power(t, state, nbrs)
        if bool(new.did_buffer_overflow):
            nbrs = neighbour_list(m, t, state.x, params)
            p, new = power(t, state, nbrs)
        out.append(float(p))
    return np.asarray(out)


@register("still-water")
def still_water(tier: str) -> Case:
    """A tank at rest, H = 0.5 m, 0.5 m wide: hydrostatic pressure, spurious motion, energy
    drift, with the Δρ term on and off, with/without artificial viscosity, and with no density
    diffusion or δ-SPH's (to see which term makes or takes energy)."""
    H = 0.5
    dx = {"smoke": H / 8, "quick": H / 16, "standard": H / 20, "paper": H / 50}[tier]
    t_end = {"smoke": 0.2, "quick": 4.0, "standard": 20.0, "paper": 20.0}[tier]
    variants = [
        ("Rusanov + Δρ, viscosity α = 0.02", {"diffusion": "rusanov", "viscosity": True}, True),
        ("Rusanov + Δρ, no viscosity", {"diffusion": "rusanov"}, False),
        ("Rusanov without Δρ, viscosity", {"diffusion": "rusanov-plain", "viscosity": True}, False),
        # where the energy goes: without density diffusion, and with δ-SPH's instead
        ("no density diffusion, viscosity", {"diffusion": "none", "viscosity": True}, False),
        ("δ-SPH, viscosity", {"diffusion": "delta-sph", "viscosity": True}, False),
    ]
    if tier == "smoke":
        variants = variants[:1]
    case = Case("still-water", f"Still water, H = {H} m, {t_end:g} s")
    series, energy_t = {}, {}
    for label, extra, judged in variants:
        every = {"smoke": 0.05, "quick": 0.05, "standard": 0.1, "paper": 0.1}[tier]
        cfg = {"length": H, "h": H, "dx": dx, "t_end": t_end, "snapshot_every": every, "cfl": 1.0, **extra}
        s, r, base = run_scene("still-water", cfg, keep_snapshots=True)
        if not judged:  # a variant shown for comparison: its instability is a finding, not a failure
            for m in base["measures"]:
                m.passed = None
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
            row(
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
                reported("max kinetic energy / (M g H)", ke, 0.0, "-", "rest"),
                reported("kinetic + potential energy change / (M g H)", settle, 0.0, "-", "the lattice settles"),
                reported(
                    "total energy change (kinetic + potential + elastic) / (M g H)",
                    drift,
                    0.0,
                    "-",
                    "rest; the Rusanov flux with Δρ makes energy (see the budget)",
                ),
                reported(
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
                reported("speed growth (last quarter / second quarter)", growth, 1.0, "-", "a slow mode grows if > 1"),
            )
        )
        series[label] = (np.asarray(d["t"]), speed)

    case.figure = partial(plot, series=series, energy_t=energy_t)
    return case


def plot(ax, series: dict, energy_t: dict) -> None:
    """The largest speed against time (left) and the energy change against the work of the
    non-conservative terms (right), one colour per variant."""
    left, right = two_panels(ax)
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
