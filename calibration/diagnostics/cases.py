"""The diagnostics' named cases: each run in turn into one record file, with its provenance."""

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Optional

import jax


def run_cases(cases: dict, out: Path, measure: Callable, describe: Callable, argv: list) -> Optional[dict]:
    """Runs the cases named in ``argv`` (default: all of ``cases``, name → scene keys), each by
    ``measure(keys)`` in float64 when its keys ask for it, and writes the record ``out``
    ({"cases": {name: entry}}, entries of earlier runs kept) after each; prints
    ``describe(name, entry)``. None (and a line naming the allowed cases) for an unknown name."""
    from jsph import provenance

    names = argv or list(cases)
    unknown = [n for n in names if n not in cases]
    if unknown:
        print(f"case {unknown}: allowed {', '.join(repr(n) for n in cases)}", file=sys.stderr)
        return None
    record = json.loads(out.read_text()) if out.exists() else {"cases": {}}
    for name in names:
        keys = cases[name]
        jax.config.update("jax_enable_x64", keys.get("dtype") == "float64")
        entry = {**measure(keys), "provenance": provenance.record()}
        record["cases"][name] = entry
        out.write_text(json.dumps(record, indent=1))
        print(describe(name, entry), flush=True)
    return record
