"""An independent numpy re-implementation of one controller period (the test oracle).

Written from the paper (Sec. 3, Eq. 12-25; Sec. 4, Eq. 27, 29-32, 40, 47) and docs/design.md §4, not
from ``msrm_sym/control``: only the *layouts* (state, log, gains vector) are shared, and those
are looked up by name. The model terms M, C qd + N, N, C and the tip Jacobian come from the
model's numpy API (tested elsewhere); everything else is plain numpy here.

Conventions (docs/design.md §4): uncertain plant ``M qdd + C qd + N + D = tau_c + tau_e``;
``e_p = q - q_r``, ``e_v = e_p_dot + eps e_p``, ``s = lambda e_p + e_v``; the control adds
``+Dhat`` and subtracts the load estimate. The C^T qd term of the observer is taken from the
Christoffel matrix ``model.coriolis_matrix`` (the controller uses dT/dq instead, so this also
checks that identity).

Also here: the Table 2 impedance profiles written out by hand (with their time derivatives),
a profile-vector builder for the controller's parametric family, and a closed-loop simulator
(controller step + held torque + fixed-step RK4 plant) as one CasADi Function accumulated over
many ticks, so long runs cost one interpreter call per chunk instead of one per tick.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.control import profiles as profiles_module
from msrm_sym.control.gains import GAIN_NAMES, N_OPTIONS, ControlOptions, Gains
from msrm_sym.control.step import log_layout, state_layout

# ----------------------------------------------------------------------------- profiles


@dataclasses.dataclass(frozen=True)
class Table2Profile:
    """Paper Table 2 (configuration-space scalars): variable
    M = 15 + 10 sin(pi t / 5), C = Mdot + alpha M, K = 30 + 20 sin(pi t / 2);
    invariable M = 15, C = 20, K = 30. ``alpha`` is not given in the paper (1,
    docs/design.md §4)."""

    variable: bool = True
    alpha: float = 1.0

    def values(self, t: float) -> dict[str, float]:
        """M, Mdot, Mddot, C, Cdot, K, Kdot at time t, by hand."""
        if not self.variable:
            return dict(M=15.0, Mdot=0.0, Mddot=0.0, C=20.0, Cdot=0.0, K=30.0, Kdot=0.0)
        a, wm, wk = self.alpha, np.pi / 5, np.pi / 2
        m = 15 + 10 * np.sin(wm * t)
        m_dot = 10 * wm * np.cos(wm * t)
        m_ddot = -10 * wm**2 * np.sin(wm * t)
        return dict(
            M=m,
            Mdot=m_dot,
            Mddot=m_ddot,
            C=m_dot + a * m,
            Cdot=m_ddot + a * m_dot,
            K=30 + 20 * np.sin(wk * t),
            Kdot=20 * wk * np.cos(wk * t),
        )


def profile_vector(profile: Table2Profile) -> np.ndarray:
    """The controller's ``profile`` input for a Table 2 profile.

    Taken from the profiles module's registry (``get_profile("table2-variable", alpha=...)``)
    when it has one, else filled into the parametric family by name. Either way the tests
    check the logged M_d, C_d, K_d against the hand-written ``Table2Profile.values``.
    """
    get = getattr(profiles_module, "get_profile", None)
    if callable(get):
        name = "table2-variable" if profile.variable else "table2-invariable"
        vec = get(name, alpha=profile.alpha).parameter_vector()
        return np.asarray(vec, dtype=float).reshape(-1)
    names = getattr(profiles_module, "PARAMETER_NAMES", None)
    if names is None:  # the earlier name of the same layout
        names = profiles_module.PROFILE_PARAMETER_NAMES
    a = profile.alpha
    if profile.variable:
        values = dict(
            m0=15,
            m1=10,
            wm=np.pi / 5,
            omega_m=np.pi / 5,
            beta=1,
            alpha=a,
            k0=30,
            k1=20,
            wk=np.pi / 2,
            omega_k=np.pi / 2,
        )
    else:
        values = dict(m0=15, c0=20, k0=30, alpha=a)
    return np.array([float(values.get(n, 0.0)) for n in names])


# ----------------------------------------------------------------------------- one period


@dataclasses.dataclass
class ReferenceResult:
    tau: np.ndarray
    state_next: np.ndarray
    log: dict[str, np.ndarray | float]


def _split(vector: np.ndarray, layout: dict[str, slice]) -> dict[str, np.ndarray]:
    return {name: np.asarray(vector[sl], dtype=float) for name, sl in layout.items()}


def reference_step(
    model: ms.SymbolicModel,
    t: float,
    q: np.ndarray,
    qd: np.ndarray,
    state: np.ndarray,
    q0: np.ndarray,
    params: np.ndarray,
    gains: Gains,
    options: ControlOptions,
    profile: Table2Profile,
    tau_meas: np.ndarray,
    impedance: str = "configuration",
) -> ReferenceResult:
    """One controller period at period ``options.period`` (docs/design.md §4, explicit Euler)."""
    n_modules = q.size // 2
    st = _split(state, state_layout(n_modules))
    dt = options.period
    q, qd, q0 = (np.asarray(v, dtype=float) for v in (q, qd, q0))

    mass = model.mass_matrix(q, params=params)
    bias = model.bias_forces(q, qd, params=params)  # C qd + N (+ viscous damping)
    potential = model.potential_forces(q, params=params)  # N
    coriolis_t_qd = model.coriolis_matrix(q, qd, params=params).T @ qd

    # Momentum observer (Eq. 40): r = K_I (p - p(0) - integral(tau_c - N + C^T qd + r)).
    residual = gains.K_I * (mass @ qd - st["p0"] - st["I"])
    load = np.asarray(tau_meas, dtype=float) if options.load_compensation == "ideal" else residual
    compensate = options.load_compensation in ("observer", "ideal")
    tau_hat_e = load if compensate else np.zeros_like(load)

    # Impedance outer loop (Eq. 27 / 47); q_r tracks the estimated load.
    prof = profile.values(t)
    xi, xi_dot = st["q_r"] - q0, st["qd_r"]
    if impedance == "configuration":
        qdd_r = (load - prof["C"] * xi_dot - prof["K"] * xi) / prof["M"]
    else:
        jac = model.tip_jacobian(st["q_r"], params=params)
        jac_dot_qd = model.tip_jacobian_dot_qd(st["q_r"], xi_dot, params=params)
        jtj = jac.T @ jac
        reg = gains.rho * np.eye(q.size)
        m_c = prof["M"] * jtj + reg
        c_c_qd = jac.T @ (prof["M"] * jac_dot_qd + prof["C"] * (jac @ xi_dot)) + gains.rho * xi_dot
        k_c = prof["K"] * jtj + reg
        qdd_r = np.linalg.solve(m_c, load - c_c_qd - k_c @ xi)

    # Errors, Eq. 12 and the sliding surface.
    eps, lam = gains.eps, gains.lam
    e_p = q - st["q_r"]
    e_p_dot = qd - st["qd_r"]
    e_v = e_p_dot + eps * e_p
    s = lam * e_p + e_v

    def bracket(nu: float) -> np.ndarray:  # Eq. 20 / 24
        return (
            -lam * (e_v - eps * e_p)
            + qdd_r
            - eps * e_p_dot
            - nu * s
            - gains.gamma * nu * np.tanh(s / gains.delta)
        )

    torque_units = options.adaptation == "torque"
    d_hat = st["Dhat"]
    if options.controller == "absm":
        d_hat_torque = d_hat if torque_units else mass @ d_hat
        tau = mass @ bracket(gains.nu) + bias + d_hat_torque - tau_hat_e
        if torque_units:
            d_hat_rate = -gains.eta * np.linalg.solve(mass.T, s)
        else:
            d_hat_rate = -gains.eta * s
    elif options.controller == "sm":
        tau = mass @ bracket(1.0) + bias - tau_hat_e
        d_hat_rate = np.zeros_like(s)
    else:  # PD inverse dynamics, Eq. 25
        u = qdd_r - gains.K_D * e_p_dot - gains.K_P * e_p
        tau = mass @ u + bias - tau_hat_e
        d_hat_rate = np.zeros_like(s)

    coriolis_term = coriolis_t_qd if options.observer == "coriolis" else 0.0
    state_next = np.concatenate(
        [
            st["I"] + dt * (tau - potential + coriolis_term + residual),
            st["p0"],
            d_hat + dt * d_hat_rate,
            st["q_r"] + dt * xi_dot + 0.5 * dt**2 * qdd_r,
            xi_dot + dt * qdd_r,
        ]
    )

    # Impedance Lyapunov function of Eq. 29 with mu from the proof of Theorem 2.
    a = profile.alpha
    upsilon = xi_dot + a * xi
    mu = -(a**2) * prof["M"] - a * prof["Mdot"] + prof["K"] + a * prof["C"]
    mu_dot = -(a**2) * prof["Mdot"] - a * prof["Mddot"] + prof["Kdot"] + a * prof["Cdot"]
    # Exact time derivative of V along the (loaded) filter trajectory, by hand.
    vdot_exact = (
        0.5 * prof["Mdot"] * upsilon @ upsilon
        + prof["M"] * upsilon @ (qdd_r + a * xi_dot)
        + mu * xi @ xi_dot
        + 0.5 * mu_dot * xi @ xi
    )
    # Eq. 32 exactly as printed.
    vdot_eq32 = (prof["Mdot"] + a * prof["M"] - prof["C"]) * xi_dot @ xi_dot + (
        (a**2 / 2 + a) * prof["Mdot"]
        - a / 2 * prof["Mddot"]
        + a / 2 * prof["Cdot"]
        + prof["Kdot"] / 2
        - a * prof["K"]
    ) * xi @ xi
    log = dict(
        r=residual,
        tau_hat_e=tau_hat_e,
        q_r=st["q_r"],
        qd_r=xi_dot,
        qdd_r=qdd_r,
        s=s,
        e_p=e_p,
        e_p_dot=e_p_dot,
        Dhat=d_hat,
        vdot_eq32=vdot_eq32,
        vdot_exact=vdot_exact,
        V2=0.5 * e_p @ e_p + 0.5 * s @ s,
        M_d=prof["M"],
        C_d=prof["C"],
        K_d=prof["K"],
    )
    return ReferenceResult(tau, state_next, log)


def unpack_log(log: np.ndarray, n_modules: int) -> dict[str, np.ndarray | float]:
    out = {}
    for name, sl in log_layout(n_modules).items():
        v = np.asarray(log[sl], dtype=float)
        out[name] = float(v[0]) if sl.stop - sl.start == 1 else v
    return out


def gain_index(name: str) -> int:
    return GAIN_NAMES.index(name)


# ----------------------------------------------------------------------------- closed loop


#: Layout of the ``load`` input of ``closed_loop_tick``.
LOAD_FIELDS = ("tau_gen", "t_gen_on", "force", "t_force_on", "t_force_off")


def load_vector(nq: int, tau_gen=None, t_gen_on=0.0, force=None, t_on=0.0, t_off=0.0):
    """A constant generalized load from ``t_gen_on`` plus a tip force (world frame, N)
    applied on [t_on, t_off), mapped by the linear rows of the tip Jacobian."""
    tau_gen = np.zeros(nq) if tau_gen is None else np.asarray(tau_gen, dtype=float)
    force = np.zeros(3) if force is None else np.asarray(force, dtype=float)
    return np.concatenate([tau_gen, [t_gen_on], force, [t_on, t_off]])


def closed_loop_tick(model: ms.SymbolicModel, step: ca.Function, substeps: int) -> ca.Function:
    """One controller tick of the closed loop as a Function.

    x = [k, q, qd, state] (k the tick index, t = k dt). Inputs (x, q0, params_ctrl,
    params_plant, gains, options, profile, load) -> (x_next, tau, tau_e, log). The external load is
    evaluated at the tick (switch times compared at t_k + dt/2, so they are exact in ticks)
    and the tip-force part uses the Jacobian at each RK4 sub-step."""
    nq = model.n_dof
    ns = step.size1_in(3)
    x = ca.SX.sym("x", 1 + 2 * nq + ns)
    q0 = ca.SX.sym("q0", nq)
    p_ctrl = ca.SX.sym("p_ctrl", model.param_vector.size)
    p_plant = ca.SX.sym("p_plant", model.param_vector.size)
    gains = ca.SX.sym("gains", len(GAIN_NAMES))
    options = ca.SX.sym("options", N_OPTIONS)
    profile = ca.SX.sym("profile", step.size1_in(8))
    load = ca.SX.sym("load", nq + 6)
    dt = gains[gain_index("dt")]
    k, q, qd, state = x[0], x[1 : 1 + nq], x[1 + nq : 1 + 2 * nq], x[1 + 2 * nq :]
    t = k * dt
    tau_gen, t_gen_on = load[:nq], load[nq]
    force, t_on, t_off = load[nq + 1 : nq + 4], load[nq + 4], load[nq + 5]
    tm = t + 0.5 * dt
    gen_active = tm >= t_gen_on
    force_active = ca.logic_and(tm >= t_on, tm < t_off)
    jac = model.functions["tip_jacobian"]

    def tau_ext(qq):
        return gen_active * tau_gen + force_active * (jac(qq, p_plant)[:3, :].T @ force)

    tau_e0 = tau_ext(q)
    tau, state_next, log = step(t, q, qd, state, q0, p_ctrl, gains, options, profile, tau_e0,
                                layout.actuators().defaults(), layout.trajectory(2).defaults())[:3]

    fd = model.functions["forward_dynamics"]
    hs = dt / substeps

    def f(xx):
        qq, vv = xx[:nq], xx[nq:]
        return ca.vertcat(vv, fd(qq, vv, tau + tau_ext(qq), p_plant))

    z = ca.vertcat(q, qd)
    for _ in range(substeps):
        k1 = f(z)
        k2 = f(z + hs / 2 * k1)
        k3 = f(z + hs / 2 * k2)
        k4 = f(z + hs * k3)
        z = z + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    x_next = ca.vertcat(k + 1, z, state_next)
    return ca.Function(
        "tick",
        [x, q0, p_ctrl, p_plant, gains, options, profile, load],
        [x_next, tau, tau_e0, log],
    )


@dataclasses.dataclass
class Trajectory:
    """Samples at the controller ticks k = 0 .. K: t, q, qd, state (K + 1 rows) and the
    tau, tau_e, log of ticks 0 .. K - 1 (K rows)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    state: np.ndarray
    tau: np.ndarray
    tau_e: np.ndarray
    log: np.ndarray


class ClosedLoop:
    """Controller step + RK4 plant, run in chunks of ticks (``Function.mapaccum``)."""

    def __init__(self, model, step, init, substeps: int = 4, chunk: int = 250):
        self.model, self.init, self.chunk = model, init, chunk
        self.nq = model.n_dof
        self.tick = closed_loop_tick(model, step, substeps)
        self._acc = self.tick.mapaccum("ticks", chunk)

    def run(
        self,
        q_init,
        qd_init,
        q0,
        p_ctrl,
        p_plant,
        gains_vec,
        options_vec,
        profile_vec,
        load,
        n_ticks: int,
        stop=None,
    ) -> Trajectory:
        """Run ``n_ticks`` (rounded up to whole chunks unless ``stop`` cuts it short).
        ``stop(x_rows) -> bool`` is checked after every chunk (e.g. divergence)."""
        nq = self.nq
        state = np.asarray(self.init(q_init, qd_init, q0, p_ctrl)).ravel()
        x = np.concatenate([[0.0], q_init, qd_init, state])
        xs, taus, taues, logs = [x[None, :]], [], [], []
        done = 0
        while done < n_ticks:
            xn, tau, tau_e, log = self._acc(x, q0, p_ctrl, p_plant, gains_vec, options_vec,
                                          profile_vec, load)
            xn = np.asarray(xn).T
            xs.append(xn)
            taus.append(np.asarray(tau).T)
            taues.append(np.asarray(tau_e).T)
            logs.append(np.asarray(log).T)
            x = xn[-1]
            done += self.chunk
            if stop is not None and stop(xn):
                break
        xall = np.vstack(xs)
        dt = gains_vec[gain_index("dt")]
        return Trajectory(
            t=xall[:, 0] * dt,
            q=xall[:, 1 : 1 + nq],
            qd=xall[:, 1 + nq : 1 + 2 * nq],
            state=xall[:, 1 + 2 * nq :],
            tau=np.vstack(taus),
            tau_e=np.vstack(taues),
            log=np.vstack(logs),
        )
