"""The generated C of one function of a structure, as a cache entry of its own.

For a structure other than the committed one, each function is derived, generated (host C
with its ``<symbol>_batch`` map) and compiled into a cache entry of its own (``fn-<hash>``)
the first time it is needed; the list of names is an entry too (``index-<hash>``), so a warm
cache derives nothing. The C symbols, ports and work sizes are those of the full generated
directory (same ``renamed`` wrapper, same CasADi code and text passes), so the results are
bit-identical to it (tests/test_ondemand.py). runtime/ondemand.py loads these entries.
"""

from __future__ import annotations

import concurrent.futures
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
from ..codegen.manifest import dump_manifest, port_entry, source_hash
from ..codegen.templates import BACKENDS, BATCH_SIZE
from ..control.step import control_functions
from ..symbolic.model_functions import Structure, model_functions
from ..symbolic.spec import FunctionSpec
from .build import build_library, find_compiler
from .cache import cache_dir, cached_entry

__all__ = ["FUNCTION_OPTIMISATION", "LARGE_FUNCTION_INSTRUCTIONS", "build_function",
           "build_in_background", "function_entry", "function_index", "function_optimisation"]

#: The optimisation level of a model function of another structure: it runs once per call
#: from Python, not in the simulator's hot tick (-O3), and its first use is dominated by the
#: compiler. -O2 calls as fast as -O3 and compiles in less time; -O1 would compile faster
#: still but call twice as slow (benchmarks/README.md, first use). Same bits at every level
#: (-ffp-contract=off).
FUNCTION_OPTIMISATION = "-O2"
#: A function of more CasADi instructions than this compiles at -O0 instead (docs/design.md
#: §8, "First use"): the analysis functions of large structures (coriolis_matrix from 6
#: modules, linearized_dynamics from 4), whose one basic block costs the optimiser minutes.
LARGE_FUNCTION_INSTRUCTIONS = 40_000


def function_optimisation(n_instructions: int) -> str:
    """The optimisation level a model function of this size compiles at.

    Parameters
    ----------
    n_instructions : int
        The function's CasADi instruction count (its manifest's ``work``).

    Returns
    -------
    str
        :data:`FUNCTION_OPTIMISATION`, or ``"-O0"`` above
        :data:`LARGE_FUNCTION_INSTRUCTIONS`.
    """
    return "-O0" if n_instructions > LARGE_FUNCTION_INSTRUCTIONS else FUNCTION_OPTIMISATION


def build_function(directory: Path) -> Path:
    """Compile a per-function entry at the level its size calls for.

    :func:`function_optimisation` of the entry's instruction count.

    Parameters
    ----------
    directory : pathlib.Path
        The entry to compile (:func:`function_entry`).

    Returns
    -------
    pathlib.Path
        The compiled library.
    """
    manifest = json.loads((Path(directory) / "manifest.json").read_text())
    size = max(int(f["work"]["n_instructions"]) for f in manifest["function"].values())
    return build_library(directory, optimisation=function_optimisation(size))


def build_in_background(directory: Path) -> tuple[int, concurrent.futures.Future]:
    """Compile an entry's library in a new thread (the compiler runs as a process).

    A process forked meanwhile has no such thread: the loader compiles itself there.

    Parameters
    ----------
    directory : pathlib.Path
        The entry to compile (:func:`function_entry`).

    Returns
    -------
    pid : int
        This process's id.
    future : concurrent.futures.Future
        The future of ``build_function(directory)``.
    """
    future: concurrent.futures.Future = concurrent.futures.Future()

    def run() -> None:
        try:
            future.set_result(build_function(directory))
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
             "inputs": [port_entry(p) for p in spec.inputs],
             "outputs": [port_entry(p) for p in spec.outputs],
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
        The entry directory (compile it with :func:`msrm_sym.artifacts.build.build_library`).
    """
    return cached_entry(f"fn-{_key(structure, 'function', name)}",
                        lambda out: _generate_function(structure, name, out),
                        what=f"the generated C of {name} for {dict(structure.__dict__)}")


