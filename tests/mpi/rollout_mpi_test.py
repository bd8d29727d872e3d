"""End-to-end checks of `mpirun -np R soadyn rollout` (ctest label mpi).

    rollout_mpi_test.py --soadyn BIN --mpiexec MPIEXEC --models DIR CASE

Each case runs soadyn under the MPI launcher on loopback and either compares
the output file byte for byte with the single-process run of the same
arguments, or checks that a failing rank ends the job with a nonzero exit, a
clear message and no output (nor temporary) file. Needs only the standard
library (the .npy controls are written by hand).
"""
import argparse
import os
import struct
import subprocess
import sys
import tempfile


def write_npy(path, shape, values):
    """A '<f8' C-order .npy file (format 1.0)."""
    dims = ", ".join(str(d) for d in shape) + ("," if len(shape) == 1 else "")
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (%s), }" % dims
    header += " " * (63 - (10 + len(header)) % 64) + "\n"
    with open(path, "wb") as f:
        f.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode())
        f.write(struct.pack(f"<{len(values)}d", *values))


def torques(batch, steps, nv):
    """Deterministic, varied open-loop torques (no RNG needed)."""
    return [3.0 * ((i * 7919) % 1000 / 1000.0 - 0.5) for i in range(batch * steps * nv)]


class Runner:
    def __init__(self, args, workdir):
        self.soadyn, self.workdir = args.soadyn, workdir
        self.model = os.path.join(args.models, "panda.urdf")
        version = subprocess.run([args.mpiexec, "--version"], capture_output=True, text=True).stdout
        openmpi = "Open MPI" in version or "OpenRTE" in version
        self.launcher = [args.mpiexec] + (["--allow-run-as-root", "--oversubscribe"] if openmpi else [])

    def path(self, name):
        return os.path.join(self.workdir, name)

    def rollout(self, ranks, options, env=None):
        """soadyn rollout on `ranks` MPI ranks (0: a plain process); returns the CompletedProcess."""
        command = [self.soadyn, "rollout", "--model", self.model] + options
        if ranks:
            command = self.launcher + ["-np", str(ranks)] + command
        full_env = dict(os.environ, **(env or {}))
        result = subprocess.run(command, capture_output=True, text=True, timeout=120, env=full_env)
        print("$", " ".join(command), f"(exit {result.returncode})\n{result.stdout}{result.stderr}")
        return result

    def same_as_single_process(self, ranks, options, out, env=None):
        single, sharded = self.path("single_" + out), self.path(f"np{ranks}_" + out)
        assert self.rollout(0, options + ["--out", single]).returncode == 0, "the single-process run failed"
        result = self.rollout(ranks, options + ["--out", sharded], env)
        assert result.returncode == 0, f"the {ranks}-rank run failed"
        with open(single, "rb") as a, open(sharded, "rb") as b:
            assert a.read() == b.read(), f"{sharded} differs from {single}"
        return result

    def fails_without_output(self, ranks, options, env=None, expect=()):
        out = self.path("out.npy")
        result = self.rollout(ranks, options + ["--out", out], env)
        assert result.returncode != 0, "the job should have failed"
        leftovers = [f for f in os.listdir(self.workdir) if f.startswith("out.npy")]
        assert not leftovers, f"left behind: {leftovers}"
        for text in expect:
            assert text in result.stderr, f"stderr lacks {text!r}"
        return result


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--soadyn", required=True)
    ap.add_argument("--mpiexec", required=True)
    ap.add_argument("--models", required=True)
    ap.add_argument("case")
    args = ap.parse_args()
    base = ["--steps", "40", "--record-every", "5", "--seed", "7"]
    with tempfile.TemporaryDirectory() as workdir:
        run = Runner(args, workdir)
        if args.case == "np2":
            # Open-loop controls sliced per rank, two threads on each rank.
            write_npy(run.path("u.npy"), (37, 40, 7), torques(37, 40, 7))
            result = run.same_as_single_process(
                2, base + ["--batch", "37", "--controls", run.path("u.npy"), "--threads", "2"], "x.npy")
            for text in ("ranks=2", "rank 0: trajectories 0..18 (19)", "rank 1: trajectories 19..36 (18)"):
                assert text in result.stdout, f"summary lacks {text!r}"
        elif args.case == "np3":
            # Uneven shards (13, 12, 12), CSV output, RK4 in float.
            run.same_as_single_process(3, base + ["--batch", "37", "--integrator", "rk4", "--precision", "f32"],
                                       "x.csv")
        elif args.case == "more_ranks_than_batch":
            result = run.same_as_single_process(5, base + ["--batch", "3"], "x.npy")
            assert "rank 4: no trajectories" in result.stdout, "rank 4 should report an empty shard"
        elif args.case == "chunked_gather":
            # 1000-byte rounds: one trajectory (8 records × 14 values) a Gatherv round.
            run.same_as_single_process(3, base + ["--batch", "20"], "x.npy", env={"SOADYN_MPI_CHUNK_BYTES": "1000"})
        elif args.case == "killed_rank":
            run.fails_without_output(2, base + ["--batch", "37"], env={"SOADYN_TEST_KILL_RANK": "1"})
        elif args.case == "rank_throws":
            # A non-finite torque in the last trajectory: only rank 2 throws, mid-job (MPI_Abort).
            u = torques(10, 40, 7)
            u[(9 * 40 + 4) * 7 + 2] = float("nan")
            write_npy(run.path("nan.npy"), (10, 40, 7), u)
            run.fails_without_output(3, base + ["--batch", "10", "--controls", run.path("nan.npy")],
                                     expect=("rank 2 of 3", "not finite", "trajectories 7..9"))
        elif args.case == "bad_setup":
            # Controls of the wrong shape: every rank fails in setup; rank 0 alone reports it.
            write_npy(run.path("u.npy"), (9, 40, 7), torques(9, 40, 7))
            result = run.fails_without_output(2, base + ["--batch", "10", "--controls", run.path("u.npy")],
                                              expect=("rank 0 of 2", "expected (10, 40, 7)"))
            assert result.stderr.count("soadyn: error:") == 1, "the error should be reported once"
            assert result.returncode == 1, "data errors exit with 1"
        else:
            sys.exit(f"unknown case {args.case}")
    print(f"{args.case}: ok")


if __name__ == "__main__":
    main()
