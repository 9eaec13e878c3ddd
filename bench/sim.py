"""Simulation benchmark: the cost of one 32-run table, and the calibrated robot against Table 5.3.

Run with ``make bench`` (or ``python -m bench sim [--runs 32] [--seed 0] [--fit]``). It prints

- the CPU time of a 32-run table of one plan (the swap) with the lock-step runs of
  :func:`ozonav.sim.simulate` (one scene query per time step for every robot of every run) and,
  measured in the same process on the same seeds, the peer: the same runs one after another with
  :func:`ozonav.sim.run_once`; the two tables must be equal;
- the fitted (classic) and held-out (1-robust) plans side by side with thesis Table 5.3, with the
  calibrated noise (``--fit``: refit it first, about 20 candidates of six plans).

Nothing is asserted: a benchmark informs, the tests check behaviour.
"""

from __future__ import annotations

import argparse
import time


def main(argv: list[str] | None = None) -> int:
    from ozonav import maps
    from ozonav.sim import run_once, simulate
    from ozonav.sim.calibration import FITTED, HELD_OUT, compare, fit, table
    from ozonav.sim.noise import noise_level

    parser = argparse.ArgumentParser(prog="python -m bench sim")
    parser.add_argument("--runs", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fit", action="store_true", help="refit the noise before the tables")
    args = parser.parse_args(argv)

    instance, plan = maps.experiment("swap")
    start = time.process_time()
    together = simulate(instance, plan, runs=args.runs, seed=args.seed)
    lockstep = time.process_time() - start
    start = time.process_time()
    alone = [run_once(instance, plan, seed=args.seed, run=k) for k in range(args.runs)]
    serial = time.process_time() - start
    same = [r.to_json() for r in together.results] == [r.to_json() for r in alone]
    print(f"swap, {args.runs} runs: lock-step {lockstep:.1f} s CPU, one run after another {serial:.1f} s "
          f"(peer / ours = {serial / lockstep:.2f}), same table: {same}")

    noise = noise_level("default")
    if args.fit:
        result = fit(noise, runs=16, seeds=(args.seed, args.seed + 100, args.seed + 200))
        noise = result.noise
        print(f"fitted: {noise} (loss {result.loss} at 16 runs; undecided: {', '.join(result.undecided) or 'none'})")
    for label, names in (("fitted (classic plans)", FITTED), ("held out (1-robust plans)", HELD_OUT)):
        start = time.process_time()
        rows = table(noise, names, runs=args.runs, seed=args.seed)
        print(f"\n{label}, {args.runs} runs, seed {args.seed} ({time.process_time() - start:.0f} s CPU):")
        print(compare(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
