"""jsph.perf_report: docs/performance.md from benchmark records, newest per benchmark."""

import json

import pytest

from jsph import perf_report
from jsph.cli import main


def _record(s_per_step, date, commit):
    return {
        "case": "dam-break",
        "n_particles": 20000,
        "format": "cells",
        "row_devices": 2,
        "sim_time": 0.6,
        "s_per_step": s_per_step,
        "pair_interactions_per_s": 1e8,
        "wall_s_per_sim_s": 250.0,
        "provenance": {
            "commit": commit,
            "date": date,
            "command": "jsph bench dam-break",
            "device": {"platform": "cpu"},
        },
    }


def test_summary_keeps_the_newest_record_and_lists_the_rest(tmp_path):
    f = tmp_path / "cpu-2core.jsonl"
    old, new = _record(0.09, "2026-01-01 00:00:00 UTC", "a" * 40), _record(0.045, "2026-02-01 00:00:00 UTC", "b" * 40)
    f.write_text(json.dumps(new) + "\n" + json.dumps(old) + "\n")
    attempts = tmp_path / "attempts.md"
    attempts.write_text("### At commit bbbbbbb: a thing that did not help\n")
    out = tmp_path / "performance.md"
    assert main(["bench", "--summary", str(f), "--summary-to", str(out), "--attempts", str(attempts)]) == 0
    text = out.read_text()
    newest, earlier = text.split("### Earlier records")
    assert "0.045" in newest and "bbbbbbb" in newest and "0.09" not in newest
    assert "0.09" in earlier and "aaaaaaa" in earlier
    assert "a thing that did not help" in text and "jsph bench dam-break" in text


def test_a_bad_line_is_named(tmp_path):
    f = tmp_path / "x.jsonl"
    f.write_text(json.dumps(_record(0.1, "d", "c")) + "\n{not json\n")
    with pytest.raises(ValueError, match="line 2"):
        perf_report.read_records(f)


def test_the_soliton_error_against_cost_table_sits_beside_the_reference(tmp_path):
    rec = {
        **_record(0.03, "2026-03-01 00:00:00 UTC", "c" * 40),
        "case": "soliton",
        "n_particles": 5000,
        "dx": 0.01,
        "sim_time": 3.5,
        "wall_s_per_sim_s": 40.0,
        "crest_2m_over_a": 0.957,
        "celerity_error": -0.004,
    }
    f = tmp_path / "cpu-2core.jsonl"
    f.write_text(json.dumps(rec) + "\n")
    ref = tmp_path / "other.json"
    row = {"case": "soliton", "dx": 0.01, "sim_time": 3.5, "wall_s": 45.0, "crest_2m_over_a": 0.76}
    ref.write_text(json.dumps({"code": "Other 1.0", "build": "b", "device": "d", "source": "s", "rows": [row]}))
    out = tmp_path / "performance.md"
    assert main(["bench", "--summary", str(f), "--summary-to", str(out), "--reference", str(ref)]) == 0
    text = out.read_text()
    assert "| jsph | 0.01 | 10 | 5,000 | 140 | 40 | 0.957 | -0.4 % | ccccccc |" in text
    assert "| Other 1.0 | 0.01 | 10 | – | 45 | 12.86 | 0.760 | – | – |" in text


def test_a_run_with_other_settings_keeps_its_own_row(tmp_path):
    gauss = _record(0.06, "2026-01-01 00:00:00 UTC", "a" * 40)
    wendland = {**_record(0.03, "2026-02-01 00:00:00 UTC", "b" * 40), "overrides": {"kernel": "wendland"}}
    f = tmp_path / "cpu-2core.jsonl"
    f.write_text(json.dumps(gauss) + "\n" + json.dumps(wendland) + "\n")
    out = tmp_path / "performance.md"
    assert main(["bench", "--summary", str(f), "--summary-to", str(out)]) == 0
    newest = out.read_text().split("### Earlier records")[0]
    assert "| kernel=wendland | 20,000 |" in newest and "0.03" in newest
    assert "| – | 20,000 |" in newest and "0.06" in newest
