"""Convergence: the soliton (a/h = 0.25) at four δx, per formulation: the crest's loss after
1.5 m of travel against δx and wall time, in a 2 m flume run until the crest is 0.2 s from
the wall. The amplitude is that of a sech² fitted to the gauge's record over the crest
(:func:`jsph.analysis.sech2_fit`); the highest sample is reported beside it.

The loss against a holds what no δx removes (the generated wave reshaping, see
``soliton-width``), so each formulation's amplitude is judged against its finest run's: the
self-convergence |A(δx) - A(finest)|/a of the inviscid formulations within 0.5 % from
δx = h/15 on (three times the ±0.15 % that separates round-off twins at h/40); and at every
tier the coarse end's order: the second-coarsest run loses less than the coarsest.

The standard tier goes from h/10 to h/40: the run's cost grows as δx⁻³ (N × steps), and
h/40 takes 20-36 minutes per formulation on 2 CPU cores; the paper tier goes to h/80 for a GPU."""

from __future__ import annotations

from functools import partial

from jsph import analysis
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row, two_panels
from jsph.validate.soliton import soliton_run

BAND = 0.005  # self-convergence band of the inviscid formulations (of a)
FROM = 15  # particles over the depth from which the band is judged


@register("convergence")
def convergence(tier: str) -> Case:
    """Loss and self-convergence per formulation and δx."""
    dxs = {
        "smoke": [0.0125, 0.01],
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
    if tier == "smoke":
        forms, length, x_gauge = {"Rusanov + Δρ": forms["Rusanov + Δρ"]}, 1.1, 1.0
    case = Case("convergence", f"Soliton convergence: crest loss at {x_gauge} m against δx and wall time")
    curves = {}
    t_wall = wm.goring_crest_time(length, a, h)
    for label, extra in forms.items():
        fitted, rows = [], []
        for dx in dxs:
            s, r, base, gauges = soliton_run(a, dx, length, t_wall - 0.2, extra)
            o = r.observables
            record = o["eta"][:, gauges.index(x_gauge)]
            fitted.append(analysis.sech2_fit(o["t"], record, h)[0])
            err = abs(1.0 - fitted[-1] / a)
            peak = abs(1.0 - analysis.crest(o["t"], record)[1] / a)
            rows.append(
                row(
                    case.name,
                    f"{label}, δx = {dx}",
                    base,
                    reported(f"|1 - A({x_gauge} m)/a|, A of the sech² fit", err, 0.0, "-", "a soliton keeps it"),
                    reported(f"|1 - a({x_gauge} m)/a|, a the highest sample", peak, 0.0, "-", "a soliton keeps it"),
                )
            )
            curves.setdefault(label, []).append((dx, base["wall_time_s"], err))
        finest = min(dxs)
        reference = fitted[dxs.index(finest)]
        inviscid = "viscosity" not in extra
        for k, (rw, amp, dx) in enumerate(zip(rows, fitted, dxs)):
            own = float(abs(amp - reference) / a)
            curves[label][k] += (own,)
            name = f"|A - A(δx = {finest})|/a at {x_gauge} m"
            src = "self-convergence: the formulation's finest run"
            if inviscid and dx != finest and h / dx >= FROM - 1e-9:
                rw["measures"].append(Measure(name, own, 0.0, "-", src, f"< {BAND}", own < BAND))
            else:
                rw["measures"].append(reported(name, own, 0.0, "-", src))
        loss = [c[2] for c in curves[label]]
        rows[1]["measures"].append(
            Measure(
                f"loss at δx = {dxs[1]} below the loss at {dxs[0]}",
                loss[1],
                loss[0],
                "-",
                "numerical dissipation falls with δx",
                "< reference",
                loss[1] < loss[0],
            )
        )
        case.rows += rows
    case.figure = partial(plot, curves=curves, x_gauge=x_gauge)
    return case


def plot(ax, curves: dict, x_gauge: float) -> None:
    """The crest loss against δx (left) and against wall time (right), one curve per
    formulation; ``curves[label]`` lists (δx (m), wall time (s), loss, self-convergence),
    the last drawn dashed on the left."""
    left, right = two_panels(ax)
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
