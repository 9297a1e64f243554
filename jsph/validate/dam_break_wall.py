"""Dam break on a wall: a column 2H wide and H = 0.6 m high collapsing onto the far wall of
a 5.366 H tank (the `dam-break-wall` scene); the pressure at the wall's sensor P1 (9 mm
across, its top 0.16 m above the bed) against Buchner's (2002) laboratory record
(``jsph/data/dam_break_buchner_2002``), in the laboratory's units t √(g/H), p / ρgH.

Judged (the record is digitised to about ±0.02 in both units): the arrival (the first
reading above 0.1 ρgH) within 0.1 of the record's, the quasi-steady plateau (the mean over
3.5-5.0) within 10 %, the time of the second peak (the plunging jet's return, the largest
reading in 5.0-6.5) within 0.2, and the RMS difference over 2.5-7.3 below 0.1 ρgH. The first
peak is reported, not judged: an impact peak is a distribution over repeats. Beyond the
quick tier the run has :data:`TWINS` - 1 round-off twins (ρ0 × (1 + k 10⁻⁶)), and the
first peak and the plateau are reported as the ensemble's mean and standard deviation.
At H/40 and H/80 the plateau and the second peak of δ-SPH (Marrone et al. 2011) at the same
δx are reported beside (``jsph/data/dam_break_buchner_2002/delta_sph_p1.csv``)."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph.validate.core import Case, Measure, reference_csv, register, reported, row, run_scene, within

LAB = "dam_break_buchner_2002/pressure_p1.csv"
SOURCE = f"Buchner (2002), jsph/data/{LAB}"
PEER = "dam_break_buchner_2002/delta_sph_p1.csv"
PEER_SOURCE = f"δ-SPH, Marrone et al. (2011), jsph/data/{PEER}"
PEER_RESOLUTIONS = (40, 80, 320)  # H/δx of the peer's records
RMS_WINDOW = (2.5, 7.3)
TWINS = 4  # runs per δx beyond the quick tier: the first and its round-off twins


def readings(t: np.ndarray, p: np.ndarray) -> dict:
    """The record's landmarks, in t √(g/H) and p / ρgH: ``arrival`` (first p > 0.1),
    ``first peak`` (largest p in the 0.5 after the arrival), ``plateau mean`` and
    ``plateau sd`` (over 3.5-5.0), ``second peak time`` (of the largest p in 5.0-6.5)."""
    wet = p > 0.1
    arrive = float(t[np.argmax(wet)]) if np.any(wet) else float("nan")
    first = p[(t >= arrive) & (t <= arrive + 0.5)]
    steady = (t >= 3.5) & (t <= 5.0)
    late = (t >= 5.0) & (t <= 6.5)
    return {
        "arrival": arrive,
        "first peak": float(first.max()) if first.size else float("nan"),
        "plateau mean": float(p[steady].mean()) if steady.any() else float("nan"),
        "plateau sd": float(p[steady].std()) if steady.any() else float("nan"),
        "second peak time": float(t[late][np.argmax(p[late])]) if late.any() else float("nan"),
    }


def laboratory() -> tuple[np.ndarray, np.ndarray]:
    """Buchner's P1 record, (t √(g/H), p / ρgH), in time order."""
    lab = reference_csv(LAB)
    order = np.argsort(lab[:, 0])
    return lab[order, 0], lab[order, 1]


def peer(resolution: int) -> tuple[np.ndarray, np.ndarray]:
    """The δ-SPH record of P1 at δx = H/``resolution`` (one of :data:`PEER_RESOLUTIONS`)."""
    data = reference_csv(PEER)
    return data[:, 0], data[:, 1 + PEER_RESOLUTIONS.index(resolution)]


def rms_difference(t, p, t_lab, p_lab) -> float:
    """RMS of p - p_lab over :data:`RMS_WINDOW` (or up to the run's end), p_lab interpolated."""
    w = (t >= RMS_WINDOW[0]) & (t <= min(RMS_WINDOW[1], t[-1]))
    return float(np.sqrt(np.mean((p[w] - np.interp(t[w], t_lab, p_lab)) ** 2))) if w.any() else float("nan")


@register("dam-break-wall")
def dam_break_wall(tier: str) -> Case:
    """The P1 record of one run against the laboratory's."""
    H = 0.6
    dx = {"smoke": H / 10, "quick": H / 20, "standard": H / 40, "paper": H / 80}[tier]
    t_end = {"smoke": 0.3, "quick": 1.8, "standard": 1.8, "paper": 1.8}[tier]
    case = Case("dam-break-wall", f"Dam break on a wall, H = {H} m, δx = H/{H / dx:.0f}, {t_end:g} s")
    t_lab, p_lab = laboratory()
    members = 1 if tier in ("smoke", "quick") else TWINS
    records = []
    for k in range(members):
        cfg = {"dx": dx, "t_end": t_end, "snapshot_every": t_end}  # the scene's P1: the laboratory's sensor
        if k:
            cfg["rho0"] = 1000.0 * (1.0 + k * 1e-6)
        s, r, base_k = run_scene("dam-break-wall", cfg)
        o = r.observables
        scale = np.sqrt(float(s.config["g"]) / H)
        t = np.asarray(o["t"]) * scale
        # in the laboratory's ρgH (ρ = 1000 kg/m³) for every twin, whose ρ0 differs by 10⁻⁶
        p = np.asarray(o["probes"]).reshape(len(t), -1)[:, 0] / (1000.0 * float(s.config["g"]) * H)
        records.append((t, p))
        if k == 0:
            base = base_k
    t, p = records[0]
    mine, lab = readings(t, p), readings(t_lab, p_lab)
    rms = rms_difference(t, p, t_lab, p_lab)
    resolution = int(round(H / dx))
    theirs = readings(*peer(resolution)) if resolution in PEER_RESOLUTIONS else None
    # Ritter's depth of the surge where it meets the wall, (2√(gH) - x/t)²/(9g) at x = 3.366 H
    # from the gate (the column's front face) when the record's plateau begins, t √(g/H) = 3.5: 0.12 H
    layer = (2.0 - 3.366 / 3.5) ** 2 / 9.0 * H
    why = f"δx = H/{resolution}: the surge meets the wall {layer / dx:.1f} δx deep (Ritter)"
    if theirs is not None:
        why += f"; δ-SPH at this δx: plateau {theirs['plateau mean']:.3f}, second peak {theirs['second peak time']:.2f}"

    def near(name, tol, what):
        ok = abs(mine[name] - lab[name]) < tol
        return Measure(what, mine[name], lab[name], "-", SOURCE, f"within ±{tol:g}", ok, "" if ok else why)

    measures = [
        near("arrival", 0.1, "arrival at P1, t √(g/H) of the first p > 0.1 ρgH"),
        reported("first peak at P1 / ρgH (one run)", mine["first peak"], lab["first peak"], "-", SOURCE),
        within(
            "plateau at P1, mean p / ρgH over t √(g/H) = 3.5-5.0",
            mine["plateau mean"],
            lab["plateau mean"],
            "-",
            SOURCE,
            0.10,
            note=why,
        ),
        reported("plateau at P1, standard deviation / ρgH", mine["plateau sd"], lab["plateau sd"], "-", SOURCE),
        near("second peak time", 0.2, "second peak at P1 (the jet's return), t √(g/H)"),
        Measure(
            f"RMS difference from the record over t √(g/H) = {RMS_WINDOW[0]:g}-{RMS_WINDOW[1]:g} / ρgH",
            rms,
            0.0,
            "-",
            SOURCE,
            "< 0.1",
            rms < 0.1,
            "" if rms < 0.1 else why,
        ),
    ]
    if members > 1:
        each = [readings(tk, pk) for tk, pk in records]
        for name in ("first peak", "plateau mean"):
            v = np.array([e[name] for e in each])
            measures += [
                reported(f"{name} at P1 / ρgH, mean of {members} twins", float(v.mean()), lab[name], "-", SOURCE),
                reported(
                    f"{name} at P1 / ρgH, standard deviation of {members} twins",
                    float(v.std(ddof=1)),
                    None,
                    "-",
                    "round-off twins ρ0 × (1 + k 10⁻⁶)",
                ),
            ]
    if theirs is not None:  # the peer at the same δx, reported beside
        measures += [
            reported(
                f"{name} at P1, δ-SPH at H/{resolution} (reference: the laboratory's)",
                theirs[name],
                lab[name],
                "-",
                PEER_SOURCE,
            )
            for name in ("plateau mean", "plateau sd", "second peak time")
        ]
    case.rows.append(row(case.name, "Rusanov + Δρ", base, *measures))
    label = f"jsph, δx = H/{resolution}"
    twin = peer(resolution) if theirs is not None else None
    case.figure = partial(plot, records=records, peer=twin, t_lab=t_lab, p_lab=p_lab, label=label)
    return case


def plot(ax, records, t_lab, p_lab, label, peer=None) -> None:
    """P1's pressure against time: the first run, the band of its twins (where there are),
    the laboratory, and δ-SPH at the same δx (where there is one)."""
    t, p = records[0]
    if len(records) > 1:
        n = min(len(tk) for tk, _ in records)
        band = np.stack([pk[:n] for _, pk in records])
        ax.fill_between(
            t[:n],
            band.min(axis=0),
            band.max(axis=0),
            color="C0",
            alpha=0.3,
            lw=0,
            label=f"{len(records)} round-off twins",
        )
    ax.plot(t, p, lw=0.8, color="C0", label=label)
    ax.plot(t_lab, p_lab, "k.", ms=3, label="Buchner (2002)")
    if peer is not None:
        ax.plot(peer[0], peer[1], color="C3", lw=0.8, ls="--", label="δ-SPH, Marrone et al. (2011), same δx")
    ax.set_xlim(1.5, max(7.5, float(t[-1]) if len(t) else 7.5))
    ax.set_xlabel("t √(g/H)")
    ax.set_ylabel("p / ρgH at P1")
    ax.legend(fontsize=7)
