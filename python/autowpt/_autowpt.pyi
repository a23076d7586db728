# Type stubs of the native module autowpt._autowpt (python/native/*.cpp), for editors and type
# checkers. tests/python/test_autowpt.py checks that they name every public member the module
# has, and nothing it lacks.
import os
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, "os.PathLike[str]"]

class InputError(ValueError):
    """Bad input: one line naming the file, the field and the value (the CLI's exit code 2)."""

class Scenario:
    """A validated scenario (immutable; pickles and copies)."""
    @staticmethod
    def load(path: PathLike) -> Scenario:
        """A scenario file: scenario JSON, GeoJSON or CVRPLIB (by content and extension)."""
    @staticmethod
    def from_json(text: str, source: str = ...) -> Scenario: ...
    @staticmethod
    def from_dict(d: Dict[str, Any], source: str = ...) -> Scenario: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None:
        """Writes autowpt JSON with the CLI's output rules (never onto the file it was loaded from)."""
    @property
    def name(self) -> str: ...
    @property
    def n(self) -> int:
        """Number of IoTDs."""
    @property
    def ids(self) -> List[str]: ...
    @property
    def depot(self) -> Tuple[float, float]:
        """(x, y) of the data center, metres."""
    @property
    def scale_m(self) -> float:
        """S, the field's size that node features are normalised by."""
    @property
    def no_fly_zones(self) -> List[Dict[str, Any]]:
        """The no-fly zones: name, polygon ((K, 2) corners, metres) and holes (a list of such)."""
    @property
    def clearance_m(self) -> float:
        """The distance a UAV keeps from every no-fly zone, metres."""
    def distance(self, a: int, b: int) -> float:
        """The flown distance between nodes a and b (0 the depot, i + 1 IoTD i), round no-fly zones."""
    @property
    def battery_j(self) -> float:
        """E_max (inf: no limit)."""
    @property
    def storage_mb(self) -> float:
        """C_max, MB."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(N, 2) IoTD positions, metres in the scenario frame (a read-only view)."""
    @property
    def data_mb(self) -> npt.NDArray[np.float64]:
        """(N,) data each IoTD uploads, MB (a read-only view)."""
    def energy(self) -> Dict[str, Any]:
        """Per IoTD: ids, data_mb, t_wpt_s, t_collect_s, energy_j (as `autowpt energy`)."""

class Plan:
    """A plan and every figure of its plan file (immutable)."""
    @property
    def scenario(self) -> Scenario: ...
    @property
    def routes(self) -> List[List[int]]:
        """Per UAV, the IoTD indices (into Scenario.ids) in visiting order."""
    @property
    def route_ids(self) -> List[List[str]]:
        """Per UAV, the IoTD ids in visiting order."""
    @property
    def route_reports(self) -> List[Dict[str, Any]]:
        """Per UAV: iotds, ids, per-stop times and energies, distance_m, route_energy_j, data_mb,
        duration_s, and path: the flown (M, 2) polyline depot to depot, detours round no-fly zones included."""
    @property
    def uav_count(self) -> int: ...
    @property
    def total_energy_j(self) -> float: ...
    @property
    def flight_energy_j(self) -> float: ...
    @property
    def hover_energy_j(self) -> float: ...
    @property
    def total_distance_m(self) -> float: ...
    @property
    def compute_ms(self) -> float: ...
    @property
    def makespan_s(self) -> float: ...
    @property
    def time_limit_s(self) -> Optional[float]:
        """The planning's wall-clock limit, or None."""
    @property
    def interrupted(self) -> bool:
        """Whether Ctrl-C ended the search: the best plan found so far, verified."""
    @property
    def solver(self) -> str: ...
    @property
    def model(self) -> str: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike, allow_infeasible: bool = False) -> None:
        """The plan file (`plan -o`'s rules); a plan the verifier rejects raises unless allow_infeasible."""
    def map(self, path: PathLike) -> None:
        """Draws the plan (SVG or PNG, by the extension), as `plan --map`."""
    def timeline(self) -> Dict[str, Any]:
        """The mission timeline (`plan --timeline`) as arrays, one entry per stop."""

class Verification:
    """The verifier's verdict: ok, and the reasons when not."""
    @property
    def ok(self) -> bool: ...
    @property
    def violations(self) -> List[str]: ...
    @property
    def reason(self) -> str: ...
    def __bool__(self) -> bool: ...

class Planner:
    """A planner with its solver loaded once (a neural model is read here)."""
    def __init__(self, solver: str = "auto", model: Optional[str] = None, decode: str = "greedy",
                 improve: Optional[float] = None, improve_iterations: Optional[int] = None,
                 device: str = "cpu", threads: int = 1, time_limit: Optional[float] = None) -> None: ...
    @property
    def solver(self) -> str: ...
    @property
    def model(self) -> str: ...
    def plan(self, scenario: Scenario, seed: int = 1) -> Plan:
        """The verified plan of `scenario`."""

class _Env:
    def __init__(self, *args: Any, **kwargs: Any) -> None: ...
    def reset(self, seed: Optional[int] = None) -> Dict[str, npt.NDArray[Any]]: ...
    def step(self, actions: npt.NDArray[np.int64]) -> Tuple[Dict[str, npt.NDArray[Any]], npt.NDArray[np.float64], npt.NDArray[np.bool_]]: ...
    @property
    def batch_size(self) -> int: ...
    @property
    def num_nodes(self) -> int: ...
    @property
    def scenarios(self) -> List[Scenario]: ...
    @property
    def all_done(self) -> bool: ...
    def plan(self, row: int) -> Plan: ...

def evaluate(scenario: Scenario, routes: List[List[int]], solver: str = "custom") -> Plan:
    """A Plan of your own routes (IoTD indices per UAV) with every figure computed."""
def verify(scenario: Scenario, plan: Plan) -> Verification:
    """The independent verifier (`autowpt verify`)."""
def override_keys() -> List[str]:
    """The keys generate() takes (those of `autowpt generate --set`)."""
def preset_names() -> List[str]: ...
def _generate(preset: str, n: Optional[int], seed: int, overrides: List[str]) -> Scenario: ...
def _load_plan(text: str, source: str, scenario: Scenario) -> Plan: ...
def _verify_text(scenario: Scenario, text: str, source: str) -> Verification: ...
