"""MPPI on the public API: the Franka Panda's hand reaches a point within 2 cm in 20 planning steps.

Model-predictive path integral control (G. Williams et al., "Information theoretic MPC for
model-based reinforcement learning", ICRA 2017). The plan is a sequence of joint references
q_ref(t), t = 0 … T−1, tracked inside the rollout by PD with gravity compensation (pd=; no Python
callback). Each planning step

  1. perturbs the plan into K = 256 samples q_ref + ε_k of T = 50 steps of 10 ms,
  2. rolls all of them out in one soadyn.rollout call, the hand's pose recorded, the results
     written into the same arrays every call (out=),
  3. scores each sample with a cost S_k (Mppi.cost) and moves the plan by the weighted mean of
     the perturbations, Σ w_k ε_k with w_k ∝ exp(−S_k / λ): the path-integral update,
  4. applies the first E = 5 steps (50 ms) of the plan to the "real" robot (the same model and
     control law) and shifts the plan by E steps: the next planning step starts from it.

    PYTHONPATH=build/ci/python python3 examples/mppi_reach.py [--seed S] [--planning-steps N]

Prints the hand's distance after each planning step, then the final distance, the planning
steps per second (the MPPI updates alone) and their share inside soadyn.rollout; exits 1 unless the
hand ends within --tolerance. bench/planning_loop.py times the same planning step against the bare
batched fd of its states.
"""
import argparse
import os
import sys
import time

import numpy as np

import soadyn

HERE = os.path.dirname(os.path.abspath(__file__))

# PD gains per joint. Explicit PD at dt = 10 ms is stable when kd·dt / I ≲ 0.5 and kp·dt² / I ≲ 0.2
# for each joint's smallest effective inertia I = 1 / (𝔐⁻¹)_jj over the workspace (joints 1 and 3
# turn about near-vertical axes: I ≈ 0.04–0.1 kg m²; the last joint 6e-3 kg m²), with damping
# ratios kd / 2√(kp I) ≈ 0.5–0.7.
KP = np.array([60, 300, 60, 200, 20, 20, 5.0])
KD = np.array([3, 20, 3, 8, 1, 1, 0.25])
HOME = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
HAND = "panda_hand"


class Mppi:
    """The plan, the reused rollout buffers, and one planning step."""

    def __init__(self, model, target, samples=256, horizon=50, dt=1e-2, execute=5, threads=2,
                 seed=0, knots=5, record_every=5):
        if samples < 4 or samples % 2:
            raise ValueError(f"samples must be even and at least 4 (antithetic pairs), got {samples}")
        self.model, self.target = model, np.asarray(target, float)
        self.K, self.T, self.dt, self.E, self.threads = samples, horizon, dt, execute, threads
        self.record_every = record_every
        self.rng = np.random.default_rng(seed)
        # The perturbations are linear between `knots` knots over the horizon: ε(t) = Σ_i L[t, i] ε_i
        # with L the (T, knots) matrix of the hat functions, so sampling and the update are one
        # small matrix product each instead of a gather per step.
        x = np.linspace(0, horizon - 1, knots)
        self.hat = np.maximum(0, 1 - np.abs(np.arange(horizon)[:, None] - x) / (x[1] - x[0]))
        self.q_plan = None                            # (T, nq): the plan of joint references
        self.q_ref = np.empty((samples, horizon, model.nq))
        self.out = None                               # the rollout's result arrays, reused
        self.rollout_seconds = 0.0                    # time inside soadyn.rollout, summed

    def noise(self, sigma):
        """(knots, K, nv) perturbations at the knots: normal with deviation sigma (rad), 0 at the
        first knot (t = 0: continuous with what is executed); self.hat spreads them over the
        horizon, linear in between (a reference PD can follow). Antithetic: ε and −ε are both
        sampled, so where the cost is flat or symmetric about the plan — at the optimum, along the
        arm's null space — the pairs cancel in the update instead of shaking the plan. Sample 0
        and its twin are the plan itself (ε = 0)."""
        knots, half = self.hat.shape[1], self.K // 2
        at_knots = np.empty((knots, self.K, self.model.nv))
        drawn = self.rng.standard_normal((half, knots, self.model.nv))
        at_knots[:, :half] = sigma * drawn.swapaxes(0, 1)
        at_knots[0, :half] = 0
        at_knots[:, 0] = 0
        np.negative(at_knots[:, :half], out=at_knots[:, half:])
        return at_knots

    def spread(self, at_knots):
        """(K, T, nv): the perturbations at the knots spread over the horizon (a view)."""
        knots, K, nv = at_knots.shape
        return (self.hat @ at_knots.reshape(knots, K * nv)).reshape(self.T, K, nv).transpose(1, 0, 2)

    def cost(self, out, q_ref):
        """S_k, in metres of hand distance d(t) to the target:
        - running cost, the mean of d over the recorded steps: get there soon;
        - terminal cost, d at the horizon's end: be there;
        - rest cost, d of the hand at the last reference's posture, where PD with gravity
          compensation brings the arm to rest if the plan is held: stay there (without it the
          plan keeps arriving 0.5 s ahead, swinging through the target);
        - velocity cost, 2e-3 m per (rad/s)² of the mean squared joint speed: arrive slowly.
        A failed trajectory costs ∞ (weight 0)."""
        hand = out["frames"][:, :, 0, :3]                          # (K, R, 3), world frame
        d = np.linalg.norm(hand - self.target, axis=2)             # (K, R)
        rest = self.model.fk(q_ref[:, -1], link=HAND)["position"]
        s = d.mean(axis=1) + d[:, -1] + np.linalg.norm(rest - self.target, axis=1)
        s += 2e-3 * np.square(out["v"]).sum(axis=2).mean(axis=1)
        s[out["failure"] != 0] = np.inf
        return s

    def plan(self, q, v):
        """One MPPI update of the plan from the state (q, v); returns the sample costs."""
        if self.q_plan is None:
            self.q_plan = np.tile(q, (self.T, 1))                  # start: hold the posture
        # Exploration shrinks with the distance left, 1 rad per metre (at most 0.3 rad): wide
        # samples find the way from afar; near the target narrow ones resolve it (MPPI minimises
        # the cost averaged over the noise, whose minimum the arm's curvature blurs by O(σ²)).
        d = np.linalg.norm(self.model.fk(q, link=HAND)["position"] - self.target)
        at_knots = self.noise(min(0.3, d))
        np.add(self.q_plan, self.spread(at_knots), out=self.q_ref)
        start = time.perf_counter()
        self.out = soadyn.rollout(
            self.model, np.broadcast_to(q, (self.K, self.model.nq)),
            np.broadcast_to(v, (self.K, self.model.nv)), dt=self.dt, steps=self.T,
            record_every=self.record_every, frames=[HAND],
            pd=dict(q_ref=self.q_ref, kp=KP, kd=KD, gravity_compensation=True),
            threads=self.threads, out=self.out)
        self.rollout_seconds += time.perf_counter() - start
        s = self.cost(self.out, self.q_ref)
        if not np.isfinite(s).any():
            raise RuntimeError("every sample failed: " + str(np.unique(self.out["failure"])))
        # The temperature λ sets how greedy the update is: λ → 0 follows the best sample alone,
        # λ → ∞ takes the plain mean of the noise. Set to a fifth of the spread between the best
        # and the median sample, it does not depend on the cost's units or scale, and some tens of
        # samples share the weight.
        lam = max(0.2 * (np.median(s) - s.min()), 1e-12)
        w = np.exp(-(s - s.min()) / lam)
        # Σ_k w_k ε_k(t) = Σ_i L[t, i] Σ_k w_k ε_k,i: weigh at the knots, then spread
        self.q_plan += self.hat @ np.tensordot(w / w.sum(), at_knots, axes=(0, 1))
        return s

    def shift(self):
        """Warm start: drops the executed steps of the plan; the tail repeats the last reference."""
        self.q_plan = np.concatenate([self.q_plan[self.E:], np.repeat(self.q_plan[-1:], self.E, 0)])

    def execute(self, q, v):
        """The "real" robot runs the first E steps of the plan under the same control law."""
        r = soadyn.rollout(self.model, q[None], v[None], dt=self.dt, record_every=0, frames=[HAND],
                           pd=dict(q_ref=self.q_plan[None, : self.E], kp=KP, kd=KD,
                                   gravity_compensation=True))
        return r["q"][0, -1], r["v"][0, -1], r["frames"][0, -1, 0, :3]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=os.path.join(HERE, "..", "models", "panda.urdf"))
    ap.add_argument("--target", type=float, nargs=3, default=[0.45, -0.25, 0.45])
    ap.add_argument("--planning-steps", type=int, default=20)
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tolerance", type=float, default=0.02, help="success distance (m)")
    args = ap.parse_args()

    panda = soadyn.Model.from_urdf(args.model)
    try:
        mppi = Mppi(panda, args.target, samples=args.samples, threads=args.threads, seed=args.seed)
    except ValueError as e:
        ap.error(str(e))
    q, v = HOME.copy(), np.zeros(panda.nv)
    planning_time = 0.0
    for k in range(args.planning_steps):
        start = time.perf_counter()
        mppi.plan(q, v)
        planning_time += time.perf_counter() - start
        q, v, hand = mppi.execute(q, v)
        mppi.shift()
        distance = np.linalg.norm(hand - mppi.target)
        print(f"planning step {k + 1:2d}: hand {distance * 100:6.2f} cm from the target, "
              f"|v| {np.linalg.norm(v):4.2f} rad/s")
    reached = distance < args.tolerance
    print(f"final distance {distance * 100:.2f} cm: {'reached' if reached else 'did not reach'} "
          f"the target within {args.tolerance * 100:g} cm; "
          f"{args.planning_steps / planning_time:.0f} planning steps/s "
          f"({args.samples} samples x {mppi.T} steps, {args.threads} threads; "
          f"{100 * mppi.rollout_seconds / planning_time:.0f} % of it in soadyn.rollout)")
    return 0 if reached else 1


if __name__ == "__main__":
    sys.exit(main())
