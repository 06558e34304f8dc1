"""Named vectors: a flat float vector described entry by entry (name, size, unit, doc,
default, valid range), in the manner of Drake's ``*_named_vector.yaml``. The vectors of this
package are declared in :mod:`msrm_sym.layout`; this module is the machinery (splitting CasADi
symbols, packing and checking values, named views, manifest entries).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

INF = math.inf


@dataclasses.dataclass(frozen=True)
class Entry:
    """One named entry of a vector.

    Parameters
    ----------
    name : str
        Name in Python, the manifest and (upper-cased) the C macros.
    unit : str
        SI unit; ``"1"`` for dimensionless. Blocks over q give the kappa and the phi unit.
    doc : str
        One-line description (paper equation where there is one).
    size : int
        Number of consecutive elements (per repetition of the block).
    default : float or None
        Default value (Table 1/2/3 where the paper gives one); None: no default (an output).
    low, high : float
        Valid range, in ``unit``.
    low_open : bool
        Whether the range excludes ``low`` itself (``(0, inf)``: positive).
    choices : tuple of str
        For a choice entry (the controller): the value is the index of the name in ``choices``.
    flag : bool
        A 0/1 switch.
    attribute : str or None
        Field name in the Python dataclass where it differs from ``name`` (``lam``).
    """

    name: str
    unit: str
    doc: str
    size: int = 1
    default: float | None = None
    low: float = -INF
    high: float = INF
    low_open: bool = False
    choices: tuple[str, ...] = ()
    flag: bool = False
    attribute: str | None = None

    @property
    def c_name(self) -> str:
        """Upper-case identifier part of the C macros (``k_psi`` -> ``K_PSI``)."""
        return self.name.upper()

    @property
    def field(self) -> str:
        """Dataclass field that holds the value."""
        return self.attribute or self.name

    def range_text(self) -> str:
        """The valid range as text.

        ``[0.001, 10]``, ``(0, inf)``, ``{0, 1}``, ``{absm=0, ...}``.

        Returns
        -------
        str
            The range.
        """
        if self.choices:
            return "{" + ", ".join(f"{c}={k}" for k, c in enumerate(self.choices)) + "}"
        if self.flag:
            return "{0, 1}"
        left = "(" if self.low_open else "["
        right = ")" if math.isinf(self.high) else "]"
        return f"{left}{self.low:g}, {self.high:g}{right}"

    def check(self, value: Any, what: str = "") -> float:
        """``value`` as a float, checked against the entry's valid range.

        Parameters
        ----------
        value : Any
            A number (a bool only for a flag).
        what : str, optional
            Prefixes the entry's name in the message (``"gain "``).

        Returns
        -------
        float
            ``value`` as a float.

        Raises
        ------
        ValueError
            If ``value`` is not a finite number, not one of the choices or 0/1 of a flag, or
            outside the range; the message names the entry.
        """
        label = f"{what}{self.name}"
        # float() takes "1.0" and True; a number is neither (a bool only for a 0/1 flag)
        if isinstance(value, (str, bytes)) or (isinstance(value, (bool, np.bool_))
                                               and not self.flag):
            raise ValueError(f"{label} must be a number, got {value!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{label} must be a number, got {value!r}") from None
        if not math.isfinite(number):
            raise ValueError(f"{label} must be finite, got {number}")
        if self.choices and number not in range(len(self.choices)):
            raise ValueError(f"{label} must be one of {self.range_text()}, got {number}")
        if self.flag and number not in (0.0, 1.0):
            raise ValueError(f"{label} must be 0 or 1 ({self.doc}), got {number}")
        if self.choices or self.flag:
            return number
        # the messages below are formatted only for a value outside the range (the sign
        # test's cases are all below it)
        below = number <= self.low if self.low_open else number < self.low
        if not (below or number > self.high):
            return number
        unit = "" if self.unit == "1" else f" {self.unit}"
        valid = f"valid range {self.range_text()}{unit}"
        zero_excluded = self.low > 0.0 or (self.low == 0.0 and self.low_open)
        if self.low >= 0.0 and (number < 0.0 or (number == 0.0 and zero_excluded)):
            sign = ">=" if self.low == 0.0 and not self.low_open else ">"
            raise ValueError(f"{label} must be {sign} 0, got {value} ({valid})")
        raise ValueError(f"{label} = {number:g}{unit} is outside its {valid}, where the model "
                         "is accurate (see msrm_sym.layout)")


@dataclasses.dataclass(frozen=True)
class Layout:
    """A flat vector: ``block`` repeated ``repeat`` times, then ``tail``.

    Parameters
    ----------
    name : str
        Vector name (the port name of the generated functions: ``params``, ``gains``...).
    c_prefix : str
        Prefix of the C macros (``MSRM_PARAM``).
    doc : str
        One-line description.
    block, tail : tuple of Entry
        Entries of the repeated block and of the tail.
    repeat : int
        Number of repetitions of the block.
    repeat_what : str
        What one repetition is (``"module"``, ``"pulse"``); empty when ``repeat`` is 1.
    """

    name: str
    c_prefix: str
    doc: str
    block: tuple[Entry, ...]
    tail: tuple[Entry, ...] = ()
    repeat: int = 1
    repeat_what: str = ""

    def __post_init__(self) -> None:
        entries = self.block + self.tail
        names = tuple(e.name for e in entries)
        if len(set(names)) != len(names):
            raise ValueError(f"layout {self.name}: duplicate entry names {list(names)}")
        # The structure, derived once (a layout is immutable): a run asks for it thousands
        # of times. Entry name -> its flat indices, and -> its slice, are filled on first
        # use (and where pack writes it); a cache keyed by the layout would hash every entry
        # of it on each look-up.
        # None of these are fields: equality and hash ignore them.
        stride = sum(e.size for e in self.block)
        for key, value in (("_entries", entries), ("_names", names),
                           ("_by_name", {e.name: e for e in entries}), ("_stride", stride),
                           ("_size", stride * self.repeat + sum(e.size for e in self.tail)),
                           ("_indices", {}), ("_slices", {}), ("_targets", {})):
            object.__setattr__(self, key, value)

    # ------------------------------------------------------------------ structure
    @property
    def entries(self) -> tuple[Entry, ...]:
        """The entries in vector order: the block, then the tail."""
        return self._entries

    @property
    def names(self) -> tuple[str, ...]:
        """Entry names in vector order."""
        return self._names

    @property
    def stride(self) -> int:
        """Elements per repetition of the block."""
        return self._stride

    @property
    def size(self) -> int:
        """Length of the vector."""
        return self._size

    def __len__(self) -> int:
        return self.size

    def entry(self, name: str) -> Entry:
        """The entry named ``name``.

        Parameters
        ----------
        name : str
            The entry's name.

        Returns
        -------
        Entry
            The entry.

        Raises
        ------
        KeyError
            If the layout has no entry ``name``.
        """
        try:
            return self._by_name[name]
        except (KeyError, TypeError):
            raise KeyError(f"layout {self.name!r} has no entry {name!r}; entries: "
                           f"{list(self.names)}") from None

    def offset(self, name: str) -> int:
        """Index of the entry's first element (in the first repetition).

        Parameters
        ----------
        name : str
            The entry's name.

        Returns
        -------
        int
            The flat index.

        Raises
        ------
        KeyError
            If the layout has no entry ``name``.
        """
        start = 0
        for e in self.block:
            if e.name == name:
                return start
            start += e.size
        start = self.stride * self.repeat
        for e in self.tail:
            if e.name == name:
                return start
            start += e.size
        raise KeyError(f"layout {self.name!r} has no entry {name!r}; entries: {list(self.names)}")

    def is_repeated(self, name: str) -> bool:
        """Whether entry ``name`` is in the block and the block is repeated more than once.

        Parameters
        ----------
        name : str
            The entry's name.

        Returns
        -------
        bool
            True for a block entry of a layout with ``repeat`` > 1.
        """
        return any(e.name == name for e in self.block) and self.repeat > 1

    def index(self, name: str, element: int = 0, repetition: int = 0) -> int:
        """Flat index of one element of entry ``name`` in one repetition.

        Parameters
        ----------
        name : str
            The entry's name.
        element : int, optional
            The element within the entry, 0-based.
        repetition : int, optional
            The repetition of the block, 0-based (0 for a tail entry).

        Returns
        -------
        int
            The flat index.

        Raises
        ------
        KeyError
            If the layout has no entry ``name``.
        IndexError
            If ``element`` or ``repetition`` is out of range.
        """
        e = self.entry(name)
        if not 0 <= element < e.size:
            raise IndexError(f"{self.name}.{name} has {e.size} element(s), asked {element}")
        reps = self.repeat if any(b.name == name for b in self.block) else 1
        if not 0 <= repetition < reps:
            raise IndexError(f"{self.name}.{name} has {reps} repetition(s), asked {repetition}")
        return self.offset(name) + repetition * self.stride + element

    def indices(self, name: str) -> np.ndarray:
        """Flat indices of every element of ``name``, repetition-major (read-only).

        Parameters
        ----------
        name : str
            The entry's name.

        Returns
        -------
        numpy.ndarray
            The indices (int), read-only, shared between calls.
        """
        try:
            return self._indices[name]
        except KeyError:
            pass
        e = self.entry(name)
        reps = self.repeat if any(b.name == name for b in self.block) else 1
        out = np.array([self.index(name, j, r) for r in range(reps) for j in range(e.size)])
        out.flags.writeable = False
        self._indices[name] = out
        return out

    def _target(self, name: str) -> slice | np.ndarray:
        """Where entry ``name`` lies: its slice, or its indices where it is no slice."""
        try:
            return self._targets[name]
        except KeyError:
            pass
        try:
            target = self.slice(name)
        except ValueError:
            target = self.indices(name)
        self._targets[name] = target
        return target

    def slice(self, name: str) -> slice:
        """The entry as a slice (strided over the repetitions of a scalar block entry).

        Parameters
        ----------
        name : str
            The entry's name.

        Returns
        -------
        slice
            The entry's elements.

        Raises
        ------
        ValueError
            For a repeated entry of size > 1 (use :meth:`indices`).
        """
        e, start = self.entry(name), self.offset(name)
        if self.is_repeated(name):
            if e.size != 1:
                raise ValueError(f"{self.name}.{name} is not one slice; use indices()")
            return slice(start, start + self.stride * self.repeat, self.stride)
        return slice(start, start + e.size)

    def slices(self) -> dict[str, slice]:
        """Name -> slice of every entry (a new dict; the slices are computed once)."""
        if not self._slices:
            self._slices.update({name: self.slice(name) for name in self.names})
        return dict(self._slices)

    def element_names(self) -> list[str]:
        """Name of every element, in vector order.

        ``mass[2]`` (1-based repetition) in a repeated block, ``q_r[3]`` (1-based element) in an
        entry of size > 1, the bare name otherwise.

        Returns
        -------
        list of str
            The names, one per element.
        """
        out: list[str] = []
        for r in range(self.repeat):
            for e in self.block:
                for j in range(e.size):
                    index = r + 1 if self.repeat > 1 else j + 1
                    out.append(f"{e.name}[{index}]" if self.repeat > 1 or e.size > 1 else e.name)
        for e in self.tail:
            out += [f"{e.name}[{j + 1}]" for j in range(e.size)] if e.size > 1 else [e.name]
        return out

    # ------------------------------------------------------------------ values
    def split(self, vector: Any) -> dict[str, Any]:
        """Name -> part of ``vector`` (CasADi SX/MX symbol or numpy array, last axis).

        Parameters
        ----------
        vector : casadi.SX, casadi.MX or array_like
            A column of the layout's size, or an array (..., size).

        Returns
        -------
        dict of str to Any
            Entry name -> its part (as :meth:`view` for an array).

        Raises
        ------
        ValueError
            If ``vector`` does not have the layout's size.
        """
        if hasattr(vector, "numel"):  # CasADi: a column
            if vector.numel() != self.size:
                raise ValueError(f"{self.name} must have {self.size} entries, got "
                                 f"{vector.numel()}")
            return {name: vector[self.slice(name)] for name in self.names}
        return dict(self.view(vector))

    def view(self, array: Any) -> NamedView:
        """Named read access to ``array`` (..., size).

        ``view["q_r"]`` is ``array[..., sl]``.

        Parameters
        ----------
        array : array_like
            Values whose last axis is the vector, shape (..., size).

        Returns
        -------
        NamedView
            The view.

        Raises
        ------
        ValueError
            If the last axis is not of the layout's size.
        """
        arr = np.asarray(array)
        if arr.ndim == 0 or arr.shape[-1] != self.size:
            raise ValueError(
                f"{self.name} must have {self.size} entries along its last axis, got shape "
                f"{arr.shape}"
            )
        return NamedView(self, arr)

    def pack(self, values: Mapping[str, Any] | None = None, check: bool = False) -> np.ndarray:
        """The vector from values by entry name (missing: the default), shape (size,).

        A scalar is broadcast over the entry's elements and repetitions; an array must have
        the entry's size (times ``repeat`` for a repeated entry).

        Parameters
        ----------
        values : Mapping of str to Any, optional
            Entry name -> a scalar or array of values.
        check : bool, optional
            Validate every value against its range (:meth:`Entry.check`).

        Returns
        -------
        numpy.ndarray
            The vector, float, shape (size,).

        Raises
        ------
        ValueError
            For an unknown name, a missing value of an entry without a default, a wrong
            number of values, or (``check``) a value out of range.
        """
        values = {} if values is None else dict(values)
        unknown = sorted(set(values) - self._by_name.keys())
        if unknown:
            raise ValueError(f"unknown {self.name} entr(ies) {unknown}; valid: {list(self.names)}")
        out = np.empty(self.size)
        for e in self.entries:
            value = values.get(e.name, e.default)
            if value is None:
                raise ValueError(f"{self.name}.{e.name} has no default; give a value")
            if type(value) in (float, int):  # the common case, broadcast as np.asarray would
                if check:
                    e.check(float(value))
                out[self._target(e.name)] = value
                continue
            idx = self.indices(e.name)
            arr = np.asarray(value, dtype=float).reshape(-1)
            if arr.size not in (1, idx.size):
                raise ValueError(f"{self.name}.{e.name} needs 1 or {idx.size} values, got "
                                 f"{arr.size}")
            if check:
                for v in arr:
                    e.check(v)
            out[idx] = arr
        return out

    def defaults(self) -> np.ndarray:
        """The vector of defaults (Table 1/2/3), shape (size,)."""
        return self.pack()

    def check_vector(self, vector: Any, what: str | None = None) -> np.ndarray:
        """``vector`` as float64 after checking its shape and every element's range.

        Parameters
        ----------
        vector : array_like
            The vector, shape (size,).
        what : str or None, optional
            Its name in messages; None: the layout's name.

        Returns
        -------
        numpy.ndarray
            ``vector`` as float64, shape (size,).

        Raises
        ------
        ValueError
            For a wrong shape or an element out of its range (the message names it).
        """
        label = self.name if what is None else what
        arr = np.asarray(vector, dtype=float)
        if arr.shape != (self.size,):
            raise ValueError(f"{label} must have shape ({self.size},), got {arr.shape}")
        for e in self.entries:
            for k, i in enumerate(self.indices(e.name)):
                suffix = f"[{k + 1}]" if self.indices(e.name).size > 1 else ""
                try:
                    e.check(arr[i])
                except ValueError as exc:
                    raise ValueError(f"{label}: {e.name}{suffix}: {exc}") from None
        return arr

    # ------------------------------------------------------------------ documentation
    def manifest(self) -> dict:
        """JSON-ready description: size, repetition and every entry with offset and range."""
        entries = []
        for e in self.entries:
            item: dict[str, Any] = {
                "name": e.name, "offset": self.offset(e.name), "size": e.size,
                "repeated": self.is_repeated(e.name), "unit": e.unit, "doc": e.doc,
                "default": e.default, "range": e.range_text(),
            }  # fmt: skip
            if e.choices:
                item["choices"] = {c: k for k, c in enumerate(e.choices)}
            entries.append(item)
        return {
            "doc": self.doc, "size": self.size, "repeat": self.repeat,
            "repeat_what": self.repeat_what, "stride": self.stride, "entries": entries,
        }  # fmt: skip


class NamedView(Mapping):
    """Read access by entry name to an array whose last axis is one layout's vector.

    Parameters
    ----------
    layout : Layout
        The vector's layout.
    array : numpy.ndarray
        The values, shape (..., layout.size).
    """

    def __init__(self, layout: Layout, array: np.ndarray) -> None:
        self.layout, self.array = layout, array

    def __getitem__(self, name: str) -> np.ndarray:
        e = self.layout.entry(name)
        if self.layout.is_repeated(name) and e.size != 1:
            return self.array[..., self.layout.indices(name)]
        return self.array[..., self.layout.slice(name)]

    def __iter__(self) -> Iterator[str]:
        return iter(self.layout.names)

    def __len__(self) -> int:
        return len(self.layout.names)

