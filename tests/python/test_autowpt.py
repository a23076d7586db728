"""The Python package against the CLI and the verifier (run by ctest: `make test`)."""

import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import autowpt

ROOT = os.environ.get("AUTOWPT_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("AUTOWPT_BINARY", os.path.join(ROOT, "build", "src", "cli", "autowpt"))


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def scenario():
    return autowpt.generate("paper", n=60, seed=11)


def test_the_package_says_the_version_the_cli_says():
    assert cli("--version").stdout.strip().endswith(autowpt.__version__)


def test_scenario_round_trips_through_dict_and_file(scenario, tmp_path):
    again = autowpt.Scenario.from_dict(scenario.to_dict())
    assert again.to_json() == scenario.to_json()
    path = tmp_path / "s.json"
    scenario.save(str(path))
    loaded = autowpt.Scenario.load(str(path))
    assert loaded.to_json() == scenario.to_json()
    assert loaded.ids == scenario.ids
    np.testing.assert_array_equal(loaded.positions, scenario.positions)


GEOJSON = """{"type": "FeatureCollection", "name": "yuelu-test", "features": [
  {"type": "Feature", "geometry": {"type": "Point", "coordinates": [112.936, 28.185]}, "properties": {"depot": true}},
  {"type": "Feature", "geometry": {"type": "Point", "coordinates": [112.936, 28.186]}, "properties": {"id": "aq-1", "data_mb": 12.5}},
  {"type": "Feature", "geometry": {"type": "Point", "coordinates": [112.937, 28.185]}, "properties": {"id": "aq-2", "data_mb": 30}}
]}"""


def test_scenarios_load_from_geojson_and_cvrplib(tmp_path):
    path = tmp_path / "field.geojson"
    path.write_text(GEOJSON)
    s = autowpt.Scenario.load(str(path))
    assert s.ids == ["aq-1", "aq-2"] and list(s.data_mb) == [12.5, 30.0]
    assert autowpt.verify(s, autowpt.plan(s, solver="savings")).ok
    assert autowpt.Scenario.from_json(GEOJSON, "field.geojson").to_json() == s.to_json()
    vrp = os.path.join(ROOT, "bench", "data", "cvrplib", "X-n101-k25.vrp")
    x = autowpt.Scenario.load(vrp)
    assert x.n == 100 and x.battery_j == float("inf")
    r = cli("plan", vrp, "--solver", "savings", "-o", str(tmp_path / "x.json"))
    assert r.returncode == 0, r.stderr
    mine = autowpt.plan(x, solver="savings")
    assert mine.total_energy_j == json.loads((tmp_path / "x.json").read_text())["total_energy_j"]


def test_scenario_arrays_hold_the_file_values_as_read_only_copies(scenario):
    d = scenario.to_dict()
    positions, data = scenario.positions, scenario.data_mb
    assert positions.shape == (60, 2) and data.shape == (60,)
    assert not positions.flags.writeable and not data.flags.writeable
    for k, iotd in enumerate(d["iotds"]):
        assert positions[k, 0] == iotd["x_m"] and positions[k, 1] == iotd["y_m"]
        assert data[k] == iotd["data_mb"]


def test_energy_equals_the_cli_energy_table(scenario, tmp_path):
    path = tmp_path / "s.json"
    scenario.save(str(path))
    rows = cli("energy", str(path)).stdout.strip().splitlines()[1:]
    e = scenario.energy()
    assert len(rows) == scenario.n
    for k, row in enumerate(rows):
        _, _, wpt, collect, energy = row.split(",")
        assert float(wpt) == pytest.approx(e["t_wpt_s"][k], rel=1e-8)
        assert float(collect) == pytest.approx(e["t_collect_s"][k], rel=1e-8)
        assert float(energy) == pytest.approx(e["energy_j"][k], rel=1e-8)


def test_generate_takes_the_set_keys(tmp_path):
    a = autowpt.generate("paper", n=30, seed=3, **{"uav.battery_mah": 1900, "data_mb_max": 1.0})
    b = autowpt.generate("paper", n=30, seed=3, battery_mah=1900, data_mb_max=1.0)
    assert a.to_json() == b.to_json()
    out = tmp_path / "g.json"
    assert cli("generate", "--preset", "paper", "--n", "30", "--seed", "3", "--set", "uav.battery_mah=1900",
               "--set", "data_mb_max=1.0", "-o", str(out)).returncode == 0
    assert autowpt.Scenario.load(str(out)).to_json() == a.to_json()
    assert a.data_mb.max() <= 1.0
    x = autowpt.generate("cvrp-x", n=50, seed=2, demand="quadrant", route_size=6)
    assert "demand_quadrant" in x.name and x.battery_j == float("inf")
    assert x.to_json() == autowpt.generate("cvrp-x", n=50, seed=2, **{"cvrp.demand": "quadrant", "cvrp.route_size": 6}).to_json()


CASES = [
    ("nearest", {}),
    ("savings", {}),
    ("savings", {"improve_iterations": 200}),
    ("atom", {}),
    ("atom", {"decode": "aug+multistart:4"}),
    ("atom", {"improve_iterations": 50}),
]


@pytest.mark.parametrize("solver,options", CASES)
def test_plan_equals_the_cli_plan_for_the_same_seed(scenario, tmp_path, solver, options):
    path, out = tmp_path / "s.json", tmp_path / "p.json"
    scenario.save(str(path))
    args = ["plan", str(path), "--solver", solver, "--seed", "5", "-o", str(out)]
    if "improve_iterations" in options:
        args += ["--improve-iterations", str(options["improve_iterations"])]
    if "decode" in options:
        args += ["--decode", options["decode"]]
    if solver == "atom":
        args += ["--threads", "1"]
    r = cli(*args)
    assert r.returncode == 0, r.stderr
    mine = autowpt.plan(scenario, solver=solver, seed=5, **options)
    theirs = json.loads(out.read_text())
    assert mine.route_ids == [[stop["id"] for stop in route["stops"]] for route in theirs["routes"]]
    assert mine.total_energy_j == pytest.approx(theirs["total_energy_j"], rel=1e-12)
    assert autowpt.verify(scenario, mine).ok
    # The plan file round trip: what Python writes, the CLI verifies.
    mine.save(str(tmp_path / "mine.json"))
    assert cli("verify", str(path), str(tmp_path / "mine.json")).returncode == 0
    assert autowpt.verify(scenario, str(tmp_path / "mine.json")).ok
    assert autowpt.load_plan(str(tmp_path / "mine.json"), scenario).to_json() == mine.to_json()


@pytest.mark.parametrize("designer", ["pn", "gnn", "gpn"])
def test_untrained_designers_plan_as_the_cli_does(scenario, tmp_path, designer):
    config, model = tmp_path / "c.json", tmp_path / "m.pt"
    config.write_text(json.dumps({"designer": designer, "embedding_dim": 16, "heads": 2, "ff_dim": 32, "lstm_hidden": 16}))
    assert cli("model", "init", "--config", str(config), "--seed", "3", "-o", str(model)).returncode == 0
    path, out = tmp_path / "s.json", tmp_path / "p.json"
    scenario.save(str(path))
    for decode in ("greedy", "sample:8"):
        r = cli("plan", str(path), "--solver", designer, "--model", str(model), "--decode", decode, "--seed", "9",
                "--threads", "1", "-o", str(out))
        assert r.returncode == 0, r.stderr
        mine = autowpt.plan(scenario, solver=designer, model=str(model), decode=decode, seed=9)
        theirs = json.loads(out.read_text())
        assert mine.route_ids == [[stop["id"] for stop in route["stops"]] for route in theirs["routes"]]
    with pytest.raises(autowpt.InputError, match="is a " + designer + " model"):
        autowpt.Planner(solver="atom", model=str(model))


def test_plan_reports_every_figure(scenario):
    p = autowpt.plan(scenario, solver="savings")
    reports = p.route_reports
    assert len(reports) == p.uav_count == len(p.routes)
    assert sum(r["route_energy_j"] for r in reports) == pytest.approx(p.total_energy_j, rel=1e-12)
    assert p.flight_energy_j + p.hover_energy_j == pytest.approx(p.total_energy_j, rel=1e-12)
    assert sorted(i for route in p.routes for i in route) == list(range(scenario.n))
    t = p.timeline()
    assert len(t["iotd"]) == scenario.n and len(t["return_s"]) == p.uav_count
    assert np.all(t["departure_s"] > t["arrival_s"])
    assert max(t["return_s"]) == pytest.approx(p.makespan_s)


def test_map_draws_svg_and_png(scenario, tmp_path):
    p = autowpt.plan(scenario, solver="nearest")
    p.map(str(tmp_path / "m.svg"))
    p.map(str(tmp_path / "m.png"))
    assert (tmp_path / "m.svg").read_text().startswith("<?xml")
    assert (tmp_path / "m.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(autowpt.InputError, match="--map"):
        p.map(str(tmp_path / "m.jpg"))


def test_verify_rejects_a_broken_plan_with_the_reason(scenario):
    p = autowpt.plan(scenario, solver="savings")
    d = p.to_dict()
    d["total_energy_j"] += 1.0  # a figure the plan states wrongly
    v = autowpt.verify(scenario, d)
    assert not v.ok and "total_energy_j" in v.reason
    missing = autowpt.evaluate(scenario, [r[1:] if k == 0 else r for k, r in enumerate(p.routes)])
    v = autowpt.verify(scenario, missing)
    assert not v.ok and "is not served by any UAV" in v.reason
    overfull = autowpt.evaluate(scenario, [list(range(scenario.n))])
    v = autowpt.verify(scenario, overfull)
    assert not v and ("storage" in v.reason or "battery" in v.reason)


def test_bad_input_raises_input_error_with_the_cli_message(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "area": {"width_m": 100, "height_m": 100}, "depot": {"x_m": 0, "y_m": 0},'
                   ' "uav": {"speed_mps": -3}, "iotds": []}')
    with pytest.raises(autowpt.InputError) as e:
        autowpt.Scenario.load(str(bad))
    r = cli("plan", str(bad))
    assert r.returncode == 2
    assert str(e.value) == r.stderr.strip()
    with pytest.raises(autowpt.InputError) as e:
        autowpt.Planner(solver="tsp")
    assert str(e.value) == cli("plan", str(ROOT + "/examples/paper-500.json"), "--solver", "tsp").stderr.strip()
    with pytest.raises(autowpt.InputError, match="decode"):
        autowpt.Planner(solver="atom", decode="beam:3")
    with pytest.raises(autowpt.InputError, match="classical"):
        autowpt.Planner(solver="savings", decode="aug")
    with pytest.raises(ValueError):  # InputError is a ValueError
        autowpt.generate("moon")


def test_two_threads_plan_at_once_with_one_planner():
    planner = autowpt.Planner(solver="atom")
    scenarios = [autowpt.generate("paper", n=80, seed=s) for s in range(4)]
    alone = [planner.plan(s).route_ids for s in scenarios]
    results = [None] * 4

    def work(k):
        results[k] = planner.plan(scenarios[k]).route_ids

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == alone


def test_planning_releases_the_gil():
    # While one thread plans (savings + search on N = 2000, a second or two), Python runs on in
    # this one: with the GIL held through the call, no sample of this loop would fall inside it.
    big = autowpt.generate("paper", n=2000, seed=1)
    planner = autowpt.Planner(solver="savings", improve_iterations=200)
    span = []

    def work():
        span.append(time.perf_counter())
        planner.plan(big)
        span.append(time.perf_counter())

    worker = threading.Thread(target=work)
    samples, k = [], 0
    worker.start()
    while worker.is_alive():
        k += 1
        if k % 1000 == 0:
            samples.append(time.perf_counter())
    worker.join()
    start, end = span
    middle = [t for t in samples if start + 0.25 * (end - start) < t < end - 0.25 * (end - start)]
    assert len(middle) > 10


def random_rollout(env, rng):
    obs = env.reset()
    reward_sum = np.zeros(env.batch_size)
    steps = 0
    while not obs["done"].all():
        mask = obs["action_mask"]
        actions = np.array([rng.choice(np.flatnonzero(row)) for row in mask])
        obs, reward, done = env.step(actions)
        reward_sum += reward
        steps += 1
        assert steps < 10 * env.num_nodes
    return obs, reward_sum


def test_a_random_policy_gives_verified_plans_whose_reward_is_minus_their_energy():
    rng = np.random.default_rng(4)
    env = autowpt.Env(preset="paper", n=25, batch_size=8, seed=100)
    for _ in range(2):
        obs, rewards = random_rollout(env, rng)
        for b, p in enumerate(env.plans()):
            assert autowpt.verify(env.scenarios[b], p).ok
            assert rewards[b] == -p.total_energy_j
            assert sorted(i for r in p.routes for i in r) == list(range(25))


def test_env_on_cvrp_scenarios_without_a_battery_limit():
    # Rounded distances and no battery: the mask is storage alone, the battery share stays 1.
    rng = np.random.default_rng(2)
    env = autowpt.Env([autowpt.generate("cvrp-x", n=30, seed=s, route_size=4) for s in range(4)])
    obs, rewards = random_rollout(env, rng)
    assert (obs["battery_left"] == 1).all()
    assert (env.reset()["node_features"][:, :, 3] == 0).all()
    obs, rewards = random_rollout(env, rng)
    for b, p in enumerate(env.plans()):
        assert autowpt.verify(env.scenarios[b], p).ok
        assert rewards[b] == -p.total_energy_j


def test_the_mask_refuses_exactly_what_the_verifier_would():
    # Tight storage and battery, so both refuse often.
    scenarios = [autowpt.generate("paper", n=12, seed=s, storage_mb=3, battery_mah=200, width_m=200, height_m=200)
                 for s in range(3)]
    expect_mask_is_the_verifier(scenarios, seed=9)


def walled(seed):
    """A tight 200 m field with a wall across its middle (2 m clearance), IoTDs near it dropped."""
    d = autowpt.generate("paper", n=14, seed=seed, storage_mb=3, battery_mah=200, width_m=200, height_m=200).to_dict()
    d["clearance_m"] = 2
    d["no_fly_zones"] = [{"name": "wall", "polygon": [[80, 20], [120, 20], [120, 180], [80, 180]]}]
    d["iotds"] = [i for i in d["iotds"] if not (76 <= i["x_m"] <= 124 and 16 <= i["y_m"] <= 184)][:10]  # one N for Env
    return autowpt.Scenario.from_dict(d)


def test_no_fly_zones_reach_scenarios_plans_and_the_env_mask():
    s = walled(3)
    assert s.clearance_m == 2 and [z["name"] for z in s.no_fly_zones] == ["wall"]
    assert s.no_fly_zones[0]["polygon"].shape == (4, 2)
    # Flown distances go round the wall: never shorter than straight, longer for some pairs.
    nodes = np.vstack([s.depot, s.positions])
    longer = 0
    for a in range(len(nodes)):
        for b in range(len(nodes)):
            straight = float(np.hypot(*(nodes[a] - nodes[b])))
            assert s.distance(a, b) >= straight - 1e-9
            longer += s.distance(a, b) > straight + 1e-6
    assert longer > 0
    p = autowpt.plan(s, solver="savings")
    assert autowpt.verify(s, p).ok
    for report in p.route_reports:
        path = report["path"]
        assert (path[0] == s.depot).all() and (path[-1] == s.depot).all()
        assert np.isclose(np.hypot(*np.diff(path, axis=0).T).sum(), report["distance_m"])
        # No segment crosses the wall's middle (x 80…120 between y 20 and 180).
        for (x0, y0), (x1, y1) in zip(path[:-1], path[1:]):
            for t in np.linspace(0, 1, 200):
                x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
                assert not (79 < x < 121 and 19 < y < 181)
    expect_mask_is_the_verifier([walled(k) for k in (3, 4, 5)], seed=10)


def expect_mask_is_the_verifier(scenarios, seed):
    rng = np.random.default_rng(seed)
    env = autowpt.Env(scenarios)
    obs = env.reset()
    routes = [[[]] for _ in scenarios]
    checked = refused = 0
    while not obs["done"].all():
        for b, s in enumerate(scenarios):
            if obs["done"][b]:
                continue
            served = {i for r in routes[b] for i in r}
            for node in range(1, env.num_nodes):
                i = node - 1
                if i in served:
                    assert not obs["action_mask"][b, node]
                    continue
                # The open route extended by i; every other unserved IoTD alone on its UAV.
                plan = [r for r in routes[b][:-1] if r] + [routes[b][-1] + [i]]
                plan += [[j] for j in range(s.n) if j not in served and j != i]
                verdict = autowpt.verify(s, autowpt.evaluate(s, plan)).ok
                assert bool(obs["action_mask"][b, node]) == verdict, (b, node)
                checked += 1
                refused += not verdict
        actions = np.array([rng.choice(np.flatnonzero(row)) for row in obs["action_mask"]])
        for b, a in enumerate(actions):
            if obs["done"][b]:
                continue
            if a == 0:
                routes[b].append([])
            else:
                routes[b][-1].append(a - 1)
        obs, _, _ = env.step(actions)
    assert checked > 100 and refused > 20


def test_env_observation_and_bad_actions():
    s = [autowpt.generate("paper", n=10, seed=k) for k in range(2)]
    env = autowpt.Env(s)
    obs = env.reset()
    assert obs["locs"].shape == (2, 11, 2) and obs["node_features"].shape == (2, 11, 4)
    np.testing.assert_array_equal(obs["locs"][:, 1:], np.stack([x.positions for x in s]))
    np.testing.assert_array_equal(obs["depot"], obs["locs"][:, 0])
    assert not obs["action_mask"][:, 0].any()  # at the depot with work to do
    assert (obs["storage_left"] == 1).all() and (obs["current_node"] == 0).all()
    with pytest.raises(autowpt.InputError, match="refused by the action mask"):
        env.step([0, 1])
    with pytest.raises(autowpt.InputError, match="not a node"):
        env.step([1, 11])
    obs, reward, done = env.step([3, 4])
    assert list(obs["current_node"]) == [3, 4] and obs["visited"][0, 3] and not done.any()
    assert obs["storage_left"][0] == pytest.approx(1 - s[0].data_mb[2] / s[0].storage_mb)
    with pytest.raises(autowpt.InputError, match="one N"):
        autowpt.Env([s[0], autowpt.generate("paper", n=11)])
    with pytest.raises(autowpt.InputError, match="not done"):
        env.plan(0)


def test_env_arrays_share_memory_with_torch():
    torch = pytest.importorskip("torch")
    env = autowpt.Env(preset="paper", n=10, batch_size=4, seed=1)
    obs = env.reset()
    features = torch.from_numpy(obs["node_features"].copy())
    assert features.shape == (4, 11, 4)
    mask = torch.from_numpy(obs["action_mask"])
    assert mask.dtype == torch.bool and mask.data_ptr() == obs["action_mask"].ctypes.data


@pytest.mark.parametrize("example", ["quickstart.py", "train_policy.py"])
def test_examples_run_in_their_short_mode(example, tmp_path):
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python", example), "--short", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "verified" in r.stdout


def test_the_type_stubs_name_every_member_of_the_native_module():
    import ast
    import inspect
    from autowpt import _autowpt
    with open(os.path.join(ROOT, "python", "autowpt", "_autowpt.pyi")) as f:
        stub = ast.parse(f.read())
    declared = {}
    for node in stub.body:
        if isinstance(node, ast.ClassDef):
            declared[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            declared[node.name] = None
        elif isinstance(node, ast.AnnAssign):
            declared[node.target.id] = None
    public = {name for name in dir(_autowpt) if not (name.startswith("__") and name != "__version__")}
    assert public == set(declared), (sorted(public - set(declared)), sorted(set(declared) - public))
    for name, members in declared.items():
        obj = getattr(_autowpt, name)
        if members is None or not inspect.isclass(obj) or issubclass(obj, Exception):
            continue
        own = {k for k in vars(obj) if not k.startswith("__")}
        stubbed = {k for k in members if not k.startswith("__")}
        assert own == stubbed, (name, sorted(own - stubbed), sorted(stubbed - own))


def test_help_of_plan_lists_its_arguments():
    doc = autowpt.plan.__doc__
    for argument in ("scenario", "solver", "improve", "improve_iterations", "seed", "model", "decode", "threads", "device",
                     "time_limit"):
        assert f"    {argument}:" in doc, argument


def test_the_package_version_is_the_projects():
    import re
    with open(os.path.join(ROOT, "pyproject.toml")) as f:
        packaged = re.search(r'^version = "([^"]+)"', f.read(), re.M).group(1)
    with open(os.path.join(ROOT, "CMakeLists.txt")) as f:
        built = re.search(r"project\(autowpt VERSION ([0-9.]+)", f.read()).group(1)
    assert packaged == built == autowpt.__version__


def test_ctrl_c_during_a_plan_returns_the_best_verified_plan_so_far():
    import signal
    import threading
    import time
    s = autowpt.generate("paper", n=800, seed=2)
    # Ctrl-C as an interactive Python has it (a test runner may start us with SIGINT ignored).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
        start = time.monotonic()
        timer.start()
        p = autowpt.plan(s, time_limit=60)
        took = time.monotonic() - start
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert p.interrupted and p.time_limit_s == 60
    assert autowpt.verify(s, p).ok
    assert took < 30, took  # it stopped, long before its minute
    # Without a signal, a plan is not marked.
    q = autowpt.plan(autowpt.generate("paper", n=30, seed=2), time_limit=0.2)
    assert not q.interrupted and q.time_limit_s == 0.2


# What a new user's third day broke (each failed before its fix).

def test_an_in_place_torch_op_on_a_scenario_array_never_changes_the_scenario():
    torch = pytest.importorskip("torch")
    s = autowpt.generate("paper", n=30, seed=5)
    before = autowpt.plan(s, solver="nearest")
    import warnings
    with warnings.catch_warnings():  # torch says the array is not writable, and writes anyway
        warnings.simplefilter("ignore")
        torch.from_numpy(s.positions).mul_(3.0)
        torch.from_numpy(s.energy()["energy_j"]).zero_()
    after = autowpt.plan(s, solver="nearest")
    assert autowpt.verify(s, after).ok
    assert after.total_energy_j == before.total_energy_j
    np.testing.assert_array_equal(s.positions, autowpt.generate("paper", n=30, seed=5).positions)


def test_save_and_map_follow_the_cli_output_rules(tmp_path):
    path = tmp_path / "s.json"
    autowpt.generate("paper", n=20, seed=3).save(path)  # a pathlib.Path is a path
    s = autowpt.Scenario.load(path)
    original = path.read_text()
    p = autowpt.plan(s, solver="nearest")
    link = tmp_path / "link.json"
    os.symlink(path, link)
    for target in (path, str(path), link, tmp_path / "." / "s.json"):
        with pytest.raises(autowpt.InputError, match="cannot replace an input"):
            p.save(target)
        with pytest.raises(autowpt.InputError, match="cannot replace an input"):
            s.save(target)
    with pytest.raises(autowpt.InputError):
        p.map(tmp_path / "s.json")  # not .svg/.png, and the input besides
    assert path.read_text() == original
    p.save(tmp_path / "p.json")
    again = autowpt.load_plan(tmp_path / "p.json", s)
    with pytest.raises(autowpt.InputError, match="cannot replace an input"):
        again.save(tmp_path / "p.json")  # the plan file it was read from
    p.map(tmp_path / "m.svg")
    p.map("/dev/null")  # /dev/null takes any output
    assert (tmp_path / "m.svg").read_text().startswith("<?xml")


def test_an_infeasible_evaluate_plan_is_refused_by_save(tmp_path):
    s = autowpt.generate("paper", n=80, seed=2, battery_mah=1000)
    one = autowpt.evaluate(s, [list(range(s.n))])
    assert not autowpt.verify(s, one).ok
    with pytest.raises(autowpt.InputError, match="fails the verifier"):
        one.save(tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()
    one.save(tmp_path / "bad.json", allow_infeasible=True)
    assert not autowpt.verify(s, tmp_path / "bad.json").ok


def test_env_step_takes_integer_node_numbers_only():
    env = autowpt.Env([autowpt.generate("paper", n=10, seed=k) for k in range(3)])
    first = env.reset()
    for bad in ([2.9, 3.99, 4.5], [True, False, True], ["2", "3", "4"], np.array([2.0, 3.0, 4.0])):
        with pytest.raises(autowpt.InputError, match="integer node numbers"):
            env.step(bad)
    obs, _, _ = env.step(np.array([2, 3, 4], dtype=np.int32))  # nothing moved before: this is the first step
    assert list(obs["current_node"]) == [2, 3, 4] and (obs["i"] == 1).all()
    assert (first["i"] == 0).all()


def test_env_first_reset_gives_the_batch_of_its_seed():
    env = autowpt.Env(preset="paper", n=8, batch_size=2, seed=1)
    obs = env.reset()
    expected = np.stack([autowpt.generate("paper", n=8, seed=k).positions for k in (1, 2)])
    np.testing.assert_array_equal(obs["locs"][:, 1:], expected)
    np.testing.assert_array_equal(env.reset(seed=1)["locs"], obs["locs"])
    nxt = env.reset()  # continues: seeds 3, 4
    np.testing.assert_array_equal(nxt["locs"][:, 1:], np.stack([autowpt.generate("paper", n=8, seed=k).positions for k in (3, 4)]))


def test_one_limit_of_n_everywhere_and_no_allocation_for_a_huge_env():
    for n in (10**9, 3_000_000):
        with pytest.raises(autowpt.InputError, match="at most 1000000"):
            autowpt.generate("paper", n=n)
    with pytest.raises(autowpt.InputError, match="batch_size"):
        autowpt.Env(preset="paper", n=20, batch_size=10**8)
    assert cli("generate", "--n", "1000001").returncode == 2


def test_battery_none_means_no_battery_limit():
    s = autowpt.generate("paper", n=5, battery_mah=None)
    assert s.battery_j == float("inf")
    assert s.to_dict()["uav"]["battery_mah"] is None


def test_scenarios_and_plans_pickle_and_copy():
    import copy
    import pickle
    s = autowpt.generate("paper", n=25, seed=9)
    p = autowpt.plan(s, solver="savings")
    s2 = pickle.loads(pickle.dumps(s))
    assert s2.to_json() == s.to_json()
    assert autowpt.plan(s2, solver="savings").total_energy_j == p.total_energy_j
    p2 = pickle.loads(pickle.dumps(p))
    assert p2.to_json() == p.to_json() and autowpt.verify(p2.scenario, p2).ok
    assert copy.copy(s) is s and copy.deepcopy(s) is s  # immutable
    assert copy.deepcopy(p).to_json() == p.to_json() and copy.copy(p).routes == p.routes
    import multiprocessing
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        assert pool.apply(_energy_of, (s,)) == p.total_energy_j


def _energy_of(s):
    return autowpt.plan(s, solver="savings").total_energy_j


def test_paths_and_non_finite_fields_are_named():
    import pathlib
    s = autowpt.generate("paper", n=5)
    d = s.to_dict()
    d["uav"]["speed_mps"] = float("nan")
    with pytest.raises(autowpt.InputError, match=r"uav\.speed_mps: must be a finite number"):
        autowpt.Scenario.from_dict(d)
    d = s.to_dict()
    d["iotds"][3]["data_mb"] = float("inf")
    with pytest.raises(autowpt.InputError, match=r"iotds\[3\]\.data_mb"):
        autowpt.Scenario.from_dict(d)
    assert autowpt.Scenario.load(pathlib.Path(ROOT) / "examples" / "paper-500.json").n == 500


def test_planner_threads_are_checked_and_capped_as_the_cli_caps_them():
    for bad in (-1, 257, 10**6):
        with pytest.raises(autowpt.InputError, match="threads"):
            autowpt.Planner(solver="nearest", threads=bad)
    cores = os.cpu_count()
    if cores < 256:
        with pytest.warns(RuntimeWarning, match=f"this machine has {cores} cores; using {cores}"):
            planner = autowpt.Planner(solver="nearest", threads=cores + 1)
        assert autowpt.verify(autowpt.generate("paper", n=10), planner.plan(autowpt.generate("paper", n=10))).ok


def _plan_with_ctrl_c_after(planner, scenario, seconds):
    """planner.plan(scenario) with a SIGINT after `seconds`, as Ctrl-C in an interactive Python
    (a test runner may start us with SIGINT ignored); the plan and how long it took."""
    import signal
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
        start = time.monotonic()
        timer.start()
        p = planner.plan(scenario)
        took = time.monotonic() - start
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    return p, took


def test_ctrl_c_during_a_long_neural_decode_ends_its_resolve_and_returns_a_verified_plan():
    s = autowpt.generate("paper", n=300, seed=4)
    # sampling: every group may change again, so the resolve would run its whole two minutes
    p, took = _plan_with_ctrl_c_after(autowpt.Planner(solver="atom", decode="sample:2+resolve:120s"), s, 1.5)
    assert p.interrupted
    assert autowpt.verify(s, p).ok
    assert took < 60, took  # not its two minutes of resolving


def test_ctrl_c_during_a_long_multistart_decode_ends_it_between_passes():
    s = autowpt.generate("paper", n=2000, seed=4)
    # 64 passes of about 0.5 s each here
    p, took = _plan_with_ctrl_c_after(autowpt.Planner(solver="atom", decode="multistart:64"), s, 1.5)
    assert p.interrupted
    assert autowpt.verify(s, p).ok
    assert took < 20, took  # not its 64 passes
