#!/usr/bin/env python3
"""The Python package's overhead, measured in one run against the C++ it binds:

  * autowpt.Planner("atom") greedy at N = 500 (the whole pipeline: decode, verify, figures)
    against bench_atom_speed's greedy N = 500 batch 1 (decode alone), the shipped model, one
    LibTorch thread;
  * autowpt.Env.step at B = 64, N = 100 (observation dict included) against bench_environment's
    BatchEnvironment.step, a random policy whose choice is not timed;
  * threads: 40 greedy ATOM plans at N = 120 by one Planner(threads=1) from 1, 2 and 4 Python
    threads at once (plans per second, best of --runs), which scales with the cores because each
    call keeps LibTorch and the BLAS to its own thread.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=build/python python3 bench/python_speed.py [--runs R] [--build DIR]
"""

import argparse
import os
import re
import subprocess
import threading
import time

import numpy as np

import autowpt


def median(values):
    return float(np.median(np.asarray(values)))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=11)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--build", default=os.path.join(here, "..", "build"))
    args = parser.parse_args()
    model = os.path.join(here, "..", "models", "atom-paper", "model.pt")

    out = subprocess.run([os.path.join(args.build, "bench", "bench_atom_speed"), "--model", model, "--sizes", "500",
                          "--designers", "atom", "--runs", str(args.runs), "--threads", "1"],
                         capture_output=True, text=True, check=True).stdout
    cpp_plan = float(re.search(r"greedy N=500 batch 1\s+([\d.]+)", out).group(1))
    planner = autowpt.Planner(solver="atom", model=model, threads=1)
    scenario = autowpt.generate("paper", n=500, seed=1)  # bench_atom_speed's scenario
    planner.plan(scenario)  # warm-up
    times = []
    for _ in range(args.runs):
        start = time.perf_counter()
        planner.plan(scenario)
        times.append((time.perf_counter() - start) * 1000)
    py_plan = median(times)

    out = subprocess.run([os.path.join(args.build, "bench", "bench_environment"), "--batch", "64", "--n", "100",
                          "--episodes", str(args.episodes)], capture_output=True, text=True, check=True).stdout
    cpp_step = float(re.search(r"median ([\d.]+) us", out).group(1))
    env = autowpt.Env([autowpt.generate("paper", n=100, seed=1000 + b) for b in range(64)])
    rng = np.random.default_rng(1)
    steps = []
    for episode in range(args.episodes + 1):
        obs = env.reset()
        while not obs["done"].all():
            mask = obs["action_mask"]
            actions = np.array([rng.choice(np.flatnonzero(row)) for row in mask])
            start = time.perf_counter()
            obs, _, _ = env.step(actions)
            if episode > 0:
                steps.append((time.perf_counter() - start) * 1e6)
    py_step = median(steps)

    scenarios = [autowpt.generate("paper", n=120, seed=k) for k in range(40)]
    planner.plan(scenarios[0])

    def plans_per_second(callers):
        chunks = [scenarios[i::callers] for i in range(callers)]
        best = float("inf")
        for _ in range(args.runs):
            workers = [threading.Thread(target=lambda c=c: [planner.plan(s) for s in c]) for c in chunks]
            start = time.perf_counter()
            for w in workers:
                w.start()
            for w in workers:
                w.join()
            best = min(best, time.perf_counter() - start)
        return len(scenarios) / best
    scaling = {k: plans_per_second(k) for k in (1, 2, 4)}

    print(f"{'case':44} {'C++':>10} {'Python':>10} {'ratio':>7}")
    print(f"{'greedy ATOM N=500 (ms, median of ' + str(args.runs) + ')':44} {cpp_plan:10.1f} {py_plan:10.1f} {py_plan / cpp_plan:7.2f}")
    print(f"{'Env.step B=64 N=100 (us, median)':44} {cpp_step:10.1f} {py_step:10.1f} {py_step / cpp_step:7.2f}")
    print(f"\ngreedy ATOM N=120 from Python threads ({os.cpu_count()} cores): plans per second")
    for callers, rate in scaling.items():
        print(f"  {callers} thread{'s' if callers > 1 else ' '}  {rate:8.1f}  ({rate / scaling[1]:.2f}x one thread)")


if __name__ == "__main__":
    main()
