"""The C extension behind the fast single-state methods (``_fastcall.c``), compiled at first
use into the artifact cache.

A ctypes foreign call plus the numpy copies around it cost several times the generated C of
``mass_matrix`` (benchmarks/README.md, section 1: the "ctypes path" rows); the extension's
``FastCall`` object is called by the interpreter directly (vectorcall), checks and copies
the arguments in C, calls the generated function through its address and returns fresh
arrays: a fraction of a microsecond on top of the C (benchmarks/bench_micro.py).

The extension is built like the model library (same compiler, ``$CC`` first) against this
interpreter's headers and numpy's, in the cache entry ``fastcall-<hash>`` (hash of the source,
the interpreter's ABI tag and version, the numpy version, the compiler and the flags), so an
installed wheel needs nothing new: it carries ``_fastcall.c`` and builds it on first use like
any cache entry.
Where it cannot be built (no compiler, no ``Python.h``) or ``$MSRM_NO_FAST_EXTENSION`` is set,
:func:`extension` returns None with the reason (:func:`unavailable_reason`) and the methods
use the ctypes path of ``runtime/fastcall.py``, with the same results.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import subprocess
import sys
import sysconfig
import threading
from pathlib import Path
from types import ModuleType

import numpy as np

from ..artifacts.build import CompilerNotFoundError, find_compiler
from ..artifacts.cache import cached_entry

SOURCE = Path(__file__).with_name("_fastcall.c")
MODULE = "_msrm_fastcall"
#: Set (to anything) to use the ctypes path only.
DISABLE_ENV = "MSRM_NO_FAST_EXTENSION"
_FLAGS = ("-O2", "-fPIC", "-shared", *(("-undefined", "dynamic_lookup")
                                       if sys.platform == "darwin" else ()))

_lock = threading.Lock()
_state: dict[str, object] = {}


def _suffix() -> str:
    return sysconfig.get_config_var("EXT_SUFFIX") or importlib.machinery.EXTENSION_SUFFIXES[0]


def _key(compiler: str) -> str:
    digest = hashlib.sha256(SOURCE.read_bytes())
    for part in (_suffix(), sys.version, np.__version__, compiler, *_FLAGS):
        digest.update(b"\0" + part.encode())
    return digest.hexdigest()[:20]


def _compile(out: Path, compiler: str, include: str) -> None:
    cmd = [compiler, *_FLAGS, "-I", include, "-I", np.get_include(), str(SOURCE), "-o",
           str(out / f"{MODULE}{_suffix()}")]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"compiling {SOURCE.name} failed ({' '.join(cmd)}):\n"
                           f"{proc.stderr[-2000:]}")


def _load() -> ModuleType:
    if os.environ.get(DISABLE_ENV):
        raise RuntimeError(f"${DISABLE_ENV} is set")
    if not SOURCE.is_file():
        raise RuntimeError(f"{SOURCE} is missing")
    include = sysconfig.get_paths()["include"]
    if not (Path(include) / "Python.h").is_file():
        raise RuntimeError(f"no Python.h in {include} (install the Python development "
                           "headers, e.g. `apt-get install python3-dev`)")
    compiler = find_compiler()
    entry = cached_entry(f"fastcall-{_key(compiler)}",
                         lambda out: _compile(out, compiler, include),
                         what="the fast-method extension")
    path = entry / f"{MODULE}{_suffix()}"
    spec = importlib.util.spec_from_file_location(MODULE, path)
    if spec is None or spec.loader is None:
        raise RuntimeError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def extension() -> ModuleType | None:
    """The loaded extension module, built on the first call; None where it cannot be.

    None where it cannot be built or is disabled (then :func:`unavailable_reason` says why;
    not retried).

    Returns
    -------
    module or None
        With ``make(...)`` (see ``_fastcall.c``).
    """
    if "module" in _state:
        return _state["module"]  # type: ignore[return-value]
    with _lock:
        if "module" not in _state:
            try:
                _state["module"] = _load()
            except (CompilerNotFoundError, RuntimeError, OSError, ImportError) as exc:
                _state["module"], _state["reason"] = None, str(exc)
    return _state["module"]  # type: ignore[return-value]


def unavailable_reason() -> str | None:
    """Why :func:`extension` returned None (after it was called), else None.

    Returns
    -------
    str or None
        The reason, e.g. no ``Python.h`` or ``$MSRM_NO_FAST_EXTENSION`` set.
    """
    return _state.get("reason")  # type: ignore[return-value]


def reset() -> None:
    """Forget the outcome of :func:`extension` (tests switch the extension off and on)."""
    with _lock:
        _state.clear()
