"""autowpt from Python: scenarios, the planners, the verifier and a batched environment.

    import autowpt
    s = autowpt.generate("paper", n=100, seed=7)
    p = autowpt.plan(s, solver="savings", improve_iterations=500)
    assert autowpt.verify(s, p).ok
    print(p.uav_count, p.total_energy_j)

Bad input raises autowpt.InputError (a ValueError) with the one-line message the CLI prints.
Every plan that leaves plan() or Planner.plan() has passed the independent verifier.
"""

import json as _json
import math as _math
import os as _os

import numpy as _np

from ._autowpt import (  # noqa: F401  (re-exported)
    __version__,
    InputError,
    Plan,
    Planner,
    Scenario,
    Verification,
    evaluate,
    override_keys,
    preset_names,
)
from . import _autowpt

__all__ = ["Env", "InputError", "Plan", "Planner", "Scenario", "Verification", "evaluate", "generate", "load_plan", "plan",
           "override_keys", "preset_names", "verify"]


def _first_non_finite(value, path=""):
    """(field path, value) of the first NaN or infinity in a scenario dict ("uav.speed_mps",
    "iotds[3].data_mb"), or None: JSON has no such numbers, so its parser could only say where."""
    if isinstance(value, float) and not _math.isfinite(value):
        return path, value
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, (list, tuple)) else ()
    for key, item in items:
        found = _first_non_finite(item, f"{path}[{key}]" if isinstance(key, int) else f"{path}.{key}" if path else str(key))
        if found is not None:
            return found
    return None


def _scenario_from_dict(d, source="scenario.json"):
    """A scenario from the dict of its JSON file (Scenario.to_dict's inverse)."""
    try:
        text = _json.dumps(d, allow_nan=False)
    except ValueError:  # a NaN or infinity somewhere: name its field (only then is the dict walked)
        bad = _first_non_finite(d)
        if bad is None:
            raise
        raise InputError(f"{source}: {bad[0]}: must be a finite number (value {bad[1]})") from None
    return Scenario.from_json(text, source)


def _scenario_to_dict(self):
    """The scenario file's content as a dict."""
    return _json.loads(self.to_json())


Scenario.from_dict = staticmethod(_scenario_from_dict)
Scenario.to_dict = _scenario_to_dict
Plan.to_dict = lambda self: _json.loads(self.to_json())
Plan.to_dict.__doc__ = "The plan file's content as a dict."


def _override_list(overrides):
    """--set assignments from keyword overrides: keys as `autowpt generate --set` takes them
    ("uav.battery_mah"), or their last part where that is unambiguous ("battery_mah")."""
    keys = override_keys()
    out = []
    for key, value in overrides.items():
        if key not in keys and "." not in key:
            matches = [k for k in keys if k.endswith("." + key)]
            if len(matches) == 1:
                key = matches[0]
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif value is None:  # as null in the scenario file: uav.battery_mah=None is no battery limit
            value = "null"
        out.append(f"{key}={value}")
    return out


def generate(preset="paper", n=None, seed=1, **overrides):
    """A generated scenario, as `autowpt generate --preset PRESET --n N --seed SEED --set k=v`.

    Overrides take the keys of --set, e.g. generate("paper", n=100, **{"uav.battery_mah": 2000}),
    or their last part where unambiguous: generate("paper", battery_mah=2000)."""
    return _autowpt._generate(preset, n, seed, _override_list(overrides))


def plan(scenario, solver="auto", improve=None, improve_iterations=None, seed=1, model=None, decode="greedy",
         threads=1, device="cpu", time_limit=None):
    """The verified plan of `scenario`, as `autowpt plan` makes it (same seed, same plan).

    Args:
        scenario: a Scenario (Scenario.load, generate, Scenario.from_dict).
        solver: "auto" (default: nearest and savings starts, then local search until the time
            limit), "nearest", "savings", or a neural designer: "atom", "pn", "gnn", "gpn".
        improve: seconds of local search after the solver (0: to the first local optimum);
            None: no search. The constructor's own time comes before it.
        improve_iterations: a fixed number of perturbations instead of seconds, so that the same
            seed gives the same plan on any machine.
        seed: the seed of the search and of sampling decodes (0 … 2**64 - 1).
        model: a model file for a neural solver (atom without one: the shipped model).
        decode: a neural solver's decode, as `plan --decode` ("greedy", "multistart:16",
            "aug+multistart:8", "greedy+split", …; docs/planners.md).
        threads: compute threads for this plan (capped at the core count).
        device: "cpu", or "cuda" with a CUDA LibTorch.
        time_limit: seconds of wall clock for the whole planning; what the solver leaves goes to
            the search. auto's default: N/400 s within [0.2, 5] (none when improve_iterations
            bounds the search instead, which makes the plan the same on any machine).

    Returns:
        A Plan that has passed the independent verifier.

    Raises:
        InputError: bad arguments or an unservable scenario, with the CLI's one-line message.
    """
    return Planner(solver=solver, model=model, decode=decode, improve=improve, improve_iterations=improve_iterations,
                   device=device, threads=threads, time_limit=time_limit).plan(scenario, seed)


def verify(scenario, plan):
    """The verifier's verdict on `plan` (a Plan, a plan file's dict, or a plan file's path)."""
    if isinstance(plan, Plan):
        return _autowpt.verify(scenario, plan)
    if isinstance(plan, dict):
        return _autowpt._verify_text(scenario, _json.dumps(plan), "plan")
    path = _os.fspath(plan)
    with open(path, encoding="utf-8") as f:
        return _autowpt._verify_text(scenario, f.read(), path)


def load_plan(path, scenario):
    """A plan file of `scenario`, with the figures it states (verify() checks them)."""
    path = _os.fspath(path)
    with open(path, encoding="utf-8") as f:
        return _autowpt._load_plan(f.read(), path, scenario)


class Env:
    """B scenarios of equal N stepped together under the action mask of docs/system-model.md.

        env = autowpt.Env([s1, s2, ...])                      # fixed scenarios
        env = autowpt.Env(preset="paper", n=20, batch_size=64, seed=1)  # a fresh batch per reset()
        obs = env.reset()
        while not obs["done"].all():
            obs, reward, done = env.step(policy(obs))
        plans = env.plans()                                  # each passes autowpt.verify

    Node 0 is the depot, node i the IoTD i − 1. The observation is a dict of NumPy arrays:
    locs (B, N+1, 2) metres; depot (B, 2); node_features (B, N+1, 4): x, y normalised to the
    frame, D_i / C_max, e_i / E_max (these three views are read-only and shared with the
    environment); current_node (B,); storage_left, battery_left (B,) as shares of C_max and
    E_max; visited, action_mask (B, N+1) bool; done (B,) bool; i (B,) steps taken. The mask is
    the decoders' own rule (which the verifier accepts): an IoTD may be chosen iff the route so
    far, extended by it and closed at the depot, is within storage and battery; the depot whenever the UAV is away from it, or
    when nothing else may be chosen. The reward is 0 until a row's last step, then minus its
    plan's total energy in joules (as Plan.total_energy_j). torch.from_numpy shares the arrays.
    """

    def __init__(self, scenarios=None, *, preset="paper", n=20, batch_size=64, seed=1, **overrides):
        if scenarios is not None:
            self._env = _autowpt._Env(list(scenarios))
        else:
            self._env = _autowpt._Env(preset, n, batch_size, seed, _override_list(overrides))
        self._obs = None

    @property
    def batch_size(self):
        return self._env.batch_size

    @property
    def num_nodes(self):
        """N + 1 (the depot is node 0)."""
        return self._env.num_nodes

    @property
    def scenarios(self):
        return self._env.scenarios

    def reset(self, seed=None):
        """The first observation; with a generator spec, a fresh batch (seeds seed, seed + 1, …,
        continuing from the last batch's when no seed is given)."""
        return self._env.reset(seed)

    def step(self, actions):
        """Applies one node per row (rows that are done ignore theirs); returns (observation,
        reward, done). Raises InputError for a node the mask refuses."""
        return self._env.step(_np.asarray(actions))

    def plan(self, row):
        """Row `row`'s plan, once it is done."""
        return self._env.plan(row)

    def plans(self):
        """Every row's plan (all rows must be done)."""
        return [self._env.plan(b) for b in range(self.batch_size)]
