"""Which chart is the robot: the (kappa, phi) model's k_phi spring against the curvature
vector, by a lateral tip force and by the linear modes (docs/model.md, "Two charts").

The paper's (kappa, phi) model gives each module a torsion-like spring 1/2 k_phi phi^2 on
its bending-plane angle. A no-twist PCC module has no such spring: bending towards +y costs
what bending towards +x costs. So near the straight pose the (kappa, phi) robot barely
moves under a lateral force along y while the curvature-vector robot (the same modules,
kappa_x, kappa_y, isotropic) deflects equally in x and y; and its linearisation has a mode
at about sqrt(k_phi / J_phi) / 2 pi that no isotropic module has. Both are computed here
from the compiled models, for the report.
"""

from __future__ import annotations

import numpy as np

from ..control.closed_loop import FORCE_VECTOR_SIZE, PULSE_WIDTH
from ..params import RobotParams
from ..runtime.loader import load
from ..simulation.charts import configuration_in_chart
from ..simulation.library import simulation_library
from ..symbolic.model_functions import Structure

__all__ = ["NEAR_STRAIGHT", "lateral_deflection", "linear_mode_frequencies",
           "anisotropy_table"]

#: The pose both experiments start from, (kappa, phi) per module: almost straight.
NEAR_STRAIGHT: tuple[float, ...] = (1e-3, 0.0, 1e-3, 0.0)
_CHARTS = ("kappa_phi", "curvature_vector")
#: The world axes a lateral_deflection force may point along.
_AXES = ("x", "y", "z")


def _start(chart: str, robot: RobotParams) -> np.ndarray:
    q0 = np.resize(np.asarray(NEAR_STRAIGHT, float), 2 * robot.n_modules)
    return np.asarray(configuration_in_chart(q0, "kappa_phi", chart), float)


def lateral_deflection(chart: str, direction: str, *, force: float = 2.0,
                       duration: float = 0.5, dt: float = 1e-3,
                       robot: RobotParams | None = None) -> float:
    """Largest tip displacement of the held robot under a constant lateral tip force.

    Largest tip displacement [m] over ``duration`` [s] of the unactuated robot held by
    its own potential forces at the start (tau = N(q0), so only the force moves it), under a
    constant tip force of ``force`` [N] along world ``direction`` ("x" or "y"), from
    :data:`NEAR_STRAIGHT`; the simulator's compiled plant period (RK4) at ``dt``.

    Parameters
    ----------
    chart : str
        The model's chart: "kappa_phi" or "curvature_vector".
    direction : str
        World axis of the force: "x" or "y" ("z" is accepted too).
    force : float
        Magnitude of the tip force [N].
    duration : float
        Simulated time [s].
    dt : float
        Plant step [s].
    robot : RobotParams, optional
        The robot (default ``RobotParams()``).

    Returns
    -------
    float
        The largest distance of the tip from its start position [m].

    Raises
    ------
    ValueError
        If ``direction`` is not one of "x", "y", "z".
    """
    if not isinstance(direction, str) or direction not in _AXES:
        raise ValueError(f"direction must be one of {list(_AXES)} (a world axis), got "
                         f"{direction!r}")
    robot = RobotParams() if robot is None else robot
    model = load(robot, parametrisation=chart)
    q = _start(chart, robot)
    nq = q.size
    plant = simulation_library(Structure.of(robot, chart), 1, "configuration").handle(
        "plant_period")
    forces = np.zeros(FORCE_VECTOR_SIZE)  # one pulse from 0 on, never ending
    forces[:PULSE_WIDTH] = [0.0, np.inf, *(force * (np.arange(3) == _AXES.index(direction)))]
    plant.set("tau_c", np.asarray(model.call("potential_forces", q), float).ravel())
    plant.set("dt", [dt])
    plant.set("params", robot.to_vector())
    plant.set("forces", forces)
    x = np.concatenate([q, np.zeros(nq)])
    tip0 = np.asarray(model.call("tip_pose", q))[:3, 3]
    largest = 0.0
    for k in range(int(round(duration / dt))):
        plant.set("x", x)
        plant.set("t", [k * dt])
        plant()
        x = np.array(plant["x_next"], float).ravel()
        tip = np.asarray(model.call("tip_pose", x[:nq]))[:3, 3]
        largest = max(largest, float(np.linalg.norm(tip - tip0)))
    return largest


def linear_mode_frequencies(chart: str, robot: RobotParams | None = None) -> list[float]:
    """Undamped frequencies [Hz] of the linearisation at :data:`NEAR_STRAIGHT`.

    The linearisation (``model.linearize``) is taken with the robot held by its potential
    forces; the frequencies are ascending, each once per conjugate pair.

    Parameters
    ----------
    chart : str
        The model's chart: "kappa_phi" or "curvature_vector".
    robot : RobotParams, optional
        The robot (default ``RobotParams()``).

    Returns
    -------
    list of float
        The positive imaginary parts of A's eigenvalues over 2 pi [Hz], ascending.
    """
    robot = RobotParams() if robot is None else robot
    model = load(robot, parametrisation=chart)
    q = _start(chart, robot)
    hold = np.asarray(model.call("potential_forces", q), float).ravel()
    a_matrix = np.asarray(model.linearize(q, np.zeros_like(q), hold)[0], float)
    imag = np.linalg.eigvals(a_matrix).imag
    return sorted(float(w) / (2 * np.pi) for w in imag if w > 0)


def anisotropy_table(robot: RobotParams | None = None) -> dict:
    """Tip deflections and linear mode frequencies per chart, for the report.

    Per chart: the tip deflection [mm] under a 2 N force along x and along y (0.5 s),
    and the linear mode frequencies [Hz]; what the report prints.

    Parameters
    ----------
    robot : RobotParams, optional
        The robot (default ``RobotParams()``).

    Returns
    -------
    dict
        ``{chart: {"deflection_x_mm": float, "deflection_y_mm": float,
        "modes_hz": list of float}}`` for "kappa_phi" and "curvature_vector".
    """
    out = {}
    for chart in _CHARTS:
        out[chart] = {
            "deflection_x_mm": 1e3 * lateral_deflection(chart, "x", robot=robot),
            "deflection_y_mm": 1e3 * lateral_deflection(chart, "y", robot=robot),
            "modes_hz": linear_mode_frequencies(chart, robot),
        }
    return out
