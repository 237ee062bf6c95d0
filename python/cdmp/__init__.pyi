# Type stub of the package cdmp (the extension cdmp._cdmp re-exported), for editors and checkers.
# Arrays are float64; shapes are written beside each name. Quaternions are (w, x, y, z) unless
# quat_order="xyzw".
import os
from typing import Literal, Sequence, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]
Path = Union[str, bytes, os.PathLike[str], os.PathLike[bytes]]
QuatOrder = Literal["wxyz", "xyzw"]
Integrator = Literal["euler", "rk4"]
Method = Literal["paper", "naive"]
LocalModel = Literal["constant", "linear", "gpr"]
Mean = Literal["karcher", "median"]
Align = Literal["none", "dtw"]
LooStart = Literal["generalized", "recorded"]

class Error(Exception): ...
class DataError(Error, ValueError): ...
class UsageError(Error, ValueError): ...
class NumericalError(Error, ValueError, ArithmeticError): ...
class IoError(Error, OSError): ...

def qlog(q: ArrayLike, quat_order: QuatOrder = "wxyz") -> Array: ...
def qexp(v: ArrayLike, quat_order: QuatOrder = "wxyz") -> Array: ...
def qconj(q: ArrayLike, quat_order: QuatOrder = "wxyz") -> Array: ...
def qmul(q1: ArrayLike, q2: ArrayLike, quat_order: QuatOrder = "wxyz") -> Array: ...
def distance(q1: ArrayLike, q2: ArrayLike, quat_order: QuatOrder = "wxyz") -> float | Array: ...
def slerp(q0: ArrayLike, q1: ArrayLike, t: ArrayLike, quat_order: QuatOrder = "wxyz") -> Array: ...

class Trajectory:
    def __init__(
        self,
        t: ArrayLike,  # (T,)
        p: ArrayLike,  # (T, 3)
        q: ArrayLike,  # (T, 4)
        *,
        v: ArrayLike | None = None,  # (T, 3)
        a: ArrayLike | None = None,  # (T, 3)
        omega_world: ArrayLike | None = None,  # (T, 3)
        domega_world: ArrayLike | None = None,  # (T, 3)
        name: str = "",
        query: ArrayLike | None = None,  # (D,)
        quat_order: QuatOrder = "wxyz",
        norm_tolerance: float = 0.01,
        check_time_unit: bool = True,
    ) -> None: ...
    @property
    def t(self) -> Array: ...  # (T,)
    @property
    def p(self) -> Array: ...  # (T, 3)
    @property
    def q(self) -> Array: ...  # (T, 4) w, x, y, z
    def quaternions(self, quat_order: QuatOrder = "wxyz") -> Array: ...
    @property
    def v(self) -> Array | None: ...
    @property
    def a(self) -> Array | None: ...
    @property
    def omega_world(self) -> Array | None: ...
    @property
    def domega_world(self) -> Array | None: ...
    name: str
    query: Array  # (D,); assign any array-like
    @property
    def duration(self) -> float: ...
    def __len__(self) -> int: ...

def read(
    path: Path,
    *,
    quat_order: QuatOrder | None = None,
    norm_tolerance: float = 0.01,
    time_unit: Literal["s", "ms", "us", "ns"] | None = None,
    rate: float | None = None,
    columns: str | None = None,
    ignore_columns: str | None = None,
    input_layout: str = "auto",
    topic: str = "",
) -> list[Trajectory]: ...
def write(
    path: Path,
    trajectories: Sequence[Trajectory],
    *,
    format: Literal["auto", "csv", "hdf5"] = "auto",
    derivatives: bool = True,
    provenance: Sequence[str] = (),
) -> None: ...

class CartesianDmp:
    name: str
    @property
    def query(self) -> Array: ...
    @property
    def formulation(self) -> str: ...
    @property
    def alpha_z(self) -> float: ...
    @property
    def beta_z(self) -> float: ...
    @property
    def alpha_x(self) -> float: ...
    @property
    def n_basis(self) -> int: ...
    @property
    def centers(self) -> Array: ...  # (N,)
    @property
    def widths(self) -> Array: ...  # (N,)
    @property
    def tau(self) -> float: ...
    @property
    def start_position(self) -> Array: ...  # (3,)
    @property
    def start_velocity(self) -> Array: ...  # (3,)
    @property
    def goal_position(self) -> Array: ...  # (3,)
    @property
    def start_orientation(self) -> Array: ...  # (4,) w, x, y, z
    @property
    def start_omega_world(self) -> Array: ...  # (3,)
    @property
    def goal_orientation(self) -> Array: ...  # (4,) w, x, y, z
    @property
    def weights_p(self) -> Array: ...  # (N, 3)
    @property
    def weights_o(self) -> Array: ...  # (N, 3)
    def start_orientation_in(self, quat_order: QuatOrder) -> Array: ...  # (4,)
    def goal_orientation_in(self, quat_order: QuatOrder) -> Array: ...  # (4,)
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str, name: str | None = None) -> CartesianDmp: ...
    def rollout(
        self,
        dt: float = 0.001,
        *,
        integrator: Integrator = "euler",
        duration: float | None = None,
        until_converged: bool = False,
        goal_position: ArrayLike | None = None,
        goal_orientation: ArrayLike | None = None,
        start_position: ArrayLike | None = None,
        start_orientation: ArrayLike | None = None,
        tau: float | None = None,
        quat_order: QuatOrder = "wxyz",
    ) -> Trajectory: ...

def fit(
    trajectory: Trajectory,
    *,
    basis: int | Literal["auto"] = "auto",
    alpha_z: float = 48.0,
    beta_z: float | None = None,
    alpha_x: float = 2.0,
    ridge: float = 0.0,
    smooth: float | Literal["auto"] = "auto",
    smooth_degree: int = 2,
    recorded_derivatives: bool = True,
    fit_tolerance: tuple[float, float] | None = None,
    formulation: Literal["ude2014-quaternion", "koutras2019"] = "ude2014-quaternion",
    position_scale: float = 1.0,
) -> CartesianDmp: ...
def dmps_to_json(dmps: Sequence[CartesianDmp]) -> str: ...
def dmps_from_json(text: str) -> list[CartesianDmp]: ...
def read_dmps(path: Path) -> list[CartesianDmp]: ...
def write_dmps(path: Path, dmps: Sequence[CartesianDmp]) -> None: ...

class Runner:
    def __init__(self, dmp: CartesianDmp, integrator: Integrator = "euler") -> None: ...
    def step(self, dt: float) -> None: ...
    def reset(self) -> None: ...
    def set_goal(
        self,
        *,
        position: ArrayLike | None = None,
        orientation: ArrayLike | None = None,
        quat_order: QuatOrder = "wxyz",
    ) -> None: ...
    @property
    def t(self) -> float: ...
    @property
    def x(self) -> float: ...
    @property
    def position(self) -> Array: ...
    @property
    def velocity(self) -> Array: ...
    @property
    def orientation(self) -> Array: ...
    @property
    def omega_world(self) -> Array: ...
    @property
    def acceleration(self) -> Array: ...
    @property
    def domega_world(self) -> Array: ...
    @property
    def goal_position(self) -> Array: ...
    @property
    def goal_orientation(self) -> Array: ...
    @property
    def dmp(self) -> CartesianDmp: ...
    def read_state(self, out: Array) -> None: ...  # (15,)
    def orientation_in(self, quat_order: QuatOrder) -> Array: ...  # (4,)

# What Database.generalize(..., diagnostics=True) returns beside the DMP (a dict at run time).
class _Diagnostics(TypedDict):
    bandwidth: float
    neighbours: list[str]
    coefficients: Array  # (len(neighbours),)
    nearest: str
    orientation_spread: float  # rad
    goal_std_position_m: float | None  # local_model="gpr" only
    goal_std_orientation_rad: float | None

class Database:
    def __init__(
        self,
        trajectories: Sequence[Trajectory],
        *,
        basis: int | Literal["auto"] = "auto",
        alpha_z: float = 48.0,
        beta_z: float | None = None,
        alpha_x: float = 2.0,
        ridge: float = 0.0,
        smooth: float | Literal["auto"] = "auto",
        smooth_degree: int = 2,
        recorded_derivatives: bool = True,
        fit_tolerance: tuple[float, float] | None = None,
        formulation: Literal["ude2014-quaternion", "koutras2019"] = "ude2014-quaternion",
        weighting: Literal["duration", "per-sample"] = "duration",
        query_scale: ArrayLike | None = None,
        position_scale: float = 1.0,
        align: Align = "none",
        align_scale: float = 0.1,  # m per rad
    ) -> None: ...
    def __len__(self) -> int: ...
    @property
    def dim(self) -> int: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def median_spacing(self) -> float: ...
    @property
    def default_bandwidth(self) -> float: ...
    @property
    def align(self) -> Align: ...
    @property
    def reference(self) -> str | None: ...
    def bandwidth(
        self,
        bandwidth: float | Literal["auto"] | None = None,
        *,
        method: Method = "paper",
        local_model: LocalModel = "constant",
        mean: Mean = "karcher",
        servo_dt: float = 0.001,
        blend: float = 0.05,
        max_spread: float = 3.141592653589793,
        start_position: ArrayLike | None = None,  # (3,)
        start_orientation: ArrayLike | None = None,  # (4,)
        start_fade: float = 1.0,
        quat_order: QuatOrder = "wxyz",
        loo_start: LooStart = "generalized",
    ) -> float: ...
    @overload
    def generalize(
        self,
        query: ArrayLike,
        *,
        name: str = "query",
        method: Method = "paper",
        local_model: LocalModel = "constant",
        mean: Mean = "karcher",
        bandwidth: float | Literal["auto"] | None = None,
        servo_dt: float = 0.001,
        blend: float = 0.05,
        max_spread: float = 3.141592653589793,
        start_position: ArrayLike | None = None,  # (3,)
        start_orientation: ArrayLike | None = None,  # (4,)
        start_fade: float = 1.0,
        quat_order: QuatOrder = "wxyz",
        diagnostics: Literal[False] = False,
    ) -> CartesianDmp: ...
    @overload
    def generalize(
        self,
        query: ArrayLike,
        *,
        name: str = "query",
        method: Method = "paper",
        local_model: LocalModel = "constant",
        mean: Mean = "karcher",
        bandwidth: float | Literal["auto"] | None = None,
        servo_dt: float = 0.001,
        blend: float = 0.05,
        max_spread: float = 3.141592653589793,
        start_position: ArrayLike | None = None,  # (3,)
        start_orientation: ArrayLike | None = None,  # (4,)
        start_fade: float = 1.0,
        quat_order: QuatOrder = "wxyz",
        diagnostics: Literal[True],
    ) -> tuple[CartesianDmp, _Diagnostics]: ...
    def leave_one_out(
        self,
        *,
        method: Method = "paper",
        local_model: LocalModel = "constant",
        mean: Mean = "karcher",
        bandwidth: float | Literal["auto"] | None = None,
        servo_dt: float = 0.001,
        blend: float = 0.05,
        max_spread: float = 3.141592653589793,
        start_fade: float = 1.0,
        loo_start: LooStart = "recorded",
        loo_timed: bool = False,
        loo_shape: bool = False,
        integrator: Integrator = "euler",
    ) -> list[dict[str, object]]: ...
