"""Load the compiled simulation functions (plant, tick, fused chunk, shared and batched ticks).

The C is an artifact (artifacts/simulation.py: ``sim-``, ``simshared-`` and ``simb-``
entries, generated on first use and compiled like the model library); this module loads an
entry's library and gives handles of its functions. A wheel ships the entries the paper
scenario needs (:data:`SHIPPED_OPTIONS`), built when the wheel is built.

Every library is built in a flavour (``flavour=``, artifacts/build.py :data:`FLAVOURS`):
``"default"``, or ``"fma"`` (fused multiply-add, opt-in, a library of its own in the cache);
a call that names none takes ``$MSRM_FLAVOUR``, else ``"default"``.
"""

from __future__ import annotations

import ctypes
import functools
import json

import numpy as np

from ..artifacts.build import build_library, check_flavour, find_library
from ..artifacts.cache import find_entry
from ..artifacts.simulation import (
    BATCH_LANES,
    CHUNK_TICKS,
    SHARES,
    batched_entry,
    shared_entry,
    shared_entry_name,
    simulation_entry,
    simulation_parts,
)
from ..runtime.chunk_handle import PredicatedChunkHandle
from ..runtime.handle import CompiledSpec, FunctionHandle
from ..symbolic.model_functions import Structure
from ..symbolic.spec import Port

__all__ = ["BATCH_LANES", "CHUNK_TICKS", "SHARES", "SHIPPED_OPTIONS", "SHIPPED_TENDON_OPTIONS",
           "BatchedRollout", "SharedChunkLibrary", "SimulationLibrary", "batched_rollout",
           "built_shared_library", "check_flavour", "loaded_shared_library", "shared_library",
           "simulation_library"]

#: (RK4 substeps, impedance form) of the simulation libraries a wheel ships for the committed
#: structure: what ``simulate("paper")`` and ``msrm-sym reproduce`` use.
SHIPPED_OPTIONS = ((1, "configuration"), (1, "task"))
#: (RK4 substeps, impedance form) a wheel also ships tendon-driven, in both charts: the
#: report's tendon-driven comparison (analysis/charts_report.py).
SHIPPED_TENDON_OPTIONS = ((1, "configuration"),)


def _spec(name: str, entry: dict) -> CompiledSpec:
    """The runtime's view of one function, from the entry's manifest."""
    # the shared chunks' entries (codegen/backends/predicated.py) name no units
    ports = [tuple(Port(e["name"], tuple(e["shape"]), e.get("unit", ""),
                        e.get("description", "")) for e in entry[key])
             for key in ("inputs", "outputs")]
    return CompiledSpec(name, ports[0], ports[1], entry["symbol"], entry["work"],
                        entry["symbol"], entry["work"], entry.get("description", ""))


class SimulationLibrary:
    """Compiled ``load_torque``, ``plant_period``, ``tick`` and ``chunk`` (mapaccum).

    ``chunk`` is the tick's mapaccum over :data:`CHUNK_TICKS` ticks. The functions are loaded
    from the entry's manifest (ports and work sizes), which the entry's recorded hashes vouch
    for; nothing is derived unless the entry has to be generated.

    Parameters
    ----------
    structure : Structure
        The model structure (number of modules, mass location, parametrisation).
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    actuation : str, optional
        What drives the plant: ``"torque"`` (default) or ``"tendons"``
        (``msrm_sym.layout.ACTUATIONS``).
    flavour : {"default", "fma"}, optional
        The build flavour (default ``"default"``; :func:`check_flavour`).

    Raises
    ------
    ValueError, FlavourUnavailableError
        For another flavour, or ``"fma"`` on a CPU without fused multiply-add.
    """

    def __init__(self, structure: Structure, substeps: int, impedance_form: str,
                 actuation: str = "torque", flavour: str = "default"):
        self.structure, self.substeps, self.impedance_form = structure, substeps, impedance_form
        self.actuation, self.flavour = actuation, check_flavour(flavour)
        directory = simulation_entry(structure, substeps, impedance_form, actuation)
        manifest = json.loads((directory / "manifest.json").read_text())
        self.specs = {name: _spec(name, entry) for name, entry in manifest["functions"].items()}
        # the entry's C and its split parts (simpart- entries) make one library
        self._lib = ctypes.CDLL(str(build_library(directory, flavour=self.flavour,
                                                  parts=simulation_parts(directory))))

    def handle(self, name: str) -> FunctionHandle:
        """A new handle (own buffers) of function ``name``.

        Parameters
        ----------
        name : str
            ``"load_torque"``, ``"plant_period"``, ``"tick"`` or ``"chunk"`` (:attr:`specs`).

        Returns
        -------
        FunctionHandle
        """
        return FunctionHandle(self._lib, self.specs[name], None)


@functools.lru_cache(maxsize=8)
def _simulation_library(structure, substeps, impedance_form, actuation, flavour):
    return SimulationLibrary(structure, substeps, impedance_form, actuation, flavour)


def simulation_library(structure: Structure, substeps: int, impedance_form: str,
                       actuation: str = "torque", flavour: str | None = None):
    """The (cached) compiled simulation library for these options.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    actuation : str, optional
        ``"torque"`` (default) or ``"tendons"`` (``msrm_sym.layout.ACTUATIONS``).
    flavour : {"default", "fma"} or None, optional
        The build flavour; None (default): ``$MSRM_FLAVOUR``, else ``"default"``.

    Returns
    -------
    SimulationLibrary

    Raises
    ------
    ValueError, FlavourUnavailableError
        As :func:`check_flavour`.
    """
    return _simulation_library(structure, substeps, impedance_form, actuation,
                               check_flavour(flavour))


simulation_library.cache_clear = _simulation_library.cache_clear  # type: ignore[attr-defined]



class SharedChunkLibrary:
    """Compiled ``chunk_shared`` or ``chunk_geometry`` of one structure and options.

    control/closed_loop.py's shared ticks, as predicated C, :data:`CHUNK_TICKS` ticks a call.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    share : {"model", "geometry"}, optional
        What the plant shares with the model (:data:`SHARES`): everything (``chunk_shared``,
        default) or the geometry (``chunk_geometry``).
    flavour : {"default", "fma"}, optional
        The build flavour (default ``"default"``; :func:`check_flavour`).

    Raises
    ------
    ValueError
        For another ``share`` or flavour.
    FlavourUnavailableError
        For ``"fma"`` on a CPU without fused multiply-add.
    """

    def __init__(self, structure, substeps: int, impedance_form: str, share: str = "model",
                 flavour: str = "default"):
        self.flavour = check_flavour(flavour)
        directory = shared_entry(structure, substeps, impedance_form, share)
        self.structure, self.substeps, self.impedance_form = structure, substeps, impedance_form
        self.share, self.name = share, SHARES[share]
        manifest = json.loads((directory / "manifest.json").read_text())
        self.spec = _spec(self.name, manifest["functions"][self.name])
        self._lib = ctypes.CDLL(str(build_library(directory, flavour=self.flavour)))

    def handle(self) -> PredicatedChunkHandle:
        """A new handle (own buffers) of the chunk, ``chunk_shared`` or ``chunk_geometry``.

        Returns
        -------
        PredicatedChunkHandle
        """
        return PredicatedChunkHandle(self._lib, self.spec)


#: The shared chunk libraries this process has loaded, by (structure, substeps, impedance
#: form, share, flavour): :func:`shared_library`'s cache, which :func:`loaded_shared_library`
#: looks up.
_LOADED_SHARED: dict[tuple, SharedChunkLibrary] = {}


def loaded_shared_library(structure, substeps: int, impedance_form: str, share: str,
                          flavour: str) -> SharedChunkLibrary | None:
    """The shared chunk library loaded in this process, or None.

    What :func:`shared_library` has returned for these options; nothing is built or loaded.

    Parameters
    ----------
    structure, substeps, impedance_form, share, flavour
        As :func:`shared_library` (``flavour``: ``"default"`` or ``"fma"``).

    Returns
    -------
    SharedChunkLibrary or None
    """
    return _LOADED_SHARED.get((structure, substeps, impedance_form, share, flavour))


def built_shared_library(structure, substeps: int, impedance_form: str, share: str,
                         flavour: str) -> SharedChunkLibrary | None:
    """The shared chunk library if it is loaded or built, else None (nothing is built).

    Loaded here from the shipped store or the cache when both its C entry and its compiled
    library are there (what :class:`SharedChunkLibrary` would otherwise generate and compile).

    Parameters
    ----------
    structure, substeps, impedance_form, share, flavour
        As :func:`shared_library` (``flavour``: ``"default"`` or ``"fma"``).

    Returns
    -------
    SharedChunkLibrary or None
    """
    loaded = loaded_shared_library(structure, substeps, impedance_form, share, flavour)
    if loaded is not None:
        return loaded
    entry = find_entry(shared_entry_name(structure, substeps, impedance_form, share))
    if entry is None or find_library(entry, flavour=flavour) is None:
        return None
    return shared_library(structure, substeps, impedance_form, share, flavour)


def shared_library(structure, substeps: int, impedance_form: str, share: str = "model",
                   flavour: str | None = None) -> SharedChunkLibrary:
    """The (cached) compiled shared chunk for these options.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    share : {"model", "geometry"}, optional
        What the plant shares with the model (:data:`SHARES`; default ``"model"``).
    flavour : {"default", "fma"} or None, optional
        The build flavour; None (default): ``$MSRM_FLAVOUR``, else ``"default"``.

    Returns
    -------
    SharedChunkLibrary

    Raises
    ------
    ValueError, FlavourUnavailableError
        For another ``share``; as :func:`check_flavour`.
    """
    key = (structure, substeps, impedance_form, share, check_flavour(flavour))
    if key not in _LOADED_SHARED:  # two threads may both load it; one library is kept
        _LOADED_SHARED.setdefault(key, SharedChunkLibrary(*key))
    return _LOADED_SHARED[key]


shared_library.cache_clear = _LOADED_SHARED.clear  # type: ignore[attr-defined]


class BatchedRollout:
    """The closed-loop ``tick`` of several independent plants per compiled call.

    The plants advance in lock-step (C from :mod:`msrm_sym.codegen.backends.lanes`).

    ``lanes`` plants share one call and each SIMD instruction; more plants run as groups of
    ``lanes``. Every plant has its own state and its own inputs (nominal and true parameters,
    gains, options, profile, forces, q0), so a Monte Carlo or a sweep passes one row per run. Each
    plant's result is bit-identical to the fused engine's ``tick``.

    Parameters
    ----------
    structure : Structure
        The model structure (number of modules, mass location, parametrisation).
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    lanes : int, optional
        Plants per vector (a power of two; default :data:`BATCH_LANES`).
    share : {None, "geometry"}, optional
        None (default): the general tick; ``"geometry"``: the tick for plants with the
        model's geometry.
    flavour : {"default", "fma"}, optional
        The build flavour (default ``"default"``; :func:`check_flavour`).

    Raises
    ------
    ValueError
        For another ``share`` or flavour.
    FlavourUnavailableError
        For ``"fma"`` on a CPU without fused multiply-add.
    """

    def __init__(self, structure: Structure, substeps: int, impedance_form: str,
                 lanes: int = BATCH_LANES, share: str | None = None, flavour: str = "default"):
        self.flavour = check_flavour(flavour)
        directory = batched_entry(structure, substeps, impedance_form, lanes, share)
        self.structure, self.substeps, self.impedance_form = structure, substeps, impedance_form
        self.lanes, self.share = int(lanes), share
        manifest = json.loads((directory / "manifest.json").read_text())
        self.input_names = [e["name"] for e in manifest["inputs"]]
        self.input_sizes = [e["size"] for e in manifest["inputs"]]
        self.state_size, self.record_size = manifest["state_size"], manifest["record_size"]
        lib = ctypes.CDLL(str(build_library(directory, flavour=self.flavour)))
        self._run = lib.msrm_simb_run
        self._run.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        self._run.restype = ctypes.c_int
        self._run_columns = lib.msrm_simb_run_columns
        self._run_columns.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p,
                                      ctypes.c_void_p, ctypes.c_long, ctypes.c_int,
                                      ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        self._run_columns.restype = ctypes.c_int

    def run(self, z0: np.ndarray, inputs: dict[str, np.ndarray], n_ticks: int,
            records: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """Advance P plants by ``n_ticks`` controller periods.

        Parameters
        ----------
        z0 : numpy.ndarray
            (P, state_size) initial tick states [k, q, qd, controller state].
        inputs : dict of str to numpy.ndarray
            Every tick input after ``z`` (:attr:`input_names`), each (P, size) or (size,)
            (the same for every plant).
        n_ticks : int
            Ticks to run (>= 0).
        records : bool, optional
            Keep every tick's record (default True).

        Returns
        -------
        z : numpy.ndarray
            (P, state_size) states after ``n_ticks`` ticks.
        records : numpy.ndarray or None
            (n_ticks, P, record_size) (control/closed_loop.record_layout), or None.

        Raises
        ------
        ValueError
            When an array has the wrong shape, an input is missing or unknown, or n_ticks < 0.
        """
        z0, n_ticks, rows = self._checked(z0, inputs, n_ticks)
        n_plants, lanes = z0.shape[0], self.lanes
        z_out = np.empty_like(z0)
        rec = np.empty((n_ticks, n_plants, self.record_size)) if records else None
        for start in range(0, n_plants, lanes):
            count = min(lanes, n_plants - start)
            z, consts, pointers = self._lanes(z0, rows, start)
            out = np.empty((n_ticks, self.record_size, lanes)) if records else None
            self._run(n_ticks, z.ctypes.data, pointers,
                      out.ctypes.data if records else None)
            z_out[start:start + count] = z.T[:count]
            if records:
                rec[:, start:start + count] = out.transpose(0, 2, 1)[:, :count]
        return z_out, rec

    def run_columns(self, z0: np.ndarray, inputs: dict[str, np.ndarray], n_ticks: int,
                    columns: np.ndarray, out: np.ndarray | None = None, offset: int = 0,
                    largest: np.ndarray | None = None,
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`run` keeping only some record entries, plant by plant.

        What a study needs (t, q, qd, q_r: 13 of the paper tick's 84 entries), written by the
        C straight into its final place.

        Parameters
        ----------
        z0, inputs, n_ticks
            As in :meth:`run`.
        columns : numpy.ndarray
            Record entries to keep (indices into control/closed_loop.record_layout), shape (m,).
        out : numpy.ndarray, optional
            Where to write them: C-contiguous float, shape (lanes, T, m) with T >=
            ``offset + n_ticks``, for at most ``lanes`` plants (a study's group writes its
            chunks of ticks into one array).
        offset : int, optional
            The first tick's row in ``out``.
        largest : numpy.ndarray, optional
            Filled with each plant's largest magnitude of each kept entry over these ticks
            (C-contiguous float, shape (P, m); NaN entries do not count, ``finite`` flags
            them): the divergence bounds without reading the series back.

        Returns
        -------
        z : numpy.ndarray
            (P, state_size) states after ``n_ticks`` ticks.
        series : numpy.ndarray
            (P, n_ticks, m): entry ``columns[i]`` of plant ``p``'s record of tick ``k`` at
            ``[p, k, i]`` (a view of ``out`` when given): each plant's rows laid out as
            the single rollout's records.
        finite : numpy.ndarray
            (P,) bool: every entry of every record of the plant was finite (all entries,
            not only the kept ones: the test of divergence.check_records).

        Raises
        ------
        ValueError
            As :meth:`run`; for a column outside the record, or an unfit ``out``.
        """
        z0, n_ticks, rows = self._checked(z0, inputs, n_ticks)
        keep = np.ascontiguousarray(columns, dtype=np.intc)
        if keep.ndim != 1 or (keep.size and not 0 <= keep.min() <= keep.max()
                              < self.record_size):
            raise ValueError(f"columns must be a 1-D array of record indices in "
                             f"[0, {self.record_size}), got {columns!r}")
        n_plants, lanes, m = z0.shape[0], self.lanes, keep.size
        offset = int(offset)
        if out is not None and (n_plants > lanes or out.ndim != 3 or out.shape[0] != lanes
                                or out.shape[2] != m or not 0 <= offset
                                or offset + n_ticks > out.shape[1] or out.dtype != float
                                or not out.flags.c_contiguous):
            raise ValueError(f"out must be a C-contiguous float array of shape ({lanes}, "
                             f">= {offset + n_ticks}, {m}) for at most {lanes} plants, got "
                             f"{getattr(out, 'shape', out)} for {n_plants}")
        if largest is not None and (not isinstance(largest, np.ndarray)
                                    or largest.shape != (n_plants, m)
                                    or largest.dtype != float
                                    or not largest.flags.c_contiguous
                                    or not largest.flags.writeable):
            raise ValueError(f"largest must be a writeable C-contiguous float array of shape "
                             f"({n_plants}, {m}), got {getattr(largest, 'shape', largest)}")
        z_out = np.empty_like(z0)
        finite = np.empty(n_plants, dtype=bool)
        bad = np.empty(lanes)
        group_largest = None if largest is None else np.empty((lanes, m))
        if out is None:
            series = np.empty((n_plants + lanes - 1) // lanes * lanes * n_ticks * m)
            series = series.reshape(-1, n_ticks, m)
            stride, base = n_ticks * m, 0
        else:
            series, stride, base = out, out.shape[1] * m, offset * m
        for start in range(0, n_plants, lanes):
            count = min(lanes, n_plants - start)
            z, _consts, pointers = self._lanes(z0, rows, start)
            where = series.ctypes.data + 8 * (start * stride + base)
            self._run_columns(n_ticks, z.ctypes.data, pointers, where, stride, m,
                              keep.ctypes.data, bad.ctypes.data,
                              None if largest is None else group_largest.ctypes.data)
            z_out[start:start + count] = z.T[:count]
            finite[start:start + count] = ~np.isnan(bad[:count])
            if largest is not None:
                largest[start:start + count] = group_largest[:count]
        return z_out, series[:n_plants, offset:offset + n_ticks], finite

    def _checked(self, z0, inputs, n_ticks) -> tuple[np.ndarray, int, list[np.ndarray]]:
        """(z0 (P, nz), n_ticks, every input as (P, size)) after checking them."""
        z0 = np.asarray(z0, dtype=float)
        if z0.ndim != 2 or z0.shape[1] != self.state_size:
            raise ValueError(f"z0 must have shape (P, {self.state_size}), got {z0.shape}")
        n_ticks = int(n_ticks)
        if n_ticks < 0:
            raise ValueError(f"n_ticks must be >= 0, got {n_ticks}")
        unknown = set(inputs) - set(self.input_names)
        missing = set(self.input_names) - set(inputs)
        if unknown or missing:
            raise ValueError(f"inputs: unknown {sorted(unknown)}, missing {sorted(missing)}; "
                             f"expected {self.input_names}")
        n_plants = z0.shape[0]
        rows = []
        for name, size in zip(self.input_names, self.input_sizes):
            value = np.asarray(inputs[name], dtype=float)
            if value.shape == (size,):
                value = np.broadcast_to(value, (n_plants, size))
            if value.shape != (n_plants, size):
                raise ValueError(f"inputs[{name!r}] must have shape ({size},) or "
                                 f"({n_plants}, {size}), got {value.shape}")
            rows.append(value)
        return z0, n_ticks, rows

    def _lanes(self, z0: np.ndarray, rows: list[np.ndarray], start: int) -> tuple:
        """The struct-of-arrays state, inputs and their pointer array of the plants from
        ``start`` (the last group padded with the first plants)."""
        group = np.arange(start, start + self.lanes) % z0.shape[0]
        z = np.ascontiguousarray(z0[group].T)
        consts = [np.ascontiguousarray(v[group].T) for v in rows]
        pointers = (ctypes.c_void_p * len(consts))(*[c.ctypes.data for c in consts])
        return z, consts, pointers


@functools.lru_cache(maxsize=8)
def _batched_rollout(structure, substeps, impedance_form, lanes, share, flavour):
    return BatchedRollout(structure, substeps, impedance_form, lanes, share, flavour)


def batched_rollout(structure: Structure, substeps: int, impedance_form: str,
                    lanes: int = BATCH_LANES, share: str | None = None,
                    flavour: str | None = None) -> BatchedRollout:
    """The (cached) compiled batched rollout for these options.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    lanes : int, optional
        Plants per vector (a power of two; default :data:`BATCH_LANES`).
    share : {None, "geometry"}, optional
        ``"geometry"``: the tick for plants with the model's geometry (engines/plan.py).
    flavour : {"default", "fma"} or None, optional
        The build flavour; None (default): ``$MSRM_FLAVOUR``, else ``"default"``.

    Returns
    -------
    BatchedRollout

    Raises
    ------
    ValueError, FlavourUnavailableError
        For another ``share``; as :func:`check_flavour`.
    """
    return _batched_rollout(structure, substeps, impedance_form, int(lanes), share,
                            check_flavour(flavour))


batched_rollout.cache_clear = _batched_rollout.cache_clear  # type: ignore[attr-defined]
