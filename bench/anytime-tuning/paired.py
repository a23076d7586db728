"""Paired comparison of two bench_anytime --runs files (same instances, seeds and budgets):
per class the mean gap of each, the mean difference B - A in points with its 95 % interval,
how often B is below A, and the mean iterations.

The unit of the interval is one (instance, improver seed): its runs at several budgets share a
start and a seed, so they are not independent; each unit contributes the mean of its
differences over the budgets compared, and the interval is Student's t over the units (--normal:
1.96, as the tables of bench/anytime-tuning/README.md were computed). With one budget a unit is
one run.

    python3 bench/anytime-tuning/paired.py A.csv B.csv [--budget SECONDS]... [--normal]
"""
import argparse, csv, statistics as st, math, collections

parser = argparse.ArgumentParser()
parser.add_argument('a')
parser.add_argument('b')
parser.add_argument('--budget', action='append', help='compare only the runs of this budget (repeatable)')
parser.add_argument('--normal', action='store_true', help='the normal approximation (1.96) instead of t')
args = parser.parse_args()
# Student's t, 0.975 quantile, by degrees of freedom (the normal's 1.96 beyond 30).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def load(f):
    d = {}
    for r in csv.DictReader(open(f)):
        if args.budget and float(r['budget_s']) not in {float(x) for x in args.budget}:
            continue
        d[(r['class'], r['instance'], r['seed'], r['budget_s'])] = (float(r['gap']), int(r['iterations']))
    return d


a, b = load(args.a), load(args.b)
units = collections.defaultdict(lambda: collections.defaultdict(list))  # class -> (instance, seed) -> differences
ga = collections.defaultdict(list); gb = collections.defaultdict(list); it = collections.defaultdict(list)
for k in a:
    if k in b:
        c = k[0]
        units[c][(k[1], k[2])].append(100 * (b[k][0] - a[k][0]))
        ga[c].append(100 * a[k][0]); gb[c].append(100 * b[k][0]); it[c].append((a[k][1], b[k][1]))


def interval(v):
    if len(v) < 2:
        return 0.0
    q = 1.96 if args.normal or len(v) - 1 > len(T975) else T975[len(v) - 2]
    return q * st.stdev(v) / math.sqrt(len(v))


allv = []
print(f"{'class':10} {'A gap':>7} {'B gap':>7} {'B-A':>7} {'±95%':>6} units wins(B<A)  iters A/B")
for c in units:
    v = [st.mean(d) for d in units[c].values()]
    allv += v
    ia = st.mean(x for x, _ in it[c]); ib = st.mean(y for _, y in it[c])
    print(f"{c:10} {st.mean(ga[c]):7.3f} {st.mean(gb[c]):7.3f} {st.mean(v):+7.3f} {interval(v):6.3f} {len(v):5} "
          f"{sum(x < -1e-9 for x in v)}/{len(v)}  {ia:.0f}/{ib:.0f}")
print(f"{'all':10} {'':7} {'':7} {st.mean(allv):+7.3f} {interval(allv):6.3f} {len(allv):5} {sum(x < -1e-9 for x in allv)}/{len(allv)}")
