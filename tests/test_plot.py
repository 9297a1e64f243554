"""jsph.plot: the particle pictures, exaggerated and windowed, and the time series."""

import pytest
from PIL import Image

from jsph import plot, runner, scenes


@pytest.fixture(scope="module")
def flume(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("plot") / "sol.h5")
    cfg = {"dx": 0.0125, "length": 1.0, "t_end": 0.02, "snapshot_every": 0.01, "gauges": [0.3, 0.5]}
    runner.run(scenes.build("soliton", cfg), out=out)
    return out


def test_exaggeration_makes_a_thin_flume_taller(flume, tmp_path):
    (tmp_path / "plain").mkdir()
    (plain,) = plot.plot_snapshots(flume, [0.0], str(tmp_path / "plain"))
    (tall,) = plot.plot_snapshots(flume, [0.0], str(tmp_path), exaggerate=5.0)
    h_plain, h_tall = (Image.open(p).size[1] / Image.open(p).size[0] for p in (plain, tall))
    assert h_tall > 1.5 * h_plain


def test_a_window_draws_only_its_part_and_an_empty_one_is_named(flume, tmp_path):
    (png,) = plot.plot_snapshots(flume, [0.0], str(tmp_path), xlim=(0.2, 0.4))
    assert Image.open(png).size[0] > 100
    with pytest.raises(ValueError, match="no particle in x = 5"):
        plot.plot_snapshots(flume, [0.0], str(tmp_path), xlim=(5.0, 6.0))
    series = plot.plot_series(flume, str(tmp_path))
    assert any(p.endswith("sol_gauges.png") for p in series)
