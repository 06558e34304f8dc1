"""The peer comparison's closed loop: 2 modules under inverse-dynamics PD, RK4 at 1 kHz.

    u = -K_P (q - q_ref) - K_D qd,   tau = M(q) u + h(q, qd),   qdd = M^-1 (tau - h)

The controller is evaluated inside every RK4 stage (continuous control), the plant is the
forward dynamics; K_P = 125, K_D = 5, q_ref = [0.05, 0.3, 0.05, 0.3], 10 s at dt = 1 ms.

Start state q(0) = [0.5, 0.2, 0.4, 0.1], qd(0) = 0: away from kappa = 0, where the peers'
plain closed form (sin(theta)/kappa, (1 - cos theta)/kappa) cancels digits: their M and h
differ from msrm_sym's exact series by ~6e-12 (relative) at the paper's q(0) =
[0.02, -0.01, 0.01, -0.03], 3e-7 at kappa = 1e-4 and by 100 % at kappa = 1e-6. The checks
compare M, h and the holding torque at the start state and at q_ref (kappa >= 0.05, agreement
~1e-13). During the transient kappa overshoots through 0 (damping ratio 0.22: module 1 crosses
four times, module 2 twice; the closest 1 kHz sample has |kappa| = 1.6e-5, where the peers' h
is off by ~1e-5). That does not show in the trajectories (they agree to ~1e-13): with inverse
dynamics the controller's M and h cancel the plant's, so the closed loop is insensitive to
model error by construction.
"""

from __future__ import annotations

import ctypes
import subprocess
import time
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import odeint
from timing import CFunction

Q_REF = np.array([0.05, 0.3, 0.05, 0.3])
X0 = np.array([0.5, 0.2, 0.4, 0.1, 0.0, 0.0, 0.0, 0.0])
KP, KD = 125.0, 5.0
DT = 1e-3
STEPS = 10_000
NQ = 4


def msrm_pd_functions(functions: dict[str, ca.Function], kind: str, steps: int = STEPS):
    """(step, rollout) CasADi Functions of the PD closed loop from msrm_sym's model
    functions. ``kind="mx"`` composes the functions as calls (each stays its own generated C
    function); ``kind="sx"`` inlines them into one expression graph with common
    subexpressions shared between controller and plant."""
    mass, bias, fwd = (functions[k] for k in ("mass_matrix", "bias_forces", "forward_dynamics"))
    sym = ca.MX if kind == "mx" else ca.SX
    n_par = mass.size1_in(1)
    x, p, g = sym.sym("x", 2 * NQ), sym.sym("params", n_par), sym.sym("gains", NQ + 2)
    q_ref, kp, kd = g[:NQ], g[NQ], g[NQ + 1]

    def deriv(state):
        q, qd = state[:NQ], state[NQ:]
        u = -kp * (q - q_ref) - kd * qd
        tau = ca.mtimes(mass(q, p), u) + bias(q, qd, p)
        return ca.vertcat(qd, fwd(q, qd, tau, p))

    k1 = deriv(x)
    k2 = deriv(x + DT / 2 * k1)
    k3 = deriv(x + DT / 2 * k2)
    k4 = deriv(x + DT * k3)
    x_next = x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    opts = {"cse": True} if kind == "sx" else {}
    step = ca.Function(f"pd_step_{kind}", [x, p, g], [x_next], ["x", "params", "gains"],
                       ["x_next"], opts)
    mapped = step.mapaccum(f"pd_map_{kind}", steps, 1)
    args = step.mx_in()  # params and gains enter once and are broadcast over the steps
    rollout = ca.Function(f"pd_rollout_{kind}", args, mapped.call(args),
                          ["x0", "params", "gains"], ["X"])
    return step, rollout


class MsrmPD:
    """The PD closed loop from msrm_sym's Functions, generated to C and compiled."""

    def __init__(self, functions: dict[str, ca.Function], out_dir: Path, params: np.ndarray,
                 steps: int = STEPS):
        from msrm_sym.runtime.build import find_compiler, host_cflags

        out_dir.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        self.fns = {}
        cg = ca.CodeGenerator("msrm_pd.c", {"with_header": False})
        for kind in ("mx", "sx"):
            step, rollout = msrm_pd_functions(functions, kind, steps)
            self.fns[kind] = (step, rollout)
            cg.add(step)
            cg.add(rollout)
        t1 = time.perf_counter()
        cg.generate(str(out_dir) + "/")
        t2 = time.perf_counter()
        lib = out_dir / "libmsrm_pd.so"
        cflags = host_cflags()  # what the runtime's own cache builds use on this machine
        cmd = [find_compiler(), *cflags, "-o", str(lib), str(out_dir / "msrm_pd.c"), "-lm"]
        subprocess.run(cmd, check=True, capture_output=True)
        t3 = time.perf_counter()
        self.build_s = {"build_graph": t1 - t0, "generate": t2 - t1, "compile": t3 - t2}
        self.cflags = " ".join(f for f in cflags if not f.startswith("-D"))
        self._lib = ctypes.CDLL(str(lib))
        gains = np.concatenate([Q_REF, [KP, KD]])
        self.handles = {}
        for kind, (step, rollout) in self.fns.items():
            hs, hr = CFunction(self._lib, step), CFunction(self._lib, rollout)
            for h in (hs, hr):
                h.inputs[1][:] = params
                h.inputs[2][:] = gains
            self.handles[kind] = (hs, hr)
        self.steps = steps
        self.n_instructions = {kind: int(step.expand().n_instructions())
                               for kind, (step, _) in self.fns.items()}

    def fused(self, kind: str = "mx", x0: np.ndarray = X0,
              params: np.ndarray | None = None) -> np.ndarray:
        """Trajectory (steps + 1, 8) from one compiled call (``params``: another plant)."""
        _, hr = self.handles[kind]
        hr.inputs[0][:] = x0
        if params is not None:
            hr.inputs[1][:] = params
        hr()
        return np.vstack([x0, hr.outputs[0].reshape(self.steps, 2 * NQ)])

    def python_loop(self, kind: str = "mx", x0: np.ndarray = X0) -> np.ndarray:
        """Trajectory from a Python loop over the compiled single step."""
        hs, _ = self.handles[kind]
        traj = np.empty((self.steps + 1, 2 * NQ))
        traj[0] = x0
        x_in, x_out = hs.inputs[0], hs.outputs[0]
        x_in[:] = x0
        for k in range(self.steps):
            hs()
            traj[k + 1] = x_out
            x_in[:] = x_out
        return traj


def closed_loop_deriv(mass_and_bias, plant_rhs, params: np.ndarray):
    """xdot(x, t) of the PD closed loop for a peer (controller inside every RK4 stage)."""

    def deriv(x, t):
        q, qd = x[:NQ], x[NQ:]
        m, h = mass_and_bias(q, qd, params)
        tau = m @ (-KP * (q - Q_REF) - KD * qd) + h
        return plant_rhs(x, t, tau, params)

    return deriv


def closed_loop_deriv_shared(mass_and_bias, params: np.ndarray):
    """xdot(x, t) of the PD closed loop computing M and h once per stage for both controller
    and plant (valid because this benchmark's controller model is the plant's): the cheapest
    way to write it in numpy, so the SymPy row is not slowed by a second evaluation."""

    def deriv(x, t):
        q, qd = x[:NQ], x[NQ:]
        m, h = mass_and_bias(q, qd, params)
        tau = m @ (-KP * (q - Q_REF) - KD * qd) + h
        return np.concatenate([qd, np.linalg.solve(m, tau - h)])

    return deriv


def rk4_rollout(deriv, x0: np.ndarray = X0, steps: int = STEPS, dt: float = DT) -> np.ndarray:
    """Fixed-step RK4 in numpy; trajectory (steps + 1, dim)."""
    traj = np.empty((steps + 1, x0.size))
    x = x0.copy()
    traj[0] = x
    half = 0.5 * dt
    for k in range(steps):
        t = k * dt
        k1 = deriv(x, t)
        k2 = deriv(x + half * k1, t + half)
        k3 = deriv(x + half * k2, t + half)
        k4 = deriv(x + dt * k3, t + dt)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        traj[k + 1] = x
    return traj


def odeint_rollout(deriv, x0: np.ndarray = X0, t_end: float = STEPS * DT, samples: int = 1001,
                   tol: float = 1e-12) -> tuple[np.ndarray, np.ndarray, dict]:
    """scipy's odeint (LSODA, adaptive) with rtol = atol = tol; returns (t, x, info)."""
    t = np.linspace(0.0, t_end, samples)
    x, info = odeint(deriv, x0, t, rtol=tol, atol=tol, mxstep=10**6, full_output=True)
    return t, x, {"nfe": int(info["nfe"][-1]), "steps": int(info["nst"][-1])}
