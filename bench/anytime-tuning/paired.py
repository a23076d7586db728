"""Paired comparison of two bench_anytime --runs files (same instances, seeds and budgets):
per class the mean gap of each, the mean difference B - A in points with its 95 % interval
(normal approximation over the runs), how often B is below A, and the mean iterations.

    python3 bench/anytime-tuning/paired.py A.csv B.csv
"""
import csv, sys, statistics as st, math, collections
def load(f):
    d = {}
    for r in csv.DictReader(open(f)):
        d[(r['class'], r['instance'], r['seed'], r['budget_s'])] = (float(r['gap']), int(r['iterations']))
    return d
a, b = load(sys.argv[1]), load(sys.argv[2])
by = collections.defaultdict(list); ga = collections.defaultdict(list); gb = collections.defaultdict(list); it = collections.defaultdict(list)
for k in a:
    if k in b:
        by[k[0]].append(100 * (b[k][0] - a[k][0])); ga[k[0]].append(100 * a[k][0]); gb[k[0]].append(100 * b[k][0]); it[k[0]].append((a[k][1], b[k][1]))
allv = []
print(f"{'class':10} {'A gap':>7} {'B gap':>7} {'B-A':>7} {'±95%':>6} wins(B<A)  iters A/B")
for c in by:
    v = by[c]; allv += v
    h = 1.96 * st.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else 0
    ia = st.mean(x for x, _ in it[c]); ib = st.mean(y for _, y in it[c])
    print(f"{c:10} {st.mean(ga[c]):7.3f} {st.mean(gb[c]):7.3f} {st.mean(v):+7.3f} {h:6.3f} {sum(x < -1e-9 for x in v)}/{len(v)}  {ia:.0f}/{ib:.0f}")
h = 1.96 * st.stdev(allv) / math.sqrt(len(allv))
print(f"{'all':10} {'':7} {'':7} {st.mean(allv):+7.3f} {h:6.3f} {sum(x < -1e-9 for x in allv)}/{len(allv)}")
