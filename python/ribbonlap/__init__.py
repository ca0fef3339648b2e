"""ribbonlap: minimum lap time of a racing motorcycle on a 3D ribbon road, from Python.

A thin layer over libribbonlap's public C API (``<ribbonlap/ribbonlap.h>``), in the conventions of
ribbonlap's files: x east, y north, z up; the lateral offset ``n``, ``ay``, lean and heading positive to the
left. Results carry every channel of the CLI's channel CSV as a numpy array under the same column name
(``v_mps``, ``t_s``, ``n_m``, ...; docs/channels.md), the summary as a dict (the members of the CLI's
``--summary`` JSON but the station-spacing check, a second lap that the CLI's ``lap`` and ``optimize`` run and
the library does not: run ``lap(..., step=step / 2)`` for it), and ``to_pandas()``.

    >>> import ribbonlap as rl
    >>> road = rl.Road.read("mugello_ribbon.csv")
    >>> bike = rl.Vehicle.load("examples/vehicles/supersport.yaml")
    >>> res = rl.lap(road, bike, jerk="long")
    >>> res.lap_time, res["v_mps"].max()

Errors raise :class:`RibbonlapError`, whose text is the CLI's one-line message. Laps, optimisations and
road fits release the GIL: roads and vehicles are immutable, so threads run laps on them in parallel.
Laps run in a :class:`Session` (one reused workspace; :func:`lap` keeps one per thread).
"""
from __future__ import annotations

import csv
import json
import os
import threading
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

__all__ = ["Road", "Vehicle", "Result", "RibbonlapError", "Session", "lap", "optimize", "check", "crosscheck",
           "version", "__version__"]


class RibbonlapError(Exception):
    """A failed call of the library: ``str(e)`` is the CLI's one-line message.

    Attributes: ``message`` (that line), ``status`` (``"RIBBONLAP_ERR_VALUE"``, ...) and ``exit_code`` (what
    the CLI would exit with: 2 for bad input or usage, 1 for an internal failure).
    """

    def __init__(self, message: str, status: str = "RIBBONLAP_ERR_INTERNAL", exit_code: int = 1):
        super().__init__(message)
        self.message = message
        self.status = status
        self.exit_code = exit_code

    def __str__(self) -> str:
        return self.message


_core._register_error(RibbonlapError)

__version__ = _core.version()


def version() -> str:
    """The version of the loaded libribbonlap, ``"MAJOR.MINOR.PATCH"``."""
    return _core.version()


def _doubles(x: Any) -> np.ndarray:
    """x as a contiguous 1-D float64 array (the extension's input form)."""
    return np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(-1))


def _read_columns(file: Union[str, os.PathLike]) -> Dict[str, np.ndarray]:
    """The numeric columns of a CSV, by header name ('#' comment lines skipped)."""
    with open(file, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#")) if r]
    header, body = rows[0], rows[1:]
    cols: Dict[str, np.ndarray] = {}
    for k, name in enumerate(header):
        try:
            cols[name.strip()] = np.array([float(r[k]) for r in body])
        except (ValueError, IndexError):
            continue
    return cols


class Road:
    """An immutable ribbon road. Make one with :meth:`Road.read` or :meth:`Road.build`."""

    __slots__ = ("_h", "file")

    def __init__(self, handle: Any, file: Optional[str] = None):
        self._h = handle
        self.file = file

    @classmethod
    def read(cls, file: Union[str, os.PathLike]) -> "Road":
        """Read a ribbon CSV (TUM's 3D columns, as ``ribbonlap road build`` writes them)."""
        return cls(_core.road_read(os.fspath(file)), os.fspath(file))

    @classmethod
    def build(cls, files: Union[str, os.PathLike, Sequence[Union[str, os.PathLike]]], *, flat: bool = False,
              open: bool = False, step: float = 2.0, width: float = 0.0, dem: Optional[str] = None,
              origin: Optional[Tuple[float, float]] = None, layer: Optional[str] = None,
              features: Optional[Sequence[str]] = None, allow_crossing: bool = False) -> "Road":
        """Fit a ribbon to track edges, as ``ribbonlap road build FILES...`` does.

        files: one or two edge files (KML, GPX, GeoJSON, CSV). flat: the 2D road (``--2d``); open: an open
        road; step: node spacing in m; width: full width of a centreline without widths; dem: a DEM raster;
        origin: (lat, lon) of the ENU origin; layer, features: which vector layer and line features;
        allow_crossing: a figure-8 without a bridge. Geographic inputs load the libribbonlap-geo plugin.
        """
        if isinstance(files, (str, os.PathLike)):
            files = [files]
        names = [os.fspath(f) for f in files]
        feats = list(features or []) + [None, None]
        h = _core.road_build(names, flat=flat, open=open, step=float(step), width=float(width),
                             dem=None if dem is None else os.fspath(dem), origin=origin, layer=layer,
                             left_feature=feats[0], right_feature=feats[1], allow_crossing=allow_crossing)
        return cls(h)

    def write(self, file: Union[str, os.PathLike]) -> None:
        """Write the ribbon CSV at the nodes (atomic)."""
        _core.road_write(self._h, os.fspath(file))

    @property
    def length(self) -> float:
        """Spine length in m (one lap of a circuit)."""
        return _core.road_info(self._h)[0]

    @property
    def closed(self) -> bool:
        """True for a closed circuit."""
        return bool(_core.road_info(self._h)[1])

    @property
    def node_count(self) -> int:
        """The number of nodes of the ribbon."""
        return _core.road_info(self._h)[2]

    def eval(self, s: Any) -> Dict[str, np.ndarray]:
        """The ribbon at arc lengths s (m): s_m, x_m, y_m, z_m (ENU), theta_rad, mu_rad, phi_rad (the ribbon
        CSV's signs), w_left_m, w_right_m."""
        s = _doubles(s)
        block = np.frombuffer(_core.road_eval(self._h, s), dtype=np.float64).reshape(9, len(s))
        names = ("s_m", "x_m", "y_m", "z_m", "theta_rad", "mu_rad", "phi_rad", "w_left_m", "w_right_m")
        return {k: block[i] for i, k in enumerate(names)}

    def __repr__(self) -> str:
        return f"Road(length={self.length:.1f} m, closed={self.closed}, nodes={self.node_count})"


class Vehicle:
    """An immutable compiled vehicle. Make one with :meth:`Vehicle.load`."""

    __slots__ = ("_h", "file")

    def __init__(self, handle: Any, file: str):
        self._h = handle
        self.file = file

    @classmethod
    def load(cls, file: Union[str, os.PathLike],
             set: Optional[Union[Mapping[str, float], Iterable[str]]] = None) -> "Vehicle":
        """Load a vehicle YAML (docs/vehicle-file.md); set changes values by key path as the CLI's ``--set``:
        ``{"chassis.mass": 260}`` or ``["chassis.mass=260"]``."""
        if set is None:
            changes: list = []
        elif isinstance(set, Mapping):
            changes = [f"{k}={float(v)!r}" for k, v in set.items()]
        else:
            changes = [str(x) for x in set]
        return cls(_core.vehicle_load(os.fspath(file), changes), os.fspath(file))

    def envelope(self, v: float, g_tilde: float = 9.81, ay_tilde: float = 0.0) -> Dict[str, Any]:
        """The envelope at speed v (m/s), apparent vertical g_tilde and lateral ay_tilde (m/s^2, + left), as
        ``ribbonlap envelope --query``: ax_max, ax_min, limit_max, limit_min, feasible, gear, engine_rpm,
        n_front, n_rear."""
        return _core.envelope(self._h, float(v), float(g_tilde), float(ay_tilde))

    def __repr__(self) -> str:
        return f"Vehicle({self.file!r})"


class Result:
    """A lap: channels as numpy arrays by the channel CSV's column names, the summary dict, the lap time."""

    __slots__ = ("channels", "units", "summary", "lap_time")

    def __init__(self, raw: tuple):
        names, units, block, count, summary, lap_time = raw
        data = np.frombuffer(block, dtype=np.float64).reshape(len(names), count)
        self.channels: Dict[str, np.ndarray] = {n: data[k] for k, n in enumerate(names)}
        self.units: Dict[str, str] = dict(zip(names, units))
        self.summary: Dict[str, Any] = json.loads(summary)
        self.lap_time: float = lap_time

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def __contains__(self, name: str) -> bool:
        return name in self.channels

    @property
    def names(self) -> list:
        """The channel names, in the channel CSV's order."""
        return list(self.channels)

    @property
    def line(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The line of the lap at its stations: (s, n, n', n''), n + left: a path for :func:`lap`."""
        c = self.channels
        return c["s_m"], c["n_m"], c["dn_ds"], c["ddn_ds2"]

    def to_pandas(self):
        """The channels as a pandas DataFrame, one column per channel, one row per station."""
        import pandas as pd

        return pd.DataFrame(self.channels)

    def write_csv(self, file: Union[str, os.PathLike]) -> None:
        """The channels as the CLI's channel CSV (readable back as a path by ``ribbonlap lap --path``)."""
        names = self.names
        with open(file, "w") as f:
            f.write(",".join(names) + "\n")
            for row in zip(*(self.channels[n] for n in names)):
                f.write(",".join(repr(float(x)) for x in row) + "\n")

    def __repr__(self) -> str:
        return f"Result(lap_time={self.lap_time:.3f} s, stations={len(self.channels['s_m'])})"


PathLike = Union[None, Result, Tuple[Any, Any], Mapping[str, Any], str, os.PathLike]
_JERK = {"none": 0, "long": 1, "full": 2, 0: 0, 1: 1, 2: 2}
_INTEGRATOR = {"cvode": 0, "grid": 1, "explicit": 2}


def _path_arrays(path: PathLike) -> Tuple[Any, Any, Any, Any]:
    """(s, n, dn, ddn) of a path: None (the centreline), a Result (its line), (s, n[, dn, ddn]), a mapping or
    DataFrame with s_m and n_m (and dn_ds, ddn_ds2), or a path CSV file."""
    if path is None:
        return None, None, None, None
    if isinstance(path, Result):
        return tuple(_doubles(a) for a in path.line)  # type: ignore[return-value]
    if isinstance(path, (str, os.PathLike)):
        path = _read_columns(path)
    if isinstance(path, tuple):
        arrs = [_doubles(a) for a in path] + [None, None]
        return arrs[0], arrs[1], arrs[2], arrs[3]
    cols = path
    s = cols["s_m"] if "s_m" in cols else cols["s_opt"]
    n = cols["n_m"] if "n_m" in cols else cols["n_opt"]
    dn = cols["dn_ds"] if "dn_ds" in cols and "ddn_ds2" in cols else None
    ddn = cols["ddn_ds2"] if dn is not None else None
    return _doubles(s), _doubles(n), None if dn is None else _doubles(dn), None if ddn is None else _doubles(ddn)


def _lap_options(jerk: Union[str, int], integrator: str, step: float, v_start: Optional[float], cog_terms: bool,
                 geometry: str, no_wdot: bool, omega_rate: str, off_road: str) -> Dict[str, Any]:
    """The keyword options of the extension from the CLI's flag values."""
    if jerk not in _JERK:
        raise ValueError(f"jerk {jerk!r}: expected 'none', 'long' or 'full'")
    if integrator not in _INTEGRATOR:
        raise ValueError(f"integrator {integrator!r}: expected 'cvode', 'grid' or 'explicit'")
    if geometry not in ("paper", "exact") or omega_rate not in ("spline", "nodes") or off_road not in ("error", "warn"):
        raise ValueError("geometry: 'paper' or 'exact'; omega_rate: 'spline' or 'nodes'; off_road: 'error' or 'warn'")
    return dict(jerk=_JERK[jerk], integrator=_INTEGRATOR[integrator], step=float(step),
                v_start=-1.0 if v_start is None else float(v_start), cog_terms=cog_terms,
                exact_geometry=geometry == "exact", no_wdot=no_wdot, omega_rate_nodes=omega_rate == "nodes",
                off_road_warn=off_road == "warn")


class Session:
    """Repeated laps of one vehicle on one road at fixed options, in one reused workspace.

    ``Session(road, vehicle, jerk="long", ...)`` takes the options of :func:`lap`; ``session.lap(path)`` gives
    what ``lap(road, vehicle, path, ...)`` gives, bit for bit, without allocating the lap's path and profile
    arrays again (libribbonlap's ``ribbonlap_session``). The session keeps its road and vehicle alive. One lap
    at a time: a second thread calling the same session during a lap gets a RuntimeError; give each thread its
    own (:func:`lap` does). Releases the GIL during the lap.
    """

    __slots__ = ("_h", "road", "vehicle", "options")

    def __init__(self, road: Road, vehicle: Vehicle, *, jerk: Union[str, int] = "none", integrator: str = "cvode",
                 step: float = 1.0, v_start: Optional[float] = None, cog_terms: bool = False, geometry: str = "paper",
                 no_wdot: bool = False, omega_rate: str = "spline", off_road: str = "error"):
        self.options = _lap_options(jerk, integrator, step, v_start, cog_terms, geometry, no_wdot, omega_rate, off_road)
        self._h = _core.SessionHandle(road._h, vehicle._h, **self.options)
        self.road = road
        self.vehicle = vehicle

    def lap(self, path: PathLike = None) -> Result:
        """The lap along path (any form :func:`lap` takes; None: the centreline)."""
        return Result(self._h.lap(*_path_arrays(path)))

    def __repr__(self) -> str:
        return f"Session({self.road!r}, {self.vehicle!r}, {self.options!r})"


# the session of this thread's last lap(): (road, vehicle, options, Session)
_sessions = threading.local()


def _session(road: Road, vehicle: Vehicle, opts: Dict[str, Any]) -> "Session":
    """This thread's session for (road, vehicle, options): the last one when they match, else a new one."""
    last = getattr(_sessions, "last", None)
    if last is not None and last[0] is road and last[1] is vehicle and last[2] == opts:
        return last[3]
    ses = Session.__new__(Session)
    ses.options = opts
    ses._h = _core.SessionHandle(road._h, vehicle._h, **opts)
    ses.road, ses.vehicle = road, vehicle
    _sessions.last = (road, vehicle, opts, ses)
    return ses


def lap(road: Road, vehicle: Vehicle, path: PathLike = None, *, jerk: Union[str, int] = "none",
        integrator: str = "cvode", step: float = 1.0, v_start: Optional[float] = None, cog_terms: bool = False,
        geometry: str = "paper", no_wdot: bool = False, omega_rate: str = "spline", off_road: str = "error") -> Result:
    """The lap of vehicle on road along path, as ``ribbonlap lap`` gives it (the same options).

    path: None (the centreline), a Result (its line), (s, n) or (s, n, dn, ddn) arrays with n + left, a
    mapping/DataFrame with s_m, n_m (and dn_ds, ddn_ds2), or a path CSV file. jerk: "none", "long",
    "full" (Levels 0-2); v_start: None for a flying lap, else the speed at s = 0. Releases the GIL.

    Each thread keeps the :class:`Session` of its last call: repeated laps with the same road, vehicle and
    options reuse one workspace (and keep that road and vehicle alive until the thread's next call with others,
    or its end). The result is the same, bit for bit, as a fresh one's.
    """
    opts = _lap_options(jerk, integrator, step, v_start, cog_terms, geometry, no_wdot, omega_rate, off_road)
    return _session(road, vehicle, opts).lap(path)


def check(road: Road, vehicle: Vehicle, path: PathLike = None, *, jerk: Union[str, int] = "none",
          step: float = 1.0) -> Dict[str, Any]:
    """The boundary check of ``ribbonlap check`` (FCL, with the lap's lean): stations, min_clearance_m,
    s_min_clearance_m, boundary_violations, and the first violation's first_s_start_m, first_s_end_m and
    first_side ("left" or "right")."""
    opts = _lap_options(jerk, "cvode", step, None, False, "paper", False, "spline", "error")
    return _core.check(road._h, vehicle._h, *_path_arrays(path), **opts)


def optimize(road: Road, vehicle: Vehicle, *, jerk: Union[str, int] = "none", margin: Optional[float] = None,
             knots: float = 12.0, max_iterations: int = 200, tolerance: float = 1e-5, step: float = 1.0,
             adaptive_knots: bool = False, coarse_stages: int = 2, multi_start: bool = False,
             init: Union[str, PathLike] = "mincurv", coarse_to_fine: Optional[bool] = None) -> Result:
    """The optimised racing line and its lap, as ``ribbonlap optimize`` gives them (the same options and
    defaults).

    init: "mincurv" (default), "centre", or a start line in any form :func:`lap` takes as a path.
    coarse_stages: the coarse stages before the finest (``--coarse-stages``, default 2; 0: one stage).
    multi_start: ``--multi-start`` (the whole optimisation from every start, the fastest kept).
    coarse_to_fine: the earlier name, True for the default stages, False for one stage. The result's
    :attr:`Result.line` is the line the CLI writes. Takes seconds; releases the GIL.
    """
    if jerk not in _JERK:
        raise ValueError(f"jerk {jerk!r}: expected 'none', 'long' or 'full'")
    if coarse_to_fine is not None:
        coarse_stages = 2 if coarse_to_fine else 0
    s = n = None
    if isinstance(init, str) and init in ("mincurv", "centre", "center"):
        mode = 0 if init == "mincurv" else 1
    else:
        mode = 2
        s, n, _, _ = _path_arrays(init)
    return Result(_core.optimize(road._h, vehicle._h, s, n, jerk=_JERK[jerk], margin=-1.0 if margin is None else margin,
                                 knot_spacing=float(knots), max_iterations=int(max_iterations),
                                 tolerance=float(tolerance), step=float(step), adaptive_knots=adaptive_knots,
                                 coarse_stages=int(coarse_stages), init=mode, multi_start=bool(multi_start)))


def crosscheck(road: Road, vehicle: Vehicle, ocp: Union[Tuple[Any, Any, Any], Mapping[str, Any], str, os.PathLike],
               *, jerk: Union[str, int] = "none", integrator: str = "cvode", step: float = 1.0) -> Result:
    """An OCP result against the QSS lap on its own path (``ribbonlap crosscheck``).

    ocp: (s, n, v) arrays (n + left), or a mapping/DataFrame/CSV with s_opt, n_opt, v_opt (TUM) or s_m,
    n_m, v_mps. The result adds the channels v_ocp_mps and dv_mps (OCP - QSS) and the summary members
    qss_lap_time_s, ocp_lap_time_s, dv_rms_mps, dv_max_mps, dv_min_mps.
    """
    if isinstance(ocp, (str, os.PathLike)):
        ocp = _read_columns(ocp)
    if isinstance(ocp, tuple):
        s, n, v = ocp
    else:
        pick = lambda *keys: next(ocp[k] for k in keys if k in ocp)  # noqa: E731
        s, n, v = pick("s_opt", "s_m", "s"), pick("n_opt", "n_m", "n"), pick("v_opt", "v_mps", "v")
    opts = _lap_options(jerk, integrator, step, None, False, "paper", False, "spline", "warn")
    return Result(_core.crosscheck(road._h, vehicle._h, _doubles(s), _doubles(n), _doubles(v), **opts))
