#!/usr/bin/python3
"""Plot the two-thread CRB inverse dynamics against one thread and RNEA
(bench/two_thread_crb_bench.cpp) and print the crossover of the product Mp.

    build/ci/bench/two_thread_crb_bench --benchmark_repetitions=3 \\
        --benchmark_report_aggregates_only=true \\
        --benchmark_out=crb.json --benchmark_out_format=json
    /usr/bin/python3 bench/plot_two_thread_crb.py crb.json docs/img/two-thread-crb.png

The figures of docs/parallel.md are in bench/results/two_thread_crb.json.
Uses the medians of the repetitions. Needs Debian's python3-matplotlib.
"""
import json
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

UNIT_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
SERIES = [
    ("Rnea", "RNEA", "k", "-"),
    ("CrbId_OneThread_RComputed", "CRB ID, 1 thread", "tab:blue", "-"),
    ("CrbId_TwoThreads_RComputed", "CRB ID, 2 threads", "tab:blue", "--"),
    ("CrbMassTimes_OneThread_RGiven", "Mp (R given), 1 thread", "tab:orange", "-"),
    ("CrbMassTimes_TwoThreads_RGiven", "Mp (R given), 2 threads", "tab:orange", "--"),
]


def medians(path):
    """{series: {n: microseconds}} from Google Benchmark JSON."""
    out = {}
    for b in json.load(open(path))["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        m = re.match(r"BM_(\w+)/n:(\d+)", b["name"])
        if m:
            out.setdefault(m.group(1), {})[int(m.group(2))] = b["real_time"] * UNIT_US[b["time_unit"]]
    return out


def main(source, png):
    data = medians(source)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, label, color, style in SERIES:
        if key in data:
            ns = sorted(data[key])
            ax.loglog(ns, [data[key][n] for n in ns], style, color=color, marker="o", ms=3, label=label)
    one, two = data["CrbMassTimes_OneThread_RGiven"], data["CrbMassTimes_TwoThreads_RGiven"]
    wins = [n for n in sorted(one) if n in two and two[n] < one[n]]
    crossover = wins[0] if wins else None
    if crossover:
        ax.axvline(crossover, color="grey", lw=0.8, ls=":")
        ax.text(crossover * 1.05, ax.get_ylim()[0] * 2, f"Mp crossover: {crossover}", color="grey")
    ax.set_xlabel("links N")
    ax.set_ylabel("µs per call (median)")
    ax.set_title("Two-thread CRB (Lemma 2, Eq. 29) on 2 cores")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"first N where two threads win the product Mp: {crossover}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
