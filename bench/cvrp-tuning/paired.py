#!/usr/bin/env python3
"""Paired comparison of bench_cvrplib tuning outputs in this folder: each setting against its
family's base, run by run (same scenario seed / improver seed), mean ± std of the % change."""
import glob, math, os, statistics as st

HERE = os.path.dirname(os.path.abspath(__file__))


def load(path):
    runs = {}
    for line in open(path):
        parts = line.split()
        if len(parts) == 3 and '/' in parts[0]:
            runs[parts[0]] = (float(parts[1]), int(parts[2]))
    return runs


for path in sorted(glob.glob(os.path.join(HERE, '*.txt'))):
    name = os.path.basename(path)[:-4]
    family, _, setting = name.rpartition('-')
    if setting == 'base':
        continue
    base, other = load(os.path.join(HERE, family + '-base.txt')), load(path)
    keys = [k for k in base if k in other]
    diff = [100 * (other[k][0] / base[k][0] - 1) for k in keys]
    mean, std = st.mean(diff), st.stdev(diff)
    perturbations = st.mean(other[k][1] for k in keys) / st.mean(base[k][1] for k in keys)
    print(f'{name:22s} runs {len(keys):2d}  {mean:+.3f} ± {std:.3f} %  (t {mean / (std / math.sqrt(len(keys))):+.2f})  '
          f'perturbations {perturbations:.2f}×')
