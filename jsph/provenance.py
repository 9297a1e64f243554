"""Provenance of a result: which code, which versions, which command, when, on what device.

Every record jsph writes (a benchmark record, a validation report, a calibration result, an
HDF5 run) carries :func:`record`, so a figure says how to reproduce it: the git commit of the
package's checkout and whether the tree had uncommitted changes, the jsph / jax / jaxlib
versions, the full command line, the UTC date, JAX's device and the CPU or GPU model.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # the checkout, when jsph is installed editable

# What a run writes into the checkout (reports, records, results): a change there does not make
# the code that produced it differ from its commit.
OUTPUTS = ("docs", "benchmarks/results", "calibration/*/result.json", "calibration/*/partial.json")


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=10, check=True
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return out.strip()


def installed_commit(direct_url: str | None) -> str | None:
    """The commit an installed jsph was built from, read from its ``direct_url.json``
    (PEP 610; ``direct_url``: that file's text, or None): pip writes ``vcs_info.commit_id``
    when it builds the wheel from a git URL (``pip install git+file:///path/to/jsph@REV``);
    None for any other install."""
    if not direct_url:
        return None
    try:
        info = json.loads(direct_url)
    except ValueError:
        return None
    vcs = info.get("vcs_info") if isinstance(info, dict) else None
    commit = vcs.get("commit_id") if isinstance(vcs, dict) else None
    return commit if isinstance(commit, str) and commit else None


def _direct_url() -> str | None:
    try:
        return metadata.distribution("jsph").read_text("direct_url.json")
    except metadata.PackageNotFoundError:
        return None


def git_commit() -> tuple[str | None, bool | None]:
    """(commit, dirty) of the checkout jsph runs from. Outside a git checkout (an installed
    wheel): the commit pip built it from (:func:`installed_commit`) and dirty False, or
    (None, None). ``dirty``: tracked files other than the outputs (:data:`OUTPUTS`) differ
    from the commit."""
    if not (ROOT / ".git").exists():
        commit = installed_commit(_direct_url())
        return (commit, False) if commit else (None, None)
    commit = _git("rev-parse", "HEAD")
    if commit is None:
        return None, None
    outputs = [f":(glob,exclude){p}" if "*" in p else f":(exclude){p}" for p in OUTPUTS]
    status = _git("status", "--porcelain", "--untracked-files=no", "--", ".", *outputs)
    return commit, (None if status is None else bool(status))


# (commit, dirty) when jsph was imported: the code a process runs is what it imported, so a
# record written at the end of a long run names that, not what was committed meanwhile
IMPORTED = git_commit()


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo`` on Linux), else :func:`platform.processor`."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def cores() -> int:
    """The CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def device() -> dict:
    """JAX's backend, its device count and kind, and the CPU (cores, model) beside it."""
    import jax

    d = jax.devices()[0]
    return {
        "platform": d.platform,
        "device_kind": d.device_kind,
        "device_count": jax.local_device_count(),
        "process_count": jax.process_count(),
        "cpu_model": cpu_model(),
        "cpu_cores": cores(),
    }


def device_name(d: dict | None = None) -> str:
    """One line naming the device ``d`` (a :func:`device` record; default: this process's):
    ``cpu (2 cores, Intel(R) Xeon(R) ...)`` or ``gpu (NVIDIA H100)``."""
    d = device() if d is None else d
    if d["platform"] == "cpu":
        return f"cpu ({d['cpu_cores']} cores, {d['cpu_model']})"
    return f"{d['platform']} ({d['device_kind']})"


def machine_kind() -> str:
    """A short name of the kind of machine, for result file names: ``cpu-2core`` or
    ``gpu-nvidia-h100-80gb-hbm3``."""
    d = device()
    if d["platform"] == "cpu":
        return f"cpu-{d['cpu_cores']}core"
    kind = "".join(c if c.isalnum() else "-" for c in d["device_kind"].lower()).strip("-")
    return f"{d['platform']}-{kind}"


def command_line(argv: list[str] | None = None) -> str:
    """The command that is running, as it could be typed again (``jsph ...`` for the CLI)."""
    argv = list(sys.argv if argv is None else argv)
    if argv and Path(argv[0]).name in ("jsph", "__main__.py"):
        argv[0] = "jsph"
    return shlex.join(argv)


def utc_now() -> str:
    return time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())


def record(command: str | None = None) -> dict:
    """The provenance of a result made now: ``commit``, ``dirty`` (the checkout's when jsph
    was imported, :data:`IMPORTED`), ``jsph``, ``jax``, ``jaxlib``, ``python``, ``command``,
    ``date`` (UTC) and ``device`` (:func:`device`)."""
    import jax
    import jaxlib

    import jsph

    commit, dirty = IMPORTED
    return {
        "commit": commit,
        "dirty": dirty,
        "jsph": jsph.__version__,
        "jax": jax.__version__,
        "jaxlib": jaxlib.__version__,
        "python": platform.python_version(),
        "command": command if command is not None else command_line(),
        "date": utc_now(),
        "device": device(),
    }
