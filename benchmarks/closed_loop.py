"""The peer comparison's closed loop: 2 modules under inverse-dynamics PD, RK4 at 1 kHz.

    u = -K_P (q - q_ref) - K_D qd,   tau = M_c(q) u + h_c(q, qd),   qdd = M_p^-1 (tau - h_p)

The controller (M_c, h_c: the nominal model) is evaluated inside every RK4 stage (continuous
control); the plant (M_p, h_p) is the forward dynamics of its own parameters, which differ
from the controller's in the timed rows (model mismatch, as in every Monte Carlo run).
K_P = 125, K_D = 5, q_ref = [0.3, 0.3, 0.3, 0.3], 10 s at dt = 1 ms.

Start state q(0) = [0.5, 0.2, 0.4, 0.1], qd(0) = 0, and q_ref keep kappa >= 0.18 over the
whole transient (damping ratio 0.22; module 1 dips to 0.186, module 2 to 0.241 with the plant's
masses +10 %): the peers' plain closed form (sin(theta)/kappa, (1 - cos theta)/kappa) cancels
digits near kappa = 0 (their M and h differ from msrm_sym's exact series by ~6e-12 relative at
the paper's q(0) = [0.02, -0.01, 0.01, -0.03], 3e-7 at kappa = 1e-4 and by 100 % at
kappa = 1e-6). With plant = model those errors cancel in the closed loop (the controller's M
and h cancel the plant's); with mismatch they do not: the earlier q_ref = [0.05, 0.3, 0.05,
0.3] overshoots to |kappa| = 1.6e-6, where PyDy's trajectory left msrm_sym's by 6e-2 and odeint
ran out of steps. Away from kappa = 0 all three agree to ~1e-13, so the 1e-9 trajectory check
measures the tools, not the peers' rounding.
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

Q_REF = np.array([0.3, 0.3, 0.3, 0.3])
X0 = np.array([0.5, 0.2, 0.4, 0.1, 0.0, 0.0, 0.0, 0.0])
KP, KD = 125.0, 5.0
DT = 1e-3
STEPS = 10_000
NQ = 4


#: The msrm_sym builds of the PD step (``MsrmPD``): like-for-like (the reference), MX calls,
#: SX with M and h shared between controller and plant (valid only when their models coincide).
KINDS = ("sx2", "mx", "sx")


def _pd_closed_loop(functions: dict[str, ca.Function], kind: str):
    """The symbols and right-hand side of the PD closed loop in ``kind``'s form
    (:func:`msrm_pd_functions`): (x, parameter inputs, their names, gains, deriv(state))."""
    mass, bias, fwd = (functions[k] for k in ("mass_matrix", "bias_forces", "forward_dynamics"))
    sym = ca.MX if kind == "mx" else ca.SX
    n_par = mass.size1_in(1)
    x, g = sym.sym("x", 2 * NQ), sym.sym("gains", NQ + 2)
    if kind == "sx":
        p_ctrl = p_plant = sym.sym("params", n_par)
        p_in, p_names = [p_ctrl], ["params"]
    else:
        p_ctrl, p_plant = sym.sym("params_controller", n_par), sym.sym("params_plant", n_par)
        p_in, p_names = [p_ctrl, p_plant], ["params_controller", "params_plant"]
    q_ref, kp, kd = g[:NQ], g[NQ], g[NQ + 1]

    def deriv(state):
        q, qd = state[:NQ], state[NQ:]
        u = -kp * (q - q_ref) - kd * qd
        tau = ca.mtimes(mass(q, p_ctrl), u) + bias(q, qd, p_ctrl)
        return ca.vertcat(qd, fwd(q, qd, tau, p_plant))

    return x, p_in, p_names, g, deriv


def msrm_pd_functions(functions: dict[str, ca.Function], kind: str,
                      steps: int = STEPS) -> tuple[ca.Function, ca.Function]:
    """(step, rollout) CasADi Functions of the PD closed loop from msrm_sym's model functions.

    ``kind``:

    * ``"sx2"`` (like-for-like): one SX graph (the functions inlined, ``cse=True``) with two
      parameter inputs, ``params_controller`` for the controller's M, h and ``params_plant``
      for the plant's forward dynamics, so nothing parameter-dependent is shared (parameter-free
      subexpressions such as sin(phi) are: legitimate with model mismatch too);
    * ``"mx"``: the same two inputs, the functions kept as separate generated calls (controller
      and plant each evaluate M and h);
    * ``"sx"``: one ``params`` input used by controller and plant, inlined with CSE, so M and h
      are computed once per stage: valid only when the controller's model is the plant's.

    Inputs: ``x`` (8,), the parameter input(s), ``gains`` = [q_ref (4), K_P, K_D]; the rollout
    returns ``X`` (8, steps) (column k: the state after step k + 1). The right-hand side
    alone, for an ODE solver: :func:`msrm_pd_rhs`.
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    x, p_in, p_names, g, deriv = _pd_closed_loop(functions, kind)
    k1 = deriv(x)
    k2 = deriv(x + DT / 2 * k1)
    k3 = deriv(x + DT / 2 * k2)
    k4 = deriv(x + DT * k3)
    x_next = x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    opts = {} if kind == "mx" else {"cse": True}
    step = ca.Function(f"pd_step_{kind}", [x, *p_in, g], [x_next], ["x", *p_names, "gains"],
                       ["x_next"], opts)
    mapped = step.mapaccum(f"pd_map_{kind}", steps, 1)
    args = step.mx_in()  # params and gains enter once and are broadcast over the steps
    rollout = ca.Function(f"pd_rollout_{kind}", args, mapped.call(args),
                          ["x0", *p_names, "gains"], ["X"])
    return step, rollout


def msrm_pd_rhs(functions: dict[str, ca.Function]) -> ca.Function:
    """The like-for-like closed loop's right-hand side ``xdot(x, params_controller,
    params_plant, gains)`` (the ``"sx2"`` form of :func:`msrm_pd_functions`, one SX graph
    with CSE), for scipy's odeint (:meth:`MsrmPD.odeint`)."""
    x, p_in, p_names, g, deriv = _pd_closed_loop(functions, "sx2")
    return ca.Function("pd_rhs", [x, *p_in, g], [deriv(x)], ["x", *p_names, "gains"],
                       ["xdot"], {"cse": True})


def gains_vector() -> np.ndarray:
    """The step's ``gains`` input: [q_ref, K_P, K_D]."""
    return np.concatenate([Q_REF, [KP, KD]])


def pd_tick(step: ca.Function, record: bool = True) -> ca.Function:
    """The PD step as a tick ``(x, params_controller, params_plant, gains) -> (x_next,
    record)``, the record x_next again (``record=False``: empty), for the chunk emitters."""
    x, pc, pp, g = step.sx_in()
    x_next = step(x, pc, pp, g)
    return ca.Function("pd_tick", [x, pc, pp, g], [x_next, x_next if record else ca.SX(0, 1)],
                       ["x", "params_controller", "params_plant", "gains"],
                       ["x_next", "record"])


def _compile(source: Path, lib: Path) -> list[str]:
    from msrm_sym.artifacts.build import find_compiler, host_cflags

    cflags = list(host_cflags())  # what the runtime's own cache builds use on this machine
    subprocess.run([find_compiler(), *cflags, "-o", str(lib), str(source), "-lm"], check=True,
                   capture_output=True)
    return cflags


def write_pd_sources(cg: ca.CodeGenerator, step: ca.Function, out_dir: Path,
                     steps: int) -> ca.Function:
    """Write ``cg``'s C (``msrm_pd.c``) and the predicated like-for-like rollout
    (``msrm_pd_predicated.c``) into ``out_dir``; return the predicated chunk's tick.

    Both take sin, cos and tanh as the simulation libraries compute them (sincos.py, tanh.py:
    the text pass of their CasADi C, and the predicated chunk's own), so that the CasADi C
    of ``step`` and its predicated rollout compute the same numbers bit for bit.
    """
    from msrm_sym.artifacts.simulation import SPECULATION
    from msrm_sym.codegen.backends.polynomial import with_polynomial_functions
    from msrm_sym.codegen.backends.predicated import chunk_source
    from msrm_sym.codegen.backends.straight_line import Speculation

    cg.generate(str(out_dir) + "/")
    source = out_dir / "msrm_pd.c"
    source.write_text(with_polynomial_functions(source.read_text()))
    # the like-for-like step as the fused engine's chunks are written (predicated.py: the
    # branch a select discards is skipped; each step first in the engine's speculative forms,
    # artifacts/simulation.SPECULATION, the full form after their misses: the same bits),
    # the states its output. The PD step has no 0/1 flags, so only the arc regimes are
    # assumed: this run's curvatures leave the series' tail and keep the series.
    tick = pd_tick(step, record=False)
    levels = tuple(Speculation(level.comparisons) for level in SPECULATION)
    (out_dir / "msrm_pd_predicated.c").write_text(
        chunk_source(tick, "pd_rollout_sx2p", steps, levels))
    return tick


class MsrmPD:
    """The PD closed loop from msrm_sym's Functions (the three :data:`KINDS`), generated to C
    by CasADi and compiled into one library, and ``"sx2p"``: the like-for-like step written
    as the fused engine writes its chunks (msrm_sym.codegen.backends.predicated, the branch a
    select discards skipped), compiled into a second one; ``fused("sx2p")``.

    ``params_controller`` / ``params_plant`` (msrm_sym parameter vectors) are loaded into the
    two-parameter builds; the shared build ``"sx"`` gets ``params_controller`` (its plant is
    the controller's model by construction).
    """

    def __init__(self, functions: dict[str, ca.Function], out_dir: Path,
                 params_controller: np.ndarray, params_plant: np.ndarray | None = None,
                 steps: int = STEPS):
        out_dir.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        self.fns = {}
        cg = ca.CodeGenerator("msrm_pd.c", {"with_header": False})
        for kind in KINDS:
            step, rollout = msrm_pd_functions(functions, kind, steps)
            self.fns[kind] = (step, rollout)
            cg.add(step)
            cg.add(rollout)
        self.rhs = msrm_pd_rhs(functions)
        cg.add(self.rhs)
        t1 = time.perf_counter()
        tick = write_pd_sources(cg, self.fns["sx2"][0], out_dir, steps)
        t2 = time.perf_counter()
        lib = out_dir / "libmsrm_pd.so"
        cflags = _compile(out_dir / "msrm_pd.c", lib)
        _compile(out_dir / "msrm_pd_predicated.c", out_dir / "libmsrm_pd_predicated.so")
        t3 = time.perf_counter()
        self.build_s = {"build_graph": t1 - t0, "generate": t2 - t1, "compile": t3 - t2}
        self.cflags = " ".join(f for f in cflags if not f.startswith("-D"))
        self._lib = ctypes.CDLL(str(lib))
        self.handles = {}
        for kind, (step, rollout) in self.fns.items():
            hs, hr = CFunction(self._lib, step), CFunction(self._lib, rollout)
            for h in (hs, hr):
                h.inputs[-1][:] = gains_vector()
            self.handles[kind] = (hs, hr)
        args = tick.mx_in()  # the chunk's ports: the constants once, (8, steps) states
        signature = ca.Function("pd_rollout_sx2p", args,
                                tick.mapaccum(steps).call(args)[:1] + [ca.MX(0, steps)])
        self.handles["sx2p"] = (self.handles["sx2"][0], CFunction(
            ctypes.CDLL(str(out_dir / "libmsrm_pd_predicated.so")), signature))
        self.handles["sx2p"][1].inputs[-1][:] = gains_vector()
        self.rhs_handle = CFunction(self._lib, self.rhs)
        self.rhs_handle.inputs[-1][:] = gains_vector()
        self.steps = steps
        self.set_params(params_controller,
                        params_controller if params_plant is None else params_plant)
        self.n_instructions = {kind: int(step.expand().n_instructions())
                               for kind, (step, _) in self.fns.items()}

    def set_params(self, params_controller: np.ndarray, params_plant: np.ndarray) -> None:
        """Load the controller's and the plant's parameters into every build."""
        self.rhs_handle.inputs[1][:] = params_controller
        self.rhs_handle.inputs[2][:] = params_plant
        for kind, pair in self.handles.items():
            for h in pair:
                h.inputs[1][:] = params_controller
                if kind != "sx":
                    h.inputs[2][:] = params_plant

    def fused(self, kind: str = "sx2", x0: np.ndarray = X0,
              params_plant: np.ndarray | None = None) -> np.ndarray:
        """Trajectory (steps + 1, 8) from one compiled call (``params_plant``: another plant,
        kept for the next calls)."""
        _, hr = self.handles[kind]
        hr.inputs[0][:] = x0
        if params_plant is not None:
            if kind == "sx":
                raise ValueError("the shared build 'sx' has no plant parameters of its own")
            hr.inputs[2][:] = params_plant
        hr()
        return np.vstack([x0, hr.outputs[0].reshape(self.steps, 2 * NQ)])

    def odeint(self, x0: np.ndarray = X0, tol: float = 1e-12
               ) -> tuple[np.ndarray, np.ndarray, dict]:
        """The like-for-like closed loop through scipy's odeint (LSODA, PyDy's normal path)
        on the compiled right-hand side: (t, x, info) as :func:`odeint_rollout`."""
        h = self.rhs_handle
        x_in, xdot = h.inputs[0], h.outputs[0]

        def deriv(x, t):
            x_in[:] = x
            h()
            return xdot.copy()

        return odeint_rollout(deriv, x0, tol=tol)

    def python_loop(self, kind: str = "sx2", x0: np.ndarray = X0) -> np.ndarray:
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


class MsrmPDBatch:
    """The like-for-like PD step (``"sx2"``) of ``lanes`` independent plants per call, in
    lock-step: ``msrm_sym.codegen.backends.lanes.batched_chunk_source`` (struct-of-arrays, every SX
    instruction one SIMD operation over the lanes, each lane the scalar code's IEEE operations),
    compiled with the runtime's flags. Only the final states are kept (what a study's metrics
    need; a 1,000-plant trajectory set would be 640 MB)."""

    def __init__(self, step: ca.Function, out_dir: Path, lanes: int):
        from msrm_sym.codegen.backends.lanes import batched_chunk_source

        out_dir.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        (out_dir / "pd_batched.c").write_text(batched_chunk_source(pd_tick(step), "pdb_",
                                                                   lanes))
        t1 = time.perf_counter()
        lib = out_dir / "libpd_batched.so"
        _compile(out_dir / "pd_batched.c", lib)
        self.build_s = {"generate": t1 - t0, "compile": time.perf_counter() - t1}
        self._lib = ctypes.CDLL(str(lib))
        self._run = self._lib.pdb_run
        self._run.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        self._run.restype = ctypes.c_int
        self.lanes = lanes

    def final_states(self, x0s: np.ndarray, params_controller: np.ndarray,
                     params_plants: np.ndarray, steps: int = STEPS) -> np.ndarray:
        """(P, 8) states after ``steps`` steps of P plants (``params_plants`` (P, n_par), one
        controller model for all); the last group of lanes is padded with repeats."""
        n_plants, lanes = x0s.shape[0], self.lanes
        out = np.empty((n_plants, 2 * NQ))
        pc = np.ascontiguousarray(np.repeat(params_controller[:, None], lanes, axis=1))
        gains = np.ascontiguousarray(np.repeat(gains_vector()[:, None], lanes, axis=1))
        for start in range(0, n_plants, lanes):
            group = np.arange(start, start + lanes) % n_plants
            z = np.ascontiguousarray(x0s[group].T)  # (8, lanes): entry-major
            pp = np.ascontiguousarray(params_plants[group].T)
            consts = (ctypes.c_void_p * 3)(pc.ctypes.data, pp.ctypes.data, gains.ctypes.data)
            if self._run(steps, z.ctypes.data, consts, None):
                raise RuntimeError("pdb_run returned an error")
            count = min(lanes, n_plants - start)
            out[start:start + count] = z.T[:count]
        return out


def closed_loop_deriv(mass_and_bias, plant_rhs, params_controller: np.ndarray,
                      params_plant: np.ndarray | None = None):
    """xdot(x, t) of the PD closed loop for a peer (controller inside every RK4 stage): the
    controller's M, h from ``params_controller``, the plant's right-hand side (its own M, h and
    a solve) from ``params_plant`` (default: the controller's): M and h once per model per
    stage, as msrm_sym's like-for-like build."""
    p_plant = params_controller if params_plant is None else params_plant

    def deriv(x, t):
        q, qd = x[:NQ], x[NQ:]
        m, h = mass_and_bias(q, qd, params_controller)
        tau = m @ (-KP * (q - Q_REF) - KD * qd) + h
        return plant_rhs(x, t, tau, p_plant)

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
