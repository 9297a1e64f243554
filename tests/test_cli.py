import os
import subprocess
import sys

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
