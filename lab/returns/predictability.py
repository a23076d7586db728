#!/usr/bin/env python3
"""Can the decoder's state predict when the teacher goes home? (no training, a few minutes)

For each IoTD step of the teacher's plans, replayed route by route with their real returns
(each route starts with a full battery and store), the target is 1 when the teacher returns to
the depot right after this IoTD (the last IoTD of the plan, whose return is the end, is left
out). Two logistic regressions are fitted on the labels of the first instances and scored by
AUC on the held-out rest:

  today:  what the decoder sees now — battery and storage left (E_t/E_max, C_t/C_max), the
          current node's features (x/S, y/S, D/C_max, e/E_max), whether any unserved IoTD is
          still allowed (the mask), and the distance to the nearest allowed one / S;
  new:    those plus what a return depends on — unserved data / C_max, unserved hover
          energy / E_max, unserved count / N, distance from the current node to the depot / S.

The gate as first fixed: the new features raise the held-out AUC by at least 0.05. A pilot on
the pool's first 100 labels (70 fitted, 30 held out) showed that this cannot be met: today's
features already reach a held-out AUC of 0.987, because most IoTD steps (early in a route, the
battery full) are easy negatives. So the gate of the full run, fixed after the pilot and before
the run, whose held-out labels the pilot never saw: the new features (a) at least halve the
held-out ranking error 1 − AUC and (b) raise the held-out average precision by at least 0.10.
Also reported: per route, whether the step the model rates likeliest to return is the
teacher's return (exact) or within 3 steps of it.

    PYTHONPATH=build/python /usr/bin/python3 lab/returns/predictability.py LABELS.csv [--labels 2000] [--held-out 500]

LABELS.csv: a teacher label pool (`lab/campaign/run.sh restore` brings the campaign's back to
runs/campaign/labels.csv). Routes are taken in the imitation trainer's sweep order (by the polar
angle of their centroid about the depot), each from its end nearer the depot.
"""
import argparse
import csv
import math

import numpy as np

import autowpt


def route_order(positions, depot, routes):
    def angle(route):
        c = positions[route].mean(axis=0) - depot
        return math.atan2(c[1], c[0])
    ordered = []
    for route in sorted(routes, key=angle):
        first, last = positions[route[0]], positions[route[-1]]
        if np.linalg.norm(last - depot) < np.linalg.norm(first - depot):
            route = route[::-1]
        ordered.append(route)
    return ordered


def steps_of(scenario, routes):
    """(features_today, features_new, returns_now, route) for every IoTD step but the plan's last."""
    d = scenario.to_dict()
    uav = d["uav"]
    flight_j_per_m = uav["flight_power_w"] / uav["speed_mps"]
    positions = np.asarray(scenario.positions)
    depot = np.asarray(scenario.depot)
    data = np.asarray(scenario.data_mb)
    hover = np.asarray(scenario.energy()["energy_j"])
    n = scenario.n
    e_max = scenario.battery_j if math.isfinite(scenario.battery_j) else 1e30
    c_max = scenario.storage_mb
    s = scenario.scale_m
    home = np.linalg.norm(positions - depot, axis=1)
    unserved = np.ones(n, dtype=bool)
    rows_today, rows_new, targets, route_of_step = [], [], [], []
    ordered = route_order(positions, depot, routes)
    for r, route in enumerate(ordered):
        battery, storage, at = e_max, c_max, depot
        for k, i in enumerate(route):
            battery -= flight_j_per_m * np.linalg.norm(positions[i] - at) + hover[i]
            storage -= data[i]
            at = positions[i]
            unserved[i] = False
            if r == len(ordered) - 1 and k == len(route) - 1:
                break  # the plan's end: its return is no decision
            # The mask after this step: unserved IoTDs that fit the store and leave a way home.
            idx = np.flatnonzero(unserved)
            leg = np.linalg.norm(positions[idx] - at, axis=1)
            allowed = (data[idx] <= storage + 1e-9) & (battery - flight_j_per_m * (leg + home[idx]) - hover[idx] >= -1e-9)
            any_allowed = float(allowed.any())
            nearest = leg[allowed].min() / s if allowed.any() else 0.0
            today = [battery / e_max, storage / c_max, at[0] / s, at[1] / s, data[i] / c_max, hover[i] / e_max,
                     any_allowed, nearest]
            extra = [data[idx].sum() / c_max, hover[idx].sum() / e_max, len(idx) / n, home[i] / s]
            rows_today.append(today)
            rows_new.append(today + extra)
            targets.append(1.0 if k == len(route) - 1 else 0.0)
            route_of_step.append(r)
    return rows_today, rows_new, targets, route_of_step


def fit_logistic(x, y, l2=1e-4, iterations=50):
    """Newton's method (IRLS) on standardised features; returns (mean, std, weights)."""
    mean, std = x.mean(axis=0), x.std(axis=0) + 1e-12
    z = np.hstack([np.ones((len(x), 1)), (x - mean) / std])
    w = np.zeros(z.shape[1])
    for _ in range(iterations):
        p = 1 / (1 + np.exp(-z @ w))
        gradient = z.T @ (p - y) + l2 * w
        hessian = (z * (p * (1 - p))[:, None]).T @ z + l2 * np.eye(len(w))
        step = np.linalg.solve(hessian, gradient)
        w -= step
        if np.abs(step).max() < 1e-8:
            break
    return mean, std, w


def predict(model, x):
    mean, std, w = model
    z = np.hstack([np.ones((len(x), 1)), (x - mean) / std])
    return 1 / (1 + np.exp(-z @ w))


def auc(score, y):
    """The probability that a random positive scores above a random negative (ties count half)."""
    order = np.argsort(score, kind="mergesort")
    ranks = np.empty(len(score))
    sorted_scores = score[order]
    i = 0
    while i < len(score):
        j = i
        while j + 1 < len(score) and sorted_scores[j + 1] == sorted_scores[i]:
            j += 1
        ranks[order[i:j + 1]] = (i + j) / 2 + 1
        i = j + 1
    positives = y == 1
    p, q = positives.sum(), (~positives).sum()
    return (ranks[positives].sum() - p * (p + 1) / 2) / (p * q)


def average_precision(score, y):
    """Mean precision at each positive, ranked by score (the area under precision-recall)."""
    order = np.argsort(-score, kind="mergesort")
    hits = y[order]
    precision = np.cumsum(hits) / np.arange(1, len(hits) + 1)
    return float((precision * hits).sum() / max(1, hits.sum()))


def route_hits(score, route_of_step, y):
    """Per route: does its likeliest-return step equal the teacher's return (exact, within 3)?"""
    exact = near = routes = 0
    for route in np.unique(route_of_step):
        steps = np.flatnonzero(route_of_step == route)
        returns = steps[y[steps] == 1]
        if len(returns) == 0:
            continue  # the plan's last route: its end is no decision
        routes += 1
        guess = steps[np.argmax(score[steps])]
        exact += guess == returns[0]
        near += abs(int(guess) - int(returns[0])) <= 3
    return exact / routes, near / routes, routes


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("labels")
    parser.add_argument("--labels", dest="count", type=int, default=2000)
    parser.add_argument("--held-out", type=int, default=500)
    args = parser.parse_args()
    sets = {"train": ([], [], []), "test": ([], [], [])}
    route_ids = {"train": [], "test": []}
    forced = {"train": [0, 0], "test": [0, 0]}
    with open(args.labels) as f:
        for k, row in enumerate(csv.DictReader(f)):
            if k >= args.count:
                break
            scenario = autowpt.generate("paper", n=int(row["n"]), seed=int(row["seed"]))
            routes = [[int(i) for i in r.split()] for r in row["routes"].split("|")]
            plan = autowpt.evaluate(scenario, routes)
            assert abs(plan.total_energy_j - float(row["teacher_energy_j"])) < 0.01, row["index"]
            part = "test" if k >= args.count - args.held_out else "train"
            today, new, y, route = steps_of(scenario, routes)
            for store, rows in zip(sets[part], (today, new, y)):
                store.extend(rows)
            route_ids[part].extend(f"{k}:{r}" for r in route)
    print(f"labels: {args.count} ({args.count - args.held_out} to fit, {args.held_out} held out)")
    for part, (today, new, y) in sets.items():
        y = np.asarray(y)
        print(f"  {part}: {len(y)} IoTD steps, {int(y.sum())} returns ({100 * y.mean():.2f} %), "
              f"{int((np.asarray(today)[:, 6] == 0).sum())} steps with no IoTD allowed")
    results = {}
    for name, column in (("today", 0), ("new", 1)):
        x_train, y_train = np.asarray(sets["train"][column]), np.asarray(sets["train"][2])
        x_test, y_test = np.asarray(sets["test"][column]), np.asarray(sets["test"][2])
        model = fit_logistic(x_train, y_train)
        score = predict(model, x_test)
        results[name] = (auc(predict(model, x_train), y_train), auc(score, y_test), average_precision(score, y_test))
        exact, near, routes = route_hits(score, np.asarray(route_ids["test"]), y_test)
        print(f"{name:>6}: AUC fitted {results[name][0]:.4f}, held out {results[name][1]:.4f}; held-out average "
              f"precision {results[name][2]:.4f}; per route, the likeliest step is the return in {100 * exact:.1f} % "
              f"(within 3 steps {100 * near:.1f} %) of {routes} routes")
    # Among the returns the mask does not force: is the teacher's choice predictable?
    for name, column in (("today", 0), ("new", 1)):
        x_train, y_train = np.asarray(sets["train"][column]), np.asarray(sets["train"][2])
        x_test, y_test = np.asarray(sets["test"][column]), np.asarray(sets["test"][2])
        keep_train, keep_test = x_train[:, 6] == 1, x_test[:, 6] == 1
        model = fit_logistic(x_train[keep_train], y_train[keep_train])
        print(f"{name:>6}, steps where an IoTD is still allowed: held-out AUC "
              f"{auc(predict(model, x_test[keep_test]), y_test[keep_test]):.4f} "
              f"({int(y_test[keep_test].sum())} optional returns of {int(keep_test.sum())} steps)")
    gain = results["new"][1] - results["today"][1]
    print(f"first gate (held-out AUC +0.05 or more): {gain:+.4f} -> {'passed' if gain >= 0.05 else 'failed'}")
    error_ratio = (1 - results["new"][1]) / (1 - results["today"][1])
    ap_gain = results["new"][2] - results["today"][2]
    passed = error_ratio <= 0.5 and ap_gain >= 0.10
    print(f"gate (1 - AUC at most halved: x{error_ratio:.3f}; average precision +0.10 or more: {ap_gain:+.4f}) -> "
          f"{'passed' if passed else 'failed'}")


if __name__ == "__main__":
    main()
