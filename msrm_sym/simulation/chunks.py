"""Which compiled chunk a fused run takes (the general tick, or a shared tick when the plant
shares the controller's model or geometry bit for bit), and this thread's reused handle of it.
"""

from __future__ import annotations

import threading
import weakref

import numpy as np

from ..control.closed_loop import geometry_indices
from .library import SHARES, shared_library

_SHARE_OF = {chunk: share for share, chunk in SHARES.items()}

def plant_is_model(inputs: dict) -> bool:
    """Whether a run's plant parameters are the controller's nominal ones, bit for bit."""
    return bool(np.array_equal(inputs["params_true"], inputs["params_nominal"]))


def geometry_is_shared(inputs: dict, n_modules: int) -> bool:
    """Whether a run's plant has the controller's geometry (``closed_loop.GEOMETRY``), bit
    for bit."""
    k = geometry_indices(n_modules)
    return bool(np.array_equal(inputs["params_true"][k], inputs["params_nominal"][k]))


def chunk_kind(lib, inputs: dict) -> str:
    """The chunk a run takes: ``"chunk_shared"`` when the plant is the model
    (:func:`plant_is_model`), ``"chunk_geometry"`` when only its dynamic parameters differ
    (:func:`geometry_is_shared`), else ``"chunk"``, the general one; the shared ticks are
    torque-driven (plant_functions' default actuation)."""
    if lib.actuation != "torque":
        return "chunk"
    if plant_is_model(inputs):
        return "chunk_shared"
    return "chunk_geometry" if geometry_is_shared(inputs, lib.structure.n_modules) else "chunk"


#: Per thread, per simulation library: chunk kind -> the handle its runs reuse (building one
#: costs ~0.2-0.4 ms, over 2 % of a paper run). engine.fused_rollout sets every input of the
#: handle, reads only what it wrote and leaves it on its own record buffer, so nothing of one
#: run reaches the next; threads have their own handles, so concurrent runs share no buffer.
_HANDLES = threading.local()


def chunk_handle(lib, inputs: dict):
    """The handle of the chunk a run takes (:func:`chunk_kind`), this thread's for ``lib``
    (made on first use, then reused by every run of the thread: simulate() and the studies'
    single runs).

    Parameters
    ----------
    lib : SimulationLibrary
        The run's simulation library (structure and options).
    inputs : dict
        The run's constant inputs (engine.run_inputs).
    """
    cache = getattr(_HANDLES, "by_library", None)
    if cache is None:
        cache = _HANDLES.by_library = weakref.WeakKeyDictionary()
    kind = chunk_kind(lib, inputs)
    handles = cache.setdefault(lib, {})
    if kind not in handles:
        handles[kind] = handle_of(lib, kind)
    return handles[kind]


def handle_of(lib, kind: str):
    """A new handle of chunk ``kind`` (``"chunk"``, ``"chunk_shared"``, ``"chunk_geometry"``)
    for ``lib``'s structure and options."""
    if kind == "chunk":
        return lib.handle("chunk")
    return shared_library(lib.structure, lib.substeps, lib.impedance_form,
                          _SHARE_OF[kind]).handle()
