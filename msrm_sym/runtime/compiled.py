"""``CompiledModel``: the generated C called from Python through ctypes with preallocated
buffers (no per-call allocation on the C side, no CasADi in the loop).

``casadi.external`` would load the same library but costs ~25 us per call in its generic
argument conversion; here each call is one ctypes foreign call on pointer arrays built once.
Every thread gets its own buffers (ctypes releases the GIL during the call), so concurrent
calls on one model are safe. Stacks ``(N, dim)`` go through the generated ``<f>_batch``
functions (CasADi ``map``) in chunks of the manifest's ``batch_size``.
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
import hashlib
import sys
import threading
import warnings
from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import numpy as np

from .._paths import is_installed, where_generated_comes_from
from ..codegen.generator import GENERATED_DIR, generate
from ..codegen.manifest import load_manifest, source_hash
from ..facade import ModelBase
from ..params import RobotParams
from ..symbolic.model_functions import Structure
from ..symbolic.spec import Port
from .build import build_library
from .cache import cache_dir, cached_entry


@dataclasses.dataclass(frozen=True)
class CompiledSpec:
    """What the runtime knows of a generated function (from the manifest)."""

    name: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    symbol: str
    work: dict
    batch_symbol: str
    batch_work: dict
    description: str = ""


def _ports(entries: list[dict]) -> tuple[Port, ...]:
    return tuple(Port(e["name"], tuple(e["shape"]), e["unit"], "") for e in entries)


def _buffer(port: Port, batch: int | None) -> np.ndarray:
    """A zeroed buffer in the memory layout CasADi expects (column-major per item)."""
    r, c = port.casadi_shape
    if len(port.shape) <= 1:
        return np.zeros(port.size if batch is None else (batch, port.size))
    return np.zeros((c, r) if batch is None else (batch, c, r))


def _user_view(buf: np.ndarray, port: Port, batch: int | None) -> np.ndarray:
    """A single matrix buffer (c, r) seen as (r, c); everything else as it is."""
    return buf.T if len(port.shape) == 2 and batch is None else buf


class FunctionHandle:
    """One generated function with its own buffers: the low-overhead path for hot loops.

    Fill ``inputs[k]`` in place (user-facing shapes; matrices are transposed views of the
    column-major buffers), call the handle, read ``outputs[k]`` (overwritten by the next call).
    A handle belongs to one thread; ``CompiledModel.handle`` gives each thread its own.
    """

    def __init__(self, lib: ctypes.CDLL, spec: CompiledSpec, batch: int | None):
        symbol, work = (spec.symbol, spec.work) if batch is None else (
            spec.batch_symbol, spec.batch_work)
        self.spec, self.batch = spec, batch
        self._in = [_buffer(p, batch) for p in spec.inputs]
        self._out = [_buffer(p, batch) for p in spec.outputs]
        self.inputs = [_user_view(b, p, batch) for b, p in zip(self._in, spec.inputs)]
        self.outputs = [_user_view(b, p, batch) for b, p in zip(self._out, spec.outputs)]
        arg = (ctypes.c_void_p * max(work["sz_arg"], 1))()
        res = (ctypes.c_void_p * max(work["sz_res"], 1))()
        for k, b in enumerate(self._in):
            arg[k] = b.ctypes.data
        for k, b in enumerate(self._out):
            res[k] = b.ctypes.data
        self._iw = np.zeros(max(work["sz_iw"], 1), dtype=np.int64)
        self._w = np.zeros(max(work["sz_w"], 1))
        fn = getattr(lib, symbol)
        fn.restype = ctypes.c_int
        # No argtypes: the arguments are ready-made ctypes objects, so the foreign call does
        # no per-call conversion (~0.3 us less per call than with argtypes).
        self._fn = fn
        self._args = (ctypes.cast(arg, ctypes.c_void_p), ctypes.cast(res, ctypes.c_void_p),
                      ctypes.c_void_p(self._iw.ctypes.data),
                      ctypes.c_void_p(self._w.ctypes.data), ctypes.c_int(0))
        self._keep = (arg, res)
        #: whether the params buffer holds the owning model's default vector (runtime cache)
        self.default_params = False

    def __call__(self) -> None:
        if self._fn(*self._args):
            raise RuntimeError(f"{self.spec.symbol} returned an error")

    def bind_input(self, k: int, array: np.ndarray) -> None:
        """Make input k read directly from ``array`` (zero copy), e.g. another handle's
        output buffer. ``array`` must be C-contiguous float64 with exactly the input's size;
        the handle keeps a reference to it."""
        port = self.spec.inputs[k]
        if (array.dtype != np.float64 or not array.flags.c_contiguous
                or array.size != port.size * (self.batch or 1)):
            raise ValueError(f"bind_input: {port.name} needs a contiguous float64 array of "
                             f"{port.size} values, got {array.dtype} {array.shape}")
        self._in[k] = array
        self.inputs[k] = array
        ctypes.cast(self._args[0], ctypes.POINTER(ctypes.c_void_p))[k] = array.ctypes.data

    # -------------------------------------------------------------- helpers for the facade
    def set_input(self, k: int, arr: np.ndarray, start: int = 0, stop: int | None = None):
        port, buf = self.spec.inputs[k], self._in[k]
        if self.batch is None:
            np.copyto(self.inputs[k], arr.reshape(self.inputs[k].shape))
        elif arr.ndim == len(port.shape):  # one item broadcast over the chunk
            buf[...] = arr.T if len(port.shape) == 2 else arr.reshape(port.size)
        else:
            part = arr[start:stop]
            m = part.shape[0]
            buf[:m] = part.transpose(0, 2, 1) if len(port.shape) == 2 else part.reshape(m, -1)

    def get_output(self, k: int, count: int | None = None) -> np.ndarray:
        port, buf = self.spec.outputs[k], self._out[k]
        if self.batch is None:
            return self.outputs[k].reshape(port.shape).copy()
        if len(port.shape) == 2:
            return buf[:count].transpose(0, 2, 1).copy()
        return buf[:count].reshape((count, *port.shape)).copy()


class CompiledModel(ModelBase):
    """The model evaluated by the generated C; same methods as ``SymbolicModel``.

    Made by :func:`load`, which finds (or builds) the library for a structure.

    Parameters
    ----------
    params : RobotParams
        The parameters whose vector the methods use by default.
    library : pathlib.Path
        The compiled host library (verified against its recorded hash).
    manifest : dict
        The generated directory's manifest (functions, ports, work sizes).
    """

    def __init__(self, params: RobotParams, library: Path, manifest: dict):
        specs = {
            name: CompiledSpec(
                name=name,
                inputs=_ports(e["inputs"]),
                outputs=_ports(e["outputs"]),
                symbol=e["symbol"],
                work=e["work"],
                batch_symbol=e["batch_symbol"],
                batch_work=e["batch_work"],
                description=e["description"],
            )
            for name, e in manifest["functions"].items()
        }
        super().__init__(params, specs)  # type: ignore[arg-type]
        self.library_path = library
        self.manifest = manifest
        self.batch_size = int(manifest["batch_size"])
        self._lib = ctypes.CDLL(str(library))
        self._local = threading.local()

    def handle(self, name: str, batch: bool = False) -> FunctionHandle:
        """This thread's handle of function ``name`` (single, or a chunk of ``batch_size``)."""
        cache = getattr(self._local, "handles", None)
        if cache is None:
            cache = self._local.handles = {}
        key = (name, batch)
        if key not in cache:
            cache[key] = FunctionHandle(
                self._lib, self.specs[name], self.batch_size if batch else None
            )
        return cache[key]

    def new_handle(self, name: str) -> FunctionHandle:
        """A handle with buffers of its own, not shared with the model's methods (for a
        caller that rewires its inputs with ``bind_input``)."""
        return FunctionHandle(self._lib, self.specs[name], None)

    def _evaluate(
        self, spec, args: Sequence[np.ndarray], batch: int | None
    ) -> list[np.ndarray]:
        if batch is None:
            h = self.handle(spec.name)
            last = len(args) - 1  # the params input: skip the copy while it is the default
            for k, arr in enumerate(args):
                if k == last and arr is self._param_vector:
                    if not h.default_params:
                        h.set_input(k, arr)
                        h.default_params = True
                    continue
                if k == last:
                    h.default_params = False
                h.set_input(k, arr)
            h()
            return [h.get_output(k) for k in range(len(spec.outputs))]
        h = self.handle(spec.name, batch=True)
        results = [np.empty((batch, *p.shape)) for p in spec.outputs]
        for start in range(0, batch, self.batch_size):
            stop = min(start + self.batch_size, batch)
            for k, arr in enumerate(args):
                h.set_input(k, arr, start, stop)
            h()
            for k, out in enumerate(results):
                out[start:stop] = h.get_output(k, stop - start)
        return results


def _committed_problem(manifest: dict | None) -> str | None:
    """Why the committed generated directory cannot be used as it is, or None."""
    if manifest is None:
        return f"{GENERATED_DIR / 'manifest.json'} is missing or unreadable"
    for rel, digest in manifest.get("files", {}).items():
        path = GENERATED_DIR / rel
        if not path.is_file():
            return f"{path} is missing"
        if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
            return f"{path} differs from the hash in its manifest (edited by hand?)"
    return None


def _generated_dir_for(structure: Structure) -> Path:
    """The committed generated directory when it is intact and matches ``structure`` and the
    current sources, else a generated copy in the cache (generated on first use, with a
    one-line message; a damaged cache copy is regenerated with a warning)."""
    wanted = source_hash(structure)
    try:
        committed = load_manifest(GENERATED_DIR)
    except (OSError, ValueError):
        committed = None
    problem = _committed_problem(committed)
    if problem is None and committed["source_hash"] == wanted:
        return GENERATED_DIR
    if structure == Structure():  # the structure the committed directory is made for
        if problem is not None:
            reason = f"{problem}; {where_generated_comes_from()}"
        elif committed.get("casadi_version") != ca.__version__:
            reason = (f"{GENERATED_DIR} was generated with CasADi "
                      f"{committed.get('casadi_version')} but CasADi {ca.__version__} is "
                      "installed (msrm_sym pins it: README, 'Installing with pip')")
        elif is_installed():
            reason = ("the installed generated C does not match the installed sources; "
                      "reinstall msrm_sym")
        else:
            reason = ("generated/ is out of date with the symbolic sources (run `make codegen` "
                      "and commit it)")
        warnings.warn(f"{reason}; using a freshly generated copy in the cache", stacklevel=4)

    def build(out: Path) -> None:
        print(f"msrm_sym: generating the C for {dict(structure.__dict__)} (one-time, some "
              f"seconds) into {cache_dir()}", file=sys.stderr, flush=True)
        generate(structure, out)

    return cached_entry(f"generated-{wanted[:20]}", build,
                        what=f"the generated C for {dict(structure.__dict__)}")


def load(
    params: RobotParams | None = None,
    n_modules: int | None = None,
    parametrisation: str = "kappa_phi",
) -> CompiledModel:
    """The compiled model for ``params``.

    Uses the committed generated C for its structure (after an installation from a wheel,
    with the library compiled at install: no compiler needed); any other ``n_modules`` or
    mass location is generated and compiled into the cache on first use, and so is the
    second parametrisation (``"curvature_vector"``, docs/design.md §5b). Models are
    cached per process (they are thread-safe); ``load.cache_clear()`` forgets them.

    Parameters
    ----------
    params : RobotParams, optional
        Physical parameters (default: Table 3 with ``n_modules`` modules).
    n_modules : int, optional
        Number of modules when ``params`` is not given (default 2, the paper's robot).
    parametrisation : str
        ``"kappa_phi"`` (the paper's) or ``"curvature_vector"``.

    Returns
    -------
    CompiledModel
        The model evaluated by the compiled C.

    Examples
    --------
    >>> import msrm_sym as ms
    >>> model = ms.load()
    >>> model.mass_matrix([0.02, -0.01, 0.01, -0.03]).shape
    (4, 4)
    """
    if params is None:
        params = RobotParams(n_modules=2 if n_modules is None else n_modules)
    elif n_modules is not None and n_modules != params.n_modules:
        raise ValueError(
            f"n_modules={n_modules} contradicts params.n_modules={params.n_modules}"
        )
    return _load_cached(params, parametrisation)


@functools.lru_cache(maxsize=32)
def _load_cached(params: RobotParams, parametrisation: str) -> CompiledModel:
    structure = Structure.of(params, parametrisation)
    generated = _generated_dir_for(structure)
    return CompiledModel(params, build_library(generated), load_manifest(generated))


load.cache_clear = _load_cached.cache_clear  # type: ignore[attr-defined]
