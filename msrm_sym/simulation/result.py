"""``SimulationResult``: the time series of one run, its metrics, its provenance, and npz /
csv export; :func:`load_result` reads a saved run back.

A result is plain data (numpy arrays, the Scenario, strings): picklable, with no live
compiled model inside; :attr:`SimulationResult.model` rebuilds the nominal compiled model
from the scenario's robot when a derived series needs it (``load`` caches it per process).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import zipfile
import zlib
from pathlib import Path

import numpy as np

from .. import layout
from .._version import __version__
from ..codegen.manifest import source_hash
from ..control.closed_loop import record_columns
from ..control.gains import control_vectors
from ..params import RobotParams
from ..runtime.loader import load
from ..symbolic.model_functions import Structure
from .charts import curvature
from .engines.plan import ENGINES
from .metrics import error_metrics
from .scenario import Scenario, scenario_from_toml

#: Where a result's records came from: a simulation engine, or a PIL run (the Python loop
#: with the float controller step on the emulated target).
RESULT_ENGINES: tuple[str, ...] = (*ENGINES, "pil")

#: The allocation entries of the log a result keeps (control/allocation.py).
ALLOCATION_LOG: tuple[str, ...] = ("tension", "pressure", "saturated", "rank_deficient",
                                   "tau_unrealised")
#: Where each recorded series of a result is in a record (control.closed_loop.record_columns):
#: a record entry or ``log.<entry>`` of the controller log.
_RECORD_SOURCES: dict[str, str] = {
    "t": "t", "q": "q", "qd": "qd", "q_r": "log.q_r", "qd_r": "log.qd_r",
    "qdd_r": "log.qdd_r", "tau_c": "tau_c", "tau_e": "tau_e", "tau_e_hat": "log.r",
    "force": "force", "vdot_eq32": "log.vdot_eq32", "vdot_exact": "log.vdot_exact",
    "s": "log.s", "d_hat": "log.Dhat", **{name: f"log.{name}" for name in ALLOCATION_LOG},
    "q_des": "log.q_des",
}  # fmt: skip
#: The one-column series, kept as (N,).
_SCALAR_SERIES = ("t", "vdot_eq32", "vdot_exact")


@dataclasses.dataclass
class SimulationResult:
    """The time series of one run, its vectors and its provenance.

    Sampled at the controller ticks t_k = k dt (k = 0 .. N-1); shapes (N, ...). The derived
    series ``cables`` (cable lengths [m], (N, n, 3)) and ``tip_error`` (tip position minus
    the tip at the set point [m], (N, 3)) are computed on access.

    Parameters
    ----------
    scenario : Scenario
        The scenario that was run.
    engine : str
        ``"fused"``, ``"python"`` or ``"pil"`` (:data:`RESULT_ENGINES`).
    t : numpy.ndarray
        Tick times [s], (N,).
    q, qd : numpy.ndarray
        Plant configuration and velocity, (N, 2n).
    q_r, qd_r, qdd_r : numpy.ndarray
        Impedance reference and its derivatives, (N, 2n).
    tau_c : numpy.ndarray
        Actuation torque, (N, 2n).
    tau_e : numpy.ndarray
        True external load J_lin^T F, (N, 2n).
    tau_e_hat : numpy.ndarray
        Observer estimate r (Eq. 40), (N, 2n).
    force : numpy.ndarray
        Tip force [N], (N, 3).
    vdot_eq32, vdot_exact : numpy.ndarray
        Impedance Lyapunov derivative as printed (Eq. 32) and exact, (N,).
    s : numpy.ndarray
        Sliding variable (Eq. 12), (N, 2n).
    d_hat : numpy.ndarray
        Adaptation estimate (Eq. 20), (N, 2n).
    final_state : numpy.ndarray
        [q, qd] after the last period, (4n,).
    plant_params : numpy.ndarray
        The true plant parameter vector, (RobotParams.vector_size(n),).
    gains_vector : numpy.ndarray or None
        The controller step's gains vector (msrm_sym.layout.gains).
    options_vector : numpy.ndarray or None
        The controller step's options vector (msrm_sym.layout.options): controller, flags.
    profile_vector : numpy.ndarray or None
        The impedance profile vector that ran (msrm_sym.layout.profile), (11,); None for a
        profile outside the parametric family (python engine).
    provenance : dict
        ``package``, ``casadi`` (versions) and ``generated_hash`` (the source hash of the
        generated code of the robot's structure, generated/manifest.json).
    tension, pressure : numpy.ndarray or None
        Allocated cable tensions [N] and chamber pressures [Pa], (N, 3n) (the step's log;
        control/allocation.py); None for a result read from a file.
    saturated, rank_deficient : numpy.ndarray or None
        Per tick and module, 1 when the allocation scaled the demand or the chart Jacobian
        lost rank, (N, n).
    tau_unrealised : numpy.ndarray or None
        Demanded minus realised generalized force, (N, 2n).
    q_des : numpy.ndarray or None
        The set point q*(t) of the run's trajectory (the constant set point without one),
        (N, 2n); None for a file written before it was logged.
    """

    scenario: Scenario
    engine: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_r: np.ndarray
    qd_r: np.ndarray
    qdd_r: np.ndarray
    tau_c: np.ndarray
    tau_e: np.ndarray
    tau_e_hat: np.ndarray
    force: np.ndarray
    vdot_eq32: np.ndarray
    vdot_exact: np.ndarray
    s: np.ndarray
    d_hat: np.ndarray
    final_state: np.ndarray
    plant_params: np.ndarray
    gains_vector: np.ndarray | None = None
    options_vector: np.ndarray | None = None
    profile_vector: np.ndarray | None = None
    provenance: dict = dataclasses.field(default_factory=dict)
    tension: np.ndarray | None = None
    pressure: np.ndarray | None = None
    saturated: np.ndarray | None = None
    rank_deficient: np.ndarray | None = None
    tau_unrealised: np.ndarray | None = None
    q_des: np.ndarray | None = None

    @property
    def model(self):
        """The nominal compiled model of ``scenario.robot``.

        Rebuilt, cached per process by ``msrm_sym.load``; not part of the result's data.
        """
        return load(self.scenario.robot, parametrisation=self.scenario.model.parametrisation)

    def __eq__(self, other: object) -> bool:
        """Equal scenario, engine and provenance, and bit-identical arrays."""
        if not isinstance(other, SimulationResult):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)
                        and a.dtype == b.dtype and a.shape == b.shape
                        and a.tobytes() == b.tobytes()):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # mutable arrays inside

    @functools.cached_property
    def cables(self) -> np.ndarray:
        """Cable lengths of the plant [m], (N, n, 3) (computed on first access, in C)."""
        return self.model.cable_lengths(self.q, params=self.plant_params)

    @functools.cached_property
    def tip_error(self) -> np.ndarray:
        """Tip position minus the tip at the set point [m], (N, 3) (on first access).

        With a trajectory, minus the nominal model's tip at q*(t).
        """
        if self.scenario.trajectory is not None:
            tip0 = self.model.tip_pose(self.set_point_series)[:, :3, 3]
        else:
            tip0 = self.model.tip_pose(np.asarray(self.scenario.run.set_point))[:3, 3]
        return self.model.tip_pose(self.q, params=self.plant_params)[:, :3, 3] - tip0

    @property
    def set_point_series(self) -> np.ndarray:
        """The set point at every tick, (N, 2n).

        The logged q*(t) (``q_des``), or the scenario's trajectory evaluated at t (its
        constant set point without one) for a file without it.
        """
        if self.q_des is not None:
            return self.q_des
        sc = self.scenario
        if sc.trajectory is None:
            return np.broadcast_to(np.asarray(sc.run.set_point, float), self.q.shape)
        return sc.trajectory.evaluate(self.t, sc.run.set_point)[0]

    @classmethod
    def from_records(cls, sc, engine, records, final, p_true, *, gains_vector=None,
                     options_vector=None, profile_vector=None,
                     flavour: str = "default") -> SimulationResult:
        """Assemble the result from the per-tick records of a run.

        The result keeps ``records`` (its signals are views of it), so the caller hands over
        a fresh array.

        Parameters
        ----------
        sc : Scenario
            The scenario that was run.
        engine : str
            The engine that ran it (``"fused"``, ``"python"``, ``"pil"``).
        records : numpy.ndarray
            The records (``control.closed_loop.record_layout``), shape (N, record size).
        final : array_like
            [q, qd] after the last period, (4n,).
        p_true : array_like
            The true plant parameter vector, (RobotParams.vector_size(n),).
        gains_vector : array_like, optional
            The controller step's gains vector (msrm_sym.layout.gains).
        options_vector : array_like, optional
            The controller step's options vector (msrm_sym.layout.options).
        profile_vector : array_like, optional
            The impedance profile vector that ran (msrm_sym.layout.profile); None for a
            profile outside the parametric family.
        flavour : {"default", "fma"}, optional
            How the simulation libraries that ran it were compiled (artifacts/build.py).

        Returns
        -------
        SimulationResult
            The result, with its provenance (:func:`provenance`) for ``sc``.
        """
        # Every signal a view of its columns of the (tick-major) records, which the result
        # owns: no copy (a copy per signal re-read all 6.7 MB of the paper run's records 19
        # times; benchmarks/README.md, "Second round").
        series = {}
        for name, where in _RECORD_SOURCES.items():
            view = records[:, record_columns(sc.n_modules, where)]
            series[name] = view[:, 0] if name in _SCALAR_SERIES else view
        return cls(
            scenario=sc, engine=engine, **series,
            final_state=np.asarray(final, float), plant_params=np.asarray(p_true, float),
            gains_vector=None if gains_vector is None else np.asarray(gains_vector, float),
            options_vector=None if options_vector is None else np.asarray(options_vector,
                                                                          float),
            profile_vector=None if profile_vector is None else np.asarray(profile_vector,
                                                                          float),
            provenance=provenance(sc, flavour),
        )

    # ------------------------------------------------------------------ metrics
    @property
    def curvature_error_vs_reference(self) -> np.ndarray:
        """The curvature error against the impedance reference, kappa_i - kappa_r,i.

        Shape (N, n).

        The tracking error the inner controller sees (in the curvature-vector chart
        |kappa_i| - |kappa_r,i|, the same quantity: charts.py).
        """
        chart = self.scenario.model.parametrisation
        return curvature(self.q, chart) - curvature(self.q_r, chart)

    @property
    def curvature_error_vs_setpoint(self) -> np.ndarray:
        """The curvature error against the set point, kappa_i - kappa_0,i, (N, n).

        Curvature vector: |kappa_i| - |kappa_0,i|; with a trajectory kappa_0,i is its q*(t).
        """
        chart = self.scenario.model.parametrisation
        return curvature(self.q, chart) - curvature(self.set_point_series, chart)

    @property
    def metrics(self) -> dict:
        """Eq. 48 on the curvature errors, against the reference and the set point.

        ``{"vs_reference": ..., "vs_setpoint": ...}``, each ``{"per_coordinate": ...,
        "sum": {"IAE", "ITAE", "ISE", "RMSE"}}`` (:func:`metrics.error_metrics`).
        """
        return {
            "vs_reference": error_metrics(self.t, self.curvature_error_vs_reference),
            "vs_setpoint": error_metrics(self.t, self.curvature_error_vs_setpoint),
        }

    # ------------------------------------------------------------------ export
    #: The recorded series (saved); cables and tip_error are derived from q and saved too,
    #: for readers without the package.
    _SERIES = ("t", "q", "qd", "q_r", "qd_r", "qdd_r", "tau_c", "tau_e", "tau_e_hat", "force",
               "vdot_eq32", "vdot_exact", "s", "d_hat")
    _DERIVED = ("cables", "tip_error")
    _VECTORS = ("final_state", "plant_params", "gains_vector", "options_vector",
                "profile_vector",
                *ALLOCATION_LOG, "q_des")  # absent in files written before them

    def to_npz(self, path: str | Path, *, compress: bool = False) -> Path:
        """Save every series, the vectors and the provenance in one .npz file.

        ``load_result`` reads it back to an equal result. Saved: the series of the class
        doc, ``cables`` and ``tip_error``, ``final_state``, ``plant_params``,
        ``gains_vector``, ``options_vector``, ``profile_vector`` (absent for a profile
        outside the parametric family), the allocation log and ``q_des`` (where not None),
        ``scenario_toml`` (Scenario.to_toml), ``engine`` and ``provenance`` (JSON: package
        and CasADi versions, generated code's hash).

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (``.npz`` appended if missing).
        compress : bool, optional
            Deflate the arrays (about half the size, several times slower). Default False.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        import json

        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        arrays = {k: getattr(self, k) for k in (*self._SERIES, *self._DERIVED)}
        arrays.update({k: getattr(self, k) for k in self._VECTORS
                       if getattr(self, k) is not None})
        arrays["scenario_toml"] = np.array(self.scenario.to_toml())
        arrays["engine"] = np.array(self.engine)
        arrays["provenance"] = np.array(json.dumps(self.provenance, sort_keys=True))
        (np.savez_compressed if compress else np.savez)(path, **arrays)
        return path

    def column_names(self) -> list[str]:
        """CSV column names with coordinate and unit (:func:`series_columns`).

        E.g. ``kappa_1 [1/m]``, ``tau_c_phi_2 [N m]``, ``cable_1_3 [m]``.

        Returns
        -------
        list of str
            One name per CSV column, in the order of :meth:`to_csv`.
        """
        return [name for key in (*self._SERIES, *self._DERIVED)
                for name in series_columns(key, self.n_modules,
                                           self.scenario.model.parametrisation)]

    @property
    def n_modules(self) -> int:
        """Number of modules n of the run."""
        return self.scenario.n_modules

    def to_csv(self, path: str | Path) -> Path:
        """Write the series to a CSV file, one row per tick.

        Columns named by coordinate and unit (:meth:`column_names`): the recorded series,
        then ``cables`` and ``tip_error``.

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        path = Path(path)
        columns = []
        for key in (*self._SERIES, *self._DERIVED):
            arr = getattr(self, key)
            columns.append(arr.reshape(arr.shape[0], -1))
        np.savetxt(path, np.hstack(columns), delimiter=",",
                   header=",".join(self.column_names()), comments="", fmt="%.17g")
        return path


#: Units of the configuration coordinates (kappa_i, phi_i) and of each series per
#: coordinate; one source for the CSV headers and the figure labels.
COORDINATE_UNITS: dict[str, str] = {"kappa": "1/m", "phi": "rad"}
_SERIES_UNITS: dict[str, tuple[str, str]] = {
    "q": ("1/m", "rad"), "qd": ("1/(m s)", "rad/s"), "q_r": ("1/m", "rad"),
    "qd_r": ("1/(m s)", "rad/s"), "qdd_r": ("1/(m s^2)", "rad/s^2"),
    # a generalized force on a curvature [1/m] is N m^2 (virtual work), on an angle N m
    "tau_c": ("N m^2", "N m"), "tau_e": ("N m^2", "N m"), "tau_e_hat": ("N m^2", "N m"),
    "s": ("1/(m s)", "rad/s"), "d_hat": ("1/(m s^2)", "rad/s^2"),
}  # fmt: skip


def coordinate_names(n_modules: int, chart: str = "kappa_phi") -> list[str]:
    """The names of the 2n configuration coordinates.

    Parameters
    ----------
    n_modules : int
        Number of modules n.
    chart : {"kappa_phi", "curvature_vector"}, optional
        The chart. Default ``"kappa_phi"``.

    Returns
    -------
    list of str
        ``["kappa_1", "phi_1", ..., "kappa_n", "phi_n"]`` (curvature vector: ``kappa_x_1``,
        ``kappa_y_1``, ...).
    """
    names = ("kappa_x", "kappa_y") if chart == "curvature_vector" else ("kappa", "phi")
    return [f"{c}_{i + 1}" for i in range(n_modules) for c in names]


def series_columns(key: str, n_modules: int, chart: str = "kappa_phi") -> list[str]:
    """CSV column names of one series of a result.

    ``q`` -> ``kappa_1 [1/m]``, ..., ``tau_c`` -> ``tau_c_kappa_1 [N m^2]``, ``cables`` ->
    ``cable_1_1 [m]`` (module, cable), ``t`` -> ``t [s]``.

    Parameters
    ----------
    key : str
        The series: a recorded series of :class:`SimulationResult` (``"t"``, ``"q"``, ...,
        ``"d_hat"``), ``"cables"`` or ``"tip_error"``.
    n_modules : int
        Number of modules n.
    chart : {"kappa_phi", "curvature_vector"}, optional
        The chart of the coordinates. Default ``"kappa_phi"``.

    Returns
    -------
    list of str
        One name (with its unit in brackets, where it has one) per column of the series.

    Raises
    ------
    KeyError
        For a ``key`` that is none of these series.
    """
    coords = coordinate_names(n_modules, chart)
    if key in _SERIES_UNITS:
        units = _SERIES_UNITS[key]
        if chart == "curvature_vector":  # both coordinates are curvatures
            units = (units[0], units[0])
        prefix = "" if key == "q" else f"{key}_"
        return [f"{prefix}{c} [{units[j % 2]}]" for j, c in enumerate(coords)]
    if key == "cables":
        return [f"cable_{i + 1}_{k + 1} [m]" for i in range(n_modules) for k in range(3)]
    if key in ("force", "tip_error"):
        unit = "N" if key == "force" else "m"
        return [f"{key}_{axis} [{unit}]" for axis in "xyz"]
    return {"t": ["t [s]"], "vdot_eq32": ["vdot_eq32"], "vdot_exact": ["vdot_exact"]}[key]


@functools.lru_cache(maxsize=16)
def _generated_hash(structure) -> str:
    return source_hash(structure)


def provenance(sc: Scenario, flavour: str = "default") -> dict:
    """Package and CasADi versions, the generated code's hash and the build flavour.

    Parameters
    ----------
    sc : Scenario
        The scenario (its robot and chart give the generated code's structure).
    flavour : {"default", "fma"}, optional
        How the simulation libraries that ran it were compiled (artifacts/build.py).

    Returns
    -------
    dict
        ``{"package": str, "casadi": str, "generated_hash": str, "flavour": str}``.
    """
    import casadi as ca

    structure = Structure.of(sc.robot, sc.model.parametrisation)
    return {"package": __version__, "casadi": ca.__version__,
            "generated_hash": _generated_hash(structure), "flavour": flavour}


#: A saved run's scenario text is a few kilobytes; its provenance and engine fields less.
_MAX_TEXT_BYTES = 1 << 20
#: What a .npy header may add to its array's bytes.
_NPY_HEADER_BYTES = 4096


def _expected_shapes(sc: Scenario) -> dict[str, tuple[int, ...]]:
    """The shape of every array a saved run of ``sc`` holds (to_npz), from its layouts."""
    n, ticks = sc.n_modules, sc.n_ticks
    shapes = {}
    for name, where in _RECORD_SOURCES.items():
        sl = record_columns(n, where)
        shapes[name] = (ticks,) if name in _SCALAR_SERIES else (ticks, sl.stop - sl.start)
    shapes.update(cables=(ticks, n, 3), tip_error=(ticks, 3),
                  final_state=(4 * n,), plant_params=(RobotParams.vector_size(n),),
                  gains_vector=(layout.gains().size,), options_vector=(layout.options().size,),
                  profile_vector=(layout.profile().size,))
    return shapes


def _bad(path: Path, problem: str) -> ValueError:
    return ValueError(f"load_result: {path} is not a saved SimulationResult ({problem})")


def _text_entry(archive: zipfile.ZipFile, path: Path, name: str) -> str:
    info = archive.getinfo(f"{name}.npy")
    if info.file_size > _MAX_TEXT_BYTES:
        raise _bad(path, f"{name} holds {info.file_size} bytes")
    with archive.open(info) as fh:
        value = np.lib.format.read_array(fh, allow_pickle=False)
    if value.shape != () or value.dtype.kind != "U":
        raise _bad(path, f"{name} must be one string, got {value.dtype} {value.shape}")
    return str(value)


def load_result(path: str | Path) -> SimulationResult:
    """Read a run that :meth:`SimulationResult.to_npz` saved back to an equal result.

    Everything is checked before it is used: the file is a zip of ``.npy`` arrays with no
    pickles; its scenario (read first, and never reading another file) gives every array's
    shape, so an entry is refused by its declared size before it is decompressed; each array
    is real float64 of that shape and finite; the times are the scenario's ticks; the gains,
    options and profile vectors are the scenario's; the engine is known. The derived
    ``cables`` and ``tip_error`` are recomputed on access from q, not taken from the file.

    Parameters
    ----------
    path : str or pathlib.Path
        The .npz file.

    Returns
    -------
    SimulationResult
        Equal to the saved one (bit-identical arrays, the scenario from its TOML).

    Raises
    ------
    ValueError
        When the file is not a saved run, naming the problem.
    """
    import json

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"load_result: no file {path}")
    needed = {*SimulationResult._SERIES, "final_state", "plant_params", "scenario_toml",
              "engine", "provenance"}
    try:
        archive = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise _bad(path, f"not a readable .npz: {exc}") from None
    with archive:
        try:
            names = {info.filename.removesuffix(".npy"): info for info in archive.infolist()}
            missing = sorted(needed - set(names))
            if missing:
                raise _bad(path, f"missing {missing}")
            sc = scenario_from_toml(_text_entry(archive, path, "scenario_toml"))
            engine = _text_entry(archive, path, "engine")
            provenance = json.loads(_text_entry(archive, path, "provenance"))
            shapes = _expected_shapes(sc)
            unknown = sorted(set(names) - set(shapes) - {"scenario_toml", "engine",
                                                         "provenance"})
            if unknown:
                raise _bad(path, f"unknown entries {unknown}")
            arrays = {}
            for name, shape in shapes.items():
                if name not in names:
                    continue
                limit = 8 * math.prod(shape) + _NPY_HEADER_BYTES
                if names[name].file_size > limit:
                    raise _bad(path, f"{name} declares {names[name].file_size} bytes, more "
                                     f"than its shape {shape} holds")
                with archive.open(names[name]) as fh:
                    value = np.lib.format.read_array(fh, allow_pickle=False)
                if value.dtype != np.float64 or value.shape != shape:
                    raise _bad(path, f"{name} must be float64 of shape {shape}, got "
                                     f"{value.dtype} {value.shape}")
                if not np.isfinite(value).all():
                    raise _bad(path, f"{name} holds non-finite values (a saved run is finite)")
                arrays[name] = value
        except ValueError as exc:
            if str(exc).startswith("load_result:"):
                raise
            raise _bad(path, str(exc).splitlines()[0]) from None
        except (zipfile.BadZipFile, OSError, EOFError, KeyError, zlib.error) as exc:
            raise _bad(path, f"a damaged entry: {exc}") from None
    if engine not in RESULT_ENGINES:
        raise _bad(path, f"engine must be one of {list(RESULT_ENGINES)}, got {engine!r}")
    if not isinstance(provenance, dict) or "package" not in provenance:
        raise _bad(path, "its provenance has no package version")
    if not np.array_equal(arrays["t"], np.arange(sc.n_ticks) * sc.run.period):
        raise _bad(path, "its times are not the scenario's ticks k * period")
    gains, options = control_vectors(sc.controller.gains, sc.control_options)
    for name, expected in (("gains_vector", gains), ("options_vector", options),
                           ("profile_vector", sc.impedance.profile_vector)):
        if name in arrays and not np.array_equal(arrays[name], expected):
            raise _bad(path, f"its {name} is not its scenario's")
    return SimulationResult(
        scenario=sc, engine=engine, provenance=provenance,
        **{k: arrays.get(k) for k in (*SimulationResult._SERIES, *SimulationResult._VECTORS)})
