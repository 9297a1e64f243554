"""jsph.provenance: a record names the commit, versions, command, date and device."""

import re

import jax

from jsph import provenance


def test_record_has_every_field():
    made = provenance.record("jsph bench dam-break")
    assert made["command"] == "jsph bench dam-break"
    assert made["jax"] == jax.__version__ and made["jsph"]
    assert re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", made["date"])
    dev = made["device"]
    assert dev["platform"] == jax.devices()[0].platform and dev["cpu_cores"] >= 1 and dev["cpu_model"]
    if (provenance.ROOT / ".git").exists():  # a checkout: the commit and whether it is dirty
        assert re.fullmatch(r"[0-9a-f]{40}", made["commit"]) and isinstance(made["dirty"], bool)
    else:  # an installed wheel has no commit to name
        assert made["commit"] is None


def test_command_line_and_machine_kind():
    assert provenance.command_line(["/x/.venv/bin/jsph", "bench", "--n", "10 000"]) == "jsph bench --n '10 000'"
    kind = provenance.machine_kind()
    assert re.fullmatch(r"[a-z0-9-]+", kind)
    assert provenance.device_name().startswith(jax.devices()[0].platform)


def test_an_installed_wheel_names_the_commit_pip_built_it_from():
    """PEP 610's direct_url.json of `pip install git+file:///...@REV` holds the commit; an
    install from a folder or an index holds none."""
    built = '{"url": "file:///src/jsph", "vcs_info": {"vcs": "git", "commit_id": "8c7ad51aa"}}'
    assert provenance.installed_commit(built) == "8c7ad51aa"
    assert provenance.installed_commit('{"url": "file:///src/jsph", "dir_info": {"editable": true}}') is None
    assert provenance.installed_commit(None) is None
    assert provenance.installed_commit("not json") is None


def test_a_record_names_the_commit_jsph_was_imported_at(tmp_path, monkeypatch):
    """A long run that writes its record at the end names the code it ran — the checkout's
    commit when jsph was imported — not one committed meanwhile."""
    import subprocess

    def git(*args):
        cmd = ["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t", *args]
        subprocess.run(cmd, check=True, capture_output=True)

    git("init", "-q")
    (tmp_path / "a.txt").write_text("1")
    git("add", "a.txt")
    git("commit", "-q", "-m", "first")
    monkeypatch.setattr(provenance, "ROOT", tmp_path)
    monkeypatch.setattr(provenance, "IMPORTED", provenance.git_commit())  # as when jsph is imported here
    first = provenance.IMPORTED[0]
    (tmp_path / "a.txt").write_text("2")
    git("commit", "-q", "-am", "second")
    now = provenance.git_commit()[0]
    assert now != first and provenance.record("x")["commit"] == first
