"""The handle of a predicated chunk: a FunctionHandle that can also run only a chunk's first
ticks (the ``<symbol>_ticks`` entry point of codegen/backends/predicated.py's C)."""

from __future__ import annotations

import ctypes

import numpy as np

from .handle import FunctionHandle

__all__ = ["PredicatedChunkHandle"]


class PredicatedChunkHandle(FunctionHandle):
    """A FunctionHandle of a predicated chunk that can run only its first ticks.

    A handle of a predicated chunk (codegen/backends/predicated.py): a FunctionHandle whose
    :meth:`run_ticks` computes only the first ticks of the chunk, for a run shorter than a
    chunk or its last, partial one (CasADi's general chunk always computes all of them).

    Parameters
    ----------
    lib : ctypes.CDLL
        The loaded library with the chunk's ``<symbol>`` and ``<symbol>_ticks`` entry points.
    spec : CompiledSpec
        The chunk's spec (outputs ``z_next`` (rows, ticks) and ``record`` (record size,
        ticks)).
    """

    def __init__(self, lib: ctypes.CDLL, spec):
        super().__init__(lib, spec, None)
        self._ticks_entry = getattr(lib, f"{spec.symbol}_ticks")
        self._ticks_entry.restype = ctypes.c_int
        self._summary = np.zeros(1 + spec.outputs[1].shape[0])  # sum, then largest |.|
        self._summary_ref = ctypes.c_void_p(self._summary.ctypes.data)

    def run_ticks(self, count: int) -> tuple[float, np.ndarray]:
        """Compute the first ``count`` ticks of the chunk on the handle's ports.

        0 <= count <= the chunk's ticks: columns ``:count`` of ``z_next`` and ``record`` as
        a whole call writes them, the columns past them untouched. Raises ValueError for
        another count.

        Parameters
        ----------
        count : int
            Number of ticks to compute, 0 .. the chunk's ticks.

        Returns
        -------
        total : float
            The sum of every record entry written (codegen/backends/predicated.py): finite only if
            each entry is.
        largest : numpy.ndarray
            (record size,) each entry's largest magnitude over these ticks (a view, rewritten
            by the next call): with ``total``, what divergence.check_records needs.

        Raises
        ------
        ValueError
            When ``count`` is not an integer in [0, the chunk's ticks].
        RuntimeError
            When the ``_ticks`` entry point returns an error.
        """
        ticks = self.spec.outputs[0].shape[1]
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not (
                0 <= count <= ticks):
            raise ValueError(f"{self.spec.name}.run_ticks: count must be an integer in "
                             f"[0, {ticks}], got {count!r}")
        arg, res = self.c_arguments[:2]
        if self._ticks_entry(arg, res, ctypes.c_longlong(int(count)), self._summary_ref):
            raise RuntimeError(f"{self.symbol}_ticks returned an error")
        return float(self._summary[0]), self._summary[1:]
