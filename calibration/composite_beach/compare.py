"""A prediction against the laboratory's downstream records: the composite beach's gauges G5 to
G10 and the largest run-up on the wall.

Reads ``prediction_case_X.json`` (written by ``predict.py``) and the laboratory's records of
that case shipped with the package (``jsph/data/composite_beach_incident/case_X_gauges4-10.csv``,
``runup.csv``; case b's gauges only: the others are not shipped), and writes
``comparison_case_X.json`` beside it with, per gauge: the laboratory's zero (its median before
the wave reaches G4, taken off its record); the incident crest's passage (from where the
measured record last rises above 5 % of its largest value to the first trough after it below
half of it: near the wall the reflection follows before the record has fallen back); the
crest measured there and the predicted one (the predicted record's first crest above half its
largest value within 0.25 s of that passage), when each comes, and their differences; the RMS
of the predicted record less the measured one over the passage; each record's largest value
after it (the wave back from the wall) and when; the largest value of each record over the
prediction's span; and the run-up measured and
predicted. G10 saturates at 53.34 mm: its measured crest is a lower bound, said so. A figure
of the records goes to ``docs/figures/composite_beach_prediction_case-X.png``.

Run from the repository root:
    python calibration/composite_beach/compare.py [calibration/composite_beach/prediction_case_b.json]
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np

from jsph import data, provenance

HERE = Path(__file__).parent
FIGURE = HERE.parent.parent / "docs" / "figures" / "composite_beach_prediction_case-{case}.png"
ZERO_BEFORE = 268.5  # s: the laboratory's gauges are read for their zero before this (the wave is at G4 after it)
SATURATED = {"G10": 0.05334}  # m: the value a gauge reads flat at its range's end
STEP = 0.0003048  # m: the gauges' resolution (0.01 ft)
MARGIN = 0.25  # s: the predicted crest is looked for this much either side of the measured crest's passage
INCIDENT = 0.05  # the crest's passage: where the measured record is above this part of its largest value
NAMES = {14.06: "G4", 15.04: "G5", 17.22: "G6", 19.40: "G7", 20.86: "G8", 22.33: "G9", 22.80: "G10"}  # x (m): gauge


def lab_gauges(case: str) -> tuple[np.ndarray, dict]:
    """(t (s), {gauge name: η (m)}) of the laboratory's records of ``case``, each less its zero."""
    rows = np.loadtxt(data.path(f"composite_beach_incident/case_{case}_gauges4-10.csv"), delimiter=",", skiprows=1)
    with open(data.path(f"composite_beach_incident/case_{case}_gauges4-10.csv")) as f:
        names = next(csv.reader(f))[1:]
    t = rows[:, 0]
    before = t < ZERO_BEFORE
    return t, {name: (rows[:, j + 1] - np.median(rows[before, j + 1]), float(np.median(rows[before, j + 1])))
               for j, name in enumerate(names)}  # fmt: skip


def lab_runup(case: str) -> float:
    """The largest run-up (m) the laboratory measured on the wall in ``case``."""
    with open(data.path("composite_beach_incident/runup.csv")) as f:
        return next(float(r["runup_m"]) for r in csv.DictReader(f) if r["case"] == case)


def incident(t: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """The incident crest's passage: from where ``eta`` last rises above :data:`INCIDENT` of its
    largest value before it, to the first trough after it below half that value (where the
    reflection that follows near the wall begins to lift the record again, by more than one of
    the gauge's 0.3 mm steps)."""
    k = int(np.argmax(eta))
    lo = k
    while lo > 0 and eta[lo - 1] > INCIDENT * eta[k]:
        lo -= 1
    hi = k
    while hi < len(t) - 1 and (eta[hi] > 0.5 * eta[k] or eta[hi + 1] <= eta[hi] + STEP):
        if eta[hi] <= INCIDENT * eta[k]:
            break
        hi += 1
    span = np.zeros(len(t), bool)
    span[lo : hi + 1] = True
    return span


def first_crest(t: np.ndarray, eta: np.ndarray, t0: float, t1: float) -> int:
    """The index of the first local maximum of ``eta`` in [t0, t1] (s) that is above half the
    largest value there: the incident crest, not the rise of the reflection behind it."""
    idx = np.where((t >= t0) & (t <= t1))[0]
    top = eta[idx].max()
    for i in idx[1:-1]:
        if eta[i] > 0.5 * top and eta[i] >= eta[i - 1] and eta[i] >= eta[i + 1]:
            return int(i)
    return int(idx[np.argmax(eta[idx])])


def reflected(t_lab, eta_lab, inside, tp, ep, after: float) -> dict:
    """The largest value of each record after ``after`` (s): the wave back from the wall, on the
    laboratory's clock; ``*_at_end`` where that largest value is the record's last (still
    rising: a lower bound)."""
    lab = np.where(inside & (t_lab > after))[0]
    model = np.where(tp > after)[0]
    if not len(lab) or not len(model):
        return {}
    i, j = lab[np.argmax(eta_lab[lab])], model[np.argmax(ep[model])]
    return {
        "lab_reflected": float(eta_lab[i]),
        "lab_reflected_t": float(t_lab[i]),
        "lab_reflected_at_end": bool(i == lab[-1]),
        "predicted_reflected": float(ep[j]),
        "predicted_reflected_t": float(tp[j]),
        "predicted_reflected_at_end": bool(j == model[-1]),
    }


def compare(prediction: dict) -> dict:
    """The comparison of one prediction (``predict.py``'s record) with the laboratory's records."""
    case = prediction["case"]
    t_lab, lab = lab_gauges(case)
    gauges = {}
    for g in prediction["gauges"].values():
        x = float(g["x"])
        name = NAMES.get(x)
        if name not in lab:
            continue
        eta_lab, zero = lab[name]
        tp, ep = np.asarray(g["t"]), np.asarray(g["eta"])
        inside = (t_lab >= tp[0]) & (t_lab <= tp[-1])
        span = incident(t_lab, np.where(inside, eta_lab, 0.0)) & inside
        k = int(np.argmax(np.where(span, eta_lab, -np.inf)))
        j = first_crest(tp, ep, t_lab[span][0] - MARGIN, t_lab[span][-1] + MARGIN)
        saturated = name in SATURATED and np.max(eta_lab + zero) >= SATURATED[name] - 1e-9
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
            **reflected(t_lab, eta_lab, inside, tp, ep, t_lab[span][-1] + MARGIN),
            "lab_max": float(np.max(eta_lab[inside])),
            "predicted_max": float(g["max_eta"]),
        }
    runup = float(prediction["max_runup"]["runup"])
    measured = lab_runup(case)
    return {
        "case": case,
        "prediction": prediction.get("fit", {}).get("file", None),
        "gauges": gauges,
        "runup": {"lab": measured, "predicted": runup, "relative_error": runup / measured - 1.0},
    }


def figure(prediction: dict, path: Path) -> None:
    """The measured and predicted records at each gauge."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_lab, lab = lab_gauges(prediction["case"])
    fig, axes = plt.subplots(len(prediction["gauges"]), 1, figsize=(8, 1.6 * len(prediction["gauges"])), sharex=True)
    for ax, g in zip(axes, prediction["gauges"].values()):
        name = NAMES.get(float(g["x"]))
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
    dst = src.with_name(f"comparison_case_{prediction['case']}.json")
    dst.write_text(json.dumps(out, indent=1) + "\n")
    for name, g in out["gauges"].items():
        bound = " (at least: the gauge saturates)" if g["lab_crest_is_lower_bound"] else ""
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
    print(f"({100 * r['relative_error']:+.0f} %)")
    figure(prediction, FIGURE.with_name(FIGURE.name.format(case=prediction["case"])))
    print(f"-> {dst}")


if __name__ == "__main__":
    main()
