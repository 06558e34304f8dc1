"""The handle of a predicated chunk: a FunctionHandle that can also run a whole run in one
call (the ``<symbol>_run`` entry point of codegen/backends/predicated.py's C)."""

from __future__ import annotations

import ctypes

import numpy as np

from .handle import FunctionHandle

__all__ = ["PredicatedChunkHandle"]

_POINTER = ctypes.c_void_p


class PredicatedChunkHandle(FunctionHandle):
    """A FunctionHandle of a predicated chunk that can run a whole run in one call.

    A handle of a predicated chunk (codegen/backends/predicated.py): a FunctionHandle whose
    :meth:`run` computes any number of ticks from its ``z`` input in one foreign call, in
    parts of the chunk's ticks, with each part's divergence summary, and stops after a part
    that left given bounds (CasADi's general chunk computes one whole chunk per call).

    Parameters
    ----------
    lib : ctypes.CDLL
        The loaded library with the chunk's ``<symbol>`` and ``<symbol>_run`` entry points.
    spec : CompiledSpec
        The chunk's spec (outputs ``z_next`` (rows, ticks) and ``record`` (record size,
        ticks)).
    """

    def __init__(self, lib: ctypes.CDLL, spec):
        super().__init__(lib, spec, None)
        self._run_entry = getattr(lib, f"{spec.symbol}_run")
        self._run_entry.restype = ctypes.c_longlong
        self._run_entry.argtypes = [_POINTER, _POINTER, _POINTER, ctypes.c_longlong, _POINTER,
                                    _POINTER]
        self.part_ticks = spec.outputs[0].shape[1]
        self.record_size = spec.outputs[1].shape[0]

    def run(self, records: np.ndarray, stop: np.ndarray) -> tuple[int, np.ndarray]:
        """Compute ``len(records)`` ticks from input ``z`` into ``records``, in one call.

        The ticks run in parts of the chunk's ticks (``part_ticks``), each part exactly the
        computation of one call of the chunk on the state the part before left: row ``t`` of
        ``records`` is the record after tick ``t``, bit for bit what the chunk calls give,
        and output ``z_next`` holds the last part's states (column ``(done - 1) %
        part_ticks`` the state after the last tick computed). No tick past
        ``len(records)`` is computed. The call stops after the first part whose summary
        sum is not finite or whose largest magnitude of some record entry ``i`` exceeds
        ``stop[i]``.

        Parameters
        ----------
        records : numpy.ndarray
            (ticks, record size) writeable C-contiguous float64: the rows to fill.
        stop : numpy.ndarray
            (record size,) float64: each entry's magnitude past which the run stops (inf:
            never).

        Returns
        -------
        done : int
            The ticks computed: ``len(records)``, or fewer after a stop (a multiple of
            ``part_ticks``).
        summaries : numpy.ndarray
            (parts computed, 1 + record size): per part the sum of every record entry
            written, finite only if each entry is, then each entry's largest magnitude
            over the part's ticks (NaN entries do not count; the sum catches them): with
            the rows, what divergence.check_parts needs.

        Raises
        ------
        ValueError
            For ``records`` or ``stop`` of another shape, dtype or memory layout.
        RuntimeError
            When the ``_run`` entry point returns an error.
        """
        size = self.record_size
        for name, array, shape in (("records", records, (None, size)),
                                   ("stop", stop, (size,))):
            if (not isinstance(array, np.ndarray) or array.dtype != np.float64
                    or array.ndim != len(shape) or array.shape[-1] != size
                    or not (array.flags.c_contiguous and array.flags.aligned)):
                raise ValueError(f"{self.spec.name}.run: {name} must be a C-contiguous "
                                 f"float64 array of shape {shape}, got "
                                 f"{getattr(array, 'shape', type(array).__name__)}")
        if not records.flags.writeable:
            raise ValueError(f"{self.spec.name}.run: records must be writeable")
        ticks = records.shape[0]
        summaries = np.empty((-(-ticks // self.part_ticks), 1 + size))
        done = self._run_entry(self.c_arguments[0], self._res[0], records.ctypes.data, ticks,
                               stop.ctypes.data, summaries.ctypes.data)
        if done < 0:
            raise RuntimeError(f"{self.symbol}_run returned an error")
        return int(done), summaries[: -(-done // self.part_ticks)]
