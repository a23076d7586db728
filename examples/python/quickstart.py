#!/usr/bin/env python3
"""autowpt from Python in one page: generate a field, plan it with a heuristic, the classical
search and the trained ATOM model, compare their energies and times, draw the maps.

    make python && PYTHONPATH=build/python python3 examples/python/quickstart.py [--short] [--out DIR]
"""

import argparse
import os
import time

import autowpt


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", action="store_true", help="a small field (the test suite's mode)")
    parser.add_argument("--out", default=".", help="folder for the maps")
    args = parser.parse_args()
    n = 60 if args.short else 500

    scenario = autowpt.generate("paper", n=n, seed=42)
    print(f"{scenario}: {scenario.n} IoTDs, {scenario.data_mb.sum():.1f} MB of data, "
          f"battery {scenario.battery_j:.0f} J, storage {scenario.storage_mb:.0f} MB")
    energy = scenario.energy()
    print(f"hovering at every IoTD costs {energy['energy_j'].sum():.0f} J whatever the plan")

    runs = [
        ("nearest", "nearest", dict(solver="nearest")),
        ("savings", "savings", dict(solver="savings")),
        ("savings + search", "savings-improve", dict(solver="savings", improve=0.2 if args.short else 2.0)),
        # The first neural plan also loads LibTorch and the model (autowpt.Planner keeps them).
        ("atom (shipped model)", "atom", dict(solver="atom")),
        ("atom aug+multistart:8", "atom-best", dict(solver="atom", decode="aug+multistart:8")),
    ]
    print(f"\n{'planner':24} {'UAVs':>4} {'energy (J)':>12} {'vs savings':>10} {'ms':>8}")
    baseline = None
    os.makedirs(args.out, exist_ok=True)
    for name, slug, options in runs:
        start = time.perf_counter()
        plan = autowpt.plan(scenario, seed=1, **options)
        wall = (time.perf_counter() - start) * 1000
        verdict = autowpt.verify(scenario, plan)
        assert verdict.ok, verdict.reason
        if options["solver"] == "savings" and baseline is None:
            baseline = plan.total_energy_j
        gap = f"{100 * (plan.total_energy_j / baseline - 1):+.1f} %" if baseline else ""
        print(f"{name:24} {plan.uav_count:4d} {plan.total_energy_j:12.0f} {gap:>10} {wall:8.1f}")
        plan.map(os.path.join(args.out, f"map-{slug}.svg"))
    print(f"\nevery plan verified; maps in {os.path.abspath(args.out)}")


if __name__ == "__main__":
    main()
