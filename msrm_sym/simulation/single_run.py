"""One closed-loop run of a scenario: ``simulate()``.

It resolves the scenario and its overrides, builds the run's inputs (run_inputs.py), plans
the run (engines/plan.py decides the engine and the compiled tick) and returns the engine's
records as a :class:`~msrm_sym.simulation.result.SimulationResult`.
"""

from __future__ import annotations

import inspect
from typing import Protocol

import numpy as np

from ..control.gains import Gains
from ..params import RobotParams
from ..runtime.loader import load
from ..symbolic.model_functions import Structure
from . import engines
from .divergence import SimulationDiverged
from .engines.plan import check_engine, plan_run
from .library import check_flavour, simulation_library
from .result import SimulationResult
from .run_inputs import (
    controller_vectors,
    plant_parameters,
    resolve_gains,
    run_inputs,
    validate_plant_params,
)
from .scenario import Scenario, load_scenario

__all__ = ["ControllerStep", "SimulationDiverged", "check_takes_trajectory", "simulate"]


class ControllerStep(Protocol):
    """A user's controller step: ``simulate(engine="python", controller_step=step)``.

    The python engine calls it once per controller period in place of the compiled step,
    with the compiled step's inputs in its order, positionally, and ``trajectory=`` (the
    step's run-time trajectory vector, msrm_sym.layout.trajectory) where the scenario has a
    trajectory. Its arguments, n the number of modules:

    * ``t`` (float): time [s];
    * ``q``, ``qd`` (2n,): the plant's configuration [1/m, rad] and velocity;
    * ``state`` (``control.step.state_size(n)``,): the controller state it returned last
      (``state_layout``: observer, adaptation, impedance reference);
    * ``q0`` (2n,): the set point; ``params`` (``RobotParams.vector_size(n)``,): the nominal
      model; ``gains`` (13,), ``options``, ``profile`` (11,): the run-time vectors of
      ``msrm_sym.layout`` of those names;
    * ``tau_e`` (2n,): the external load's generalized force [N m^2 | N m] (what
      ``load_compensation = "ideal"`` subtracts).

    It returns ``(tau, state_next, log, ...)``: the generalized force (2n,), the next state
    and the log (``msrm_sym.log_size(n)``,; ``control.step.log_layout`` names its entries);
    outputs past the third are ignored. With ``actuation = "tendons"`` the log's ``tension``
    and ``pressure`` entries drive the plant.
    """

    def __call__(self, t: float, q: np.ndarray, qd: np.ndarray, state: np.ndarray,
                 q0: np.ndarray, params: np.ndarray, gains: np.ndarray, options: np.ndarray,
                 profile: np.ndarray, tau_e: np.ndarray, /, **trajectory: np.ndarray,
                 ) -> tuple[np.ndarray, ...]:
        ...


def check_takes_trajectory(step: ControllerStep) -> None:
    """Refuse a controller step that does not take the keyword ``trajectory``.

    ``trajectory=`` (or ``**kwargs``) is the only way a controller step of the python engine
    learns a scenario's set-point trajectory (the positional arguments carry the constant
    q0). A callable without a readable signature passes.

    Parameters
    ----------
    step : callable
        The user's controller step (``simulate(controller_step=...)``).

    Raises
    ------
    ValueError
        If ``step`` takes neither ``trajectory`` nor ``**kwargs``.
    """
    try:
        parameters = inspect.signature(step).parameters.values()
    except (TypeError, ValueError):  # no signature to read: let the call decide
        return
    if not any(p.name == "trajectory" or p.kind is inspect.Parameter.VAR_KEYWORD
               for p in parameters):
        raise ValueError("controller_step: the scenario has a trajectory, so the step must "
                         "take the keyword trajectory= (its run-time vector, "
                         "msrm_sym.layout.trajectory); this one takes only the constant "
                         "set point q0")


def simulate(
    scenario: str | Scenario = "paper",
    *,
    controller: str | None = None,
    pu: float | None = None,
    engine: str = "fused",
    params: RobotParams | None = None,
    plant_params: np.ndarray | None = None,
    gains: Gains | None = None,
    controller_step: ControllerStep | None = None,
    flavour: str | None = None,
    **overrides,
) -> SimulationResult:
    """Run one closed loop and return its time series and metrics.

    Precedence: keyword arguments override the scenario, through the one override path
    ``Scenario.replace`` (field names such as ``duration=2.0``, ``K_I=50``, ``pu=0.25``,
    ``profile=ParametricProfile(...)``, or dotted TOML keys as
    ``**{"impedance.profile.m0": 5}``), validated together as one Scenario. ``params``
    replaces the scenario's robot (``robot=``; its n must match initial_q). ``plant_params``
    and ``gains`` hold what a scenario does not; ``gains.K_I`` must agree with the
    scenario's K_I (resolve_gains), else ValueError.

    Parameters
    ----------
    scenario : str, Path or Scenario
        ``"paper"``, a TOML path or a Scenario.
    controller : {"absm", "sm", "pd"}, optional
        Overrides the scenario's controller.
    pu : float, optional
        Uncertainty level in [0, 1).
    engine : {"fused", "python"}
        One compiled call per chunk of ticks, or a Python loop over compiled calls.
    params : RobotParams, optional
        The nominal model the controller uses (default: the scenario's ``[robot]``).
    plant_params : array_like, optional
        The true plant parameter vector, shape exactly (RobotParams.vector_size(n),)
        (default: from the scenario's uncertainty); see validate_plant_params. Not part of
        the scenario: a re-run of ``result.scenario`` passes ``result.plant_params``.
    gains : Gains, optional
        Every gain but K_I, which the scenario holds (resolve_gains); becomes the result's
        ``scenario.gains``.
    controller_step : ControllerStep, optional
        Python engine only: ``step(t, q, qd, state, q0, params, gains, options, profile,
        tau_e) -> (tau, state_next, log, ...)`` (:class:`ControllerStep` documents each
        argument), replacing the compiled step (whose actuator limits are the scenario's).
        With a scenario trajectory it is also given ``trajectory=`` and must take that
        keyword.
    flavour : {"default", "fma"}, optional
        How the simulation libraries are compiled (``msrm_sym.artifacts.build.FLAVOURS``):
        ``"default"`` (bit-identical to CasADi's interpreter) or ``"fma"`` (fused
        multiply-add, fused engine only; docs/design.md §8); None (default):
        ``$MSRM_FLAVOUR``, else ``"default"``.
    **overrides : dict
        Any other scenario key (``duration=2.0``); an unknown key raises ValueError.

    Returns
    -------
    SimulationResult
        Time series sampled at the controller ticks, and the Eq. 48 metrics.

    Raises
    ------
    SimulationDiverged
        Instead of returning non-finite or runaway values (simulation/divergence.py): at
        any tick and after the last period.
    ValueError
        For an unknown scenario key, engine or flavour, or a flavour the engine cannot run.
    FlavourUnavailableError
        For ``flavour="fma"`` on a CPU without fused multiply-add.

    Examples
    --------
    >>> import msrm_sym as ms
    >>> run = ms.simulate("paper", duration=0.5)
    >>> run.q.shape
    (500, 4)
    """
    if controller is not None:
        overrides["controller"] = controller
    if pu is not None:
        overrides["pu"] = pu
    if params is not None:
        if not isinstance(params, RobotParams):
            raise ValueError(f"params must be a msrm_sym.RobotParams, got "
                             f"{type(params).__name__}")
        overrides["robot"] = params
    sc = load_scenario(scenario, **overrides)
    if gains is not None:  # into the scenario, so that the saved run re-runs as it ran
        sc = sc.replace(gains=resolve_gains(sc, gains))
    nominal = sc.robot
    flavour = check_flavour(flavour)
    check_engine(engine, sc, controller_step, flavour)  # before anything is built
    if controller_step is not None and sc.trajectory is not None:
        check_takes_trajectory(controller_step)
    structure = Structure.of(nominal, sc.model.parametrisation)
    p_true = (plant_parameters(sc, nominal) if plant_params is None
              else validate_plant_params(plant_params, nominal))
    vectors = controller_vectors(sc, gains)  # checked before anything is built
    model = load(nominal, parametrisation=sc.model.parametrisation)
    model.prefetch("initial_state")  # another structure compiles it beside the library
    lib = simulation_library(structure, sc.run.rk4_substeps, sc.impedance.form, sc.run.actuation,
                             flavour)
    x0, st0, inputs = run_inputs(sc, nominal, model, p_true, gains, vectors)
    plan = plan_run(engine, lib, sc, inputs, model=model, step=controller_step)
    records, final = engines.run(plan, x0, st0, inputs)
    return SimulationResult.from_records(sc, engine, records, final, p_true,
                                         gains_vector=inputs["gains"],
                                         options_vector=inputs["options"],
                                         profile_vector=sc.impedance.profile_vector,
                                         flavour=lib.flavour)
