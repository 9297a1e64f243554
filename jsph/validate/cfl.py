"""CFL: the largest stable CFL = δt c0/ε of RK4 with the run's kernel (the truncated Gaussian
unless ``jsph validate --set kernel=...``): a dam break run at increasing CFL; stable means
it finishes (finite, in the domain, density in band). Judged: it is at least the run-time
check's limit for that kernel, :attr:`jsph.kernels.Kernel.stable_cfl`
(:data:`jsph.scenes.STABLE_CFL` for the Gaussian)."""

from __future__ import annotations

from functools import partial

from jsph import scenes
from jsph.validate.core import Case, Measure, register, reported, row, run_scene


@register("cfl")
def cfl_sweep(tier: str) -> Case:
    """The dam break to 0.6 s at each CFL of the tier."""
    cfls = {
        "smoke": [1.2, 2.0],
        "quick": [1.0, 1.2, 1.4, 1.6, 2.0],
        "standard": [1.0, 1.2, 1.3, 1.4, 1.5, 1.75, 2.0, 2.5],
        "paper": [1.0, 1.2, 1.3, 1.4, 1.5, 1.75, 2.0, 2.5],
    }[tier]
    dx = {"smoke": 0.1, "quick": 0.1, "standard": 0.05, "paper": 0.02}[tier]
    case = Case("cfl", f"CFL sweep, dam break δx = {dx} m to 0.6 s")
    stable, reached, limit = [], [], scenes.STABLE_CFL
    for cfl in cfls:
        cfg = {"dx": dx, "t_end": 0.6, "cfl": cfl, "allow_unstable_cfl": True, "snapshot_every": 0.6}
        s, r, base = run_scene("dam-break", cfg)
        limit = s.model.kernel.stable_cfl  # the limit the run-time check holds this kernel to
        ok = r.status == "completed"
        stable.append((cfl, ok))
        reached.append((cfl, r.steps * s.dt))  # simulated time reached (s)
        for m in base["measures"]:
            m.passed = None  # instability is the finding here, not a failure
        case.rows.append(row(case.name, f"CFL = {cfl}", base, reported("stable", float(ok), None, "-", "-")))
    largest = max([c for c, ok in stable if ok], default=0.0)
    case.rows.append(
        {
            "case": case.name,
            "variant": "summary",
            "measures": [
                Measure(
                    "largest stable CFL",
                    largest,
                    limit,
                    "-",
                    "the kernel's stable_cfl, the run-time check's limit (jsph.scenes.STABLE_CFL for the Gaussian)",
                    "≥ the kernel's stable_cfl",
                    largest >= limit,
                )
            ],
        }
    )
    case.figure = partial(plot, reached=reached, limit=limit)
    return case


def plot(ax, reached: list, limit: float = scenes.STABLE_CFL) -> None:
    """The simulated time each CFL reached before it went unstable (0.6 s: stable); ``limit``:
    the run-time check's CFL limit for the runs' kernel."""
    ax.plot([c for c, _ in reached], [t for _, t in reached], "o-")
    ax.axvline(limit, color="k", ls=":", lw=0.8, label="run-time limit (the kernel's stable_cfl)")
    ax.set_xlabel("CFL = δt c0 / ε")
    ax.set_ylabel("simulated time reached (s) of 0.6")
    ax.legend(fontsize=7)
