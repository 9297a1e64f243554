"""What noise does to the rebound case's dip: SGN's foot-pressure record of a reflecting
solitary wave, with white noise added whose oscillation, read as
``benchmarks/rebound_ringing.py`` reads the model's (the 10 ms record less its 80 ms mean over
±0.3 s about its largest), has the RMS σ (of the largest value); its dip (the foot pressure at
the run-up's top over its largest, through the case's 10 ms sensor) over many draws, against
the clean record's.

    python benchmarks/dip_noise_bias.py [--ratios 0.419 0.443] [--sigma 0.03 0.05] [--draws 400]

``--ratios`` are arriving a/h (0.419 and 0.443: the a/h = 0.5 wave's at h/8 and h/10), h = 0.1
m, sampled every 1.37 ms (the runs' δt at h/8, CFL 1). The noise lifts the record's largest
value and leaves the value at the run-up's top unbiased, so the dip read through 10 ms falls
short of the clean one by about 2σ.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from rebound_ringing import strongest_period

from jsph import sgn
from jsph.validate import rebound as rb

DT = 0.00137  # s: the sampling of the h/8 runs (their δt at CFL 1)


def dip_with_noise(arriving: float, sigma: float, draws: int, seed: int = 1) -> dict:
    """SGN's foot-pressure dip for an arriving crest a/h ``arriving``, clean and with noise of
    RMS ``sigma`` over ``draws`` draws: ``{"clean", "mean", "sd", "bias"}``."""
    h, g = rb.H, 9.81
    ref = sgn.reflect(arriving * h, h, g=g)
    y_foot = 0.0125 / 2
    t = np.arange(ref.t[0], ref.t[-1], DT)
    p = np.interp(t, ref.t, ref.pressure(y_foot) - g * (h - y_foot))
    top = int(np.argmax(np.interp(t, ref.t, ref.runup)))
    clean = float(p[top] / p.max())
    k = int(np.argmax(p))
    rng = np.random.default_rng(seed)
    dips = []
    for _ in range(draws):
        n = rng.standard_normal(len(t))
        scale = sigma * p.max() / np.std(strongest_period(t, n, k)[2])  # its oscillation as the model's is read
        sensed = rb.moving_average(t, p + scale * n, rb.SENSOR_S)
        dips.append(sensed[top] / sensed.max())
    mean = float(np.mean(dips))
    return {"clean": clean, "mean": mean, "sd": float(np.std(dips)), "bias": mean - clean}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ratios", type=float, nargs="+", default=[0.419, 0.443], help="arriving a/h")
    ap.add_argument("--sigma", type=float, nargs="+", default=[0.03, 0.05], help="noise RMS, of the largest value")
    ap.add_argument("--draws", type=int, default=400)
    args = ap.parse_args(argv)
    for e in args.ratios:
        for sigma in args.sigma:
            d = dip_with_noise(e, sigma, args.draws)
            print(
                f"arriving a/h {e:g}: SGN's dip {d['clean']:.3f}; with noise of RMS {sigma:.0%} "
                f"{d['mean']:.3f} ± {d['sd']:.3f} over {args.draws} draws (bias {d['bias']:+.3f})"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
