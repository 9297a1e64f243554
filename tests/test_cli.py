import os
import subprocess
import sys

import numpy as np

from jsph import io
from jsph.cli import main


def test_run_and_plot(tmp_path):
    out = str(tmp_path / "sw.h5")
    rc = main(["run", "still-water", "--dx", "0.025", "--t-end", "0.02", "--snapshot-every", "0.01",
               "--set", "length=0.3", "--set", "h=0.2", "--out", out])  # fmt: skip
    assert rc == 0
    assert io.read_attrs(out)["status"] == "completed"
    assert main(["plot", out, "--times", "0", "0.02"]) == 0
    pngs = [f for f in os.listdir(tmp_path) if f.endswith(".png")]
    assert len(pngs) == 2


def test_bad_set_is_a_clear_error(capsys):
    assert main(["run", "still-water", "--set", "h=-1"]) == 2
    assert "'h'" in capsys.readouterr().err


def test_scenes_lists_parameters():
    p = subprocess.run([sys.executable, "-m", "jsph.cli", "scenes"], capture_output=True, text=True)
    assert p.returncode == 0
    assert "dam-break" in p.stdout and "still-water" in p.stdout and "dx (m)" in p.stdout


def test_flume_run_plot_export_resume(tmp_path):
    import xml.etree.ElementTree as ET

    import h5py

    out = str(tmp_path / "sol.h5")
    rc = main(["run", "soliton", "--dx", "0.0125", "--t-end", "0.02", "--snapshot-every", "0.01",
               "--set", "length=0.8", "--set", "gauges=0.3,0.5", "--set", "probes=0.01", "--out", out])  # fmt: skip
    assert rc == 0
    assert main(["plot", out]) == 0
    pngs = sorted(f for f in os.listdir(tmp_path) if f.endswith(".png"))
    assert "sol_gauges.png" in pngs and "sol_probes.png" in pngs and "sol_wall.png" in pngs
    assert "sol_space_time.png" not in pngs  # drawn from three gauges on
    assert main(["export", out]) == 0
    root = ET.parse(tmp_path / "sol.xdmf").getroot()
    items = [d.text for d in root.iter("DataItem")]
    with h5py.File(out, "r") as f:
        for item in items:
            assert item.split(":", 1)[1] in f
        n_snap = len(f["snapshots"])
    assert len(items) == 4 * n_snap
    with h5py.File(out, "r") as f:
        first_part = float(f.attrs["wall_time_s"])
    assert main(["run", "--resume", out, "--t-end", "0.04"]) == 0
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "completed"
        assert f.attrs["wall_time_s"] > first_part  # the wall time counts both parts
        t = f["gauges/G1/t"][()]
        assert abs(t[-1] - 0.04) < f.attrs["dt"] and np.all(np.diff(t) > 0)
    assert main(["run", "soliton", "--resume", out]) == 2  # a scene with --resume is refused


def test_calibrate_rejects_a_bad_trace(tmp_path, capsys):
    csv = tmp_path / "trace.csv"
    csv.write_text("t,eta\n0.0,0.0\n0.1,0.01\n0.1,0.02\n0.3,0.0\n")
    assert main(["calibrate", "--trace", str(csv), "--gauge-x", "1.0"]) == 2
    assert "strictly increasing" in capsys.readouterr().err


def test_a_trace_with_a_non_numeric_cell_names_its_row(tmp_path, capsys):
    csv = tmp_path / "trace.csv"
    csv.write_text("t,eta\n0.0,0.0\n0.1,0.01\n0.2,n/a\n0.3,0.0\n")
    assert main(["calibrate", "--trace", str(csv), "--gauge-x", "1.0"]) == 2
    err = capsys.readouterr().err.strip()
    assert "row 3 (line 4)" in err and "'eta'" in err and len(err.splitlines()) == 1


def test_calibrate_with_several_gauges_reads_each_and_names_a_missing_position(tmp_path, capsys):
    """One CSV with a column per gauge (--trace-gauge names them) and a position for only one
    of them: a one-line error naming --gauge-x, before any flume is built."""
    csv = tmp_path / "gauges.csv"
    csv.write_text("t,G4,G5\n" + "".join(f"{0.1 * k:.1f},{0.001 * k},{0.002 * k}\n" for k in range(10)))
    args = ["calibrate", "--trace", str(csv), "--trace-gauge", "G4", "--trace-gauge", "G5", "--gauge-x", "1.0"]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert "--gauge-x: 1 positions for 2 traces" in err and len(err.splitlines()) == 1
    assert main(args[:-2] + ["--trace-gauge", "G6", "--gauge-x", "1.0", "2.0", "3.0"]) == 2
    assert "columns t, G6; it has ('t', 'G4', 'G5')" in capsys.readouterr().err
