"""``FunctionHandle``: one generated C function with buffers of its own, called through ctypes.

A handle owns one contiguous block of float64 memory holding every input and output in the
layout CasADi's C reads and writes (column-major per matrix, item after item for the
``<f>_batch`` functions); the pointer arrays passed to C are built once, so a call is one
foreign call with ready-made arguments. Ports are reached by name, resolved once when the
handle is built: ``h["q"]`` (the user-shaped view of the input or output ``q``),
``h.set("params", v)``, ``h.bind("x", array)``; ``h.inputs`` / ``h.outputs`` give the same
views by name or by position.

Before any buffer is handed to C the handle checks what the library itself reports
(``<symbol>_n_in``, ``<symbol>_n_out``, ``<symbol>_sparsity_in/out``, ``<symbol>_work``)
against the spec it was built from, so an edited manifest or a library of another build is a
``LibraryMismatchError``, not a buffer overrun.
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
import operator
from collections.abc import Callable, Iterator, Mapping

import numpy as np

from ..symbolic.spec import Port
from . import fastext

#: CasADi's ``casadi_int`` in the host build (``long long``, generated/host/*.c)
_CASADI_INT = ctypes.c_longlong
_WORK_KEYS = ("sz_arg", "sz_res", "sz_iw", "sz_w")


@dataclasses.dataclass(frozen=True)
class CompiledSpec:
    """What the runtime knows of a generated function (from the manifest).

    Parameters
    ----------
    name : str
        The function's name (a key of the manifest's ``functions``).
    inputs : tuple of Port
        Its inputs, in order.
    outputs : tuple of Port
        Its outputs, in order.
    symbol : str
        The C symbol of the single-item function in the library.
    work : dict
        Its work sizes ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w`` (int each).
    batch_symbol : str
        The C symbol of the ``<f>_batch`` function.
    batch_work : dict
        The batch function's work sizes, same keys.
    description : str, optional
        What the function computes.
    """

    name: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    symbol: str
    work: dict
    batch_symbol: str
    batch_work: dict
    description: str = ""


class UnknownPortError(KeyError, IndexError):
    """A port name or position that the function does not have.

    A ``KeyError`` (unknown name) and an ``IndexError`` (position out of range) at once, so
    either ``except`` clause catches it; the message names the function and lists its ports.
    """

    def __str__(self) -> str:  # KeyError would print the message quoted
        return str(self.args[0])


class LibraryMismatchError(RuntimeError):
    """The compiled library does not match the manifest (or spec) that describes it.

    An edited ``manifest.json``, or a library from another generation. Rebuild it (``make
    codegen``, or delete the cache entry) rather than calling it.
    """


def _port_list(ports: tuple[Port, ...]) -> str:
    return ", ".join(f"{p.name} {p.shape}" for p in ports)


def check_library_function(
    lib: ctypes.CDLL, symbol: str, spec: CompiledSpec, work: dict, batch: int | None
) -> dict:
    """Compare what ``lib`` reports for ``symbol`` with ``spec`` (ports) and ``work``.

    The number of inputs and outputs and every port's dense (rows, columns) must be equal
    (for a batch function of ``batch`` items: columns times ``batch``); each work size of the
    spec must be at least what the library needs (the manifest may state CasADi's larger
    interpreter figure). Returns the library's own work sizes. Raises LibraryMismatchError.

    Parameters
    ----------
    lib : ctypes.CDLL
        The loaded library.
    symbol : str
        The C function to check (``spec.symbol`` or ``spec.batch_symbol``).
    spec : CompiledSpec
        The function's ports.
    work : dict
        The work sizes the caller will allocate (``sz_arg``, ``sz_res``, ``sz_iw``,
        ``sz_w``).
    batch : int or None
        None for the single-item function, else the batch function's number of items.

    Returns
    -------
    dict of str to int
        The library's own work sizes, same keys.

    Raises
    ------
    LibraryMismatchError
        When the library does not export ``symbol`` or its metadata, the port counts or
        dense shapes differ, or a work size of ``work`` is smaller than the library's.
    """
    where = f"{symbol} in {getattr(lib, '_name', 'the library')}"
    try:
        fns = {part: getattr(lib, f"{symbol}_{part}")
               for part in ("n_in", "n_out", "sparsity_in", "sparsity_out", "work")}
        getattr(lib, symbol)
    except AttributeError:
        raise LibraryMismatchError(
            f"{where}: the library does not export this function (or its metadata); the "
            "manifest describes another library") from None
    for part in ("n_in", "n_out"):
        fns[part].restype = _CASADI_INT
        fns[part].argtypes = []
    for part in ("sparsity_in", "sparsity_out"):
        fns[part].restype = ctypes.POINTER(_CASADI_INT)
        fns[part].argtypes = [_CASADI_INT]
    fns["work"].restype = ctypes.c_int
    fns["work"].argtypes = [ctypes.POINTER(_CASADI_INT)] * 4
    for kind, ports in (("in", spec.inputs), ("out", spec.outputs)):
        count = int(fns[f"n_{kind}"]())
        if count != len(ports):
            raise LibraryMismatchError(
                f"{where}: the library has {count} {kind}puts, the manifest lists "
                f"{len(ports)} ({_port_list(ports)})")
        for k, port in enumerate(ports):
            sp = fns[f"sparsity_{kind}"](k)
            if not sp:
                raise LibraryMismatchError(f"{where}: no sparsity for {kind}put {k}")
            rows, cols = int(sp[0]), int(sp[1])
            # CasADi's compressed column storage: [rows, cols, 1] when dense, else
            # [rows, cols, colind[0..cols], row[...]] with colind[cols] = number of nonzeros
            nnz = rows * cols if sp[2] == 1 else int(sp[2 + cols])
            r, c = port.casadi_shape
            want = (r, c * (batch or 1))
            if (rows, cols) != want or nnz != rows * cols:
                raise LibraryMismatchError(
                    f"{where}: {kind}put {k} ({port.name}) is {rows}x{cols} with {nnz} "
                    f"nonzeros in the library, but the manifest says dense {want[0]}x"
                    f"{want[1]}" + ("" if batch is None else f" ({batch} items of {r}x{c})"))
    sizes = [_CASADI_INT() for _ in _WORK_KEYS]
    if fns["work"](*(ctypes.byref(s) for s in sizes)):
        raise LibraryMismatchError(f"{where}: <symbol>_work returned an error")
    needed = {key: int(s.value) for key, s in zip(_WORK_KEYS, sizes)}
    short = [f"{key} {work.get(key)} < {needed[key]}" for key in _WORK_KEYS
             if not isinstance(work.get(key), int) or work[key] < needed[key]]
    if short:
        raise LibraryMismatchError(
            f"{where}: the manifest's work sizes are smaller than the library needs "
            f"({', '.join(short)}); buffers of that size would be overrun")
    return needed


class PortViews:
    """The user-shaped arrays of a handle's inputs (or outputs), by name or position.

    ``views["q"]`` or ``views[0]``: the array the C function reads (writes); fill it in
    place (``views["q"][:] = q``). Names are resolved once, so a lookup is one dict access.
    An unknown name or a position outside ``0 .. len - 1`` (negative ones included) raises
    ``UnknownPortError``. Iterating yields the arrays in port order; ``keys()`` the names.

    Parameters
    ----------
    function : str
        The function's name, for the error messages.
    kind : str
        ``"input"`` or ``"output"``.
    ports : tuple of Port
        The ports, in order.
    views : list of numpy.ndarray
        Their user-shaped arrays, in the same order.
    """

    __slots__ = ("_function", "_kind", "_ports", "_position", "_views")

    def __init__(self, function: str, kind: str, ports: tuple[Port, ...],
                 views: list[np.ndarray]):
        self._function, self._kind, self._ports = function, kind, ports
        self._position = {p.name: k for k, p in enumerate(ports)}
        self._views = views

    def position(self, key: str | int) -> int:
        """The position of port ``key`` (a name, or a position checked to be in range).

        Parameters
        ----------
        key : str or int
            A port name, or a position 0 .. len - 1.

        Returns
        -------
        int
            The position.

        Raises
        ------
        UnknownPortError
            For an unknown name or a position out of range.
        TypeError
            For a key that is neither a name nor an integer.
        """
        if isinstance(key, str):
            try:
                return self._position[key]
            except KeyError:
                raise UnknownPortError(
                    f"unknown {self._kind} port {key!r} of {self._function}; available: "
                    f"{', '.join(self._position)}") from None
        try:
            k = operator.index(key)
        except TypeError:
            raise TypeError(f"{self._kind} ports of {self._function} are indexed by name "
                            f"or position, not {type(key).__name__}") from None
        if not 0 <= k < len(self._views):
            raise UnknownPortError(
                f"{self._kind} port position {k} out of range for {self._function}: "
                f"0 .. {len(self._views) - 1} ({', '.join(self._position)})")
        return k

    def __getitem__(self, key: str | int) -> np.ndarray:
        return self._views[self.position(key)]

    def __setitem__(self, key, value) -> None:
        raise TypeError(
            f"assign into the buffer (h.{self._kind}s[{key!r}][:] = value, or "
            f"h.set(name, value)); to make C read your own array use h.bind(name, array)")

    def __len__(self) -> int:
        return len(self._views)

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter(list(self._views))

    def __contains__(self, name: object) -> bool:
        return name in self._position

    def keys(self) -> tuple[str, ...]:
        """The port names in order."""
        return tuple(self._position)

    def items(self) -> list[tuple[str, np.ndarray]]:
        """The (name, array) pairs in port order.

        Returns
        -------
        list of tuple of (str, numpy.ndarray)
            One pair per port.
        """
        return list(zip(self._position, self._views))

    @property
    def ports(self) -> tuple[Port, ...]:
        """The ports, in order."""
        return self._ports

    def __repr__(self) -> str:
        return f"<{self._function} {self._kind}s: {_port_list(self._ports)}>"


def _views_of(block: np.ndarray, offset: int, port: Port, batch: int | None):
    """The buffer of ``port`` at ``offset`` in ``block`` (C's layout) and its user-shaped view.

    C reads a matrix column by column, so a single (r, c) matrix lives in a (c, r) C-ordered
    buffer seen as its transpose; a batch of N items is (N, c, r) seen as (N, r, c). Vectors
    and scalars need no reordering; a single scalar is a (1,) array so ``[:] =`` works.
    """
    n = batch or 1
    flat = block[offset : offset + n * port.size]
    if len(port.shape) == 2:
        r, c = port.shape
        buf = flat.reshape((c, r) if batch is None else (batch, c, r))
        return buf, (buf.T if batch is None else buf.transpose(0, 2, 1))
    if batch is None:
        return flat, flat
    view = flat.reshape((batch, *port.shape))
    return view, view


class FunctionHandle:
    """One generated function with its own buffers: a low-overhead path for hot loops.

    Fill the inputs in place through their user-shaped views (``h["q"][:] = q``), call the
    handle, read the outputs (``h["qdd"]``, overwritten by the next call). The generated
    functions name their inputs and outputs distinctly, so ``h[name]`` is unambiguous; the
    same views by position are ``h.inputs[k]`` and ``h.outputs[k]``. (Should a function
    ever name an input like an output, ``h[name]`` refuses it and points to ``h.inputs``.)

    A handle is not thread-safe (give each thread its own); ``CompiledModel.handle`` returns
    a new one on every call.

    Parameters
    ----------
    lib : ctypes.CDLL
        The loaded library that exports ``spec.symbol`` (and ``spec.batch_symbol``).
    spec : CompiledSpec
        Ports and work sizes; checked against what the library reports.
    batch : int or None
        None: one item. N: the ``<f>_batch`` function over N items; every view then has a
        leading axis of N.
    fill : mapping of str to array_like, optional
        Initial values of inputs by name (e.g. ``{"params": model.param_vector}``; a single
        item is broadcast over a batch). Every other input starts at zero.

    Raises
    ------
    ValueError
        When input or output names are not unique, or a ``fill`` value has a wrong shape.
    LibraryMismatchError
        When the library does not match ``spec`` (:func:`check_library_function`).
    """

    def __init__(self, lib: ctypes.CDLL, spec: CompiledSpec, batch: int | None,
                 fill: Mapping[str, np.ndarray] | None = None):
        symbol, work = (spec.symbol, spec.work) if batch is None else (
            spec.batch_symbol, spec.batch_work)
        for kind, ports in (("input", spec.inputs), ("output", spec.outputs)):
            names = [p.name for p in ports]
            if len(set(names)) != len(names):
                raise ValueError(f"{spec.name}: {kind} names are not unique: {names}")
        check_library_function(lib, symbol, spec, work, batch)
        self.spec, self.batch, self.symbol = spec, batch, symbol
        ports = (*spec.inputs, *spec.outputs)
        n = batch or 1
        #: every input and output, one after the other (one reduction checks them all)
        self._block = np.zeros(max(sum(p.size for p in ports) * n, 1))
        offset, bufs, views = 0, [], []
        for port in ports:
            buf, view = _views_of(self._block, offset, port, batch)
            bufs.append(buf)
            views.append(view)
            offset += port.size * n
        n_in = len(spec.inputs)
        self.inputs = PortViews(spec.name, "input", spec.inputs, views[:n_in])
        self.outputs = PortViews(spec.name, "output", spec.outputs, views[n_in:])
        #: names that are an input and an output at once: only h.inputs / h.outputs reach them
        self._ambiguous = {p.name for p in spec.inputs} & {p.name for p in spec.outputs}
        self._by_name = {p.name: v for p, v in zip(ports, views)
                         if p.name not in self._ambiguous}
        self._arg = (ctypes.c_void_p * max(work["sz_arg"], 1))()
        self._res = (ctypes.c_void_p * max(work["sz_res"], 1))()
        for k, b in enumerate(bufs[:n_in]):
            self._arg[k] = b.ctypes.data
        for k, b in enumerate(bufs[n_in:]):
            self._res[k] = b.ctypes.data
        self._iw = np.zeros(max(work["sz_iw"], 1), dtype=np.int64)
        self._w = np.zeros(max(work["sz_w"], 1))
        fn = getattr(lib, symbol)
        fn.restype = ctypes.c_int
        # No argtypes: the arguments are ready-made ctypes objects, so the foreign call does
        # no per-call conversion.
        self._fn = fn
        self._args = (ctypes.cast(self._arg, ctypes.c_void_p),
                      ctypes.cast(self._res, ctypes.c_void_p),
                      ctypes.c_void_p(self._iw.ctypes.data),
                      ctypes.c_void_p(self._w.ctypes.data), ctypes.c_int(0))
        for name, value in (fill or {}).items():
            self.set(name, value)

    @property
    def buffer(self) -> np.ndarray:
        """Every input and output, one after the other, flat: the views' memory."""
        return self._block

    @property
    def c_function(self):
        """The generated function as a ctypes foreign function (``restype`` int)."""
        return self._fn

    @property
    def c_arguments(self) -> tuple:
        """The ctypes arguments of ``c_function``: (arg, res, iw, w, mem)."""
        return self._args

    def __call__(self) -> None:
        if self._fn(*self._args):
            raise RuntimeError(f"{self.symbol} returned an error")

    def caller(self) -> Callable[[], None]:
        """A zero-argument callable that does what calling the handle does.

        One C call of the fast-call extension (runtime/fastext.py; a fraction of a ctypes
        call's cost) where it is built, else the handle itself: for loops that call a handle
        thousands of times.

        Returns
        -------
        callable
            Raises RuntimeError when the generated function reports an error.
        """
        module = fastext.extension()
        if module is None or not hasattr(module, "invoke"):
            return self
        addresses = (ctypes.cast(self._fn, ctypes.c_void_p).value, ctypes.addressof(self._arg),
                     ctypes.addressof(self._res), self._iw.ctypes.data, self._w.ctypes.data)
        call = functools.partial(module.invoke, *addresses)
        call.handle = self  # keeps the handle's buffers alive as long as the callable
        return call

    def __repr__(self) -> str:
        return (f"<FunctionHandle {self.spec.name}"
                f"{'' if self.batch is None else f' x{self.batch}'}: "
                f"({_port_list(self.spec.inputs)}) -> ({_port_list(self.spec.outputs)})>")

    # ------------------------------------------------------------------ ports by name
    def __getitem__(self, name: str) -> np.ndarray:
        """The user-shaped view of input or output ``name`` (fill inputs in place)."""
        try:
            return self._by_name[name]
        except (KeyError, TypeError):
            if name in self._ambiguous:
                raise UnknownPortError(
                    f"{name!r} is both an input and an output of {self.spec.name}: use "
                    f"h.inputs[{name!r}] or h.outputs[{name!r}]") from None
            raise UnknownPortError(
                f"unknown port {name!r} of {self.spec.name}; available: inputs "
                f"{', '.join(self.inputs.keys())}; outputs "
                f"{', '.join(self.outputs.keys())}") from None

    def set(self, name: str | int, value) -> None:
        """Copy ``value`` into input ``name``.

        ``value`` has the port's shape (a batch handle also takes a stack of ``batch``
        items, or one item for all). Values are not checked for finiteness: a handle is the
        unchecked fast path. Raises ValueError.

        Parameters
        ----------
        name : str or int
            The input's name or position.
        value : array_like
            Real values of the port's shape, or for a batch handle (batch, *port shape).

        Raises
        ------
        ValueError
            For a complex value or a wrong shape.
        UnknownPortError
            For an unknown input.
        """
        view = self.inputs[name]
        port = self.inputs.ports[self.inputs.position(name)]
        if np.iscomplexobj(value):
            raise ValueError(f"{self.spec.name}: input {port.name} must be real")
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape not in {view.shape, port.shape}:
            raise ValueError(f"{self.spec.name}: input {port.name} must have shape "
                             f"{view.shape}" + ("" if self.batch is None else
                                                f" or {port.shape}") + f", got {arr.shape}")
        view[...] = arr

    def bind(self, name: str | int, array: np.ndarray) -> None:
        """Make input ``name`` read directly from ``array`` (zero copy).

        E.g. another handle's output view: every later call reads its current values. The
        handle keeps a reference.

        ``array`` must be float64 with the input's view shape (``h.inputs[name].shape``) and
        lie in memory the way C reads it: contiguous for a vector or scalar; for a matrix
        (r, c), column by column, as ``np.asfortranarray`` gives (or the ``.T`` of a
        C-ordered (c, r) array), because CasADi's C is column-major. A C-ordered (r, c)
        matrix would be read transposed, so it is refused. Raises ValueError.

        Parameters
        ----------
        name : str or int
            The input's name or position.
        array : numpy.ndarray
            float64, of the input's view shape, in C's memory layout.

        Raises
        ------
        ValueError
            For another dtype or shape, or a layout C would not read as the view.
        UnknownPortError
            For an unknown input.
        """
        self._bind(name, array, output=False)

    def bind_output(self, name: str | int, array: np.ndarray) -> None:
        """Make output ``name`` be written directly into ``array`` (zero copy).

        E.g. the rows of a larger result: every later call writes there. Same rules as
        :meth:`bind` (float64, the output's view shape, the memory layout C writes). Raises
        ValueError.

        Parameters
        ----------
        name : str or int
            The output's name or position.
        array : numpy.ndarray
            Writeable float64, of the output's view shape, in C's memory layout.

        Raises
        ------
        ValueError
            For another dtype or shape, a read-only array, or a layout C would not write as
            the view.
        UnknownPortError
            For an unknown output.
        """
        self._bind(name, array, output=True)

    def _bind(self, name: str | int, array: np.ndarray, output: bool) -> None:
        views, pointers = (self.outputs, self._res) if output else (self.inputs, self._arg)
        verb = "bind_output" if output else "bind"
        k = views.position(name)
        port, view = views.ports[k], views[k]
        what = f"{self.spec.name}.{verb}({port.name!r})"
        if not isinstance(array, np.ndarray) or array.dtype != np.float64:
            raise ValueError(f"{what}: needs a float64 numpy array, got "
                             f"{getattr(array, 'dtype', type(array).__name__)}")
        if array.shape != view.shape:
            raise ValueError(f"{what}: needs shape {view.shape}, got {array.shape}")
        if len(port.shape) == 2:
            layout = array.T if self.batch is None else array.transpose(0, 2, 1)
            if not (layout.flags.c_contiguous and array.flags.aligned):
                raise ValueError(
                    f"{what}: C reads this {port.shape[0]}x{port.shape[1]} matrix column by "
                    "column; bind a column-major array (np.asfortranarray(a), or the .T of a "
                    "C-ordered (c, r) array) and write into it in place")
        elif not (array.flags.c_contiguous and array.flags.aligned):
            raise ValueError(f"{what}: needs a contiguous array (got strides "
                             f"{array.strides})")
        if output and not array.flags.writeable:
            raise ValueError(f"{what}: needs a writeable array")
        views._views[k] = array
        if port.name in self._by_name:
            self._by_name[port.name] = array
        pointers[k] = array.ctypes.data

    def bind_input(self, k: str | int, array: np.ndarray) -> None:
        """``bind`` by position or name (the positional form predates names).

        Parameters
        ----------
        k : str or int
            The input's position or name.
        array : numpy.ndarray
            As for :meth:`bind`.
        """
        self.bind(k, array)
