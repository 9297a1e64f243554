"""CFL sweep: the largest CFL = dt c0 / eps at which RK4 with the truncated Gaussian stays stable.

Runs the still-water tank (h = 0.3 m, dx = h/12, float32) and the dam break (dx = L/20)
for a fixed simulated time at increasing CFL and prints which stay stable. The stable limit
in ``jsph.scenes.STABLE_CFL`` comes from this sweep, with a margin.

    python benchmarks/cfl_sweep.py
"""

from jsph import runner, scenes

CASES = {
    "still-water": {"length": 0.3, "h": 0.3, "dx": 0.025, "t_end": 0.5},
    "dam-break": {"dx": 0.05, "t_end": 0.3},
}


def main():
    print(f"{'scene':12s} {'cfl':>5s} {'status':>10s} {'t reached (s)':>14s}")
    for scene, cfg in CASES.items():
        for cfl in (0.5, 1.0, 1.5, 1.75, 2.0, 2.25, 2.5, 3.0):
            s = scenes.build(scene, {**cfg, "cfl": cfl, "allow_unstable_cfl": True, "snapshot_every": cfg["t_end"]})
            r = runner.run(s)
            print(f"{scene:12s} {cfl:5.2f} {r.status:>10s} {r.t:14.3f}", flush=True)


if __name__ == "__main__":
    main()
