"""jsph validate: the report, its record and summary, and every case of the registry at its smoke size."""

import json

import numpy as np
import pytest

from jsph import validate as val
from jsph.cli import main


def test_report_records_provenance_keeps_earlier_cases_and_summarises(tmp_path):
    out = tmp_path / "v"
    cases = val.validate(["cfl", "sound-speed"], val.SMOKE, str(out), command="pytest")
    assert [c.name for c in cases] == ["cfl", "sound-speed"]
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
    runs = [r for r in data["rows"] if r["variant"] != "summary"]
    assert runs and all(keys <= set(r) for r in runs)
    for r in runs:
        assert r["steps"] > 0 and r["wall_time_s"] > 0 and r["n_particles"] > 0
    for r in data["rows"]:
        assert all(
            {"name", "value", "reference", "source", "criterion", "passed", "note"} <= set(m) for m in r["measures"]
        )
    made = {c["name"]: c["provenance"] for c in data["cases"]}
    assert made["cfl"]["command"] == "pytest" and made["cfl"]["jax"] and made["cfl"]["device"]["cpu_cores"] >= 1
    # stiffer water is closer to the incompressible limit: the kinetic-energy error falls with c0
    err = [
        next(m["value"] for m in r["measures"] if m["name"].startswith("kinetic energy"))
        for r in data["rows"]
        if r["case"] == "sound-speed"
    ]
    assert err[0] > err[1] > err[2] == 0.0
    report = (out / "report.md").read_text()
    assert "## cfl" in report and "## sound-speed" in report and "sound-speed.png" in report
    assert (out / "sound-speed.png").stat().st_size > 1000
    # rerunning one case into the same folder keeps the other's rows, figure and command
    val.validate(["cfl"], val.SMOKE, str(out), command="pytest again")
    again = json.loads((out / "results.json").read_text())
    assert {r["case"] for r in again["rows"]} == {"cfl", "sound-speed"}
    assert {c["name"]: c["command"] for c in again["cases"]} == {"cfl": "pytest again", "sound-speed": "pytest"}
    assert "sound-speed.png" in (out / "report.md").read_text()
    # the summary page lists each judged measure beside its criterion
    page = tmp_path / "docs" / "validation.md"
    assert main(["validate", "--summary", str(out), "--summary-to", str(page)]) == 0
    text = page.read_text()
    assert "largest stable CFL" in text and "≥ the kernel's stable_cfl" in text and "kinetic energy at 0.6 s" in text
    assert "../v/report.md" in text
    assert main(["validate", "--summary", str(tmp_path / "nothing"), "--summary-to", str(page)]) == 2


def test_unknown_case_and_tier_are_refused(capsys):
    assert main(["validate", "no-such-case"]) == 2
    assert "unknown case" in capsys.readouterr().err
    with pytest.raises(ValueError, match="tier"):
        val.validate(["cfl"], "huge")


RUN_CHECKS = ("run finished", "fluid volume change")


# the five longest at their smoke size (0.8-2.5 min each on 2 cores) run with -m slow
SLOW_SMOKE = ("soliton-width", "precision", "convergence", "sound-speed", "rebound")


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_SMOKE else n for n in val.CASES])
def test_every_case_measures_and_plots_at_smoke_size(name, tmp_path):
    """Each registered case runs at its smoke size, returns rows whose measures are plain
    numbers, judges at least one physical measure (or says why the resolution cannot), and
    draws its figure from the measured data."""
    import matplotlib

    matplotlib.use("Agg")
    import jax
    import matplotlib.pyplot as plt

    jax.config.update("jax_enable_x64", True)
    case = val.CASES[name](val.SMOKE)
    assert case.name == name and case.rows
    measures = [m for r in case.rows for m in r["measures"]]
    json.dumps([m.__dict__ for m in measures])
    physical = [m for m in measures if not m.name.startswith(RUN_CHECKS)]
    assert physical
    assert any(m.passed is not None for m in physical) or any("not judged" in m.criterion for m in physical)
    fig, ax = plt.subplots()
    case.figure(ax)
    fig.savefig(tmp_path / f"{name}.png")
    plt.close(fig)
    assert (tmp_path / f"{name}.png").stat().st_size > 1000


def test_dam_break_wall_readings_of_a_made_up_record():
    """The landmarks of a record whose values are known: arrival at the first p > 0.1, the
    largest p in the 0.5 after it, the plateau's mean and spread over 3.5-5.0, the time of
    the largest p in 5.0-6.5; and the laboratory's record reads as the case says it does."""
    from jsph.validate import dam_break_wall as dbw

    t = np.linspace(0.0, 8.0, 8001)
    p = np.where(t > 2.5, 0.5, 0.0) + np.where(np.abs(t - 2.6) < 0.01, 1.0, 0.0)
    p = p + np.where(np.abs(t - 6.0) < 0.01, 0.4, 0.0) + np.where(t > 3.5, 0.01 * np.sin(40 * t), 0.0)
    r = dbw.readings(t, p)
    assert r["arrival"] == pytest.approx(2.501, abs=2e-3)
    assert r["first peak"] == pytest.approx(1.5, abs=1e-6)
    assert r["plateau mean"] == pytest.approx(0.5, abs=1e-3)
    assert r["plateau sd"] == pytest.approx(0.01 / np.sqrt(2), rel=0.05)
    assert r["second peak time"] == pytest.approx(6.0, abs=0.011)
    assert dbw.rms_difference(t, p, t, p) == 0.0
    lab = dbw.readings(*dbw.laboratory())
    assert 2.4 < lab["arrival"] < 2.6 and 0.5 < lab["plateau mean"] < 0.6 and 5.5 < lab["second peak time"] < 6.2
    for n in dbw.PEER_RESOLUTIONS:  # the peer's δ-SPH records: the laboratory's plateau, a later second peak
        theirs = dbw.readings(*dbw.peer(n))
        assert 0.5 < theirs["plateau mean"] < 0.6 and 6.2 < theirs["second peak time"] < 6.5, n


def test_dam_break_wall_window_means_and_de_courcys_record():
    """Half-unit means of a made-up record are its values; De Courcy's computed sensors read as
    the case's docstring says: at 0.16 m from about 0.2 over 3.0-3.5 to 0.45 over 5.0-5.5, at
    0.06 m about 0.9 falling to 0.7, and 0.3 ρgH or more below Marrone's δ-SPH at the
    laboratory's P1 over 3.0-3.5, while the two agree to 0.05 over 5.5-6.0."""
    from jsph.validate import dam_break_wall as dbw

    t = np.linspace(0.0, 8.0, 8001)
    np.testing.assert_allclose(dbw.window_means(t, 0.5 + 0.0 * t), 0.5)
    np.testing.assert_allclose(dbw.window_means(t, t), [a + 0.25 for a, _ in dbw.WINDOWS], atol=1e-3)
    assert np.isnan(dbw.window_means(t[t < 4.0], t[t < 4.0])[-1])
    high, low = dbw.window_means(*dbw.computed(0.16)), dbw.window_means(*dbw.computed(0.06))
    assert 0.15 < high[0] < 0.25 and 0.42 < high[4] < 0.48 and 0.85 < low[0] < 0.98 and 0.65 < low[-1] < 0.72
    marrone = dbw.window_means(*dbw.peer(320))
    assert marrone[0] - high[0] > 0.3 and abs(marrone[-1] - high[-1]) < 0.05


def test_rebound_reads_the_reflection_window_and_the_momentum_lost():
    """The window is where a made-up force excess stands above 5 % of its peak; the momentum
    lost is P(t_0) - P(t_1) / ρ0 at the snapshots that bracket it."""
    from jsph.validate import rebound

    t = np.linspace(0.0, 4.0, 4001)
    excess = np.exp(-(((t - 2.0) / 0.2) ** 2))  # above 0.05 for |t - 2| < 0.2 √(ln 20) = 0.3462
    t_a, t_b = rebound.reflection_window(t, excess)
    assert t_a == pytest.approx(2.0 - 0.3462, abs=2e-3) and t_b == pytest.approx(2.0 + 0.3462, abs=2e-3)
    mass = np.full(3, 2.0)
    snaps = [{"t": s, "u": np.stack([np.full(3, 1.0 - s), np.zeros(3)], axis=1)} for s in np.arange(0.0, 4.01, 0.5)]
    t0, t1, lost = rebound.momentum_lost(snaps, mass, 1000.0, t_a, t_b)
    assert (t0, t1) == (1.5, 2.5) and lost == pytest.approx(6.0 * 1.0 / 1000.0)
    assert rebound.momentum_lost(snaps, mass, 1000.0, 3.0, 9.0)[1] == 4.0  # the run ended first


def test_rebound_judges_the_twins_mean_and_notes_their_spread():
    """Two twins whose largest force lies 6 % and 16 % above the reference: their mean (11 %)
    fails the 10 % criterion, which the first alone passes; each judged measure's note gives
    the sd and range over the twins, a ratio less one in that same form."""
    from jsph.validate import rebound

    h, g = 0.1, 9.81
    unit_f, hydrostatic = g * h**2, 0.5 * g * h**2
    q = {"runup": 0.02, "r2": 0.0196, "r3": 0.0197, "runup_sgn": 0.0196, "eps": 0.096, "f_ref": 0.2 * unit_f,
         "p_max": 0.18 * g * h, "p_ref": 0.18 * g * h, "dip": 0.98, "dip_ref": 1.0, "n_peaks": 1, "n_ref": 1,
         "p_max_r": 0.17 * g * h, "dip_r": 0.97, "dip_r_long": 0.98, "dip_ref_long": 1.0,
         "impulse": 0.0151, "lost": 0.015, "impulse_r": 0.0151, "bed": 0.0, "piston": 0.0, "impulse_all": 0.015,
         "r_max": 0.2 * unit_f, "ref_impulse": 0.0155, "r_still": hydrostatic, "over_after": 0.01,
         "over_before": 0.001, "g_still": 0.999, "g_wave": 0.98, "g_after": 0.982, "impulse_rg": 0.0152}  # fmt: skip
    runs = [
        rebound.Quantities(0.1, 0.01, 0.005, {**q, "f_max": 0.212 * unit_f, "f_still": 1.01 * hydrostatic}),
        rebound.Quantities(0.1, 0.01, 0.005, {**q, "f_max": 0.232 * unit_f, "f_still": 1.03 * hydrostatic}),
    ]
    one = {m.name: m for m in rebound.judged(runs[0])}
    force = "largest wall force above still water / ρ g h²"
    assert one[force].passed and one[force].value == pytest.approx(0.212)
    mean, spread = rebound.mean_over_twins(runs)
    both = {m.name: m for m in rebound.judged(mean, spread, 2)}
    assert both[force].value == pytest.approx(0.222) and not both[force].passed
    assert both[force].note.startswith(f"sd {np.std([0.212, 0.232], ddof=1):.3g} over 2 twins, 0.212–0.232")
    still = both["still-water wall force / (ρ g h²/2) - 1"]
    assert still.value == pytest.approx(0.02) and "0.01–0.03" in still.note
    assert both["run-up R (m)"].passed and "sd 0 over 2 twins" in both["run-up R (m)"].note


def test_impact_ensemble_judges_the_twins_mean_within_its_standard_error():
    """The impact case's row over its twins: at 73 mm the mean first peak must lie in the
    measured 170 to the paper's highest computed 265 mbar and the mean plateau within 50 % of
    the measured 50 mbar, each band widened by two standard errors of the mean (2 sd / √n);
    the other probes are reported. Made-up readings of four twins, in Pa."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsph.validate import impact

    heights = [0.053, 0.073, 0.093]

    def members(peaks, plateaus, reaction_peaks=(0.0,) * 4):
        """Per member, both readings: the fitted pressure's and the reaction's (its own peaks)."""
        return [
            {
                tag: {z: {"first_peak": 100.0 * pk, "plateau": 100.0 * pl, "impulse": 300.0} for z in heights}
                for tag, pk in (("", pk), (" (reaction)", rk))
            }
            for pk, pl, rk in zip(peaks, plateaus, reaction_peaks)
        ]

    base = {"dx": 0.02, "n_particles": 10, "steps": 5, "wall_time_s": 2.0, "steps_per_s": 2.5, "measures": []}

    def judged(readings):
        r = impact._ensemble_row("impact", [base] * 4, readings, heights, 0.02, 0.713)
        assert r["steps"] == 20 and r["wall_time_s"] == 8.0
        return {m.name: m for m in r["measures"] if m.passed is not None}

    # mean 165, sd 12.9: 2 sd/√4 = 12.9 widens 170 down to 157.1; plateau mean 30 within 25 + 12.9 of 50
    # (the reaction's reading: peaks 50 mbar lower, 115 ± 12.9 mbar, which fail)
    ok = judged(members([150, 160, 170, 180], [20, 30, 30, 40], [100, 110, 120, 130]))
    assert set(ok) == {
        "first peak at 73 mm, mean over the twins (mbar)",
        "plateau at 73 mm, mean over the twins (mbar)",
        "first peak at 73 mm (reaction), mean over the twins (mbar)",
        "plateau at 73 mm (reaction), mean over the twins (mbar)",
    }
    assert [name for name, m in ok.items() if not m.passed] == [
        "first peak at 73 mm (reaction), mean over the twins (mbar)"
    ]
    assert ok["first peak at 73 mm, mean over the twins (mbar)"].value == pytest.approx(165.0)
    assert ok["first peak at 73 mm (reaction), mean over the twins (mbar)"].value == pytest.approx(115.0)
    # the same spread 50 mbar lower, and a plateau of 10 ± 1: both fail
    bad = judged(members([100, 110, 120, 130], [9, 10, 10, 11]))
    assert not any(m.passed for m in bad.values())
    # the figure: each probe's band over the twins, each from its own impact
    t = np.linspace(-0.01, 0.05, 61)
    each = [{z: (t, 1e4 * np.exp(-(((t - 0.002 * k) / 0.01) ** 2))) for z in heights} for k in range(4)]
    fig, ax = plt.subplots()
    impact.plot(ax, [{"": tr, " (reaction)": tr} for tr in each], heights)
    assert len(fig.axes) == 2  # the fitted pressure's panel and the reaction's
    assert all(len(a.collections) == 3 and len(a.lines) == 5 for a in fig.axes)
    plt.close(fig)


def test_a_kept_run_is_read_back_as_it_ran(tmp_path):
    """``run_scene(out=...)`` writes the run; called again with the same configuration it
    reads the file instead of running (the records, the float32 values exactly in float64,
    the last state, the wall time and the volume measure the run's); the file is no run of
    another configuration."""
    from jsph import scenes
    from jsph.runner import completed_run
    from jsph.validate.core import run_scene

    cfg = {"dx": 0.06, "t_end": 0.05, "snapshot_every": 0.05}
    path = str(tmp_path / "kept" / "run.h5")
    _, ran, row = run_scene("dam-break-wall", cfg, out=path)
    _, read, row_read = run_scene("dam-break-wall", cfg, out=path)
    assert read.wall_time_s == ran.wall_time_s and read.steps == ran.steps
    assert sorted(read.observables) == sorted(ran.observables)
    for key, v in ran.observables.items():
        np.testing.assert_array_equal(read.observables[key], np.asarray(v, np.float64), err_msg=key)
    np.testing.assert_array_equal(np.asarray(read.state.rho), np.asarray(ran.state.rho))
    assert row_read["measures"][1].value == row["measures"][1].value
    assert completed_run(scenes.build("dam-break-wall", {**cfg, "rho0": 1000.001}), path) is None


def test_settings_reach_every_run_and_keep_a_report_of_their_own(tmp_path, capsys):
    """``jsph validate --set``: the keys are laid over each run's configuration, the record
    carries them, a rerun with other settings does not keep the earlier cases, and the
    summary shows the report as a tier of its own."""
    with_wendland = {"kernel": "wendland", "eps_over_dx": 1.8}
    token = val.SETTINGS.set(with_wendland)
    try:
        setup, _, _ = val.run_scene("dam-break", {"dx": 0.1, "t_end": 0.01, "snapshot_every": 0.01, "cfl": 0.8})
    finally:
        val.SETTINGS.reset(token)
    assert setup.config.kernel == "wendland" and setup.config.eps_over_dx == 1.8
    assert setup.config.cfl == 0.8  # the case's own keys stay where the settings name none
    out = tmp_path / "w"
    val.validate(["dam-break"], val.SMOKE, str(out), command="pytest", settings=with_wendland)
    data = json.loads((out / "results.json").read_text())
    assert data["meta"]["settings"] == with_wendland
    assert "kernel=wendland, eps_over_dx=1.8" in (out / "report.md").read_text()
    assert val.load_cases(out, val.SMOKE, with_wendland).keys() == {"dam-break"}
    assert val.load_cases(out, val.SMOKE, {}) == {}  # another catalogue's cases are not kept
    page = tmp_path / "validation.md"
    assert main(["validate", "--summary", str(out), "--summary-to", str(page)]) == 0
    assert "smoke (kernel=wendland, eps_over_dx=1.8): passed" in page.read_text()
    assert main(["validate", "--set", "length=2", "--out", str(out)]) == 2
    assert "numerics keys only" in capsys.readouterr().err
    assert main(["validate", "--set", "eps_over_dx=9", "--out", str(out)]) == 2
    assert "eps_over_dx" in capsys.readouterr().err


def test_impact_window_keeps_its_runs_under_the_scripts_names(tmp_path):
    """A windowed tier of the impact case (the smoke size: a window at 0.05 m driven by the
    whole flume at 0.085 m) runs the driving flume, writes the piston's stroke and runs the
    twins in the window, keeping them under the names ``benchmarks/window_ensemble.sh`` gives
    them; called again it reads every run back instead of running it."""
    from jsph.validate import impact

    token = val.RUNS.set(str(tmp_path))
    try:
        case = impact.impact(val.SMOKE)
        again = impact.impact(val.SMOKE)
    finally:
        val.RUNS.reset(token)
    assert impact._window_start(8.0, 0.085) == 7.97076023  # 94 columns of 14.5 m / 171, as the script places it
    start = impact._window_start(8.0, 0.05)
    name = f"0.05_from_0.085_at_{start:.9g}"
    assert start == 8.0 and name == "0.05_from_0.085_at_8"
    assert (tmp_path / f"full_0.085_row_{start:.9g}.h5").is_file()
    assert (tmp_path / f"window_{name}.stroke.csv").is_file()
    assert (tmp_path / f"twins_{name}_reaction" / "member_000.h5").is_file()
    drive, member = case.rows[0], case.rows[1]
    assert drive["variant"] == "driving run: the whole flume at 0.085 m"
    assert drive["measures"][-1].name == "crest at the 2.8 m gauge (m)"
    assert member["measures"][2].name == "crest at the 13.5 m gauge (m)" and member["measures"][2].passed is None
    assert "in the window from 8 m" in case.title
    assert [r["wall_time_s"] for r in again.rows] == [r["wall_time_s"] for r in case.rows]  # read back, not run again
