"""Dam break on a wall: a column 2H wide and H = 0.6 m high collapsing onto the far wall of
a 5.366 H tank (the `dam-break-wall` scene), in the units t √(g/H), p / ρgH. The scene's
probes: P1, the laboratory's sensor (9 mm across, its top 0.16 m above the bed), and P2, P3
at 0.06 m and 0.16 m, the heights of two of De Courcy et al.'s (2024) sensors.

Judged: the arrival at P1 (the first reading above 0.1 ρgH) within 0.1 of Buchner's (2002)
laboratory record (``jsph/data/dam_break_buchner_2002``, digitised to about ±0.02); and at
P2 and P3 the pressure's mean over each half unit of 3.0-6.0 (from the impact's aftermath to
the plunging jet's return) within 0.05 ρgH of De Courcy et al.'s (2024) computation at the
same height (``jsph/data/dam_break_decourcy_2024``, δ-SPH at H/400; its figure has two close
curves, up to 0.04 apart, and is digitised to about ±0.02, whence the tolerance).

Reported, not judged: P1's first peak (an impact peak is a distribution over repeats), its
plateau (mean over 3.5-5.0), the time of its second peak (the largest reading in 5.0-6.5)
and the RMS difference over 2.5-7.3 from the laboratory's record, with δ-SPH's (Marrone et
al. 2011) at H/40, H/80 and H/320. The laboratory's P1 and Marrone's δ-SPH read 0.55-0.65
from the impact on, while De Courcy's δ-SPH at the same height rises from 0.2 at
t √(g/H) = 3 to 0.45 at 5: the two computations of the same sensor disagree by up to
0.4 ρgH (and agree after 5.5). A record on which two computations of its own sensor
disagree that much is not a criterion yet; jsph's pressures at 0.06 m and 0.16 m are judged
against the computation that gives both heights, P1's are reported (docs/wall-loads.md).

The scene moves its particles with the particle shifting (``[terms.shifting]``): at H/40
the largest half-unit difference from De Courcy's is 0.03 ρgH at 0.06 m and 0.01 at 0.16 m
with it, 0.11 and 0.08 without, and at H/80 0.01 and 0.01 against 0.03 and 0.01
(``docs/dam-break-wall.md``).

Each probe is read twice, and each reading judged alike: the wall's fitted pressure over the
sensor's face (``probes``) and its share of the wall's reaction (``reaction_probes``, the
run records the right wall's reaction; :func:`jsph.observables.probes.reaction_reading`),
the load that changes the fluid's momentum, which the fitted pressure reads over the kernel
completeness of the wall's layer (docs/wall-loads.md).

Beyond the quick tier the run has :data:`TWINS` - 1 round-off twins (ρ0 × (1 + k 10⁻⁶)),
and P1's first peak and plateau are reported as the ensemble's mean and standard deviation."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph.validate.core import Case, Measure, reference_csv, register, reported, row, run_scene, two_panels

LAB = "dam_break_buchner_2002/pressure_p1.csv"
SOURCE = f"Buchner (2002), jsph/data/{LAB}"
PEER = "dam_break_buchner_2002/delta_sph_p1.csv"
PEER_SOURCE = f"δ-SPH, Marrone et al. (2011), jsph/data/{PEER}"
PEER_RESOLUTIONS = (40, 80, 320)  # H/δx of the peer's records
RMS_WINDOW = (2.5, 7.3)
COMPUTED = "dam_break_decourcy_2024/sensor_{mm:03d}mm.csv"
COMPUTED_SOURCE = "δ-SPH, De Courcy et al. (2024), jsph/data/dam_break_decourcy_2024"
SENSORS = {"P1": 0.1555, "P2": 0.06, "P3": 0.16}  # the validation's probes (m above the bed)
COMPUTED_AT = ("P2", "P3")  # the probes at the heights of De Courcy's sensors
WINDOWS = tuple((a, a + 0.5) for a in (3.0, 3.5, 4.0, 4.5, 5.0, 5.5))  # t √(g/H)
COMPUTED_TOLERANCE = 0.05  # ρgH: the two curves of the figure, up to 0.04 apart, and its digitising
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


def computed(height: float) -> tuple[np.ndarray, np.ndarray]:
    """De Courcy et al.'s (2024) δ-SPH record at ``height`` (m: 0.06 or 0.16), (t √(g/H), p / ρgH)."""
    data = reference_csv(COMPUTED.format(mm=int(round(height * 1000))))
    return data[:, 0], data[:, 1]


def window_means(t: np.ndarray, p: np.ndarray, windows=WINDOWS) -> np.ndarray:
    """The mean of ``p`` over each (start, end) of ``windows`` (NaN where a window is empty)."""
    out = []
    for a, b in windows:
        w = (t >= a) & (t < b)
        out.append(float(p[w].mean()) if w.any() else float("nan"))
    return np.asarray(out)


def gaps(t: np.ndarray, p: np.ndarray, height: float) -> np.ndarray:
    """p's :func:`window_means` minus De Courcy's at ``height`` (m), per window (ρgH)."""
    return window_means(t, p) - window_means(*computed(height))


def rms_difference(t, p, t_lab, p_lab) -> float:
    """RMS of p - p_lab over :data:`RMS_WINDOW` (or up to the run's end), p_lab interpolated."""
    w = (t >= RMS_WINDOW[0]) & (t <= min(RMS_WINDOW[1], t[-1]))
    return float(np.sqrt(np.mean((p[w] - np.interp(t[w], t_lab, p_lab)) ** 2))) if w.any() else float("nan")


READINGS = {"": "probes", " (reaction)": "reaction_probes"}  # name tag: the record each reading is in


@register("dam-break-wall")
def dam_break_wall(tier: str) -> Case:
    """The probes of one run (and its twins) against the laboratory's P1 and De Courcy's
    sensors, each probe read twice: the wall's fitted pressure (``probes``) and its share of
    the wall's reaction (``reaction_probes``, tagged "(reaction)")."""
    H = 0.6
    dx = {"smoke": H / 10, "quick": H / 20, "standard": H / 40, "paper": H / 80}[tier]
    t_end = {"smoke": 0.3, "quick": 1.8, "standard": 1.8, "paper": 1.8}[tier]
    case = Case("dam-break-wall", f"Dam break on a wall, H = {H} m, δx = H/{H / dx:.0f}, {t_end:g} s")
    t_lab, p_lab = laboratory()
    members = 1 if tier in ("smoke", "quick") else TWINS
    records = []  # per twin: (t, {tag: {probe: p}})
    for k in range(members):
        cfg = {"dx": dx, "t_end": t_end, "snapshot_every": t_end, "probes": list(SENSORS.values()), "reaction": "right"}
        if k:
            cfg["rho0"] = 1000.0 * (1.0 + k * 1e-6)
        s, r, base_k = run_scene("dam-break-wall", cfg)
        o = r.observables
        scale = np.sqrt(float(s.config.g) / H)
        t = np.asarray(o["t"]) * scale
        # in the laboratory's ρgH (ρ = 1000 kg/m³) for every twin, whose ρ0 differs by 10⁻⁶
        read = {
            tag: dict(zip(SENSORS, (np.asarray(o[key]).reshape(len(t), -1) / (1000.0 * float(s.config.g) * H)).T))
            for tag, key in READINGS.items()
        }
        records.append((t, read))
        if k == 0:
            base = base_k
    resolution = int(round(H / dx))
    # Ritter's depth of the surge where it meets the wall, (2√(gH) - x/t)²/(9g) at x = 3.366 H
    # from the gate (the column's front face) at t √(g/H) = 3.5: 0.12 H
    layer = (2.0 - 3.366 / 3.5) ** 2 / 9.0 * H
    why = f"δx = H/{resolution}: the surge meets the wall {layer / dx:.1f} δx deep (Ritter)"
    measures = []
    for tag in READINGS:
        measures += reading_measures(records, tag, t_lab, p_lab, why)
    theirs = readings(*peer(resolution)) if resolution in PEER_RESOLUTIONS else None
    if theirs is not None:  # Marrone's δ-SPH at the same δx, reported beside
        lab = readings(t_lab, p_lab)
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
    shifting = f", shifting A = {s.config.shift:g}" if s.config.shifting else ""
    case.rows.append(row(case.name, "Rusanov + Δρ" + shifting, base, *measures))
    label = f"jsph, δx = H/{resolution}"
    twin = peer(resolution) if theirs is not None else None
    case.figure = partial(plot, records=records, peer=twin, t_lab=t_lab, p_lab=p_lab, label=label)
    return case


def reading_measures(records: list, tag: str, t_lab, p_lab, why: str) -> list[Measure]:
    """The judged and reported measures of one reading of the probes (``tag``: "" for the
    fitted pressure, " (reaction)" for the reaction's) over the run and its twins."""
    t, p = records[0][0], records[0][1][tag]
    mine, lab = readings(t, p["P1"]), readings(t_lab, p_lab)
    ok = abs(mine["arrival"] - lab["arrival"]) < 0.1
    measures = [
        Measure(
            f"arrival at P1{tag}, t √(g/H) of the first p > 0.1 ρgH",
            mine["arrival"],
            lab["arrival"],
            "-",
            SOURCE,
            "within ±0.1",
            ok,
            "" if ok else why,
        )
    ]
    for name in COMPUTED_AT:
        height = SENSORS[name]
        gap = gaps(t, p[name], height)
        if np.any(np.isnan(gap)):  # a run that ends before the last window (the smoke tier)
            worst, ok, note = float("nan"), False, f"the run ends at t √(g/H) = {t[-1]:.2f}"
        else:
            k = int(np.argmax(np.abs(gap)))
            worst = float(abs(gap[k]))
            ok = worst < COMPUTED_TOLERANCE
            note = "" if ok else f"{gap[k]:+.3f} over {WINDOWS[k][0]:g}-{WINDOWS[k][1]:g}; {why}"
        measures.append(
            Measure(
                f"{name} ({height:g} m){tag}: largest difference of the half-unit means over t √(g/H) = "
                f"{WINDOWS[0][0]:g}-{WINDOWS[-1][1]:g} / ρgH",
                worst,
                0.0,
                "-",
                COMPUTED_SOURCE,
                f"< {COMPUTED_TOLERANCE:g}",
                ok,
                note,
            )
        )
    measures += [
        reported(f"first peak at P1{tag} / ρgH (one run)", mine["first peak"], lab["first peak"], "-", SOURCE),
        reported(
            f"plateau at P1{tag}, mean p / ρgH over t √(g/H) = 3.5-5.0",
            mine["plateau mean"],
            lab["plateau mean"],
            "-",
            SOURCE,
        ),
        reported(f"plateau at P1{tag}, standard deviation / ρgH", mine["plateau sd"], lab["plateau sd"], "-", SOURCE),
        reported(
            f"second peak at P1{tag} (the jet's return), t √(g/H)",
            mine["second peak time"],
            lab["second peak time"],
            "-",
            SOURCE,
        ),
        reported(
            f"RMS difference at P1{tag} from the record over t √(g/H) = {RMS_WINDOW[0]:g}-{RMS_WINDOW[1]:g} / ρgH",
            rms_difference(t, p["P1"], t_lab, p_lab),
            0.0,
            "-",
            SOURCE,
        ),
    ]
    members = len(records)
    if members > 1:
        twins = "round-off twins ρ0 × (1 + k 10⁻⁶)"
        each = [readings(tk, rk[tag]["P1"]) for tk, rk in records]
        for name in ("first peak", "plateau mean"):
            v = np.array([e[name] for e in each])
            measures += [
                reported(f"{name} at P1{tag} / ρgH, mean of {members} twins", float(v.mean()), lab[name], "-", SOURCE),
                reported(
                    f"{name} at P1{tag} / ρgH, standard deviation of {members} twins",
                    float(v.std(ddof=1)),
                    None,
                    "-",
                    twins,
                ),
            ]
        for name in COMPUTED_AT:
            v = np.array([np.max(np.abs(gaps(tk, rk[tag][name], SENSORS[name]))) for tk, rk in records])
            measures += [
                reported(
                    f"{name}{tag}: largest difference from De Courcy's, mean of {members} twins",
                    float(v.mean()),
                    0.0,
                    "-",
                    COMPUTED_SOURCE,
                ),
                reported(
                    f"{name}{tag}: largest difference, standard deviation of {members} twins",
                    float(v.std(ddof=1)),
                    None,
                    "-",
                    twins,
                ),
            ]
    return measures


def plot(ax, records, t_lab, p_lab, label, peer=None) -> None:
    """The probes' pressure against time, the fitted pressure on the left and the reaction's
    reading on the right: P1 (its twins' band, where there are twins) with the laboratory
    and Marrone's δ-SPH at the same δx (where there is one), and P2, P3 with De Courcy's
    δ-SPH at their heights."""
    for ax_k, (tag, title) in zip(two_panels(ax), (("", "fitted pressure"), (" (reaction)", "the reaction's reading"))):
        draw_reading(ax_k, [(tk, rk[tag]) for tk, rk in records], t_lab, p_lab, label, peer)
        ax_k.set_title(f"probes: {title}", fontsize=9)


def draw_reading(ax, records, t_lab, p_lab, label, peer=None) -> None:
    """One reading of the probes (``records``: per twin, (t, {probe: p})) against time."""
    t, p = records[0]
    if len(records) > 1:
        n = min(len(tk) for tk, _ in records)
        band = np.stack([pk["P1"][:n] for _, pk in records])
        ax.fill_between(
            t[:n],
            band.min(axis=0),
            band.max(axis=0),
            color="C0",
            alpha=0.3,
            lw=0,
            label=f"{len(records)} round-off twins",
        )
    ax.plot(t, p["P1"], lw=0.8, color="C0", label=f"{label}, P1")
    ax.plot(t_lab, p_lab, "k.", ms=3, label="Buchner (2002), P1")
    if peer is not None:
        ax.plot(peer[0], peer[1], color="C3", lw=0.8, ls="--", label="δ-SPH, Marrone et al. (2011), same δx")
    for name, colour in zip(COMPUTED_AT, ("C1", "C2")):
        ax.plot(t, p[name], lw=0.6, color=colour, label=f"{label}, {name} ({SENSORS[name]:g} m)")
        t_c, p_c = computed(SENSORS[name])
        ax.plot(t_c, p_c, ".", color=colour, ms=2, label=f"De Courcy et al. (2024), {SENSORS[name]:g} m")
    ax.set_xlim(1.5, max(7.5, float(t[-1]) if len(t) else 7.5))
    ax.set_xlabel("t √(g/H)")
    ax.set_ylim(-0.5, 2.0)  # the levels compared; a coarse run's spikes go beyond
    ax.set_ylabel("p / ρgH")
    ax.legend(fontsize=6)
