"""The closed-loop tick for a plant that is the controller's own model.

When the plant's parameters equal the controller's nominal ones (no uncertainty), the
controller's M(q), C(q, qd), N(q) and the first RK4 stage's M(q) and h(q, qd) of the plant are
the same expressions of the same inputs. :func:`shared_tick` gives the tick with one
parameter input (``params_nominal``, also the plant's), expanded into one SX graph with
common-subexpression elimination, so that work is done once per tick (and the arc closed
forms, shared trigonometry and the load torque's Jacobian with it): about 20 % fewer
operations on the paper robot (benchmarks/bench_paper.py prints the counts).

Every merged expression is the same sequence of IEEE operations on the same values, so the
shared tick is bit-identical to the general tick called with ``params_true =
params_nominal`` (tests/test_shared_tick.py); the engine selects it by itself when the two
vectors are equal (:func:`chunk_kind`), and a plant that differs from the model (every
Monte Carlo run) runs the general tick as before.

A plant that differs from the model only in its dynamic parameters (every Monte Carlo and
``pu`` run: the uncertainty scales masses, stiffnesses, inertias and damping, never the
geometry, engine.UNCERTAIN_PARAMETERS) has the controller's kinematics: :func:`geometry_tick`
takes the plant's module lengths and tendon radii from ``params_nominal``, so CSE finds the
first RK4 stage's arc functions, positions and Jacobians in the controller's (paper tick:
9,062 -> 8,025 operations), bit-identical to the general tick whenever those entries are
equal (:func:`geometry_is_shared`), which the engine checks before it selects it.

Its compiled ``chunk_shared`` is a cache entry of its own (``simshared-<hash>``, generated on
the first run with a plant equal to the model; a wheel ships the paper structure's), so the
general simulation library, which every run needs, compiles no more than before. Its C is
predicated.py's, which skips the branch of each select that the select discards (the arc
functions' closed forms while |theta| < 1): n = 2, 0.34 MB of C, about 3 s of gcc -O3.
"""

from __future__ import annotations

import ctypes
import functools
import json
import sys
import threading
import weakref
from pathlib import Path

import casadi as ca
import numpy as np

from ..runtime.handle import FunctionHandle

#: Name of the shared tick's parameter input: the nominal vector, which is the plant's too.
SHARED_PARAMS = "params_nominal"
#: What a shared chunk shares -> its name: the whole model (plant = model), or the geometry.
SHARES = {"model": "chunk_shared", "geometry": "chunk_geometry"}
_SHARE_OF = {chunk: share for share, chunk in SHARES.items()}


def _plant_from_nominal(tick: ca.Function, name: str, entries: list[int] | None,
                        keep_plant_input: bool) -> ca.Function:
    """``tick`` expanded to SX with CSE, its plant reading ``params_true``'s ``entries``
    (None: all) from ``params_nominal``; ``keep_plant_input=False`` drops ``params_true``.
    Inputs are found by name, so the order of the rest may change."""
    names = tick.name_in()
    if SHARED_PARAMS not in names or "params_true" not in names:
        raise ValueError(f"{name}: unexpected tick inputs {names}")
    nominal, true = names.index(SHARED_PARAMS), names.index("params_true")
    sx = tick.expand() if tick.is_a("MXFunction") else tick
    args = sx.sx_in()
    call = list(args)
    if entries is None:
        call[true] = args[nominal]
    else:
        call[true] = ca.SX(args[true])
        for k in entries:
            call[true][k] = args[nominal][k]
    kept = [k for k in range(len(args)) if keep_plant_input or k != true]
    return ca.Function(name, [args[k] for k in kept], sx.call(call), [names[k] for k in kept],
                       tick.name_out(), {"cse": True})


def shared_tick(tick: ca.Function) -> ca.Function:
    """``tick_shared(z, q0, params_nominal, ..., forces) -> (z_next, record)``:
    ``tick`` (plant.py) with ``params_true := params_nominal``, expanded to SX with CSE.

    Parameters
    ----------
    tick : casadi.Function
        The general tick (plant.py), with inputs ``params_nominal`` and ``params_true``
        among the others (found by name, so the order of the rest may change).

    Returns
    -------
    casadi.Function
        The shared tick; its records and next state equal ``tick``'s for equal parameters.
    """
    return _plant_from_nominal(tick, "tick_shared", None, keep_plant_input=False)


#: The plant parameters that make its kinematics: the geometry of every module.
GEOMETRY = ("length", "tendon_radius")


def _geometry_indices(n_modules: int) -> list[int]:
    from .. import layout

    lay = layout.params(n_modules)
    return [lay.index(name, repetition=i) for i in range(n_modules) for name in GEOMETRY]


def geometry_tick(tick: ca.Function, n_modules: int) -> ca.Function:
    """``tick_geometry``: ``tick`` (same inputs) with the plant's geometry entries of
    ``params_true`` (:data:`GEOMETRY` of every module) read from ``params_nominal``, expanded
    to SX with CSE; equal to ``tick`` whenever those entries are equal."""
    return _plant_from_nominal(tick, "tick_geometry", _geometry_indices(n_modules),
                               keep_plant_input=True)


class SharedChunkLibrary:
    """The compiled ``chunk_shared`` of one structure and set of run options (module doc).

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    """

    def __init__(self, structure, substeps: int, impedance_form: str, share: str = "model"):
        from ..runtime.build import build_library
        from ..runtime.cache import cached_entry
        from . import library
        from .ssa import EMITTER_OPTIONS

        if share not in SHARES:
            raise ValueError(f"share must be one of {list(SHARES)}, got {share!r}")
        self.structure, self.substeps, self.impedance_form = structure, substeps, impedance_form
        self.share, self.name = share, SHARES[share]
        options = f"{substeps} {impedance_form} {library.CHUNK_TICKS} {EMITTER_OPTIONS}"
        key = library.entry_key(structure, (*library._SIM_SOURCES, "shared.py",
                                            "predicated.py", "ssa.py"),
                                options if share == "model" else f"{options} {share}")
        directory = cached_entry(f"simshared-{key}", lambda out: self._generate(out, key),
                                 what=f"the shared-tick simulation C ({share})")
        manifest = json.loads((directory / "manifest.json").read_text())
        self.spec = library._spec(self.name, manifest["functions"][self.name])
        self._lib = ctypes.CDLL(str(build_library(directory)))

    def _generate(self, out: Path, key: str) -> None:
        from ..codegen.manifest import dump_manifest
        from ..runtime.cache import cache_dir
        from . import library
        from .plant import plant_functions
        from .predicated import chunk_manifest, chunk_source

        what = "plant = model" if self.share == "model" else "the plant's geometry = model's"
        print(f"msrm_sym: generating the shared-tick simulation C ({what}; "
              f"{self.substeps} RK4 substeps, {self.impedance_form} impedance; one-time, some "
              f"seconds) into {cache_dir()}", file=sys.stderr, flush=True)
        tick = plant_functions(self.structure, self.substeps, self.impedance_form)["tick"]
        shared = (shared_tick(tick) if self.share == "model"
                  else geometry_tick(tick, self.structure.n_modules))
        symbol, ticks = f"msrm_simshared_{self.name}", library.CHUNK_TICKS
        (out / "host").mkdir()
        # The tick's discarded branches skipped (predicated.py), with CasADi's calling
        # convention: the handle calls it as it would call CasADi's mapaccum chunk.
        (out / "host" / "msrm_simulation_shared.c").write_text(
            chunk_source(shared, symbol, ticks))
        manifest = {"source_hash": key, "options": {
            "substeps": self.substeps, "impedance_form": self.impedance_form,
            "chunk_ticks": ticks, "structure": dict(self.structure.__dict__)},
            "share": self.share,
            "functions": {self.name: chunk_manifest(shared, symbol, ticks)}}
        (out / "manifest.json").write_text(dump_manifest(manifest))

    def handle(self) -> PredicatedChunkHandle:
        """A new handle (own buffers) of the chunk (``chunk_shared`` or ``chunk_geometry``)."""
        return PredicatedChunkHandle(self._lib, self.spec)


class PredicatedChunkHandle(FunctionHandle):
    """A handle of a predicated chunk (predicated.chunk_source): a FunctionHandle whose
    :meth:`run_ticks` computes only the first ticks of the chunk, for a run shorter than a
    chunk or its last, partial one (CasADi's general chunk always computes all of them)."""

    def __init__(self, lib: ctypes.CDLL, spec):
        super().__init__(lib, spec, None)
        self._ticks_entry = getattr(lib, f"{spec.symbol}_ticks")
        self._ticks_entry.restype = ctypes.c_int
        self._summary = np.zeros(1 + spec.outputs[1].shape[0])  # sum, then largest |.|
        self._summary_ref = ctypes.c_void_p(self._summary.ctypes.data)

    def run_ticks(self, count: int) -> tuple[float, np.ndarray]:
        """Compute the first ``count`` ticks (0 <= count <= the chunk's ticks) on the
        handle's ports: columns ``:count`` of ``z_next`` and ``record`` as a whole call
        writes them, the columns past them untouched. Raises ValueError for another count.

        Returns
        -------
        total : float
            The sum of every record entry written (predicated.chunk_source): finite only if
            each entry is.
        largest : numpy.ndarray
            (record size,) each entry's largest magnitude over these ticks (a view, rewritten
            by the next call): with ``total``, what divergence.check_records needs.
        """
        ticks = self.spec.outputs[0].shape[1]
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not (
                0 <= count <= ticks):
            raise ValueError(f"{self.spec.name}.run_ticks: count must be an integer in "
                             f"[0, {ticks}], got {count!r}")
        if self._ticks_entry(self._args[0], self._args[1], ctypes.c_longlong(int(count)),
                             self._summary_ref):
            raise RuntimeError(f"{self.symbol}_ticks returned an error")
        return float(self._summary[0]), self._summary[1:]


@functools.lru_cache(maxsize=8)
def shared_library(structure, substeps: int, impedance_form: str,
                   share: str = "model") -> SharedChunkLibrary:
    """The (cached) compiled shared chunk for these options (``share``: see :data:`SHARES`)."""
    return SharedChunkLibrary(structure, substeps, impedance_form, share)


def plant_is_model(inputs: dict) -> bool:
    """Whether a run's plant parameters are the controller's nominal ones, bit for bit."""
    return bool(np.array_equal(inputs["params_true"], inputs["params_nominal"]))


def geometry_is_shared(inputs: dict, n_modules: int) -> bool:
    """Whether a run's plant has the controller's geometry (:data:`GEOMETRY`), bit for bit."""
    k = _geometry_indices(n_modules)
    return bool(np.array_equal(inputs["params_true"][k], inputs["params_nominal"][k]))


def chunk_kind(lib, inputs: dict) -> str:
    """The chunk a run takes: ``"chunk_shared"`` when the plant is the model
    (:func:`plant_is_model`), ``"chunk_geometry"`` when only its dynamic parameters differ
    (:func:`geometry_is_shared`), else ``"chunk"``, the general one; the shared ticks are
    torque-driven (plant_functions' default actuation)."""
    if lib.actuation != "torque":
        return "chunk"
    if plant_is_model(inputs):
        return "chunk_shared"
    return "chunk_geometry" if geometry_is_shared(inputs, lib.structure.n_modules) else "chunk"


#: Per thread, per simulation library: chunk kind -> the handle its runs reuse (building one
#: costs ~0.2-0.4 ms, over 2 % of a paper run). engine.fused_rollout sets every input of the
#: handle, reads only what it wrote and leaves it on its own record buffer, so nothing of one
#: run reaches the next; threads have their own handles, so concurrent runs share no buffer.
_HANDLES = threading.local()


def chunk_handle(lib, inputs: dict):
    """The handle of the chunk a run takes (:func:`chunk_kind`), this thread's for ``lib``
    (made on first use, then reused by every run of the thread: simulate() and the studies'
    single runs).

    Parameters
    ----------
    lib : SimulationLibrary
        The run's simulation library (structure and options).
    inputs : dict
        The run's constant inputs (engine.run_inputs).
    """
    cache = getattr(_HANDLES, "by_library", None)
    if cache is None:
        cache = _HANDLES.by_library = weakref.WeakKeyDictionary()
    kind = chunk_kind(lib, inputs)
    handles = cache.setdefault(lib, {})
    if kind not in handles:
        handles[kind] = handle_of(lib, kind)
    return handles[kind]


def handle_of(lib, kind: str):
    """A new handle of chunk ``kind`` (``"chunk"``, ``"chunk_shared"``, ``"chunk_geometry"``)
    for ``lib``'s structure and options."""
    if kind == "chunk":
        return lib.handle("chunk")
    return shared_library(lib.structure, lib.substeps, lib.impedance_form,
                          _SHARE_OF[kind]).handle()
