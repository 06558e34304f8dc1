"""The PCC side of the validation: equilibria, passive trajectories and linear modes.

Everything is the package's own model, ``SymbolicModel(params, chart)`` (the CasADi
functions the generated C is printed from), composed symbolically:

* **Equilibria** (:class:`PccStatics`): the total potential of dead loads,
  ``Pi(q) = U_elastic(q) - sum_i m g_b . c_i(q) - F . p_tip(q)``, with ``U_elastic`` the
  model's ``potential_energy`` at g = 0, ``c_i`` the model's mass points
  (``module_tip_positions``, or the arc centres of mass as 16-point Gauss-Legendre means of
  ``backbone``) and ``p_tip`` from ``tip_pose``; a tip moment enters the residual as
  ``-J_omega^T M`` (``tip_jacobian``). The residual ``dPi/dq - J_omega^T M`` (which is
  ``stiffness + gravity - J^T F``) and its Jacobian are CasADi AD; a Newton solve with a
  line search finds the root, modified (|eigenvalues|) so that it descends Pi and leaves
  a saddle along negative curvature, so it ends in a stable equilibrium.
* **Trajectories** (:class:`PccDynamics`): ``forward_dynamics(q, qd, J_v^T F)`` integrated
  by CasADi's CVODES (tolerances 1e-10), piecewise between the load's switching times.
* **Linear modes**: eigenvalues of ``linearize`` (``linearized_dynamics``) at an
  equilibrium, split into bending modes and, in (kappa, phi), bending-plane (phi) modes.
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np

from ...model import SymbolicModel
from ...params import RobotParams

__all__ = ["PccStatics", "PccDynamics", "LinearMode", "bending_angle", "gauss_legendre",
           "mass_points"]

#: Nodes of the Gauss-Legendre mean over a module's arc for its centre of mass.
GAUSS_NODES = 16


def gauss_legendre(count: int = GAUSS_NODES) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1].

    Parameters
    ----------
    count : int
        Number of nodes (exact for polynomials of degree 2 count - 1).

    Returns
    -------
    nodes : numpy.ndarray
        (count,) in (0, 1).
    weights : numpy.ndarray
        (count,), summing to 1.
    """
    x, w = np.polynomial.legendre.leggauss(count)
    return (x + 1) / 2, w / 2


def bending_angle(pose: np.ndarray) -> float:
    """Angle between the tip's z axis and the base's +z [rad], from a tip pose.

    Parameters
    ----------
    pose : numpy.ndarray
        Homogeneous transform (4, 4) of the tip.

    Returns
    -------
    float
        The angle in [0, pi] [rad].
    """
    return math.acos(float(np.clip(pose[2, 2], -1.0, 1.0)))


def _gravity_free(params: RobotParams) -> np.ndarray:
    return dataclasses.replace(params, gravity=0.0).to_vector()


def mass_points(model: SymbolicModel, q: ca.SX, vector: np.ndarray) -> list[ca.SX]:
    """The model's mass points (3,) per module, as expressions of q [m].

    Parameters
    ----------
    model : SymbolicModel
        The model.
    q : casadi.SX
        Configuration symbol (2n,).
    vector : numpy.ndarray
        Parameter vector.

    Returns
    -------
    list of casadi.SX
        Module tips (``mass_location="tip"``) or arc centres of mass (``"arc_com"``).
    """
    n = model.n_modules
    if model.params.mass_location == "tip":
        tips = model.specs["module_tip_positions"].function(q, vector)
        return [tips[i, :].T for i in range(n)]
    nodes, weights = gauss_legendre()
    backbone = model.specs["backbone"].function
    points = [backbone(q, float(s), vector)[0] for s in nodes]
    return [sum(float(w) * p[i, :].T for w, p in zip(weights, points)) for i in range(n)]


class PccStatics:
    """Equilibria of the PCC model under a tip force, a tip moment and gravity.

    Parameters
    ----------
    params : RobotParams
        The robot.
    chart : {"kappa_phi", "curvature_vector"}
        The model's chart.
    """

    def __init__(self, params: RobotParams, chart: str = "curvature_vector"):
        self.params = params
        self.chart = chart
        self.model = SymbolicModel(params, chart)
        n = 2 * params.n_modules
        q = ca.SX.sym("q", n)
        force, moment, gravity = ca.SX.sym("F", 3), ca.SX.sym("M", 3), ca.SX.sym("g", 3)
        vector = _gravity_free(params)
        specs = self.model.specs
        elastic = specs["potential_energy"].function(q, vector)
        tip = specs["tip_pose"].function(q, vector)[0:3, 3]
        jacobian = specs["tip_jacobian"].function(q, vector)
        weight = sum(params.mass * ca.dot(gravity, c) for c in mass_points(self.model, q,
                                                                            vector))
        potential = elastic - weight - ca.dot(force, tip)
        residual = ca.gradient(potential, q) - jacobian[3:6, :].T @ moment
        self.function = ca.Function("pcc_statics", [q, force, moment, gravity],
                                    [potential, residual, ca.jacobian(residual, q)])

    def residual(self, q, force=(0, 0, 0), moment=(0, 0, 0), gravity=(0, 0, 0)):
        """Potential, residual and its Jacobian at q.

        Parameters
        ----------
        q : array_like
            Configuration (2n,) in the chart.
        force : array_like
            Tip force (3,) [N], base frame.
        moment : array_like
            Tip moment (3,) [N m], base frame.
        gravity : array_like
            Gravitational acceleration (3,) [m/s^2], base frame.

        Returns
        -------
        potential : float
            Pi(q) [J] (without the moment's work).
        residual : numpy.ndarray
            dPi/dq - J_omega^T M, (2n,) [N m^2 | N m].
        jacobian : numpy.ndarray
            d residual / dq, (2n, 2n).
        """
        out = self.function(np.asarray(q, float), np.asarray(force, float),
                            np.asarray(moment, float), np.asarray(gravity, float))
        return float(out[0]), np.asarray(out[1]).ravel(), np.asarray(out[2])

    def solve(self, q0=None, force=(0, 0, 0), moment=(0, 0, 0), gravity=(0, 0, 0),
              tolerance: float = 1e-11, max_iterations: int = 200) -> np.ndarray:
        """A stable equilibrium near ``q0``: residual zero, Jacobian positive definite.

        Parameters
        ----------
        q0 : array_like, optional
            Start (2n,) (default: straight, with 1e-9 on each coordinate).
        force : array_like
            Tip force (3,) [N], base frame.
        moment : array_like
            Tip moment (3,) [N m], base frame.
        gravity : array_like
            Gravitational acceleration (3,) [m/s^2], base frame.
        tolerance : float
            Converged when the step is below ``tolerance`` (in 1/m and rad) and the
            residual below ``tolerance`` k_psi l^2 / l.
        max_iterations : int
            Newton iterations at most.

        Returns
        -------
        numpy.ndarray
            The equilibrium q (2n,).

        Raises
        ------
        RuntimeError
            When Newton does not converge.
        """
        p = self.params
        scale = p.k_psi * p.length
        n = 2 * p.n_modules
        q = np.full(n, 1e-9) if q0 is None else np.array(q0, dtype=float)
        conservative = not np.any(np.asarray(moment, float))
        loads = (force, moment, gravity)
        for _ in range(max_iterations):
            value, res, jac = self.residual(q, *loads)
            sym = 0.5 * (jac + jac.T)
            eigenvalues, vectors = np.linalg.eigh(sym)
            if np.linalg.norm(res) < tolerance * scale:
                if not conservative or eigenvalues[0] > 0:
                    return q
                q = q + 1e-4 * vectors[:, 0]  # a saddle: leave it along negative curvature
                continue
            if conservative:
                floor = 1e-8 * max(abs(eigenvalues).max(), scale)
                step = -vectors @ ((vectors.T @ res) / np.maximum(abs(eigenvalues), floor))
            else:
                step = -np.linalg.solve(jac, res)
            t = 1.0
            while t > 1e-12 and not self._accept(q, step, t, value, res, loads, conservative):
                t /= 2
            q = q + t * step
            if np.linalg.norm(t * step) < tolerance and np.linalg.norm(res) < 1e3 * \
                    tolerance * scale:
                return q
        raise RuntimeError(f"the PCC equilibrium did not converge in {max_iterations} "
                           f"iterations (chart {self.chart}, force {list(force)}, moment "
                           f"{list(moment)}, gravity {list(gravity)})")

    def _accept(self, q, step, t, value, res, loads, conservative) -> bool:
        """Armijo on Pi (descent towards a minimum) or on |residual| (which also ends
        the solve where Pi's decrease is below its round-off)."""
        trial_value, trial_res, _ = self.residual(q + t * step, *loads)
        shrink = np.linalg.norm(trial_res) <= (1 - 1e-4 * t) * np.linalg.norm(res)
        if not conservative:
            return bool(shrink)
        descent = trial_value <= value + 1e-4 * t * float(res @ step)
        return bool(descent or (shrink and trial_value <= value + 1e-12 * abs(value)))

    def tip_pose(self, q) -> np.ndarray:
        """Tip pose (4, 4) at q (the model's ``tip_pose``).

        Parameters
        ----------
        q : array_like
            Configuration (2n,).

        Returns
        -------
        numpy.ndarray
            The homogeneous transform, translation [m].
        """
        return np.asarray(self.model.tip_pose(q))

    def centreline(self, q, points: int = 41) -> np.ndarray:
        """The PCC arcs at q: the base, then ``points`` points per module [m].

        Parameters
        ----------
        q : array_like
            Configuration (2n,).
        points : int
            Samples per module, s from 0 to 1.

        Returns
        -------
        numpy.ndarray
            (1 + n points, 3) [m], base frame.
        """
        s = np.linspace(0.0, 1.0, points)
        arcs = np.asarray(self.model.backbone(q, s))  # (K, n, 3)
        return np.vstack([np.zeros((1, 3))] + [arcs[:, i, :] for i in range(arcs.shape[1])])


@dataclasses.dataclass(frozen=True)
class LinearMode:
    """One undamped mode of the linearised PCC model.

    Parameters
    ----------
    frequency : float
        Frequency [Hz].
    kind : str
        ``"bending"`` or ``"plane"`` (a phi mode of the (kappa, phi) chart).
    """

    frequency: float
    kind: str


class PccDynamics:
    """Passive PCC motion under a tip force (gravity as the model's, along +z).

    Parameters
    ----------
    params : RobotParams
        The robot.
    chart : {"kappa_phi", "curvature_vector"}
        The model's chart.
    """

    def __init__(self, params: RobotParams, chart: str = "curvature_vector"):
        self.params = params
        self.chart = chart
        self.model = SymbolicModel(params, chart)
        n = 2 * params.n_modules
        x, force = ca.SX.sym("x", 2 * n), ca.SX.sym("F", 3)
        q, qd = x[:n], x[n:]
        vector = params.to_vector()
        specs = self.model.specs
        jacobian = specs["tip_jacobian"].function(q, vector)[0:3, :]
        qdd = specs["forward_dynamics"].function(q, qd, jacobian.T @ force, vector)
        self.dae = {"x": x, "p": force, "ode": ca.vertcat(qd, qdd)}

    def trajectory(self, q0, times, force=(0, 0, 0), window=(0.0, math.inf)) -> np.ndarray:
        """q(t) from rest at ``q0`` with the tip force on in ``window``.

        Parameters
        ----------
        q0 : array_like
            Start configuration (2n,), at rest.
        times : array_like
            Increasing output times (T,) [s], from 0.
        force : array_like
            Tip force (3,) [N], base frame.
        window : tuple of float
            ``(on, off)`` [s]: the force acts for on <= t < off.

        Returns
        -------
        numpy.ndarray
            Configurations (T, 2n).

        Raises
        ------
        ValueError
            For times that are not increasing from 0.
        """
        times = np.asarray(times, dtype=float)
        if times.ndim != 1 or times[0] != 0 or np.any(np.diff(times) <= 0):
            raise ValueError("times must be a 1-D array increasing from 0")
        n = 2 * self.params.n_modules
        state = np.concatenate([np.asarray(q0, float), np.zeros(n)])
        edges = sorted({0.0, times[-1], *[w for w in window if 0 < w < times[-1]]})
        out = np.zeros((times.size, 2 * n))
        out[0] = state
        for a, b in zip(edges[:-1], edges[1:]):
            on = window[0] <= a < window[1]
            grid = times[(times > a) & (times <= b)]
            if grid.size == 0:
                continue
            sim = ca.integrator("pcc", "cvodes", self.dae, a, list(grid),
                                {"abstol": 1e-10, "reltol": 1e-10, "max_num_steps": 10**6})
            result = np.asarray(sim(x0=state, p=np.asarray(force, float) * on)["xf"])
            out[np.searchsorted(times, grid)] = result.T
            state = result[:, -1]
        return out[:, :n]

    def module_tips(self, q_series) -> np.ndarray:
        """Module tip positions along a trajectory [m].

        Parameters
        ----------
        q_series : array_like
            Configurations (T, 2n).

        Returns
        -------
        numpy.ndarray
            (T, n, 3) [m], base frame.
        """
        return np.asarray(self.model.module_tip_positions(np.asarray(q_series, float)))

    def modes(self, q, hold=None) -> list[LinearMode]:
        """Undamped modes of ``linearize`` at the equilibrium q, ascending.

        Parameters
        ----------
        q : array_like
            Equilibrium configuration (2n,).
        hold : array_like, optional
            Generalized force holding q (default: the potential forces at q).

        Returns
        -------
        list of LinearMode
            One per conjugate pair; in (kappa, phi) a mode whose eigenvector moves the
            phi coordinates more than the bending angles (l kappa) is ``"plane"``.
        """
        q = np.asarray(q, float)
        tau = self.model.potential_forces(q) if hold is None else np.asarray(hold, float)
        a_matrix = np.asarray(self.model.linearize(q, np.zeros_like(q), tau)[0])
        values, vectors = np.linalg.eig(a_matrix)
        n = q.size
        modes = []
        for value, vector in zip(values, vectors.T):
            if value.imag <= 0:
                continue
            shape = np.abs(vector[:n])
            kind = "bending"
            if self.chart == "kappa_phi":
                bend = np.linalg.norm(shape[0::2] * self.params.length)
                kind = "bending" if bend >= np.linalg.norm(shape[1::2]) else "plane"
            modes.append(LinearMode(float(value.imag) / (2 * math.pi), kind))
        return sorted(modes, key=lambda m: m.frequency)
