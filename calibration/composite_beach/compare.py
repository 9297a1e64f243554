"""A prediction against the laboratory's downstream records: the composite beach's gauges G5 to
G10 and the largest run-up on the wall.

Reads ``prediction_case_X.json`` (written by ``predict.py``) and the laboratory's records of
that case shipped with the package (``jsph/data/composite_beach_incident/case_X_gauges4-10.csv``,
``runup.csv``; cases a, b and c), and writes
``comparison_case_X.json`` beside it (of ``prediction_case_X_dx-DX.json``,
``comparison_case_X_dx-DX.json``) with, per gauge: the laboratory's zero (its median before the
wave reaches G4, taken off its record); the incident crest's passage (from where the measured
record last rises above 5 % of its crest to its lowest point after it before it rises again by
a tenth of the crest: near the wall the reflection follows before the record has fallen back);
the crest measured there (the record's first crest above half its largest value: the
reflection may be the higher) and the predicted one (the predicted record's first crest within
0.25 s of that passage), when each comes, and their differences; the RMS of the predicted
record less the measured one over the passage; each record's largest value after its own
crest's passage (the wave back from the wall) and when; the largest value of each record over
the prediction's span; and the run-up measured and predicted (and, of a prediction that
recorded it, predicted above the run's reading at rest). In case b G10 reads 53.34 mm
flat at both its crests, likely its range: its measured crests there are lower bounds, said
so. A figure of the records goes to ``docs/figures/composite_beach_prediction_case-X.png``.

Run from the repository root:
    python calibration/composite_beach/compare.py [calibration/composite_beach/prediction_case_b.json]
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np
from lab import CASES

from jsph import data, provenance

HERE = Path(__file__).parent
FIGURE = HERE.parent.parent / "docs" / "figures" / "composite_beach_prediction_case-{case}.png"
ZERO_BEFORE = 268.5  # s: the laboratory's gauges are read for their zero before this (the wave is at G4 after it)
SATURATED = {"b": {"G10": 0.05334}}  # m: per case, the value a gauge reads flat at, likely its range's end
# s: a crest is the largest value within this either side: longer than a gauge's flat step of one
# 0.3 mm on a rising crest (0.15 s in case a), shorter than an incident crest and its reflection
# apart at the wall (0.6 s at G10 in case b)
CREST_SPAN = 0.25
REBOUND = 0.1  # of the crest: a rise this large after it is the next wave, not the crest's own passage
MARGIN = 0.25  # s: the predicted crest is looked for this much either side of the measured crest's passage
INCIDENT = 0.05  # the crest's passage: where the measured record is above this part of its largest value
DOWNSTREAM = {15.04: "G5", 17.22: "G6", 19.40: "G7", 20.86: "G8", 22.33: "G9", 22.80: "G10"}  # x (m): gauge


def gauge_name(case: str, x: float):
    """The laboratory's name of the gauge at ``x`` (m) in ``case`` (G4 where the case had it)."""
    return "G4" if abs(x - CASES[case][0]) < 1e-9 else DOWNSTREAM.get(x)


def lab_gauges(case: str) -> tuple[np.ndarray, dict]:
    """(t (s), {gauge name: (η less its zero (m), the zero (m))}) of the laboratory's records of
    ``case``."""
    table = np.genfromtxt(data.path(f"composite_beach_incident/case_{case}_gauges4-10.csv"), delimiter=",", names=True)
    t = table["t"]
    before = t < ZERO_BEFORE
    zeros = {name: float(np.median(table[name][before])) for name in table.dtype.names[1:]}
    return t, {name: (table[name] - zero, zero) for name, zero in zeros.items()}


def lab_runup(case: str) -> float:
    """The largest run-up (m) the laboratory measured on the wall in ``case``."""
    with open(data.path("composite_beach_incident/runup.csv")) as f:
        return next(float(r["runup_m"]) for r in csv.DictReader(f) if r["case"] == case)


def first_crest(t: np.ndarray, eta: np.ndarray, t0: float = -np.inf, t1: float = np.inf) -> int:
    """The index of the first crest of ``eta`` in [t0, t1] (s) above half its largest value
    there — the largest value within :data:`CREST_SPAN` either side —: the incident crest, not
    the reflection behind it (which near the wall, or once the wave has broken, may be the
    higher)."""
    idx = np.where((t >= t0) & (t <= t1))[0]
    top = eta[idx].max()
    for i in idx:
        near = idx[np.abs(t[idx] - t[i]) <= CREST_SPAN]
        if eta[i] > 0.5 * top and eta[i] >= eta[near].max():
            return int(i)
    return int(idx[np.argmax(eta[idx])])


def incident(t: np.ndarray, eta: np.ndarray, k: int) -> np.ndarray:
    """The incident crest's passage about its crest at index ``k``: from where ``eta`` last
    rises above :data:`INCIDENT` of the crest before it, on to where it falls below that level
    again, or, where the record first rises by :data:`REBOUND` of the crest above its lowest
    value since the crest (near the wall the reflection follows before the record has fallen
    back) or ends, to that lowest value."""
    level, lo = INCIDENT * eta[k], k
    while lo > 0 and eta[lo - 1] > level:
        lo -= 1
    low = end = k
    for i in range(k + 1, len(t)):
        if eta[i] <= level:  # fallen back: the whole passage, to the last value above the level
            break
        if eta[i] > eta[low] + REBOUND * eta[k]:  # the next wave: the passage ends at the trough
            end = low
            break
        end = i
        low = i if eta[i] < eta[low] else low
    else:
        end = low
    span = np.zeros(len(t), bool)
    span[lo : end + 1] = True
    return span


def reflected(t_lab, eta_lab, inside, after_lab: float, tp, ep, after_model: float) -> dict:
    """The largest value of each record after its incident crest's passage (``after_lab``,
    ``after_model``, s): the wave back from the wall, on the laboratory's clock; ``*_at_end``
    where the record's last value is as high (still rising: a lower bound)."""
    lab = np.where(inside & (t_lab > after_lab))[0]
    model = np.where(tp > after_model)[0]
    if not len(lab) or not len(model):
        return {}
    i, j = lab[np.argmax(eta_lab[lab])], model[np.argmax(ep[model])]
    return {
        "lab_reflected": float(eta_lab[i]),
        "lab_reflected_t": float(t_lab[i]),
        "lab_reflected_at_end": bool(eta_lab[i] == eta_lab[lab[-1]]),
        "predicted_reflected": float(ep[j]),
        "predicted_reflected_t": float(tp[j]),
        "predicted_reflected_at_end": bool(ep[j] == ep[model[-1]]),
    }


def compare(prediction: dict) -> dict:
    """The comparison of one prediction (``predict.py``'s record) with the laboratory's records."""
    case = prediction["case"]
    t_lab, lab = lab_gauges(case)
    gauges = {}
    for g in prediction["gauges"].values():
        x = float(g["x"])
        name = gauge_name(case, x)
        if name not in lab:
            continue
        eta_lab, zero = lab[name]
        tp, ep = np.asarray(g["t"]), np.asarray(g["eta"])
        inside = (t_lab >= tp[0]) & (t_lab <= tp[-1])
        k = first_crest(t_lab, eta_lab, tp[0], tp[-1])
        span = incident(t_lab, eta_lab, k) & inside
        j = first_crest(tp, ep, t_lab[span][0] - MARGIN, t_lab[span][-1] + MARGIN)
        flat = SATURATED.get(case, {}).get(name)
        saturated = flat is not None and np.max(eta_lab + zero) >= flat - 1e-9
        gauges[name] = {
            "x": x,
            "lab_zero": zero,
            "incident_window": [float(t_lab[span][0]), float(t_lab[span][-1])],
            "lab_crest": float(eta_lab[k]),
            "lab_crest_t": float(t_lab[k]),
            "lab_crest_is_lower_bound": bool(saturated),
            "predicted_crest": float(ep[j]),
            "predicted_crest_t": float(tp[j]),
            "crest_error": float(ep[j] - eta_lab[k]),
            "crest_error_relative": float(ep[j] / eta_lab[k] - 1.0),
            "crest_time_difference_s": float(tp[j] - t_lab[k]),
            "incident_rms": float(np.sqrt(np.mean((np.interp(t_lab[span], tp, ep) - eta_lab[span]) ** 2))),
            **reflected(t_lab, eta_lab, inside, t_lab[span][-1], tp, ep, tp[incident(tp, ep, j)][-1]),
            "lab_max": float(np.max(eta_lab[inside])),
            "predicted_max": float(g["max_eta"]),
        }
    runup = float(prediction["max_runup"]["runup"])
    measured = lab_runup(case)
    read = {"lab": measured, "predicted": runup, "relative_error": runup / measured - 1.0}
    if "at_start" in prediction["max_runup"]:  # above the reading at rest (predictions from ce262de on)
        above = runup - float(prediction["max_runup"]["at_start"])
        read |= {"predicted_above_start": above, "relative_error_above_start": above / measured - 1.0}
    return {
        "case": case,
        "prediction": prediction.get("fit", {}).get("file", None),
        "gauges": gauges,
        "runup": read,
    }


def figure(prediction: dict, path: Path) -> None:
    """The measured and predicted records at each gauge."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_lab, lab = lab_gauges(prediction["case"])
    fig, axes = plt.subplots(len(prediction["gauges"]), 1, figsize=(8, 1.6 * len(prediction["gauges"])), sharex=True)
    for ax, g in zip(axes, prediction["gauges"].values()):
        name = gauge_name(prediction["case"], float(g["x"]))
        if name in lab:
            ax.plot(t_lab, 1000 * lab[name][0], "k.", ms=2, label="laboratory")
        ax.plot(g["t"], 1000 * np.asarray(g["eta"]), "C0", lw=1, label="jsph")
        ax.set_ylabel(f"{name or ''} {float(g['x']):g} m\nη (mm)", fontsize=8)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (s, laboratory clock)")
    axes[-1].set_xlim(float(np.asarray(prediction["gauges"][next(iter(prediction["gauges"]))]["t"])[0]), t_lab[-1])
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def main():
    src = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "prediction_case_b.json"
    prediction = json.loads(src.read_text())
    out = {**compare(prediction), "prediction_file": src.name, "provenance": provenance.record()}
    dst = src.with_name(src.name.replace("prediction_", "comparison_", 1))
    dst.write_text(json.dumps(out, indent=1) + "\n")
    for name, g in out["gauges"].items():
        bound = " (at least: the gauge reads flat there)" if g["lab_crest_is_lower_bound"] else ""
        print(
            f"{name} {g['x']:g} m: incident crest measured {1000 * g['lab_crest']:.1f} mm{bound} at "
            f"{g['lab_crest_t']:.2f} s, predicted {1000 * g['predicted_crest']:.1f} mm "
            f"({100 * g['crest_error_relative']:+.0f} %) at {g['predicted_crest_t']:.2f} s "
            f"({g['crest_time_difference_s']:+.2f} s); RMS over its passage {1000 * g['incident_rms']:.1f} mm; "
            f"largest over the record {1000 * g['lab_max']:.1f} and {1000 * g['predicted_max']:.1f} mm"
        )
        if "lab_reflected" in g:
            ends = [" (the record's end)" if g[f"{w}_reflected_at_end"] else "" for w in ("lab", "predicted")]
            print(
                f"  after it: measured {1000 * g['lab_reflected']:.1f} mm at {g['lab_reflected_t']:.2f} s{ends[0]}, "
                f"predicted {1000 * g['predicted_reflected']:.1f} mm at {g['predicted_reflected_t']:.2f} s{ends[1]}"
            )
    r = out["runup"]
    print(f"run-up on the wall: measured {r['lab']:.3f} m, predicted {r['predicted']:.3f} m", end=" ")
    print(f"({100 * r['relative_error']:+.0f} %)", end="")
    if "predicted_above_start" in r:
        above, error = r["predicted_above_start"], r["relative_error_above_start"]
        print(f"; above its reading at rest {above:.3f} m ({100 * error:+.0f} %)")
    else:
        print()
    figure(prediction, FIGURE.with_name(FIGURE.name.format(case=src.stem.replace("prediction_case_", "", 1))))
    print(f"-> {dst}")


if __name__ == "__main__":
    main()
