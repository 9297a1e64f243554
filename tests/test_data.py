"""jsph.data: the reference data ships with the package, each folder with its source."""

import numpy as np
import pytest

from jsph import data


def test_every_shipped_file_is_described_and_reads():
    readme = (data.ROOT / "README.md").read_text()
    files = sorted(data.ROOT.rglob("*.csv"))
    assert len(files) >= 7
    for f in files:
        assert f.parent.name + "/" in readme and f.name in readme, f
        table = np.genfromtxt(f, delimiter=",", names=True, dtype=None, encoding="utf-8")
        numeric = [n for n in table.dtype.names if table.dtype[n].kind in "fi"]
        assert table.size > 0 and numeric and all(np.all(np.isfinite(table[n])) for n in numeric), f
    assert "Koshizuka" in readme and "Briggs" in readme and "licence" in readme.lower()


def test_a_missing_reference_is_an_error():
    with pytest.raises(FileNotFoundError, match="no_such_case/front.csv"):
        data.path("no_such_case/front.csv")


def test_the_composite_beachs_records_of_one_gauge_agree():
    """Cases a's, b's and c's gauges G4-G10 and their G4 excerpts are excerpts of one
    laboratory record each: G4 the same over the rows they share (case c's less its 1.524 mm
    offset), every value a whole number of the gauges' 0.01 ft; and the measured run-ups are
    the laboratory's table."""
    for case, n_rows in (("a", 414), ("b", 319)):
        rows = np.loadtxt(data.path(f"composite_beach_incident/case_{case}_gauges4-10.csv"), delimiter=",", skiprows=1)
        g4 = np.loadtxt(data.path(f"composite_beach_incident/case_{case}_gauge4.csv"), delimiter=",", skiprows=1)
        n = len(rows)
        assert n == n_rows and np.allclose(np.diff(rows[:, 0]), 0.05)
        assert np.array_equal(rows[:, :2], g4[:n])
        steps = rows[:, 1:] / 0.0003048
        assert np.abs(np.round(steps) * 0.0003048 - rows[:, 1:]).max() < 6e-7
    # case c's G4 is its excerpt's with the known calibration offset left in
    rows = np.loadtxt(data.path("composite_beach_incident/case_c_gauges4-10.csv"), delimiter=",", skiprows=1)
    g4 = np.loadtxt(data.path("composite_beach_incident/case_c_gauge4.csv"), delimiter=",", skiprows=1)
    assert len(rows) == 260 and np.array_equal(rows[:, 0], g4[: len(rows), 0])
    assert np.allclose(rows[:, 1] - g4[: len(rows), 1], 0.001524, atol=1e-9)
    runup = np.genfromtxt(data.path("composite_beach_incident/runup.csv"), delimiter=",", names=True, dtype=None,
                          encoding="utf-8")  # fmt: skip
    assert list(runup["case"]) == ["a", "b", "c"]
    assert np.allclose(runup["runup_over_d"], np.round(runup["runup_m"] / 0.218, 2))
