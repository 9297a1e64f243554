"""jsph validate: a trimmed catalogue (the cheap stiff-case checks) writes its report."""

import json

import numpy as np
import pytest

from jsph import analysis
from jsph import validate as val
from jsph.cli import main


def test_trimmed_quick_tier_writes_report_and_passes(tmp_path):
    out = tmp_path / "v"
    cases = val.validate(["precision", "sound-speed"], "quick", str(out), command="pytest")
    assert [c.name for c in cases] == ["precision", "sound-speed"]
    assert all(val.case_passed(c) for c in cases), [
        (r["variant"], m) for c in cases for r in c.rows for m in r["measures"] if m.passed is False
    ]
    data = json.loads((out / "results.json").read_text())
    keys = {
        "case",
        "variant",
        "dx",
        "n_particles",
        "steps",
        "wall_time_s",
        "steps_per_s",
        "device",
        "dtype",
        "measures",
    }
    assert all(keys <= set(r) for r in data["rows"])
    assert {r["dtype"] for r in data["rows"] if r["case"] == "precision"} == {"float32", "float64"}
    for r in data["rows"]:
        assert r["steps"] > 0 and r["wall_time_s"] > 0 and r["n_particles"] > 0
        assert all({"name", "value", "reference", "source", "criterion", "passed"} <= set(m) for m in r["measures"])
    # stiffer water is closer to the incompressible limit: the kinetic-energy error falls with c0
    err = [
        next(m["value"] for m in r["measures"] if m["name"].startswith("kinetic energy"))
        for r in data["rows"]
        if r["case"] == "sound-speed"
    ]
    assert err[0] > err[1] > err[2] == 0.0
    report = (out / "report.md").read_text()
    assert "## precision" in report and "## sound-speed" in report and "sound-speed.png" in report
    assert (out / "sound-speed.png").stat().st_size > 1000
    # rerunning one case into the same folder keeps the other's rows, figure and command
    val.validate(["precision"], "quick", str(out), command="pytest again")
    again = json.loads((out / "results.json").read_text())
    assert {r["case"] for r in again["rows"]} == {"precision", "sound-speed"}
    assert {c["name"]: c["command"] for c in again["cases"]} == {"precision": "pytest again", "sound-speed": "pytest"}
    assert "sound-speed.png" in (out / "report.md").read_text()


def test_unknown_case_and_tier_are_refused(capsys):
    assert main(["validate", "no-such-case"]) == 2
    assert "unknown case" in capsys.readouterr().err
    with pytest.raises(ValueError, match="tier"):
        val.validate(["cfl"], "huge")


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
