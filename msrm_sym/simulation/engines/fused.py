"""The fused engine: ``CHUNK_TICKS`` controller ticks per compiled call.

CasADi's general chunk (mapaccum of the closed-loop tick) runs one chunk of ticks per call,
its records checked for divergence after every call; a predicated chunk
(codegen/backends/predicated.py) runs the whole run in one call, in parts of a chunk's ticks
that are each exactly one chunk call, and stops after a part that surely diverged; its parts
are then checked in turn. Either way the records are written straight into the result.
"""

from __future__ import annotations

import threading
import weakref

import numpy as np

from ...control.closed_loop import record_layout
from ...runtime.chunk_handle import PredicatedChunkHandle
from ..divergence import check_final, check_parts, check_records, stop_magnitudes
from ..library import CHUNK_TICKS, shared_library
from .plan import Chunk, Plan

__all__ = ["chunk_handle", "fused_rollout", "handle_of", "run"]

#: Per thread, per simulation library: chunk -> the handle its runs reuse (building one is a
#: noticeable part of a short run). fused_rollout sets every input of the handle, reads only
#: what it wrote and leaves it on its own record buffer, so nothing of one run reaches the
#: next; threads have their own handles, so concurrent runs share no buffer.
_HANDLES = threading.local()


def handle_of(library, chunk: Chunk):
    """A new handle (own buffers) of compiled tick ``chunk`` for ``library``'s options.

    Parameters
    ----------
    library : SimulationLibrary
        The structure and run options.
    chunk : Chunk
        Which compiled tick.

    Returns
    -------
    FunctionHandle or PredicatedChunkHandle
    """
    chunk = Chunk(chunk)
    if chunk is Chunk.GENERAL:
        return library.handle(chunk.value)
    return shared_library(library.structure, library.substeps, library.impedance_form,
                          chunk.share, library.flavour).handle()


def chunk_handle(library, chunk: Chunk):
    """This thread's reused handle of compiled tick ``chunk`` for ``library``.

    Made on first use, then reused by every fused run of the thread (simulate() and the
    studies' single runs).

    Parameters
    ----------
    library : SimulationLibrary
        The run's simulation library.
    chunk : Chunk
        Which compiled tick (plan.chunk_for).

    Returns
    -------
    FunctionHandle or PredicatedChunkHandle
    """
    cache = getattr(_HANDLES, "by_library", None)
    if cache is None:
        cache = _HANDLES.by_library = weakref.WeakKeyDictionary()
    handles = cache.setdefault(library, {})
    if chunk not in handles:
        handles[chunk] = handle_of(library, chunk)
    return handles[chunk]


def run(plan: Plan, x0: np.ndarray, state0: np.ndarray,
        inputs: dict) -> tuple[np.ndarray, np.ndarray]:
    """Run the plan's scenario through this thread's handle of its compiled tick.

    Parameters
    ----------
    plan : Plan
        A FUSED plan (plan.plan_run).
    x0 : numpy.ndarray
        Initial plant state [q, qd], (4n,).
    state0 : numpy.ndarray
        Initial controller state (the step's ``state``).
    inputs : dict
        The run's constant inputs (run_inputs.run_inputs).

    Returns
    -------
    records : numpy.ndarray
        (n_ticks, record size), rows as control/closed_loop.record_layout.
    final : numpy.ndarray
        [q, qd] after the last period, (4n,).

    Raises
    ------
    SimulationDiverged
        At the first tick whose record is non-finite or out of bounds.
    """
    return fused_rollout(chunk_handle(plan.library, plan.chunk), plan.scenario, x0, state0,
                         inputs)


def fused_rollout(h, sc, x0, st0, inputs: dict) -> tuple[np.ndarray, np.ndarray]:
    """Run a scenario through the compiled chunk handle ``h``.

    Parameters
    ----------
    h : FunctionHandle or PredicatedChunkHandle
        A handle of ``chunk``, ``chunk_shared`` or ``chunk_geometry``.
    sc : Scenario
        The run (its tick count and divergence bounds).
    x0 : numpy.ndarray
        Initial plant state [q, qd], (4n,).
    st0 : numpy.ndarray
        Initial controller state.
    inputs : dict
        The run's constant inputs (run_inputs.run_inputs); the shared chunk takes no
        ``params_true``.

    Returns
    -------
    records : numpy.ndarray
        (n_ticks, record size).
    final : numpy.ndarray
        [q, qd] after the last period, (4n,).

    Raises
    ------
    SimulationDiverged
        At the first bad tick, or after the last period.
    """
    n_ticks = sc.n_ticks
    lay = record_layout(sc.n_modules)
    for port in h.spec.inputs[1:]:  # the shared chunk has no params_true
        h.set(port.name, inputs[port.name])
    z = h["z"]
    z[:] = np.concatenate([[0.0], x0, st0])
    records = np.empty((n_ticks, lay["log"].stop))
    if isinstance(h, PredicatedChunkHandle):
        _predicated(h, sc, records)
    else:
        spare = h["record"]  # the handle's own record buffer (see the finally below)
        try:
            _chunks(h, sc, records, spare)
        finally:
            # Left writing into its own buffer again: a handle that the next run reuses
            # must not write that run's partial chunk into these records (nor keep them
            # alive).
            h.bind_output("record", spare)
    nx = 4 * sc.n_modules
    final = np.array(z[1 : 1 + nx])
    check_final(sc, final, z[1 + nx :])
    return records, final


def _predicated(h: PredicatedChunkHandle, sc, records: np.ndarray) -> None:
    """The ticks of fused_rollout through a predicated chunk: one C call for the whole run.

    The chunk computes only the run's ticks, in parts of a chunk's ticks, and per part sums
    its records and takes their largest magnitudes while they are in cache (what
    check_parts tests, without reading the records back); it stops after a part that
    surely diverged (divergence.stop_magnitudes). A stop that the test finds no divergence
    in (a finite sum of finite entries that overflowed) goes on from there.
    """
    z, z_next = h["z"], h["z_next"]
    stop, part = stop_magnitudes(sc), h.part_ticks
    start = 0
    while start < sc.n_ticks:
        done, summaries = h.run(records[start:], stop)
        check_parts(sc, records[start : start + done], summaries, part)
        start += done
        z[:] = z_next[:, (done - 1) % part]


def _chunks(h, sc, records: np.ndarray, spare: np.ndarray) -> None:
    """The chunk calls of fused_rollout through CasADi's general chunk, each checked
    (check_records) as it is done."""
    z, z_next, n_ticks = h["z"], h["z_next"], sc.n_ticks
    for start in range(0, n_ticks, CHUNK_TICKS):
        count = min(CHUNK_TICKS, n_ticks - start)
        # A whole chunk writes its records straight into the result's rows (the C-ordered
        # rows are the column-major (record size, CHUNK_TICKS) output); a last, partial one
        # into the handle's own buffer, copied after.
        whole = count == CHUNK_TICKS
        h.bind_output("record", records[start : start + count].T if whole else spare)
        h()
        if not whole:
            records[start : start + count] = spare.T[:count]
        check_records(sc, records[start : start + count])
        # mapaccum returns z after every tick; a last, partial chunk ran past the end, so
        # the state after the run's last period is the one after tick count - 1.
        z[:] = z_next[:, count - 1]
