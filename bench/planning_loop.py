"""The MPPI planning step of examples/mppi_reach.py, timed against the bare batched fd of its states.

One planning step (Mppi.plan) = sample 256 joint-reference sequences of 50 steps of 10 ms, roll
them out in one soadyn.rollout call (pd= with gravity compensation, the hand's pose recorded every
5 steps, out= reusing the result arrays), cost and weight them (exp(-cost/λ)), update the plan;
between planning steps the example's "real" robot executes 5 steps and the plan shifts (not
timed), as in the example's own loop. Reported, as medians over --repeat planning steps:

  planning steps/s            1 / the planning step's wall time
  share inside soadyn         the rollout call's time / the planning step's time
  fd yardstick                model.fd on the same B·T = 12 800 states in one batched call
                              (threads as the rollout), timed in the same run
  step / fd                   the planning step over that yardstick (target ≤ 3)

The issue's targets (docs/performance.md): ≥ 400 planning steps/s on 2 threads, step / fd ≤ 3.
Time on an idle machine only:

    PYTHONPATH=build/release/python python3 bench/planning_loop.py --threads 2 [--json FILE]

`--quick` runs a few repetitions (the test suite's smoke run; its figures mean nothing).
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

import soadyn

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "examples"))
from mppi_reach import HOME, Mppi  # noqa: E402  (the example is the planner timed)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=os.path.join(HERE, "..", "models", "panda.urdf"))
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--horizon", type=int, default=50)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args()
    if args.quick:
        args.repeat = 3

    panda = soadyn.Model.from_urdf(args.model)
    K, T = args.samples, args.horizon
    mppi = Mppi(panda, [0.45, -0.25, 0.45], samples=K, horizon=T, threads=args.threads)
    rng = np.random.default_rng(0)
    q, v = HOME.copy(), np.zeros(panda.nv)
    step_s, inside_s = [], []
    for _ in range(args.repeat + 1):  # the first call allocates out and is not counted
        inside = mppi.rollout_seconds
        start = time.perf_counter()
        mppi.plan(q, v)
        step_s.append(time.perf_counter() - start)
        inside_s.append(mppi.rollout_seconds - inside)
        q, v, _ = mppi.execute(q, v)
        mppi.shift()
    step_s, inside_s = step_s[1:], inside_s[1:]

    # The yardstick: the bare batched fd of the same K·T states, in one call.
    states = K * T
    qs = np.tile(HOME, (states, 1)) + rng.uniform(-0.3, 0.3, (states, 7))
    vs, taus = rng.uniform(-1, 1, (states, 7)), rng.uniform(-5, 5, (states, 7))
    panda.fd(qs, vs, taus, threads=args.threads)
    fd_s = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        panda.fd(qs, vs, taus, threads=args.threads)
        fd_s.append(time.perf_counter() - start)

    step, inside, fd = (statistics.median(x) for x in (step_s, inside_s, fd_s))
    figures = dict(samples=K, horizon=T, threads=args.threads, repeat=args.repeat,
                   planning_step_ms=step * 1e3, planning_steps_per_s=1 / step,
                   share_inside_soadyn=inside / step, fd_same_states_ms=fd * 1e3,
                   step_over_fd=step / fd, engine=mppi.out["engine"])
    print(f"MPPI {K} x {T} on {args.threads} thread(s), {mppi.out['engine']}, "
          f"medians of {args.repeat}:")
    print(f"  planning step      {step * 1e3:8.3f} ms   {1 / step:8.1f} planning steps/s")
    print(f"  inside soadyn      {inside * 1e3:8.3f} ms   {100 * inside / step:8.1f} % of the step")
    print(f"  fd of {states} states {fd * 1e3:6.3f} ms   step / fd = {step / fd:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
