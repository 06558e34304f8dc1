"""The closed-loop tick for a plant that is the controller's own model (issue 17 item 1).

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
vectors are equal (:func:`chunk_handle`), and a plant that differs from the model (every
Monte Carlo run) runs the general tick as before.

Its compiled ``chunk_shared`` is a cache entry of its own (``simshared-<hash>``, generated on
the first run with a plant equal to the model; a wheel ships the paper structure's), so the
general simulation library, which every run needs, compiles no more than before: the
inlined graph is about three times the general chunk's C (n = 2: 0.66 MB against 0.21 MB,
5.4 s against 1.9 s of gcc -O3).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import json
import sys
from pathlib import Path

import casadi as ca
import numpy as np

#: Name of the shared tick's parameter input: the nominal vector, which is the plant's too.
SHARED_PARAMS = "params_nominal"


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
    names = tick.name_in()
    if SHARED_PARAMS not in names or "params_true" not in names:
        raise ValueError(f"shared_tick: unexpected tick inputs {names}")
    nominal, true = names.index(SHARED_PARAMS), names.index("params_true")
    sx = tick.expand() if tick.is_a("MXFunction") else tick
    args = sx.sx_in()
    call = list(args)
    call[true] = args[nominal]  # the plant is the controller's model
    inputs = [a for k, a in enumerate(args) if k != true]
    return ca.Function("tick_shared", inputs, sx.call(call),
                       [n for k, n in enumerate(names) if k != true], tick.name_out(),
                       {"cse": True})


def shared_chunk(tick_shared: ca.Function, chunk_ticks: int) -> ca.Function:
    """``chunk_shared``: ``chunk_ticks`` shared ticks in one call (mapaccum over z), the
    constants entering once, like the general ``chunk`` (library.py)."""
    mapped = tick_shared.mapaccum("chunk_shared_mapped", chunk_ticks, 1)
    args = tick_shared.mx_in()
    return ca.Function("chunk_shared", args, mapped.call(args), tick_shared.name_in(),
                       tick_shared.name_out())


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

    def __init__(self, structure, substeps: int, impedance_form: str):
        from ..codegen.manifest import source_hash
        from ..runtime.build import build_library
        from ..runtime.cache import cached_entry
        from . import library

        self.structure, self.substeps, self.impedance_form = structure, substeps, impedance_form
        digest = hashlib.sha256(source_hash(structure).encode())
        here = Path(__file__).parent
        for name in (*library._SIM_SOURCES, "shared.py"):
            digest.update((here / name).read_bytes())
        digest.update(f"{substeps} {impedance_form} {library.CHUNK_TICKS}".encode())
        key = digest.hexdigest()[:20]
        directory = cached_entry(f"simshared-{key}", lambda out: self._generate(out, key),
                                 what="the shared-tick simulation C")
        manifest = json.loads((directory / "manifest.json").read_text())
        self.spec = library._spec("chunk_shared", manifest["functions"]["chunk_shared"])
        self._lib = ctypes.CDLL(str(build_library(directory)))

    def _generate(self, out: Path, key: str) -> None:
        from ..codegen.generator import renamed, work_sizes
        from ..codegen.manifest import dump_manifest
        from ..runtime.cache import cache_dir
        from . import library
        from .plant import plant_functions

        print(f"msrm_sym: generating the shared-tick simulation C (plant = model; "
              f"{self.substeps} RK4 substeps, {self.impedance_form} impedance; one-time, some "
              f"seconds) into {cache_dir()}", file=sys.stderr, flush=True)
        tick = plant_functions(self.structure, self.substeps, self.impedance_form)["tick"]
        fn = renamed(shared_chunk(shared_tick(tick), library.CHUNK_TICKS),
                     "msrm_simshared_chunk_shared")
        (out / "host").mkdir()
        cg = ca.CodeGenerator("msrm_simulation_shared.c", {"with_header": False,
                                                            "prefix": "msrm_simshared_"})
        cg.add(fn)
        cg.generate(str(out / "host") + "/")
        ports = {key: library._port_entries(library._ports(fn, key == "inputs"))
                 for key in ("inputs", "outputs")}
        manifest = {"source_hash": key, "options": {
            "substeps": self.substeps, "impedance_form": self.impedance_form,
            "chunk_ticks": library.CHUNK_TICKS, "structure": dict(self.structure.__dict__)},
            "functions": {"chunk_shared": {"symbol": fn.name(), **ports,
                                           "work": work_sizes(fn)}}}
        (out / "manifest.json").write_text(dump_manifest(manifest))

    def handle(self):
        """A new handle (own buffers) of ``chunk_shared``."""
        from ..runtime.compiled import FunctionHandle

        return FunctionHandle(self._lib, self.spec, None)


@functools.lru_cache(maxsize=8)
def shared_library(structure, substeps: int, impedance_form: str) -> SharedChunkLibrary:
    """The (cached) compiled shared chunk for these options."""
    return SharedChunkLibrary(structure, substeps, impedance_form)


def plant_is_model(inputs: dict) -> bool:
    """Whether a run's plant parameters are the controller's nominal ones, bit for bit."""
    return bool(np.array_equal(inputs["params_true"], inputs["params_nominal"]))


def chunk_handle(lib, inputs: dict):
    """A new handle of the chunk a run takes: ``chunk_shared`` when the plant is the model
    (:func:`plant_is_model`), else ``lib``'s general ``chunk``.

    Parameters
    ----------
    lib : SimulationLibrary
        The run's simulation library (structure and options).
    inputs : dict
        The run's constant inputs (engine.run_inputs).
    """
    # the shared tick is torque-driven (plant_functions' default actuation)
    if plant_is_model(inputs) and lib.actuation == "torque":
        return shared_library(lib.structure, lib.substeps, lib.impedance_form).handle()
    return lib.handle("chunk")
