"""Sampling-based MPC: the Franka Panda reaches a point with its hand.

Each control cycle samples joint set-points around the current plan, rolls all
of them out at once with soadyn (PD tracking with gravity compensation, the
hand pose recorded), keeps the elite samples (cross-entropy method), and
applies the best set-point to the "real" robot for one cycle.

    PYTHONPATH=build/release/python python3 examples/mpc_reach.py [--cycles N] [--samples K]
"""
import argparse
import os
import sys

import numpy as np

import soadyn

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=os.path.join(HERE, "..", "models", "panda.urdf"))
    ap.add_argument("--target", type=float, nargs=3, default=[0.45, -0.25, 0.45])
    ap.add_argument("--cycles", type=int, default=40)
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--tolerance", type=float, default=0.02, help="success distance (m)")
    args = ap.parse_args()

    panda = soadyn.Model.from_urdf(args.model)
    target = np.array(args.target)
    dt, horizon, cycle_steps = 2e-3, 150, 25  # 0.3 s look-ahead, 0.05 s per cycle
    # Stiff shoulder, light wrist: kd·dt / inertia ≪ 2 keeps the PD loop stable.
    gains = dict(kp=np.array([400, 400, 400, 400, 100, 100, 50.0]),
                 kd=np.array([40, 40, 40, 40, 5, 5, 2.0]), gravity_compensation=True)
    rng = np.random.default_rng(0)

    q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    v = np.zeros(7)
    mean, sigma = q.copy(), np.full(7, 0.4)
    for cycle in range(args.cycles):
        for _ in range(3):  # cross-entropy refinements
            q_ref = mean + sigma * rng.standard_normal((args.samples, 7))
            out = soadyn.rollout(panda, np.tile(q, (args.samples, 1)), np.tile(v, (args.samples, 1)),
                                 dt=dt, steps=horizon, record_every=horizon // 3, frames=["panda_hand"],
                                 pd=dict(q_ref=q_ref, **gains), threads=2)
            hand = out["frames"][:, :, 0, :3]                      # (K, records, 3)
            cost = np.linalg.norm(hand - target, axis=2).sum(axis=1)
            cost += 1e-3 * np.abs(out["v"][:, -1]).sum(axis=1)     # arrive at rest
            cost[out["failed_step"] >= 0] = np.inf
            elite = q_ref[np.argsort(cost)[: args.samples // 10]]
            mean, sigma = elite.mean(axis=0), np.maximum(elite.std(axis=0), 0.02)
        step = soadyn.rollout(panda, q[None], v[None], dt=dt, steps=cycle_steps, record_every=0,
                              frames=["panda_hand"], pd=dict(q_ref=mean, **gains))
        q, v = step["q"][0, -1], step["v"][0, -1]
        distance = np.linalg.norm(step["frames"][0, -1, 0, :3] - target)
        print(f"cycle {cycle:2d}: hand {distance * 100:6.2f} cm from the target")
        sigma = np.maximum(sigma, 0.05)
    reached = distance < args.tolerance
    print("reached" if reached else "did not reach", f"the target within {args.tolerance * 100:.0f} cm")
    return 0 if reached else 1


if __name__ == "__main__":
    sys.exit(main())
