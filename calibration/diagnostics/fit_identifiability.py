"""What a fit's trace constrains: the fitted parameters' correlations and variance inflation
at a fit's result, re-evaluated in its flume.

Reads one or more fit records (``calibration/composite_beach/result*.json``: their scene,
config, trace, window, gauge and fitted ``params``), runs each flume once with its tangents at
the fitted values (``jsph.calibrate.fit`` with no iteration) and prints and writes
``FIT_identifiability.json`` beside each: the parameters' correlations, their variance
inflation (``jsph.calibrate.variance_inflation``: how far the others being free widens each
one's error bar, squared) and those the trace does not constrain by themselves (VIF ≥ 100).

Run from the repository root:
    python calibration/diagnostics/fit_identifiability.py FIT.json [FIT.json ...] [fit=a,h,t0,offset]
(e.g. FIT.json = calibration/composite_beach/result_0.0218_case-a.json)

``fit=`` reads them for other free parameters than the fit's own (e.g. with the gauge's offset
free too, ``FIT_identifiability_fit-a-h-t0-offset.json``), the others at their fitted values.
"""

import json
import sys
from pathlib import Path

from jsph import calibrate as cal
from jsph import provenance


def identifiability(path: Path, names: tuple | None = None) -> dict:
    """The record beside the fit ``path``, made at its fitted values, for its free parameters
    or ``names``."""
    fit = json.loads(path.read_text())
    own = tuple(k for k in ("a", "h", "t0", "offset", "gain") if k in fit["params"])
    suffix = "" if names is None else "_fit-" + "-".join(names)
    names = own if names is None else names
    res = cal.fit(
        cal.read_trace(fit["trace"]),
        fit["scene"],
        gauge_x=fit["gauge_x"],
        init=fit["params"],
        fit_params=names,
        overrides=fit["config"],
        window=tuple(fit["window"]),
        max_iterations=0,
    )
    out = {
        "fit": str(path),
        "params": res.params,
        "stderr": res.stderr,
        "stderr_correlated": res.stderr_correlated,
        "correlation": res.correlation,
        "variance_inflation": res.to_json()["variance_inflation"],
        "unconstrained": res.unconstrained,
        "rms_residual": res.rms_residual,
        "provenance": provenance.record(),
    }
    path.with_name(f"{path.stem}_identifiability{suffix}.json").write_text(json.dumps(out, indent=1) + "\n")
    return out


def main():
    files = [a for a in sys.argv[1:] if not a.startswith("fit=")]
    names = next((tuple(a[4:].split(",")) for a in sys.argv[1:] if a.startswith("fit=")), None)
    if not files:
        raise SystemExit("usage: python calibration/diagnostics/fit_identifiability.py FIT.json [...] [fit=a,h,...]")
    for arg in files:
        out = identifiability(Path(arg), names)
        rho = out["correlation"]
        names = list(rho)
        pairs = ", ".join(f"ρ({p}, {q}) = {rho[p][q]:+.3f}" for i, p in enumerate(names) for q in names[i + 1 :])
        vif = ", ".join(f"{k} {v:.3g}" if v is not None else f"{k} inf" for k, v in out["variance_inflation"].items())
        print(f"{arg}: {pairs}; variance inflation {vif}; unconstrained: {out['unconstrained'] or 'none'}")


if __name__ == "__main__":
    main()
