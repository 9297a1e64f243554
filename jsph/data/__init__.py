"""Reference data shipped with the package: laboratory records and exact solutions that the
validation cases and the calibration examples compare against (each folder's source and
licence in ``jsph/data/README.md``).

:func:`path` names a file of it; a missing file is an error naming the file, so that a case
never passes with its reference silently left out.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent


def path(name: str) -> Path:
    """The file ``name`` (relative, e.g. ``dam_break_koshizuka_oka_1996/front_position.csv``)
    of the package's reference data."""
    p = ROOT / name
    if not p.is_file():
        shipped = sorted(str(q.relative_to(ROOT)) for q in ROOT.rglob("*.csv"))
        raise FileNotFoundError(f"reference data {name!r} is not in {ROOT}: shipped are {', '.join(shipped)}")
    return p
