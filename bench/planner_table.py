#!/usr/bin/env python3
"""The README's "which planner" table: quality against time of each planner as a user runs it.

Each pipeline plans every scenario of bench/eval-set through the CLI, one process per plan
(cold: the process start and, for atom, LibTorch and the model load are counted), one thread
(but for "every core", the CLI's own default),
OPENBLAS_NUM_THREADS=1. Per N it prints the mean gap to the set's references ± its standard
deviation, the mean UAV count, the mean wall time of the whole `plan` process and the mean
planning time the plan file reports (`compute_ms`). Every plan is verified by `autowpt verify`.

    OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/planner_table.py [--binary build/src/cli/autowpt]
        [--sizes 100,500,1000] [--limit K] [--pipelines NAME,...]

--limit K plans the first K scenarios of each size only (a quick look, not a measurement).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
PIPELINES = {
    "auto (the default)": [],
    "auto (the default) on every core": ["--threads", "0"],
    "auto --time-limit 1": ["--time-limit", "1"],
    "nearest": ["--solver", "nearest"],
    "nearest --improve 1": ["--solver", "nearest", "--improve", "1"],
    "savings": ["--solver", "savings"],
    "savings --improve 1": ["--solver", "savings", "--improve", "1"],
    "atom (greedy)": ["--solver", "atom"],
    "atom multistart:16": ["--solver", "atom", "--decode", "multistart:16"],
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "autowpt"))
    parser.add_argument("--sizes", default="100,500,1000")
    parser.add_argument("--limit", type=int, default=0)
    parser.add_argument("--pipelines", default=",".join(PIPELINES))
    args = parser.parse_args()
    names = args.pipelines.split(",")
    for name in names:
        if name not in PIPELINES:
            sys.exit(f"--pipelines: unknown pipeline '{name}' (known: {', '.join(PIPELINES)})")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", AUTOWPT_PROGRESS="never")
    scenarios = os.path.join(ROOT, "bench", "eval-set", "scenarios")
    references = os.path.join(ROOT, "bench", "eval-set", "references")
    print("| N | planner | gap to reference | UAVs | wall s (process) | planning s (plan file) |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "plan.json")
        for n in [int(x) for x in args.sizes.split(",")]:
            files = sorted(f for f in os.listdir(scenarios) if f.startswith(f"paper-n{n}-"))
            if args.limit:
                files = files[: args.limit]
            for name in names:
                gaps, uavs, walls, computes = [], [], [], []
                for f in files:
                    scenario = os.path.join(scenarios, f)
                    with open(os.path.join(references, f)) as r:
                        reference = json.load(r)
                    start = time.perf_counter()
                    threads = [] if "--threads" in PIPELINES[name] else ["--threads", "1"]
                    subprocess.run([args.binary, "plan", scenario, *PIPELINES[name], *threads, "-o", out],
                                   check=True, env=env, stdout=subprocess.DEVNULL)
                    walls.append(time.perf_counter() - start)
                    subprocess.run([args.binary, "verify", scenario, out], check=True, env=env, stdout=subprocess.DEVNULL)
                    with open(out) as p:
                        plan = json.load(p)
                    gaps.append(100 * (plan["total_energy_j"] / reference["total_energy_j"] - 1))
                    uavs.append(plan["uav_count"])
                    computes.append(plan["compute_ms"] / 1000)
                std = statistics.stdev(gaps) if len(gaps) > 1 else 0.0
                print(f"| {n} | `{name}` | {statistics.mean(gaps):+.2f} ± {std:.2f} % | {statistics.mean(uavs):.2f} "
                      f"| {statistics.mean(walls):.2f} | {statistics.mean(computes):.3f} |", flush=True)


if __name__ == "__main__":
    main()
