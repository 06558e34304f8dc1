"""Which engine runs a closed loop, and on which compiled tick: the one place that decides.

Every run and every study goes through :func:`plan_run` or :func:`plan_batch`, resolved once
per run (or per lane group of a study); the engines (python_loop.py, fused.py, batched.py)
only execute the :class:`Plan` they are given. docs/design.md §8 ("Engines") says why there
are three and how to add one.
"""

from __future__ import annotations

import dataclasses
import enum
from collections import defaultdict
from collections.abc import Callable
from typing import Any

import numpy as np

from ...control.closed_loop import geometry_indices
from ..library import SHARES
from ..shared_builds import ready_shared_library

__all__ = ["ENGINES", "Chunk", "Engine", "Plan", "batchable", "check_engine", "check_lanes",
           "chunk_for", "geometry_is_shared", "group_runs", "min_fill", "plan_batch",
           "plan_run", "plant_is_model"]


class Engine(str, enum.Enum):
    """How a closed loop is executed: fused, Python loop or batched lanes.

    FUSED and BATCHED give the same records bit for bit; PYTHON gives them to the tolerance
    of docs/design.md §8, "One sin/cos" (its compiled step is the committed C, with libm's
    sin, cos and tanh).

    ``FUSED``: one compiled call per CHUNK_TICKS controller ticks (CasADi mapaccum, or a
    predicated shared tick); ``PYTHON``: a Python loop over the compiled load torque,
    controller step and plant period (or a user's controller step); ``BATCHED``: several
    plants per compiled call, one per SIMD lane (a study's lane groups).
    """

    FUSED = "fused"
    PYTHON = "python"
    BATCHED = "batched"


#: The engines one run can take (``simulate(engine=...)``, ``msrm-sym simulate --engine``).
ENGINES: tuple[str, ...] = tuple(e.value for e in Engine if e is not Engine.BATCHED)


class Chunk(str, enum.Enum):
    """Which compiled tick a fused or batched run takes.

    Its value is the name of the compiled function: ``chunk`` is the general closed-loop
    tick, ``chunk_shared`` the tick for a plant that is the controller's model (M and h
    computed once for the controller and the first RK4 stage), ``chunk_geometry`` the tick
    for a plant with the model's geometry (the kinematics computed once).
    """

    GENERAL = "chunk"
    SHARED = "chunk_shared"
    GEOMETRY = "chunk_geometry"

    @property
    def share(self) -> str | None:
        """What the plant shares with the model in this tick (library.SHARES), or None."""
        return next((share for share, name in SHARES.items() if name == self.value), None)


@dataclasses.dataclass(frozen=True)
class Plan:
    """What an engine needs to run one closed loop (or one lane group).

    Parameters
    ----------
    engine : Engine
        Which engine runs it.
    chunk : Chunk
        The compiled tick (fused and batched engines; GENERAL for the Python loop).
    library : SimulationLibrary
        The compiled simulation functions of the run's structure and options.
    scenarios : tuple of Scenario
        The run's scenario (one), or each lane's (batched).
    model : CompiledModel or None
        Python engine: the compiled model whose controller step runs.
    step : callable or None
        Python engine: a user's controller step replacing the compiled one.
    lanes : int
        Batched engine: plants per compiled call (1 otherwise).
    """

    engine: Engine
    chunk: Chunk
    library: Any
    scenarios: tuple
    model: Any = None
    step: Callable | None = None
    lanes: int = 1

    @property
    def scenario(self):
        """The (first) scenario of the plan."""
        return self.scenarios[0]


def plant_is_model(inputs: dict) -> bool:
    """Whether a run's plant parameters are the controller's nominal ones, bit for bit.

    Parameters
    ----------
    inputs : dict
        The run's constant inputs (run_inputs.run_inputs): ``params_true``, ``params_nominal``.

    Returns
    -------
    bool
    """
    return bool(np.array_equal(inputs["params_true"], inputs["params_nominal"]))


def geometry_is_shared(inputs: dict, n_modules: int) -> bool:
    """Whether a run's plant has the controller's geometry, bit for bit.

    Parameters
    ----------
    inputs : dict
        The run's constant inputs (run_inputs.run_inputs): ``params_true``, ``params_nominal``.
    n_modules : int
        Number of modules n.

    Returns
    -------
    bool
        The geometry entries (``closed_loop.GEOMETRY``) of both parameter vectors agree.
    """
    k = geometry_indices(n_modules)
    return bool(np.array_equal(inputs["params_true"][k], inputs["params_nominal"][k]))


def batchable(scenario) -> bool:
    """Whether the batched engine runs ``scenario``'s loop (torque-driven runs only).

    Parameters
    ----------
    scenario : Scenario
        The run.

    Returns
    -------
    bool
        The batched tick is the torque-driven one; a tendon-driven run goes alone.
    """
    return scenario.run.actuation == "torque"


def chunk_for(library, inputs: dict) -> Chunk:
    """The compiled tick of a fused run.

    SHARED when the plant is the model (:func:`plant_is_model`), GEOMETRY when only its
    dynamic parameters differ (:func:`geometry_is_shared`), else GENERAL; the shared ticks
    are torque-driven, so a tendon-driven run takes GENERAL. All three are bit-identical,
    so a shared tick that is not built yet is not waited for: the run takes GENERAL and the
    shared tick compiles in the background (shared_builds.ready_shared_library).

    Parameters
    ----------
    library : SimulationLibrary
        The run's simulation library (its structure and actuation).
    inputs : dict
        The run's constant inputs (run_inputs.run_inputs).

    Returns
    -------
    Chunk
    """
    if library.actuation != "torque":
        return Chunk.GENERAL
    if plant_is_model(inputs):
        chunk = Chunk.SHARED
    elif geometry_is_shared(inputs, library.structure.n_modules):
        chunk = Chunk.GEOMETRY
    else:
        return Chunk.GENERAL
    built = ready_shared_library(library.structure, library.substeps, library.impedance_form,
                                 chunk.share, library.flavour)
    return Chunk.GENERAL if built is None else chunk


def check_engine(engine: str, scenario, step: Callable | None = None,
                 flavour: str = "default") -> Engine:
    """The single-run engine asked for, checked against what the run needs.

    Parameters
    ----------
    engine : {"fused", "python"}
        The engine the caller asked for (:data:`ENGINES`).
    scenario : Scenario
        The run: a profile outside the parametric family needs the Python loop.
    step : callable, optional
        A user's controller step, which only the Python loop runs.
    flavour : {"default", "fma"}, optional
        The simulation library's build flavour (library.check_flavour): ``"fma"`` builds
        the fused engine's chunks, not the model library whose controller step the Python
        loop calls, so it needs the fused engine.

    Returns
    -------
    Engine

    Raises
    ------
    ValueError
        For another engine name, or an engine that cannot run this step, profile or flavour.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {list(ENGINES)}, got {engine!r}")
    chosen = Engine(engine)
    if flavour != "default" and chosen is Engine.PYTHON:
        raise ValueError(f"flavour {flavour!r} needs engine='fused': the Python loop calls the "
                         "model library's controller step, which is built in the default "
                         "flavour only (unset $MSRM_FLAVOUR or pass flavour='default')")
    if step is not None and chosen is not Engine.PYTHON:
        raise ValueError("controller_step needs engine='python'")
    if scenario.impedance.profile_vector is None and chosen is not Engine.PYTHON:
        raise ValueError("profile: a profile outside the parametric family (a UserProfile or "
                         "a callable) needs engine='python'; the compiled fused engine takes "
                         "only the family's run-time vector")
    return chosen


def plan_run(engine: str, library, scenario, inputs: dict, *, model=None,
             step: Callable | None = None) -> Plan:
    """The plan of one run: its engine, checked, and the compiled tick it takes.

    Parameters
    ----------
    engine : {"fused", "python"}
        The engine the caller asked for (:data:`ENGINES`).
    library : SimulationLibrary
        The compiled simulation functions of the run's structure and options.
    scenario : Scenario
        The run.
    inputs : dict
        The run's constant inputs (run_inputs.run_inputs).
    model : CompiledModel, optional
        The compiled model (the Python loop's controller step).
    step : callable, optional
        A user's controller step (Python loop only).

    Returns
    -------
    Plan

    Raises
    ------
    ValueError
        As :func:`check_engine` (with the library's flavour).
    """
    chosen = check_engine(engine, scenario, step, library.flavour)
    chunk = chunk_for(library, inputs) if chosen is Engine.FUSED else Chunk.GENERAL
    return Plan(chosen, chunk, library, (scenario,), model=model, step=step)


def plan_batch(library, scenarios: list, inputs: list[dict], lanes: int) -> Plan:
    """The plan of one lane group of a study.

    Parameters
    ----------
    library : SimulationLibrary
        The compiled simulation functions of the group's structure and options.
    scenarios : list of Scenario
        One per lane, at most ``lanes``, all :func:`batchable`, with one tick count.
    inputs : list of dict
        Each lane's constant inputs (run_inputs.run_inputs).
    lanes : int
        Plants per compiled call (a power of two).

    Returns
    -------
    Plan
        GEOMETRY when every lane's plant has the model's geometry, else GENERAL.
    """
    n_modules = scenarios[0].n_modules
    shared = all(geometry_is_shared(i, n_modules) for i in inputs)
    return Plan(Engine.BATCHED, Chunk.GEOMETRY if shared else Chunk.GENERAL, library,
                tuple(scenarios), lanes=lanes)


#: Fewest runs of 8 worth an 8-lane call (benchmarks/README.md, "Batched lanes").
MIN_LANE_FILL = 5


def min_fill(lanes: int) -> int:
    """Fewest runs worth a ``lanes``-wide batched call (5 of 8, 3 of 4, 2 of 2).

    Parameters
    ----------
    lanes : int
        Plants per batched call.

    Returns
    -------
    int
    """
    return max(2, (MIN_LANE_FILL * lanes + 7) // 8)


def check_lanes(lanes: int | None) -> int | None:
    """A study's ``lanes`` argument, checked: None or a power of two >= 1.

    Parameters
    ----------
    lanes : int or None
        Plants per batched call; None: the library's default width; 1: every run alone.

    Returns
    -------
    int or None

    Raises
    ------
    ValueError
        For anything else.
    """
    if lanes is None:
        return None
    if (isinstance(lanes, bool) or not isinstance(lanes, int) or lanes < 1
            or lanes & (lanes - 1)):
        raise ValueError(f"lanes must be a power of two >= 1 or None, got {lanes!r}")
    return lanes


def group_runs(prepared: list[tuple], lanes: int) -> tuple[list[list[int]], list[int]]:
    """Split a study's runs into lane groups for the batched engine and single runs.

    Parameters
    ----------
    prepared : list of tuple
        Per run ``(scenario, compiled-state key, ...)``; a scenario that is not
        :func:`batchable` runs alone.
    lanes : int
        Plants per batched call; 1 (or less) runs every task alone.

    Returns
    -------
    groups : list of list of int
        Run indices, at most ``lanes`` per group, each group of one compiled tick and one
        tick count, with at least :func:`min_fill` runs.
    singles : list of int
        The run indices left to the fused engine.
    """
    if lanes <= 1:
        return [], list(range(len(prepared)))
    by_key: dict = defaultdict(list)
    groups, singles = [], []
    for i, entry in enumerate(prepared):
        sc, key = entry[0], entry[1]
        if batchable(sc):
            by_key[(key, sc.n_ticks)].append(i)
        else:
            singles.append([i])
    for members in by_key.values():
        for start in range(0, len(members), lanes):
            chunk = members[start : start + lanes]
            (groups if len(chunk) >= min_fill(lanes) else singles).append(chunk)
    return groups, [i for chunk in singles for i in chunk]
