"""Output-error refinement of an identification: multiple shooting over the simulated plant,
solved with IPOPT (``ms.identify(..., method="output_error")``).

The plant is replayed as the simulator integrates it (control/closed_loop.py): from the state
x = (q, qd) at a sample, ``substeps`` fixed RK4 steps over the sample period with the logged
drive held (zero-order hold), ``qdd`` from the model's forward dynamics
(symbolic/model_functions.py) with the fitted parameters as decision variables, and, for a
run with tip-force pulses, the load ``J_lin(q)^T F(t)`` at every RK4 stage as the plant has it.
The drive is the generalized force (``actuation="torque"``) or, as a tendon-driven plant has
it, the cable tensions and chamber pressures (``actuation="tendons"``), whose generalized force
``-(dl/dq)^T T + A (dl_c/dq)^T p`` (symbolic/actuation.py) is taken at every RK4 stage's q.

The samples are cut into ``nodes`` intervals of equal length (a remainder shorter than one
interval at the end is left out); the state at the start of each interval is a decision
variable (multiple shooting), continuity between intervals an equality constraint. The
objective is half the sum of squared output errors, q re-simulated minus q measured at every
sample, each coordinate divided by its noise level (:func:`noise_level`). IPOPT
(``casadi.nlpsol("s", "ipopt", ...)``) solves it with the Gauss-Newton Hessian ``J^T J`` of
those residuals as its Lagrangian Hessian; J comes from the sensitivities of every period,
``A = dx_next/dx`` and ``B = dx_next/dparams``, evaluated once per iterate and chained along
each interval. The objective goes to IPOPT unscaled (a weighted residual of 1 is one noise
level; IPOPT's gradient-based scaling is off) and its barrier parameter starts at
:data:`BARRIER_INIT`. The parameters are bounded by their ranges: one whose optimum lies on a
bound (a conservative plant's damping, 0) is held there by the stopping test's
bound-constrained Gauss-Newton step, and one that IPOPT's interior iterate leaves within
:data:`PARAMETER_STEP_TOL` standard errors of a bound is put on it
(:attr:`OutputErrorFit.at_bound`; docs/design.md, "Identification at a bound"). Uncertainty:
the constrained Gauss-Newton covariance at the optimum (the KKT matrix's inverse, sandwiched
with the residuals' per-coordinate variance), the Fisher information of white measurement
noise on q, every parameter free.
"""

from __future__ import annotations

import dataclasses
import functools
import sys

import casadi as ca
import numpy as np

from ..artifacts.build import CompilerNotFoundError
from ..artifacts.compiled_functions import compiled_functions
from ..control.closed_loop import FORCE_VECTOR_SIZE, tip_force
from ..layout import ACTUATIONS
from ..symbolic.actuation import actuator_forces
from ..symbolic.kinematics import split_params
from ..symbolic.model_functions import Structure, model_functions
from ..symbolic.parametrisation import get_parametrisation

__all__ = ["OutputErrorFit", "drive_size", "fit_output_error", "noise_level",
           "step_function"]

#: A noise level below this share of a coordinate's range (at least 1) is raised to it.
NOISE_FLOOR = 1e-9
#: Converged once the continuity gaps are below GAP_TOL [1/m | rad | their rates] and the
#: full Gauss-Newton step would move every parameter by less than PARAMETER_STEP_TOL of its
#: standard error or (noise-free data, errors at rounding level) every decision variable by
#: less than STEP_TOL relative to 1 + its size (the parameters are scaled to about 1).
GAP_TOL = 1e-9
PARAMETER_STEP_TOL = 1e-3
STEP_TOL = 1e-9
#: IPOPT's initial barrier parameter (objective units): a barrier subproblem's optimum keeps
#: a parameter whose optimum is on its bound about sqrt(BARRIER_INIT) standard errors off it,
#: a tenth of PARAMETER_STEP_TOL.
BARRIER_INIT = (0.1 * PARAMETER_STEP_TOL) ** 2
#: Most Levenberg-Marquardt iterations fitting the node states before the solve.
NODE_FIT_ITERATIONS = 8


@dataclasses.dataclass(frozen=True)
class OutputErrorFit:
    """The result of :func:`fit_output_error`.

    Parameters
    ----------
    estimate : numpy.ndarray
        Fitted values of the free parameters, (p,) (SI units, the layout's).
    covariance : numpy.ndarray
        Their (p, p) covariance from the Gauss-Newton Fisher information.
    initial_state : numpy.ndarray
        Fitted state (q, qd) at the first sample, (4n,).
    predicted_q : numpy.ndarray
        The re-simulated configuration at the samples used, (N, 2n) [1/m | rad].
    noise : numpy.ndarray
        Per-coordinate standard deviation of the output residuals, (2n,) [1/m | rad].
    samples : int
        Samples used N.
    nodes : int
        Shooting intervals.
    iterations : int
        IPOPT iterations.
    converged : bool
        Whether IPOPT converged, or stopped once an iteration moved no variable by more
        than :data:`STEP_TOL` relative (``status`` then ``"User_Requested_Stop"``).
    status : str
        IPOPT's return status.
    at_bound : numpy.ndarray
        (p,) bool: the parameters reported on a bound of their range (within
        :data:`PARAMETER_STEP_TOL` standard errors of it at IPOPT's interior iterate, and
        not moved inward by the bound-constrained Gauss-Newton step); their estimate is the
        bound itself.
    """

    estimate: np.ndarray
    covariance: np.ndarray
    initial_state: np.ndarray
    predicted_q: np.ndarray
    noise: np.ndarray
    samples: int
    nodes: int
    iterations: int
    converged: bool
    status: str
    at_bound: np.ndarray


def drive_size(n_modules: int, actuation: str = "torque") -> int:
    """Entries of the held drive of one sample period.

    Parameters
    ----------
    n_modules : int
        Number of modules n.
    actuation : {"torque", "tendons"}
        What drives the plant: the generalized force (2n entries [N m^2 | N m]), or the
        tensions (3n [N], module-major), the chamber pressures (3n [Pa]), the chamber arm
        [m] and the chamber area [m^2] (6n + 2 entries).

    Returns
    -------
    int
        2n or 6n + 2.

    Raises
    ------
    ValueError
        If ``actuation`` is not one of ``msrm_sym.layout.ACTUATIONS``.
    """
    if actuation not in ACTUATIONS:
        raise ValueError(f"actuation must be one of {list(ACTUATIONS)}, got {actuation!r}")
    return 2 * n_modules if actuation == "torque" else 6 * n_modules + 2


@functools.lru_cache(maxsize=16)
def step_function(structure: Structure, substeps: int, tip_load: bool,
                  actuation: str = "torque") -> ca.Function:
    """One sample period of the plant, as the simulator integrates it.

    ``step(x, tau, t, dt, params, forces) -> x_next``: ``substeps`` RK4 steps of
    ``dt / substeps`` on ``M(q) qdd + h(q, qd) = tau + J_lin(q)^T F(t)`` with the drive
    held; with ``actuation="tendons"``, tau is the tensions' and pressures' generalized force
    at each stage's q (symbolic/actuation.py).

    Parameters
    ----------
    structure : Structure
        Number of modules, mass location and chart.
    substeps : int
        RK4 steps per sample period (>= 1).
    tip_load : bool
        Whether the tip-force pulses ``forces`` act (``J_lin^T F`` at every RK4 stage);
        without, ``forces`` is an input that is not used.
    actuation : {"torque", "tendons"}
        The drive (:func:`drive_size`).

    Returns
    -------
    casadi.Function
        ``step`` (SX): x (4n,), tau (the drive, (:func:`drive_size`,)), t [s], dt [s],
        params (``RobotParams.to_vector`` layout), forces (the plant's pulses vector).

    Raises
    ------
    ValueError
        If ``substeps`` is not a positive integer or ``actuation`` is unknown.
    """
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
    n = structure.n_modules
    drive_entries = drive_size(n, actuation)
    model = model_functions(structure)
    nq = 2 * n
    forward = model["forward_dynamics"].function
    tip = model["tip_pose"].function
    x, tau = ca.SX.sym("x", 2 * nq), ca.SX.sym("tau", drive_entries)
    t, dt = ca.SX.sym("t"), ca.SX.sym("dt")
    params = ca.SX.sym("params", forward.size1_in(3))
    forces = ca.SX.sym("forces", FORCE_VECTOR_SIZE)
    q_sym = ca.SX.sym("q", nq)
    # as closed_loop.plant_functions: J_lin^T F at the stage's q and time
    tip_torque = ca.Function("tip_torque", [q_sym, t, params, forces], [
        ca.jacobian(tip(q_sym, params)[:3, 3], q_sym).T @ tip_force(t, forces)])

    if actuation == "tendons":  # as closed_loop.plant_functions: at the stage's q
        q_act = ca.SX.sym("q", nq)
        cable_force = ca.Function("cable_force", [q_act, tau, params], [actuator_forces(
            get_parametrisation(structure.parametrisation), q_act, split_params(params, n)[0],
            tau[: 3 * n], tau[3 * n: 6 * n], tau[6 * n], tau[6 * n + 1])])

    def derivative(state: ca.SX, time: ca.SX) -> ca.SX:
        q = state[:nq]
        drive = cable_force(q, tau, params) if actuation == "tendons" else tau
        load = drive + tip_torque(q, time, params, forces) if tip_load else drive
        return ca.vertcat(state[nq:], forward(q, state[nq:], load, params))

    h = dt / substeps
    state = x
    for j in range(substeps):
        tj = t + j * h
        k1 = derivative(state, tj)
        k2 = derivative(state + h / 2 * k1, tj + h / 2)
        k3 = derivative(state + h / 2 * k2, tj + h / 2)
        k4 = derivative(state + h * k3, tj + h)
        state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("step", [x, tau, t, dt, params, forces], [state],
                       ["x", "tau", "t", "dt", "params", "forces"], ["x_next"], {"cse": True})


@functools.lru_cache(maxsize=16)
def _step_sensitivity(structure: Structure, substeps: int, tip_load: bool,
                      actuation: str) -> ca.Function:
    """``(x, tau, t, dt, params, forces) -> d x_next / d(x, params)``, (4n, 4n + 9n + 1)."""
    step = step_function(structure, substeps, tip_load, actuation)
    args = step.sx_in()
    return ca.Function("step_sensitivity", args,
                       [ca.jacobian(step(*args), ca.vertcat(args[0], args[4]))],
                       step.name_in(), ["jacobian"], {"cse": True})


def noise_level(q: np.ndarray) -> np.ndarray:
    """Per-coordinate noise level of a sampled signal, from its third differences.

    Parameters
    ----------
    q : numpy.ndarray
        Samples, (N, m) with N >= 4, of a signal smooth on the sampling scale plus white
        noise.

    Returns
    -------
    numpy.ndarray
        (m,) standard deviation of the noise (the third difference of white noise has 20
        times its variance), at least :data:`NOISE_FLOOR` times the coordinate's range
        (or 1, if larger).

    Raises
    ------
    ValueError
        If ``q`` is not a 2-D array of at least 4 rows.
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[0] < 4:
        raise ValueError(f"q must have shape (N >= 4, m), got {q.shape}")
    level = np.sqrt(np.mean(np.diff(q, 3, axis=0) ** 2, axis=0) / 20.0)
    return np.maximum(level, NOISE_FLOOR * np.maximum(np.ptp(q, axis=0), 1.0))


class _Callback(ca.Callback):
    """A casadi.Function evaluated by a Python function of numpy arrays."""

    def __init__(self, name: str, inputs: list, outputs: list, evaluate) -> None:
        ca.Callback.__init__(self)
        self._inputs, self._outputs, self._evaluate = inputs, outputs, evaluate
        self.construct(name, {})

    def get_n_in(self) -> int:
        return len(self._inputs)

    def get_n_out(self) -> int:
        return len(self._outputs)

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return self._inputs[i]

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return self._outputs[i]

    def eval(self, arg: list) -> list:
        return self._evaluate(*(np.asarray(ca.densify(a)) for a in arg))


class _Monitor(ca.Callback):
    """IPOPT's iteration callback: stops once the gaps are below :data:`GAP_TOL` and the
    full Gauss-Newton step, bound-constrained by the scaled parameters' ``low`` and ``high``
    (a parameter it would carry past a bound held on it), would move every parameter by
    less than :data:`PARAMETER_STEP_TOL` of its standard error, or every variable by less
    than :data:`STEP_TOL` relative; optionally prints a line per iteration."""

    def __init__(self, problem: _Shooting, low: np.ndarray, high: np.ndarray,
                 progress: bool) -> None:
        ca.Callback.__init__(self)
        self._low, self._high = low, high
        dense = ca.Sparsity.dense
        size, gaps = problem.size, (problem.nodes - 1) * problem.nx
        self._sparsity = {"x": dense(size), "f": dense(1), "g": dense(gaps),
                          "lam_x": dense(size), "lam_g": dense(gaps)}
        self._problem, self._progress = problem, progress
        self.converged = False
        self.iteration = -1
        self.construct("monitor", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "stop"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return self._sparsity.get(ca.nlpsol_out(i), ca.Sparsity.dense(0, 1))

    def eval(self, arg: list) -> list:
        z = np.asarray(arg[0]).ravel()
        gaps = np.asarray(arg[2]).ravel()
        self.iteration += 1
        gap = float(np.max(np.abs(gaps))) if gaps.size else 0.0
        p = self._problem.p
        # the full Gauss-Newton step from z (the line search may shorten the one taken)
        step, kkt_inverse, held = self._problem.newton_step(z, self._low, self._high)
        spread = np.sqrt(np.maximum(np.diag(kkt_inverse)[-p:], 1e-300))
        parameter_step = float(np.max(np.abs(step[-p:]) / spread))
        relative_step = float(np.max(np.abs(step) / (1.0 + np.abs(z))))
        self.converged = gap < GAP_TOL and (parameter_step < PARAMETER_STEP_TOL
                                            or relative_step < STEP_TOL)
        if self._progress:
            print(f"output error: iteration {self.iteration:3d}  cost {float(arg[1]):.6e}  "
                  f"continuity gap {gap:.2e}  next step {parameter_step:.2e} standard "
                  f"errors" + (f"  ({int(held.sum())} held on a bound)" if held.any()
                               else ""), file=sys.stderr)
        return [1 if self.converged else 0]


@functools.lru_cache(maxsize=16)
def _compiled_step(structure: Structure, substeps: int, tip_load: bool,
                   actuation: str = "torque") -> tuple[ca.Function, ca.Function]:
    """(step, step_sensitivity) compiled to C once (artifacts/compiled_functions.py), the
    same results as CasADi's interpreter, about 20 times faster; the interpreted Functions
    where no C compiler is found."""
    step = step_function(structure, substeps, tip_load, actuation)
    sensitivity = _step_sensitivity(structure, substeps, tip_load, actuation)
    try:
        compiled = compiled_functions("identification", [step, sensitivity])
    except CompilerNotFoundError:
        return step, sensitivity
    return compiled["step"], compiled["step_sensitivity"]


class _Shooting:
    """The multiple-shooting problem in the decision vector z = (X_0 .. X_{M-1}, u):
    X_j the state at node j, u the free parameters over their scale (1 at the start)."""

    def __init__(self, structure, t, q, tau, params, free, start, scale, nodes, substeps,
                 forces, actuation):
        self.nq = q.shape[1]
        self.nx = 2 * self.nq
        self.nodes = nodes
        self.length = (q.shape[0] - 1) // nodes
        self.used = nodes * self.length + 1
        self.steps = nodes * self.length
        self.q = q[: self.used]
        self.weight = 1.0 / noise_level(self.q)
        self.params, self.free, self.start, self.scale = params, free, start, scale
        self.free_scaled = free * scale  # d params / d u
        self.p = start.size
        self.size = self.nx * nodes + self.p
        tip_load = forces is not None and bool(np.any(forces))
        force = np.zeros(FORCE_VECTOR_SIZE) if forces is None else np.asarray(forces, float)
        step, sensitivity = _compiled_step(structure, substeps, tip_load, actuation)
        self._trajectory = step.mapaccum("interval", self.length).map(nodes)
        self._sensitivity = sensitivity.map(self.steps)
        dt = float(np.mean(np.diff(t)))
        self._inputs = (ca.DM(tau[: self.steps].T), ca.DM(t[: self.steps][None, :]),
                        ca.DM(np.full((1, self.steps), dt)),
                        ca.DM(np.tile(force[:, None], (1, self.steps))))
        self._cache: dict = {}

    def split(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(X (M, 4n), params vector) of a decision vector."""
        z = np.asarray(z, dtype=float).ravel()
        return (z[: -self.p].reshape(self.nodes, self.nx),
                self.params + self.free @ (self.theta(z) - self.start))

    def theta(self, z: np.ndarray) -> np.ndarray:
        """The free parameters of a decision vector."""
        return self.start + self.scale * (np.asarray(z, dtype=float).ravel()[-self.p:] - 1.0)

    def simulate(self, z: np.ndarray) -> dict:
        """Trajectory, weighted residuals (N, 2n) and continuity gaps of z (cached)."""
        key = np.asarray(z, dtype=float).tobytes()
        if key in self._cache:
            return self._cache[key]
        nodes_x, p_full = self.split(z)
        tau, t, dt, force = self._inputs
        p_in = ca.DM(np.tile(p_full[:, None], (1, self.steps)))
        traj = np.asarray(self._trajectory(nodes_x.T, tau, t, dt, p_in, force))
        traj = traj.reshape(self.nx, self.nodes, self.length)  # [:, j, i]: after i + 1 steps
        predicted = np.vstack([nodes_x[0, : self.nq], traj[: self.nq].reshape(self.nq, -1).T])
        residual = (predicted - self.q) * self.weight
        gaps = (traj[:, :-1, -1] - nodes_x[1:].T).T.ravel()  # node j's end minus node j + 1
        value = {"z": z, "traj": traj, "predicted": predicted, "residual": residual,
                 "gaps": gaps, "p_full": p_in}
        self._cache = {key: value}
        return value

    def derivatives(self, z: np.ndarray) -> dict:
        """Sensitivities of z's residuals and gaps (cached with :meth:`simulate`)."""
        value = self.simulate(z)
        if "jx" in value:
            return value
        nodes_x, _ = self.split(z)
        traj = value["traj"]
        before = np.concatenate([nodes_x.T[:, :, None], traj[:, :, :-1]], axis=2)
        tau, t, dt, force = self._inputs
        jac = self._sensitivity(ca.DM(before.reshape(self.nx, -1)), tau, t, dt,
                                value["p_full"], force)
        m, length, nx, nq = self.nodes, self.length, self.nx, self.nq
        jac = np.asarray(jac).reshape(nx, m, length, -1).transpose(1, 2, 0, 3)
        a, b = jac[..., :nx], jac[..., nx:] @ self.free_scaled
        s_x = np.broadcast_to(np.eye(nx), (m, nx, nx)).copy()
        s_u = np.zeros((m, nx, self.p))
        jx = np.empty((m, length, nq, nx))
        ju = np.empty((m, length, nq, self.p))
        for i in range(length):  # chain the periods of every interval at once
            s_x = a[:, i] @ s_x
            s_u = a[:, i] @ s_u + b[:, i]
            jx[:, i], ju[:, i] = s_x[:, :nq], s_u[:, :nq]
        value.update(jx=jx, ju=ju, end_x=s_x, end_u=s_u)
        return value

    def gauss_newton(self, z: np.ndarray, coordinate_weight: np.ndarray) -> np.ndarray:
        """Dense (size, size) J^T C J of the unweighted output errors, C = diag of
        ``coordinate_weight`` (2n,) per coordinate."""
        d = self.derivatives(z)
        jx, ju = d["jx"], d["ju"]
        c = coordinate_weight
        h = np.zeros((self.size, self.size))
        nx, p = self.nx, self.p
        xx = np.einsum("jiak,a,jial->jkl", jx, c, jx)
        xu = np.einsum("jiak,a,jial->jkl", jx, c, ju)
        uu = np.einsum("jiak,a,jial->kl", ju, c, ju)
        xx[0, : self.nq, : self.nq] += np.diag(c)  # sample 0 is node 0's q itself
        for j in range(self.nodes):
            block = slice(j * nx, (j + 1) * nx)
            h[block, block] = xx[j]
            h[block, -p:] = xu[j]
            h[-p:, block] = xu[j].T
        h[-p:, -p:] = uu
        return h

    def gradient(self, z: np.ndarray) -> np.ndarray:
        """d(objective)/dz, (size,)."""
        d = self.derivatives(z)
        r = d["residual"]  # weighted
        rw = (r[1:] * self.weight).reshape(self.nodes, self.length, self.nq)
        gx = np.einsum("jiak,jia->jk", d["jx"], rw)
        gx[0, : self.nq] += r[0] * self.weight
        gu = np.einsum("jiak,jia->k", d["ju"], rw)
        return np.concatenate([gx.ravel(), gu])

    def gap_jacobian(self, z: np.ndarray) -> np.ndarray:
        """Dense d(gaps)/dz, ((M - 1) 4n, size)."""
        d = self.derivatives(z)
        nx, p = self.nx, self.p
        g = np.zeros(((self.nodes - 1) * nx, self.size))
        for j in range(self.nodes - 1):
            rows = slice(j * nx, (j + 1) * nx)
            g[rows, j * nx:(j + 1) * nx] = d["end_x"][j]
            g[rows, (j + 1) * nx:(j + 2) * nx] = -np.eye(nx)
            g[rows, -p:] = d["end_u"][j]
        return g

    def kkt_inverse(self, z: np.ndarray) -> np.ndarray:
        """Inverse (pseudo-inverse where singular) of the KKT matrix [H G^T; G 0] at z, H
        the objective's Gauss-Newton Hessian, G the gap Jacobian; (size + gaps, size +
        gaps)."""
        return _kkt_inverse(self.gauss_newton(z, self.weight**2), self.gap_jacobian(z))

    def newton_step(self, z: np.ndarray, low: np.ndarray | None = None,
                    high: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(the full Gauss-Newton step of z, (size,); the KKT inverse's z block, the
        covariance of z when the weights are the inverse noise levels, every parameter
        free; (p,) bool, the parameters the step holds on a bound).

        With ``low`` and ``high`` (p,), the bounds of the scaled parameters u, the step is
        the bound-constrained one: a parameter the step would carry past a bound is held on
        it (its step is its distance to the bound) and the step of the others solved again,
        until none crosses."""
        hess, jg = self.gauss_newton(z, self.weight**2), self.gap_jacobian(z)
        inverse = _kkt_inverse(hess, jg)
        rhs = np.concatenate([-self.gradient(z), -self.simulate(z)["gaps"]])
        step = (inverse @ rhs)[: self.size]
        p, size = self.p, self.size
        held = np.zeros(p, dtype=bool)
        if low is None or high is None:
            return step, inverse[:size, :size], held
        u = np.asarray(z, dtype=float)[-p:]
        target = np.zeros(p)
        for _ in range(p):
            after = u + step[-p:]
            below, above = ~held & (after < low), ~held & (after > high)
            if not (below | above).any():
                break
            target = np.where(below, low, np.where(above, high, target))
            held |= below | above
            rows = np.zeros((int(held.sum()), size))
            rows[np.arange(rows.shape[0]), size - p + np.nonzero(held)[0]] = 1.0
            held_rhs = np.concatenate([rhs, (target - u)[held]])
            step = (_kkt_inverse(hess, np.vstack([jg, rows])) @ held_rhs)[:size]
        return step, inverse[:size, :size], held

    def covariance(self, z: np.ndarray, noise: np.ndarray) -> np.ndarray:
        """Covariance (size, size) of z's estimate, linearized at z: the constrained
        Gauss-Newton sandwich K^-1 [F_S 0; 0 0] K^-1 (K: :meth:`kkt_inverse`'s matrix),
        F_S the Gauss-Newton Hessian with each coordinate's weight times its ``noise``
        (2n,) variance."""
        inverse = self.kkt_inverse(z)[: self.size, : self.size]
        middle = self.gauss_newton(z, self.weight**4 * noise**2)
        return inverse @ middle @ inverse

    def interval_costs(self, z: np.ndarray) -> np.ndarray:
        """Half the squared weighted residuals of each interval (node 0's sample in
        interval 0), (M,)."""
        r = self.simulate(z)["residual"]
        costs = 0.5 * np.sum(r[1:].reshape(self.nodes, self.length, self.nq) ** 2, axis=(1, 2))
        costs[0] += 0.5 * float(r[0] @ r[0])
        return costs

    def fit_nodes(self, z: np.ndarray) -> np.ndarray:
        """z with each node's state fitted to its interval's measurements, the parameters
        held (Levenberg-Marquardt, every interval on its own): the solver's start."""
        z = np.asarray(z, dtype=float).copy()
        nx, nq, m = self.nx, self.nq, self.nodes
        damping = np.full(m, 1e-3)
        costs = self.interval_costs(z)
        for _ in range(NODE_FIT_ITERATIONS):
            d = self.derivatives(z)
            jx = d["jx"] * self.weight[None, None, :, None]
            r = d["residual"]
            hess = np.einsum("jiak,jial->jkl", jx, jx)
            grad = np.einsum("jiak,jia->jk", jx, r[1:].reshape(m, self.length, nq))
            hess[0, :nq, :nq] += np.diag(self.weight**2)
            grad[0, :nq] += r[0] * self.weight
            diagonal = np.einsum("jkk->jk", hess)
            step = np.linalg.solve(hess + damping[:, None, None] * np.eye(nx)
                                   * diagonal[:, :, None], -grad[:, :, None])[:, :, 0]
            trial = z.copy()
            trial[: m * nx] += step.ravel()
            trial_costs = self.interval_costs(trial)
            better = trial_costs < costs
            nodes_z = z[: m * nx].reshape(m, nx)
            nodes_z[better] = trial[: m * nx].reshape(m, nx)[better]
            gain = np.sum(costs - np.where(better, trial_costs, costs)) / max(costs.sum(),
                                                                              1e-300)
            costs = np.where(better, trial_costs, costs)
            damping = np.where(better, damping / 10, damping * 10)
            if gain < 1e-3:
                break
        return z

    def sparsities(self) -> tuple[ca.Sparsity, ca.Sparsity]:
        """The structural sparsity of the gap Jacobian and of the Hessian's upper triangle."""
        nx, p, m = self.nx, self.p, self.nodes
        jac = np.zeros(((m - 1) * nx, self.size), dtype=bool)
        hess = np.zeros((self.size, self.size), dtype=bool)
        for j in range(m):
            hess[j * nx:(j + 1) * nx, j * nx:(j + 1) * nx] = True
            hess[j * nx:(j + 1) * nx, -p:] = True
            if j < m - 1:
                jac[j * nx:(j + 1) * nx, j * nx:(j + 2) * nx] = True
                jac[j * nx:(j + 1) * nx, -p:] = True
        hess[-p:, -p:] = True
        return _pattern(jac), _pattern(np.triu(hess))


def _kkt_inverse(hess: np.ndarray, constraints: np.ndarray) -> np.ndarray:
    """Inverse (pseudo-inverse where singular) of [H C^T; C 0], equilibrated symmetrically
    (unit Hessian diagonal, unit largest constraint entry) before it is inverted."""
    rows = constraints.shape[0]
    d_z = 1.0 / np.sqrt(np.maximum(np.diag(hess), 1e-300))
    d_g = 1.0 / np.maximum(np.max(np.abs(constraints * d_z), axis=1, initial=0.0), 1e-300)
    d = np.concatenate([d_z, d_g])
    kkt = np.block([[hess, constraints.T], [constraints, np.zeros((rows, rows))]])
    kkt = kkt * np.outer(d, d)
    try:
        inverse = np.linalg.inv(kkt)
    except np.linalg.LinAlgError:  # a direction the data does not determine
        inverse = np.linalg.pinv(kkt)
    return inverse * np.outer(d, d)


def _pattern(mask: np.ndarray) -> ca.Sparsity:
    rows, cols = np.nonzero(mask)
    return ca.Sparsity.triplet(mask.shape[0], mask.shape[1], rows.tolist(), cols.tolist())


def _values(sparsity: ca.Sparsity, dense: np.ndarray) -> ca.DM:
    rows, cols = sparsity.get_triplet()
    return ca.DM(sparsity, dense[np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)])


def fit_output_error(structure: Structure, t: np.ndarray, q: np.ndarray, tau: np.ndarray,
                     start_state: np.ndarray, params: np.ndarray, free: np.ndarray,
                     start: np.ndarray, bounds: tuple[np.ndarray, np.ndarray], *,
                     nodes: int, substeps: int = 1, forces: np.ndarray | None = None,
                     scale: np.ndarray | None = None, progress: bool = False,
                     max_iter: int = 100, actuation: str = "torque") -> OutputErrorFit:
    """Fit parameters to measured q by multiple shooting over the plant (module doc).

    Parameters
    ----------
    structure : Structure
        The robot structure (number of modules n, mass location, chart).
    t : numpy.ndarray
        Evenly spaced sample times, (N,) [s].
    q : numpy.ndarray
        Measured configuration, (N, 2n) [1/m | rad].
    tau : numpy.ndarray
        The drive held from each sample to the next: the generalized force, (N, 2n)
        [N m^2 | N m], or with ``actuation="tendons"`` the tensions, pressures, chamber arm
        and area, (N, 6n + 2) (:func:`drive_size`).
    start_state : numpy.ndarray
        Initial guess of the state (q, qd) at every sample, (N, 4n) (its rows at the
        shooting nodes are used).
    params : numpy.ndarray
        The full parameter vector (``RobotParams.to_vector`` layout), (9n + 1,), with the
        free parameters at ``start``; its other entries are kept.
    free : numpy.ndarray
        (9n + 1, p) 0/1 matrix placing the p free parameters in the vector: the vector at
        theta is ``params + free @ (theta - start)`` (a parameter shared by the modules has
        a 1 in each module's row).
    start : numpy.ndarray
        The starting values of the free parameters, (p,), within ``bounds``.
    bounds : tuple of numpy.ndarray
        (low, high), each (p,), the free parameters' ranges.
    nodes : int
        Shooting intervals (>= 1), each at least 2 samples long.
    substeps : int
        RK4 steps per sample period.
    forces : numpy.ndarray, optional
        The plant's tip-force pulses vector (``control.closed_loop.FORCE_VECTOR_SIZE``);
        None: no tip load.
    scale : numpy.ndarray, optional
        (p,) positive typical magnitudes of the free parameters: the solver's variables are
        the parameters over them (default: abs(start), which then must have no 0).
    progress : bool
        Print a line per IPOPT iteration (cost, continuity gap, step) to stderr.
    max_iter : int
        IPOPT's iteration limit.
    actuation : {"torque", "tendons"}
        What ``tau`` holds (:func:`drive_size`).

    Returns
    -------
    OutputErrorFit

    Raises
    ------
    ValueError
        If ``nodes`` leaves an interval shorter than 2 samples, ``start`` lies outside
        ``bounds``, ``scale`` is not positive, or an argument's shape differs from the one
        given.
    """
    t, q, tau = (np.asarray(a, dtype=float) for a in (t, q, tau))
    if q.ndim != 2:
        raise ValueError(f"q must have shape (N, 2n), got {q.shape}")
    n_samples, nq = q.shape
    nx = 2 * nq
    width = drive_size(structure.n_modules, actuation)
    start_state = np.asarray(start_state, dtype=float)
    if t.shape != (n_samples,) or q.shape != (n_samples, 2 * structure.n_modules) or \
            tau.shape != (n_samples, width) or start_state.shape != (n_samples, nx):
        raise ValueError(f"t (N,), q (N, {2 * structure.n_modules}), tau (N, {width}) and "
                         f"start_state (N, {nx}) expected, got {t.shape}, {q.shape}, "
                         f"{tau.shape}, {start_state.shape}")
    most = (n_samples - 1) // 2
    if isinstance(nodes, bool) or not isinstance(nodes, int) or not 1 <= nodes <= most:
        raise ValueError(f"nodes must be an integer in [1, {most}] for {n_samples} samples "
                         f"(each interval at least 2 samples), got {nodes!r}")
    start = np.asarray(start, dtype=float).ravel()
    p = start.size
    params = np.asarray(params, dtype=float).ravel()
    free = np.asarray(free, dtype=float)
    if free.shape != (params.size, p):
        raise ValueError(f"free must have shape ({params.size}, {p}), got {free.shape}")
    low, high = (np.asarray(b, dtype=float).ravel() for b in bounds)
    if low.shape != (p,) or high.shape != (p,) or not ((low <= start) & (start <= high)).all():
        raise ValueError(f"start {start} must lie within bounds (low {low}, high {high})")
    scale = np.abs(start) if scale is None else np.asarray(scale, dtype=float).ravel()
    if scale.shape != (p,) or not (scale > 0).all():
        raise ValueError(f"scale must be {p} positive magnitudes, got {scale}")

    problem = _Shooting(structure, t, q, tau, params, free, start, scale, nodes, substeps,
                        forces, actuation)
    size, gaps_size = problem.size, (nodes - 1) * nx
    jac_sparsity, hess_sparsity = problem.sparsities()
    dense = ca.Sparsity.dense
    empty = dense(0, 1)

    def objective(z):
        return [0.5 * float(np.sum(problem.simulate(z)["residual"] ** 2))]

    f = _Callback("objective", [dense(size)], [dense(1)], objective)
    g = _Callback("gaps", [dense(size)], [dense(gaps_size)],
                  lambda z: [problem.simulate(z)["gaps"]])
    grad = _Callback("grad_f", [dense(size), empty], [dense(1), dense(size)],
                     lambda z, _: [objective(z)[0], problem.gradient(z)])
    jac = _Callback("jac_g", [dense(size), empty], [dense(gaps_size), jac_sparsity],
                    lambda z, _: [problem.simulate(z)["gaps"],
                                  _values(jac_sparsity, problem.gap_jacobian(z))])
    square_weight = problem.weight ** 2
    hess = _Callback("hess_lag", [dense(size), empty, dense(1), dense(gaps_size)],
                     [hess_sparsity],
                     lambda z, _, lam_f, __: [_values(
                         hess_sparsity, float(lam_f.ravel()[0])
                         * problem.gauss_newton(z, square_weight))])
    z = ca.MX.sym("z", size)
    low_u, high_u = (low - start) / scale + 1.0, (high - start) / scale + 1.0
    monitor = _Monitor(problem, low_u, high_u, progress)
    options = {"grad_f": grad, "jac_g": jac, "hess_lag": hess, "no_nlp_grad": True,
               "calc_lam_p": False, "print_time": False, "iteration_callback": monitor,
               "ipopt": {"print_level": 0, "sb": "yes", "max_iter": max_iter, "tol": 1e-8,
                         "mu_init": BARRIER_INIT, "nlp_scaling_method": "none"}}
    solver = ca.nlpsol("s", "ipopt", {"x": z, "f": f(z), "g": g(z)}, options)
    node_index = np.arange(nodes) * problem.length
    z0 = problem.fit_nodes(np.concatenate([start_state[node_index].ravel(), np.ones(p)]))
    lbz = np.concatenate([np.full(nx * nodes, -np.inf), low_u])
    ubz = np.concatenate([np.full(nx * nodes, np.inf), high_u])
    solution = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=0.0, ubg=0.0)
    stats = solver.stats()
    z_opt = np.asarray(solution["x"]).ravel()
    converged = bool(stats["success"]) or monitor.converged
    z_opt, on_low, on_high = _onto_bounds(problem, z_opt, low_u, high_u)

    value = problem.derivatives(z_opt)
    residual = value["residual"] / problem.weight
    used = problem.used
    free_count = nx + p  # the initial state and the parameters fix the whole trajectory
    noise = np.sqrt(np.sum(residual**2, axis=0) / max(used - free_count / nq, 1.0))
    covariance_u = problem.covariance(z_opt, noise)[-p:, -p:]
    estimate = np.where(on_low, low, np.where(on_high, high, problem.theta(z_opt)))
    return OutputErrorFit(
        estimate=estimate, covariance=covariance_u * np.outer(scale, scale),
        initial_state=z_opt[:nx].copy(), predicted_q=value["predicted"], noise=noise,
        samples=used, nodes=nodes, iterations=int(stats["iter_count"]),
        converged=converged, status=str(stats["return_status"]),
        at_bound=on_low | on_high)


def _onto_bounds(problem: _Shooting, z: np.ndarray, low: np.ndarray,
                 high: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(z with the parameters within :data:`PARAMETER_STEP_TOL` standard errors of a bound
    of ``low``, ``high`` (p,) put on it, those the bound-constrained step does not move
    inward by more; (p,) bool, those put on ``low``; (p,) bool, on ``high``)."""
    p = problem.p
    step, kkt_inverse, held = problem.newton_step(z, low, high)
    spread = np.sqrt(np.maximum(np.diag(kkt_inverse)[-p:], 1e-300))
    u, reach = z[-p:], PARAMETER_STEP_TOL * spread
    stays = held | (np.abs(step[-p:]) < reach)
    on_low, on_high = stays & (u - low < reach), stays & (high - u < reach)
    z = z.copy()
    z[-p:] = np.where(on_low, low, np.where(on_high, high, u))
    return z, on_low, on_high
