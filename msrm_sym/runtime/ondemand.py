"""The compiled model of a structure other than the committed one, built one function at a time.

The committed structure (two modules) ships all its functions in three role files. Another
structure is generated into the cache on first use; generating and compiling every function
there took 45 s for 4 modules and grew as n^2.4, although a simulation
calls one of the model's 22 functions (``initial_state``; its result calls ``tip_pose`` and
``cable_lengths`` when the tip error or the cables are read). Here each function is
derived, generated (host C with its ``<symbol>_batch`` map) and compiled into a cache entry
of its own (``fn-<hash>``) the first time it is called (or in the background after
:meth:`OnDemandModel.prefetch`), so the first use costs what it uses; the list of names is
an entry too (``index-<hash>``), so a warm cache derives nothing. The C symbols, ports and
work sizes are those of the full generated directory (same ``renamed`` wrapper, same CasADi
code and text passes), and the results are bit-identical to it (tests/test_ondemand.py).
"""

from __future__ import annotations

import concurrent.futures
import ctypes
import functools
import hashlib
import json
import os
import sys
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path

from ..codegen.backends import casadi_c
from ..codegen.backends.casadi_c import renamed, work_sizes
from ..codegen.catalog import exported_symbol
from ..codegen.manifest import dump_manifest, source_hash
from ..codegen.templates import BACKENDS, BATCH_SIZE
from ..control.step import control_functions
from ..facade import ModelBase
from ..params import RobotParams
from ..symbolic.model_functions import Structure, model_functions
from ..symbolic.spec import FunctionSpec, LazySpecs
from .build import build_library, find_compiler
from .cache import cache_dir, cached_entry
from .compiled import CompiledModel, manifest_ports
from .handle import CompiledSpec, check_library_function

__all__ = ["OnDemandModel", "function_entry", "function_index"]

def _in_background(directory: Path) -> tuple[int, concurrent.futures.Future]:
    """(this process id, the future of ``build_library(directory)`` run by a new thread; the
    compiler is a separate process, so the thread only waits). A process forked meanwhile
    has no such thread: :meth:`OnDemandModel._build` compiles itself there."""
    future: concurrent.futures.Future = concurrent.futures.Future()

    def run() -> None:
        try:
            future.set_result(build_library(directory))
        except BaseException as exc:  # handed to the caller of result()
            future.set_exception(exc)

    threading.Thread(target=run, name="msrm-compile", daemon=True).start()
    return os.getpid(), future


def _key(structure: Structure, *parts: str) -> str:
    digest = hashlib.sha256(source_hash(structure).encode())
    digest.update(Path(__file__).read_bytes())
    digest.update(" ".join((str(BATCH_SIZE), *parts)).encode())
    return digest.hexdigest()[:20]


def _specs(structure: Structure) -> Mapping[str, FunctionSpec]:
    """Every function of ``structure`` (model, then controllers); model specs are built on
    access, the controllers' all at once (control_functions)."""
    class _All(Mapping):
        def __getitem__(self, name: str) -> FunctionSpec:
            model = model_functions(structure)
            return model[name] if name in model else control_functions(structure)[name]

        def __iter__(self) -> Iterator[str]:
            yield from model_functions(structure)
            yield from control_functions(structure)

        def __len__(self) -> int:
            return sum(1 for _ in self)

    return _All()


def function_index(structure: Structure) -> dict:
    """The function names of ``structure`` (cache entry ``index-<hash>``).

    Parameters
    ----------
    structure : Structure
        Number of modules, mass location and parametrisation.

    Returns
    -------
    dict
        ``{"source_hash": str, "structure": dict, "batch_size": int, "functions": [name]}``.
    """
    def build(out: Path) -> None:
        index = {"source_hash": source_hash(structure), "structure": dict(structure.__dict__),
                 "batch_size": BATCH_SIZE, "functions": list(_specs(structure))}
        (out / "manifest.json").write_text(dump_manifest(index))

    entry = cached_entry(f"index-{_key(structure, 'index')}", build,
                         what=f"the function list of {dict(structure.__dict__)}")
    return json.loads((entry / "manifest.json").read_text())


def _port_json(port) -> dict:
    return {"name": port.name, "shape": list(port.shape), "unit": port.unit}


def _generate_function(structure: Structure, name: str, out: Path) -> None:
    find_compiler()  # before the derivation and generation, not after them
    spec = _specs(structure)[name]
    symbol = exported_symbol(spec)
    print(f"msrm_sym: generating {name} for {dict(structure.__dict__)} (one-time) into "
          f"{cache_dir()}", file=sys.stderr, flush=True)
    fn = renamed(spec.function, symbol)
    mapped = fn.map(f"{symbol}_batch", "serial", BATCH_SIZE, [], [])
    source, casadi_header = casadi_c.render("msrm_function", [fn, mapped],
                                            dict(BACKENDS["host"].casadi_options,
                                                 prefix=f"{symbol}_"))
    (out / "host").mkdir()
    (out / "host" / "msrm_function.c").write_text(source)
    (out / "host" / "msrm_function.h").write_text(casadi_header)
    entry = {"role": spec.role, "description": spec.description, "equation": spec.equation,
             "inputs": [_port_json(p) for p in spec.inputs],
             "outputs": [_port_json(p) for p in spec.outputs],
             "symbol": symbol, "work": work_sizes(fn),
             "batch_symbol": f"{symbol}_batch", "batch_work": work_sizes(mapped)}
    (out / "manifest.json").write_text(dump_manifest(
        {"source_hash": source_hash(structure), "structure": dict(structure.__dict__),
         "batch_size": BATCH_SIZE, "function": {name: entry}}))


def function_entry(structure: Structure, name: str) -> Path:
    """The cache entry ``fn-<hash>`` of one function, generated when absent.

    It holds the function's C source and header under ``host`` (the function and its batch
    map) and ``manifest.json``.

    Parameters
    ----------
    structure : Structure
        Number of modules, mass location and parametrisation.
    name : str
        A function name of ``structure`` (:func:`function_index`).

    Returns
    -------
    pathlib.Path
        The entry directory (compile it with :func:`msrm_sym.runtime.build.build_library`).
    """
    return cached_entry(f"fn-{_key(structure, 'function', name)}",
                        lambda out: _generate_function(structure, name, out),
                        what=f"the generated C of {name} for {dict(structure.__dict__)}")


class OnDemandModel(CompiledModel):
    """A compiled model whose functions are each generated and compiled on first call.

    A :class:`~msrm_sym.runtime.compiled.CompiledModel` whose functions are each generated
    and compiled on their first call (module docstring); same methods, same results.

    Made by :func:`msrm_sym.load` for any structure but the committed one. ``library_path``
    is None (one library per function: ``libraries`` maps the built ones to their paths).

    Parameters
    ----------
    params : RobotParams
        The parameters whose vector the methods use by default.
    structure : Structure
        The structure of ``params`` and the parametrisation.
    """

    def __init__(self, params: RobotParams, structure: Structure):
        index = function_index(structure)
        self.structure = structure
        self.library_path = None
        self.libraries: dict[str, Path] = {}
        self.manifest = index
        self.batch_size = int(index["batch_size"])
        self._libs: dict[str, ctypes.CDLL] = {}
        self._compiling: dict[str, tuple[int, concurrent.futures.Future]] = {}
        self._functions: dict = {}
        self._functions_lock = threading.Lock()
        # Name -> CompiledSpec; the first access of a name builds (or finds) its library.
        specs = LazySpecs({name: functools.partial(self._build, name)
                           for name in index["functions"]})
        ModelBase.__init__(self, params, specs)

    def prefetch(self, *names: str) -> None:
        """Generate ``names`` now and compile them in a background thread.

        Their compiler then runs beside other work (``simulate`` builds ``initial_state``
        while it generates and compiles the simulation library); the first call waits for
        it.

        Parameters
        ----------
        *names : str
            Function names (unknown ones are a KeyError).

        Raises
        ------
        KeyError
            For an unknown function name.
        """
        for name in names:
            if name not in self.specs:
                raise KeyError(f"unknown function {name!r}")
            with self.specs.lock:  # type: ignore[attr-defined]
                if name in self._libs or name in self._compiling:
                    continue
                directory = function_entry(self.structure, name)
                self._compiling[name] = _in_background(directory)

    def _build(self, name: str) -> CompiledSpec:
        directory = function_entry(self.structure, name)
        e = json.loads((directory / "manifest.json").read_text())["function"][name]
        spec = CompiledSpec(name=name, inputs=manifest_ports(e["inputs"]),
                            outputs=manifest_ports(e["outputs"]),
                            symbol=e["symbol"], work=e["work"], batch_symbol=e["batch_symbol"],
                            batch_work=e["batch_work"], description=e["description"])
        pid, pending = self._compiling.pop(name, (None, None))
        path = pending.result() if pending is not None and pid == os.getpid() else (
            build_library(directory))
        lib = ctypes.CDLL(str(path))
        check_library_function(lib, spec.symbol, spec, spec.work, None)
        check_library_function(lib, spec.batch_symbol, spec, spec.batch_work, self.batch_size)
        self._libs[name], self.libraries[name] = lib, path
        return spec

    def library_of(self, name: str) -> ctypes.CDLL:
        """The library of function ``name``, generated and compiled on first use.

        Parameters
        ----------
        name : str
            A key of ``specs``.

        Returns
        -------
        ctypes.CDLL
        """
        self.spec(name)  # builds it on first use
        return self._libs[name]
