"""Batch rollouts sharded over MPI ranks with mpi4py (docs/scale-out.md).

Each rank rolls out a contiguous slice of the batch with soadyn.rollout (its
own threads inside), and rank 0 gathers q, v and the failure flags with
comm.Gatherv. A trajectory's initial state and open-loop torques come from a
generator seeded with (seed, trajectory index) alone, so a rank makes only its
slice and the result does not depend on the number of ranks. --check also
rolls the whole batch out on rank 0 alone and requires bitwise equality.

    PYTHONPATH=<build>/python mpirun -np 2 python3 examples/mpi_rollout.py [--batch B] [--steps T] [--check]

(as root, add --allow-run-as-root to mpirun; --oversubscribe for more ranks
than cores; python3 must be the interpreter the bindings were built for.)
"""
import argparse
import os
import sys
import time

import numpy as np
from mpi4py import MPI

import soadyn

HERE = os.path.dirname(os.path.abspath(__file__))


def shard(batch, rank, ranks):
    """Trajectories [first, first + count) of rank: the first batch % ranks ranks take one more."""
    count = batch // ranks + (rank < batch % ranks)
    first = rank * (batch // ranks) + min(rank, batch % ranks)
    return first, count


def trajectories(model, first, count, steps, seed):
    """Initial states (count, nq), (count, nv) and torques (count, steps, nv) of trajectories first…"""
    q0 = np.empty((count, model.nq))
    u = np.empty((count, steps, model.nv))
    for i in range(count):
        rng = np.random.default_rng([seed, first + i])
        q0[i] = model.neutral_configuration + rng.uniform(-0.5, 0.5, model.nq)
        u[i] = rng.normal(0.0, 2.0, (steps, model.nv))
    return q0, np.zeros((count, model.nv)), u


def gather_rows(comm, mine, counts, shape, dtype, mpi_type):
    """Rank 0 receives each rank's trajectories (rows of shape[1:]) in rank order; None elsewhere."""
    width = int(np.prod(shape[1:]))
    full = np.empty(shape, dtype) if comm.rank == 0 else None
    if width == 0:  # no records (record_every > steps)
        return full
    row = mpi_type.Create_contiguous(width).Commit()  # counts and displacements in trajectories
    displs = np.concatenate([[0], np.cumsum(counts)[:-1]])
    send = np.ascontiguousarray(mine, dtype).reshape(-1)
    comm.Gatherv([send, len(send) // width, row], [full, counts, displs, row] if comm.rank == 0 else None, root=0)
    row.Free()
    return full


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=os.path.join(HERE, "..", "models", "panda.urdf"))
    ap.add_argument("--batch", type=int, default=4096)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--record-every", type=int, default=100)
    ap.add_argument("--threads", type=int, default=1, help="threads on each rank")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--check", action="store_true", help="compare with a single-process rollout on rank 0")
    args = ap.parse_args()

    comm = MPI.COMM_WORLD
    model = soadyn.Model.from_file(args.model)
    first, count = shard(args.batch, comm.rank, comm.size)
    counts = np.array([shard(args.batch, r, comm.size)[1] for r in range(comm.size)])

    out, seconds = None, 0.0
    if count > 0:  # a rank beyond the batch only takes part in the gathers
        q0, v0, u = trajectories(model, first, count, args.steps, args.seed)
        start = time.perf_counter()
        out = soadyn.rollout(model, q0, v0, controls=u, dt=args.dt, record_every=args.record_every,
                             threads=args.threads)
        seconds = time.perf_counter() - start
    records = comm.bcast(out["q"].shape[1] if comm.rank == 0 else None, root=0)  # rank 0's shard is never empty
    empty = {"q": np.empty((0, records, model.nq)), "v": np.empty((0, records, model.nv)),
             "failure": np.empty(0, np.int32), "failed_step": np.empty(0, np.int32)}
    if out is None:
        out = empty
    B = args.batch
    q = gather_rows(comm, out["q"], counts, (B, records, model.nq), np.float64, MPI.DOUBLE)
    v = gather_rows(comm, out["v"], counts, (B, records, model.nv), np.float64, MPI.DOUBLE)
    failure = gather_rows(comm, out["failure"], counts, (B,), np.int32, MPI.INT32_T)
    failed_step = gather_rows(comm, out["failed_step"], counts, (B,), np.int32, MPI.INT32_T)
    timings = comm.gather((first, count, seconds), root=0)
    if comm.rank != 0:
        return 0

    slowest = max(s for _, _, s in timings)
    print(f"mpi_rollout: {model.name} batch={B} steps={args.steps} ranks={comm.size} threads={args.threads}: "
          f"{slowest:.3f} s, {B * args.steps / slowest:.4g} states*steps/s, failures {np.count_nonzero(failure)}/{B}")
    for r, (f, c, s) in enumerate(timings):
        print(f"  rank {r}: trajectories {f}..{f + c - 1} ({c}), {s:.3f} s" if c else f"  rank {r}: no trajectories")
    if args.check:
        q0, v0, u = trajectories(model, 0, B, args.steps, args.seed)
        ref = soadyn.rollout(model, q0, v0, controls=u, dt=args.dt, record_every=args.record_every,
                             threads=args.threads)
        same = all(a.tobytes() == np.ascontiguousarray(b, a.dtype).tobytes()
                   for a, b in ((q, ref["q"]), (v, ref["v"]), (failure, ref["failure"]),
                                (failed_step, ref["failed_step"])))
        print("check: the gathered batch is bitwise equal to the single-process rollout" if same
              else "check FAILED: the gathered batch differs from the single-process rollout")
        return 0 if same else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
