#!/usr/bin/env python3
"""Quality against total time of every pipeline: `auto` and each fixed start followed by local
search, the start's own time counted, within --time-limit T.

For each pipeline, budget T and scenario, one plan: warm (a Python Planner made once, so the
model and the process are loaded before the clock starts) and, with --cold, from the CLI (one
`autowpt plan --time-limit T` process per plan, its start-up counted in its wall time). One
thread, OPENBLAS_NUM_THREADS=1. Scenarios: the first K of each size of bench/eval-set with its
references, and generated N = 2000 and 10 000 scenarios (seeds 910000 + k, 920000 + k; never
used to choose anything) whose references are built once by `savings` with a long search
(--build-references; kept in bench/anytime-pipelines/references.json). Every plan is verified.
Rows are appended to a ledger (CSV) as they finish, so a stopped run continues.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=build/python /usr/bin/python3 bench/anytime_pipelines.py
        [--build-references] [--cold] [--ledger bench/anytime-pipelines/runs.csv] [--table] [--plot gap.png]
        [--counts N:K,…] [--extra N:K,…] [--paired]

--extra 500:K,1000:K adds K generated scenarios of that size (seeds 930000 + k, 940000 + k; never
used to choose; references by the evaluation set's recipe, 30 s of savings and search).
--paired prints auto's paired difference to each fixed pipeline, the figure auto's rule answers to.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import autowpt

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
HERE = os.path.join(ROOT, "bench", "anytime-pipelines")
BUDGETS = [0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10]
PIPELINES = {  # name: (solver, decode)
    "auto": ("auto", "greedy"),
    "nearest": ("nearest", "greedy"),
    "savings": ("savings", "greedy"),
    "atom": ("atom", "greedy"),
    "atom multistart:8": ("atom", "multistart:8"),
}
EVAL_COUNTS = {100: 10, 500: 5, 1000: 3}
GENERATED = {2000: (910000, 2, 60.0), 10000: (920000, 1, 120.0)}  # seed base, count, reference seconds
# More scenarios of the evaluation set's sizes (--extra N:K), where its 20 / 5 files leave a
# paired difference unresolved; their references by the evaluation set's recipe (30 s).
EXTRA = {500: (930000, 0, 30.0), 1000: (940000, 0, 30.0)}


def use_counts(text):
    """--counts N:K,…: the first K scenarios of each named size (the generated sizes' too)."""
    counts = dict((int(n), int(k)) for n, k in (item.split(":") for item in text.split(",")))
    unknown = set(counts) - set(EVAL_COUNTS) - set(GENERATED)
    if unknown:
        sys.exit(f"--counts: no scenarios of N = {sorted(unknown)} (sizes: {sorted(EVAL_COUNTS) + sorted(GENERATED)})")
    for n in list(EVAL_COUNTS):
        if n in counts:
            EVAL_COUNTS[n] = counts[n]
        else:
            del EVAL_COUNTS[n]
    for n in list(GENERATED):
        if n in counts:
            base, _, seconds = GENERATED[n]
            GENERATED[n] = (base, counts[n], seconds)
        else:
            del GENERATED[n]


def use_extra(text):
    """--extra N:K,…: K generated scenarios of N beside the evaluation set's."""
    try:
        pairs = [(int(n), int(k)) for n, k in (item.split(":") for item in text.split(","))]
    except ValueError:
        sys.exit(f"--extra: '{text}' is not N:K,… (whole numbers)")
    for n, k in pairs:
        if n not in EXTRA:
            sys.exit(f"--extra: no extra scenarios of N = {n} (sizes: {sorted(EXTRA)})")
        base, _, seconds = EXTRA[n]
        EXTRA[n] = (base, k, seconds)


def generated():
    """(N, seed base, count, reference seconds) of every generated family in use."""
    return [(n, *spec) for n, spec in GENERATED.items()] + [(n, *spec) for n, spec in EXTRA.items()]


def scenarios():
    """(key, N, path or None, scenario, reference energy or None)."""
    out = []
    folder = os.path.join(ROOT, "bench", "eval-set")
    for n, count in EVAL_COUNTS.items():
        files = sorted(f for f in os.listdir(os.path.join(folder, "scenarios")) if f.startswith(f"paper-n{n}-"))[:count]
        for f in files:
            with open(os.path.join(folder, "references", f)) as r:
                ref = json.load(r)["total_energy_j"]
            path = os.path.join(folder, "scenarios", f)
            out.append((f[:-5], n, path, autowpt.Scenario.load(path), ref))
    refs = {}
    if os.path.exists(os.path.join(HERE, "references.json")):
        with open(os.path.join(HERE, "references.json")) as f:
            refs = json.load(f)
    for n, base, count, _ in generated():
        for k in range(count):
            key = f"paper-n{n}-s{base + k}"
            out.append((key, n, None, autowpt.generate("paper", n=n, seed=base + k), refs.get(key)))
    return out


def build_references():
    os.makedirs(HERE, exist_ok=True)
    path = os.path.join(HERE, "references.json")
    refs = json.load(open(path)) if os.path.exists(path) else {}
    for n, base, count, seconds in generated():
        for k in range(count):
            key = f"paper-n{n}-s{base + k}"
            if key in refs:
                continue
            s = autowpt.generate("paper", n=n, seed=base + k)
            p = autowpt.plan(s, solver="savings", improve=seconds, threads=1)
            assert autowpt.verify(s, p).ok
            refs[key] = p.total_energy_j
            with open(path, "w") as f:
                json.dump(refs, f, indent=1, sort_keys=True)
            print(f"reference {key}: {p.total_energy_j:.1f} J ({seconds:g} s of savings + search)", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build-references", action="store_true")
    parser.add_argument("--cold", action="store_true", help="also one CLI process per plan")
    parser.add_argument("--ledger", default=os.path.join(HERE, "runs.csv"))
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "autowpt"))
    parser.add_argument("--table", action="store_true", help="only print the table from the ledger")
    parser.add_argument("--plot", help="also draw the mean gap against the budget, one panel per N (PNG)")
    parser.add_argument("--pipelines", default=",".join(PIPELINES))
    parser.add_argument("--budgets", default=",".join(str(b) for b in BUDGETS))
    parser.add_argument("--counts", help="N:K,… the first K scenarios of each size (default: "
                        + ",".join(f"{n}:{k}" for n, k in EVAL_COUNTS.items()) + ","
                        + ",".join(f"{n}:{c}" for n, (_, c, _) in GENERATED.items()) + ")")
    parser.add_argument("--extra", help="N:K,… also K generated scenarios of N (500: seeds 930000 on, 1000: 940000 on)")
    parser.add_argument("--paired", action="store_true",
                        help="also auto's paired difference to each fixed pipeline (mean ± standard error, %%)")
    args = parser.parse_args()
    if args.counts:
        use_counts(args.counts)
    if args.extra:
        use_extra(args.extra)
    if args.build_references:
        build_references()
        return
    os.makedirs(os.path.dirname(args.ledger), exist_ok=True)
    done = set()
    if os.path.exists(args.ledger):
        with open(args.ledger) as f:
            done = {(r["mode"], r["pipeline"], r["budget"], r["scenario"]) for r in csv.DictReader(f)}
    if not args.table:
        fields = ["mode", "pipeline", "budget", "scenario", "n", "energy_j", "reference_j", "gap_pct", "wall_s", "compute_s", "uavs"]
        new = not os.path.exists(args.ledger)
        ledger = open(args.ledger, "a", newline="")
        writer = csv.DictWriter(ledger, fieldnames=fields)
        if new:
            writer.writeheader()
        budgets = [float(b) for b in args.budgets.split(",")]
        items = scenarios()
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", AUTOWPT_PROGRESS="never")
        for name in args.pipelines.split(","):
            solver, decode = PIPELINES[name]
            planners = {budget: autowpt.Planner(solver=solver, decode=decode, threads=1, time_limit=budget) for budget in budgets}
            for key, n, path, s, ref in items:
                if ref is None:
                    continue
                for budget in budgets:
                    for mode in ["warm"] + (["cold"] if args.cold else []):
                        if (mode, name, f"{budget:g}", key) in done:
                            continue
                        if mode == "warm":
                            start = time.perf_counter()
                            p = planners[budget].plan(s)
                            wall = time.perf_counter() - start
                            assert autowpt.verify(s, p).ok
                            energy, compute, uavs = p.total_energy_j, p.compute_ms / 1000, p.uav_count
                        else:
                            with tempfile.TemporaryDirectory() as tmp:
                                source = path or os.path.join(tmp, "s.json")
                                if path is None:
                                    s.save(source)
                                out = os.path.join(tmp, "p.json")
                                command = [args.binary, "plan", source, "--solver", solver, "--time-limit", f"{budget:g}",
                                           "--threads", "1", "-o", out]
                                if solver == "atom":
                                    command += ["--decode", decode]
                                start = time.perf_counter()
                                subprocess.run(command, check=True, env=env, stdout=subprocess.DEVNULL)
                                wall = time.perf_counter() - start
                                subprocess.run([args.binary, "verify", source, out], check=True, env=env, stdout=subprocess.DEVNULL)
                                with open(out) as f:
                                    plan = json.load(f)
                                energy, compute, uavs = plan["total_energy_j"], plan["compute_ms"] / 1000, plan["uav_count"]
                        writer.writerow(dict(mode=mode, pipeline=name, budget=f"{budget:g}", scenario=key, n=n,
                                             energy_j=f"{energy:.3f}", reference_j=f"{ref:.3f}",
                                             gap_pct=f"{100 * (energy / ref - 1):.4f}", wall_s=f"{wall:.4f}",
                                             compute_s=f"{compute:.4f}", uavs=uavs))
                        ledger.flush()
        ledger.close()
    table(args.ledger)
    if args.paired:
        paired(args.ledger)
    if args.plot:
        plot(args.ledger, args.plot)


def table(path):
    rows = list(csv.DictReader(open(path)))
    for mode in ("warm", "cold"):
        sub = [r for r in rows if r["mode"] == mode]
        if not sub:
            continue
        budgets = sorted({float(r["budget"]) for r in sub})
        print(f"\n{mode}: mean gap to the reference (%) at each total budget T (s); in brackets the mean wall time where it is over 1.1 T")
        print("| N | pipeline | " + " | ".join(f"{b:g} s" for b in budgets) + " |")
        print("|---|---|" + "---|" * len(budgets))
        for n in sorted({int(r["n"]) for r in sub}):
            for name in PIPELINES:
                cells = []
                for b in budgets:
                    pick = [r for r in sub if int(r["n"]) == n and r["pipeline"] == name and float(r["budget"]) == b]
                    if not pick:
                        cells.append("–")
                        continue
                    gap = statistics.mean(float(r["gap_pct"]) for r in pick)
                    wall = statistics.mean(float(r["wall_s"]) for r in pick)
                    cells.append(f"{gap:+.2f}" + (f" ({wall:.2g} s)" if wall > 1.1 * b else ""))
                if any(c != "–" for c in cells):
                    print(f"| {n} | {name} | " + " | ".join(cells) + " |")


def paired(path):
    """auto against each fixed pipeline on the same scenarios: 100 · (E_auto / E_fixed − 1), mean ±
    standard error over the scenarios, per mode, N and budget (negative: auto's plans are lower)."""
    rows = list(csv.DictReader(open(path)))
    energy = {(r["mode"], int(r["n"]), float(r["budget"]), r["pipeline"], r["scenario"]): float(r["energy_j"]) for r in rows}
    for mode in ("warm", "cold"):
        cells = sorted({(n, b) for (m, n, b, _, _) in energy if m == mode})
        if not cells:
            continue
        print(f"\n{mode}: auto − each fixed pipeline, paired (%, mean ± standard error; scenarios)")
        print("| N | T (s) | " + " | ".join(name for name in PIPELINES if name != "auto") + " |")
        print("|---|---|" + "---|" * (len(PIPELINES) - 1))
        for n, b in cells:
            out = []
            for name in PIPELINES:
                if name == "auto":
                    continue
                d = [100 * (energy[key] / energy[(mode, n, b, name, key[4])] - 1) for key in energy
                     if key[:4] == (mode, n, b, "auto") and (mode, n, b, name, key[4]) in energy]
                if not d:
                    out.append("–")
                    continue
                se = statistics.stdev(d) / len(d) ** 0.5 if len(d) > 1 else 0.0
                out.append(f"{statistics.mean(d):+.2f} ± {se:.2f} ({len(d)})")
            print(f"| {n} | {b:g} | " + " | ".join(out) + " |")


def plot(path, out):
    """Mean gap to the reference against the total budget (log scale), one panel per N, warm."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [r for r in csv.DictReader(open(path)) if r["mode"] == "warm"]
    sizes = sorted({int(r["n"]) for r in rows})
    figure, axes = plt.subplots(1, len(sizes), figsize=(3.2 * len(sizes), 3.4), squeeze=False)
    for ax, n in zip(axes[0], sizes):
        for name in PIPELINES:
            points = sorted({float(r["budget"]) for r in rows if int(r["n"]) == n and r["pipeline"] == name})
            if not points:
                continue
            gaps = [statistics.mean(float(r["gap_pct"]) for r in rows
                                    if int(r["n"]) == n and r["pipeline"] == name and float(r["budget"]) == b) for b in points]
            ax.plot(points, gaps, marker="o", markersize=3, label=name)
        count = len({r["scenario"] for r in rows if int(r["n"]) == n})
        ax.set_xscale("log")
        ax.set_title(f"N = {n} ({count} scenario{'s' if count > 1 else ''})", fontsize=9)
        ax.set_xlabel("total time T (s)", fontsize=8)
        ax.axhline(0, color="grey", linewidth=0.5)
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel("mean gap to the reference (%)", fontsize=8)
    axes[0][-1].legend(fontsize=7)
    figure.suptitle("Plan quality against total planning time (warm, one thread; construction counted)", fontsize=10)
    figure.tight_layout()
    figure.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
