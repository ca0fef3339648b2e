# Type hints of the ribbonlap package (ribbonlap/__init__.py): channels are float64 numpy arrays named as
# the channel CSV's columns; n, ay, lean and chi positive to the left; SI units.
import os
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class RibbonlapError(Exception):
    message: str
    status: str
    exit_code: int
    def __init__(self, message: str, status: str = ..., exit_code: int = ...) -> None: ...

def version() -> str: ...

_File = Union[str, os.PathLike[str]]
_Array = npt.ArrayLike

class Road:
    file: Optional[str]
    @classmethod
    def read(cls, file: _File) -> Road: ...
    @classmethod
    def build(cls, files: Union[_File, Sequence[_File]], *, flat: bool = ..., open: bool = ..., step: float = ...,
              width: float = ..., dem: Optional[_File] = ..., origin: Optional[Tuple[float, float]] = ...,
              layer: Optional[str] = ..., features: Optional[Sequence[str]] = ...,
              allow_crossing: bool = ...) -> Road: ...
    def write(self, file: _File) -> None: ...
    @property
    def length(self) -> float: ...
    @property
    def closed(self) -> bool: ...
    @property
    def node_count(self) -> int: ...
    def eval(self, s: _Array) -> Dict[str, np.ndarray]: ...

class Vehicle:
    file: str
    @classmethod
    def load(cls, file: _File, set: Optional[Union[Mapping[str, float], Iterable[str]]] = ...) -> Vehicle: ...
    def envelope(self, v: float, g_tilde: float = ..., ay_tilde: float = ...) -> Dict[str, Any]: ...

class Result:
    channels: Dict[str, np.ndarray]
    units: Dict[str, str]
    summary: Dict[str, Any]
    lap_time: float
    def __getitem__(self, name: str) -> np.ndarray: ...
    def __contains__(self, name: str) -> bool: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def line(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
    def to_pandas(self) -> Any: ...
    def write_csv(self, file: _File) -> None: ...

PathLike = Union[None, Result, Tuple[_Array, ...], Mapping[str, _Array], _File]

class Session:
    road: Road
    vehicle: Vehicle
    options: Dict[str, Any]
    def __init__(self, road: Road, vehicle: Vehicle, *, jerk: Union[str, int] = ..., integrator: str = ...,
                 step: float = ..., v_start: Optional[float] = ..., cog_terms: bool = ..., geometry: str = ...,
                 no_wdot: bool = ..., omega_rate: str = ..., off_road: str = ...) -> None: ...
    def lap(self, path: PathLike = ...) -> Result: ...

def lap(road: Road, vehicle: Vehicle, path: PathLike = ..., *, jerk: Union[str, int] = ..., integrator: str = ...,
        step: float = ..., v_start: Optional[float] = ..., cog_terms: bool = ..., geometry: str = ...,
        no_wdot: bool = ..., omega_rate: str = ..., off_road: str = ...) -> Result: ...
def check(road: Road, vehicle: Vehicle, path: PathLike = ..., *, jerk: Union[str, int] = ...,
          step: float = ...) -> Dict[str, Any]: ...
def optimize(road: Road, vehicle: Vehicle, *, jerk: Union[str, int] = ..., margin: Optional[float] = ...,
             knots: float = ..., max_iterations: int = ..., tolerance: float = ..., step: float = ...,
             adaptive_knots: bool = ..., coarse_stages: int = ..., multi_start: bool = ...,
             init: Union[str, PathLike] = ..., coarse_to_fine: Optional[bool] = ...) -> Result: ...
def crosscheck(road: Road, vehicle: Vehicle, ocp: Union[Tuple[_Array, _Array, _Array], Mapping[str, _Array], _File],
               *, jerk: Union[str, int] = ..., integrator: str = ..., step: float = ...) -> Result: ...
