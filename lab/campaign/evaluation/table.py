"""The campaign's evaluation table from bench_atom_quality --csv files: per arm, N and decode, the mean
gap to the eval set's references ± its standard deviation, the mean UAVs, and the paired
difference to the first arm (the shipped model) with the same decode: mean ± 95 % interval
(t over the instances) and the instances where the arm plans less energy.

    python3 lab/campaign/evaluation/table.py DIR ARM...
"""
import csv, math, statistics as st, sys
from collections import defaultdict

T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 9: 2.262, 19: 2.093, 99: 1.984}


def load(path):
    rows = defaultdict(dict)  # (n, decode) -> instance -> (gap, uavs, energy)
    for r in csv.DictReader(open(path)):
        decode = r['planner'].split(':', 1)[1].replace('+split', '')
        rows[(int(r['n']), decode)][r['instance']] = (float(r['gap']), int(r['uavs']), float(r['energy_j']))
    return rows


folder, arms = sys.argv[1], sys.argv[2:]
data = {a: load(f"{folder}/{a}.csv") for a in arms}
base = data[arms[0]]
print(f"| arm | N | decode | gap (mean ± std) | UAVs | vs {arms[0]} (95 % interval) | wins |")
print("|---|---|---|---|---|---|---|")
for key in sorted(base):
    for a in arms:
        cell = data[a].get(key)
        if not cell:
            continue
        gaps = [g for g, _, _ in cell.values()]
        uavs = st.mean(u for _, u, _ in cell.values())
        line = f"| {a} | {key[0]} | {key[1]} | {100 * st.mean(gaps):+.2f} ± {100 * st.stdev(gaps):.2f} % | {uavs:.2f} |"
        if a == arms[0]:
            print(line + " – | – |")
            continue
        d = [100 * (cell[i][0] - base[key][i][0]) for i in cell if i in base[key]]
        half = T95.get(len(d) - 1, 1.96) * st.stdev(d) / math.sqrt(len(d)) if len(d) > 1 else float('nan')
        wins = sum(cell[i][2] < base[key][i][2] - 1e-6 for i in cell if i in base[key])
        print(line + f" {st.mean(d):+.2f} ({st.mean(d) - half:+.2f} … {st.mean(d) + half:+.2f}) | {wins}/{len(d)} |")
