"""Every run-time vector of the package, written down once: names, sizes, units, docs,
defaults and valid ranges (ARCHITECTURE "One layout per vector").

The machinery (:class:`Entry`, :class:`Layout`, :class:`NamedView`) is
:mod:`msrm_sym.named_vector`; this module declares the vectors.

The generated functions take flat vectors (``params``, ``gains``, ``options``, ``profile``,
the controller ``state``, the ``log``; the simulation adds its ``record`` and the ``forces``
pulses). Each has one :class:`Layout` here, and every consumer goes through it: the CasADi
symbols are split by :meth:`Layout.split`, the dataclasses are packed by :meth:`Layout.pack`
and validated by :meth:`Entry.check`, results are read by name through :meth:`Layout.view`
(``layout.log(2).view(result_log)["q_r"]``), and the code generator writes the manifest entries
(:meth:`Layout.manifest`) and the C index macros (``msrm_layout.h``) from the same objects.
Drake's named vectors (``*_named_vector.yaml`` -> ``*Indices::kMass``) are the model.

A layout is a *block* of entries repeated ``repeat`` times (the modules of ``params``, the
pulses of ``forces``; 1 elsewhere) followed by a *tail* (``gravity``). An entry of size k in a
block occupies k consecutive elements of every repetition.

Valid range of the physical parameters
--------------------------------------
The lumped pseudo-rigid-body model itself has no upper limit, but its float64 evaluation has:
``RobotParams(mass=1e160)`` made ``forward_dynamics`` finite and wrong (entries of M near
1e160 square to overflow inside the solve), ``1e200`` gave zeros. The ranges below bound a box
around the paper's scale (Table 3: l = 0.15 m, m = 0.25 kg, J = 1e-3 kg m^2, k = 1 N m)
wide enough for any laboratory module, from a millimetre micro-robot to a 10 m boom, in which
the double-precision dynamics keep at least 7 significant digits: at every corner of the box
(length, mass, J_psi, J_phi, k_psi, k_phi at their bounds) ``forward_dynamics`` agrees with the
20-digit SymPy/mpmath reference model to 1e-7 relative (``tests/test_layout.py``; the worst
corner, l = 1 mm with m = 1 t and J_phi = 100 kg m^2, gives 7e-8). Damping and gravity may be
0 (a conservative model; a robot in orbit). Beyond the box the model is not wrong by physics
but by arithmetic, so values outside are refused with a ValueError naming the parameter, the
value and the range.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .named_vector import INF, Entry, Layout, NamedView

__all__ = ["CONTROLLERS", "INF", "Entry", "Layout", "NamedView", "actuators", "all_layouts",
           "defaults", "forces", "gains", "log", "options", "params", "profile", "record",
           "state", "trajectory", "vector"]

# ============================================================================ the vectors
_POS = {"low": 0.0, "low_open": True}
Q_UNITS = "1/m | rad"  # a block over q = [kappa_1, phi_1, ...]: kappa rows | phi rows
QD_UNITS = "1/(m s) | rad/s"
QDD_UNITS = "1/(m s^2) | rad/s^2"
#: Generalized force conjugate to q: kappa is in 1/m, so its force is in N m^2 (work in J).
FORCE_UNITS = "N m^2 | N m"
MOMENTUM_UNITS = "N m^2 s | N m s"


@functools.lru_cache(maxsize=16)
def params(n_modules: int = 2) -> Layout:
    """Physical parameters (paper Table 3): one block per module, then gravity.

    Parameters
    ----------
    n_modules : int
        Number of modules n; the vector has 9 n + 1 entries.

    Returns
    -------
    Layout
        ``params``: tendon_radius, length, mass, k_psi, k_phi, J_psi, J_phi, damping_psi,
        damping_phi per module, then gravity; ranges as in the module docstring.
    """
    module = (
        Entry("tendon_radius", "m", "distance r of the tendons from the backbone (Table 3: R)",
              default=0.03, low=1e-4, high=1.0),
        Entry("length", "m", "arc length l of one module", default=0.15, low=1e-3, high=10.0),
        Entry("mass", "kg", "lumped mass m of one module", default=0.25, low=1e-4, high=1e3),
        Entry("k_psi", "N m/rad", "bending stiffness on theta = kappa l", default=0.5,
              low=1e-4, high=1e4),
        Entry("k_phi", "N m/rad", "torsional stiffness on phi", default=1.0, low=1e-4, high=1e4),
        Entry("J_psi", "kg m^2", "bending inertia on theta", default=4.5e-3, low=1e-8, high=1e2),
        Entry("J_phi", "kg m^2", "torsional inertia on phi", default=9e-4, low=1e-8, high=1e2),
        Entry("damping_psi", "N m s", "viscous damping on theta (0: conservative)",
              default=0.0, low=0.0, high=1e4),
        Entry("damping_phi", "N m s", "viscous damping on phi (0: conservative)",
              default=0.0, low=0.0, high=1e4),
    )
    tail = (Entry("gravity", "m/s^2", "g; gravity acts along world +z (the robot hangs down)",
                  default=9.81, low=0.0, high=100.0),)
    return Layout("params", "MSRM_PARAM", "physical parameters, one block per module, then g",
                  module, tail, repeat=n_modules, repeat_what="module")


#: Controller laws, in the order of their value in ``options[controller]``.
CONTROLLERS: tuple[str, ...] = ("absm", "sm", "pd")
#: (table name, controller) of each law, in the order of the paper's Tables 4-5.
TABLE_CONTROLLERS: tuple[tuple[str, str], ...] = (("PD", "pd"), ("SM", "sm"), ("ABSM", "absm"))
#: The two charts of a module (``SymbolicModel(parametrisation=...)``), the paper's first.
CHARTS: tuple[str, ...] = ("kappa_phi", "curvature_vector")
#: Values of ``[run] actuation``: what drives the plant (generalized torques or cables).
ACTUATIONS: tuple[str, ...] = ("torque", "tendons")
#: At most this many force pulses in a scenario (a run-time vector of the compiled plant,
#: :func:`forces`).
MAX_PULSES = 8
#: At most this many minimum-jerk moves in a set-point trajectory (a run-time vector of the
#: controller step, :func:`trajectory`): a trajectory through up to MAX_MOVES waypoints.
MAX_MOVES = 4
#: At most this many modules: the symbolic derivation and its C grow faster than n^3, so the
#: first build of n = 8 takes about an hour on a 2-core machine and n = 12 about three days
#: (artifacts.generated.build_time_estimate).
MAX_MODULES = 8


@functools.lru_cache(maxsize=1)
def gains() -> Layout:
    """Gains of the controller step (Table 1), the observer gain, rho and the period.

    Returns
    -------
    Layout
        ``gains``: K_P, K_D, eps, nu, gamma, lambda, delta, eta, K_I, rho, sigma, dhat_max,
        dt (all numbers; the controller choice and the 0/1 flags are :func:`options`).
    """
    entries = (
        Entry("K_P", "1/s^2", "PD position gain (Eq. 25)", default=125.0, **_POS),
        Entry("K_D", "1/s", "PD velocity gain (Eq. 25)", default=5.0, **_POS),
        Entry("eps", "1/s", "epsilon of sigma = eps e_p (Eq. 12)", default=2.9, **_POS),
        Entry("nu", "1/s", "sliding gain nu (Eq. 20; SM uses 1)", default=1.9, **_POS),
        Entry("gamma", QD_UNITS, "switching gain gamma (Eq. 20)", default=1.1, **_POS),
        Entry("lambda", "1/s", "sliding surface s = lambda e_p + e_v (Eq. 12)", default=10.5,
              attribute="lam", **_POS),
        Entry("delta", QD_UNITS, "boundary layer of tanh(s / delta) (Eq. 20)", default=0.05,
              **_POS),
        Entry("eta", "1/s", "adaptation rate (Eq. 20; acceleration units by default)",
              default=1000.0, **_POS),
        Entry("K_I", "1/s", "momentum observer gain (Eq. 40; not in the paper, docs/design.md §4)",
              default=200.0, **_POS),
        Entry("rho", "m^2", "regularisation of J^T J + rho I (task-space impedance only; "
              "0 is regular in the curvature-vector chart, singular at kappa = 0 in kappa, phi)",
              default=1e-4, low=0.0),
        Entry("sigma", "1/s", "leakage of the adaptation, Dhat_dot = -eta s - sigma Dhat "
              "(sigma-modification; 0: the paper's law)", default=0.0, low=0.0),
        Entry("dhat_max", "Dhat units", "projection bound: every Dhat entry kept in "
              "[-dhat_max, dhat_max] (0: no bound, the paper's law)", default=0.0, low=0.0),
        Entry("dt", "s", "controller period (zero-order hold)", default=1e-3, **_POS),
    )
    return Layout("gains", "MSRM_GAIN", "gains of the controller step (Table 1)", entries)


@functools.lru_cache(maxsize=1)
def options() -> Layout:
    """Run-time options of the controller step: the control law and the 0/1 flags.

    Returns
    -------
    Layout
        ``options``: controller (a choice, :data:`CONTROLLERS`), adapt_torque_units,
        comp_observer, comp_ideal, observer_coriolis, realised_force, adapt_hold_saturated
        (0/1 flags).
    """
    entries = (
        Entry("controller", "1", "control law: ABSM (Eq. 20), SM (Eq. 24), PD (Eq. 25)",
              default=0.0, choices=CONTROLLERS),
        Entry("adapt_torque_units", "1", "1: the paper's literal adaptation law in torque units",
              default=0.0, flag=True),
        Entry("comp_observer", "1", "1: subtract the observer's load estimate r",
              default=1.0, flag=True),
        Entry("comp_ideal", "1", "1: use and subtract the measured load tau_meas instead",
              default=0.0, flag=True),
        Entry("observer_coriolis", "1", "1: observer with the C^T qd term (Eq. 39); 0: Eq. 40",
              default=1.0, flag=True),
        Entry("realised_force", "1", "1: the actuators apply the allocation (tendons): the "
              "observer integrates the realised force tau - tau_unrealised", default=0.0,
              flag=True),
        Entry("adapt_hold_saturated", "1", "1 (with realised_force): no adaptation in a "
              "module whose cables saturated this period (anti-windup)", default=0.0,
              flag=True),
    )
    return Layout("options", "MSRM_OPTION", "controller choice and 0/1 flags of the step",
                  entries)


@functools.lru_cache(maxsize=1)
def actuators() -> Layout:
    """Actuator limits of the tendon/chamber allocation, the same for every module.

    The allocation is msrm_sym/control/allocation.py.

    Defaults: a 2 N pretension keeps every cable taut; T_max = 60 N is a
    Bowden-cable-driven tendon well inside a 0.5 mm Dyneema line's rating and gives a
    tension spread of 58 N, against the at most 37.2 N the curvature-vector controllers need
    in the paper scenario, so that run allocates without saturating. The chambers (off by
    default) are pneumatic pairs between the cables (at sigma_j + pi/3, "alternately
    displaced", Sec. 2) with an effective area of a 10 mm bore, 2 bar maximum and a 25 mm
    moment arm; they take ``chamber_share`` of the demand, the cables the rest.

    Returns
    -------
    Layout
        ``actuators``: T_min, T_max, chambers, chamber_share, chamber_arm, chamber_area,
        p_max, rank_tol, prioritised.
    """
    entries = (
        Entry("T_min", "N", "cable pretension: lower bound of every tension (pull only)",
              default=2.0, low=0.0, high=1e5),
        Entry("T_max", "N", "maximum cable tension", default=60.0, low=0.0, high=1e5),
        Entry("chambers", "1", "1: the chambers share the load with the cables",
              default=0.0, flag=True),
        Entry("chamber_share", "1", "fraction of the demanded force given to the chambers "
              "first (their saturated remainder goes to the cables)", default=0.5, low=0.0,
              high=1.0),
        Entry("chamber_arm", "m", "distance a of the chamber lines from the backbone",
              default=0.025, low=1e-4, high=1.0),
        Entry("chamber_area", "m^2", "effective area A of a chamber pair (push force = A p)",
              default=7.85e-5, low=1e-8, high=1.0),
        Entry("p_max", "Pa", "maximum chamber pressure (push only: p in [0, p_max])",
              default=2e5, low=0.0, high=1e8),
        Entry("rank_tol", "1", "a module's chart Jacobian with reciprocal condition below "
              "this is reported rank deficient and solved by damped least squares",
              default=1e-3, low=0.0, low_open=True, high=1.0),
        Entry("prioritised", "1", "1: a saturated module realises its curvature force first "
              "and the bending-plane force from what the spread leaves; 0: the whole demand "
              "scaled", default=0.0, flag=True),
    )
    return Layout("actuators", "MSRM_ACT", "actuator limits of the force allocation",
                  entries)


@functools.lru_cache(maxsize=1)
def profile() -> Layout:
    """Parametric impedance profile family; defaults: Table 2 variable.

    The family is control/profiles.py.

    ``M = m0 + m1 sin(wm t)``, ``K = k0 + k1 sin(wk t)``,
    ``C = c0 + c1 sin(wc t) + beta (Mdot + alpha M)``; per unit of q.
    """
    entries = (
        Entry("m0", "kg m^2", "mean of the impedance inertia M_d", default=15.0),
        Entry("m1", "kg m^2", "amplitude of M_d", default=10.0),
        Entry("wm", "rad/s", "angular frequency of M_d", default=math.pi / 5.0),
        Entry("c0", "N m s", "mean of the independent damping", default=0.0),
        Entry("c1", "N m s", "amplitude of the independent damping", default=0.0),
        Entry("wc", "rad/s", "angular frequency of the independent damping", default=0.0),
        Entry("beta", "1", "1: C_d also has Mdot + alpha M (Table 2); 0: independent C_d",
              default=1.0, flag=True),
        Entry("alpha", "1/s", "alpha of Theorem 2 (C = Mdot + alpha M)", default=1.0, **_POS),
        Entry("k0", "N m", "mean of the impedance stiffness K_d", default=30.0),
        Entry("k1", "N m", "amplitude of K_d", default=20.0),
        Entry("wk", "rad/s", "angular frequency of K_d", default=math.pi / 2.0),
    )
    return Layout("profile", "MSRM_PROFILE", "impedance profile parameters (Eq. 27, Table 2)",
                  entries)


@functools.lru_cache(maxsize=16)
def trajectory(n_modules: int = 2) -> Layout:
    """The set-point trajectory q*(t) of the controller step (control/trajectory.py).

    ``q*(t) = q0 + sum_k delta_k mj((t - start_k) / duration_k)
    + e(t) (cos_amp cos(omega (t - h_start)) + sin_amp sin(omega (t - h_start)))``
    with mj(s) = 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] (0 before, 1 after: a minimum-jerk move
    from rest to rest) and the envelope e(t) = mj((t - h_start) / h_ramp) that brings the
    harmonic term in smoothly. The defaults (every delta and amplitude 0) are the paper's
    constant set point q0.

    Parameters
    ----------
    n_modules : int
        Number of modules n; the vector has MAX_MOVES (2 + 2 n) + 3 + 4 n entries.
    """
    w = 2 * n_modules
    move = (
        Entry("start", "s", "start of the minimum-jerk move", default=0.0, low=0.0),
        Entry("duration", "s", "duration of the move", default=1.0, low=0.0, low_open=True),
    )
    tail = (
        Entry("delta", Q_UNITS, "change of q* over each move: move i's 2n entries at "
              "2n i .. 2n i + 2n - 1", size=MAX_MOVES * w, default=0.0),
        Entry("h_start", "s", "time the harmonic term starts", default=0.0, low=0.0),
        Entry("h_ramp", "s", "duration of its minimum-jerk envelope", default=1.0, low=0.0,
              low_open=True),
        Entry("h_omega", "rad/s", "angular frequency of the harmonic term", default=0.0),
        Entry("h_cos", Q_UNITS, "amplitude of cos(omega (t - h_start))", size=w, default=0.0),
        Entry("h_sin", Q_UNITS, "amplitude of sin(omega (t - h_start))", size=w, default=0.0),
    )
    return Layout("trajectory", "MSRM_TRAJ", "set-point trajectory: minimum-jerk moves, then "
                  "a harmonic term (0: the constant set point q0)", move, tail,
                  repeat=MAX_MOVES, repeat_what="move")


@functools.lru_cache(maxsize=16)
def state(n_modules: int = 2) -> Layout:
    """Controller state of the step (2n elements per entry, q order).

    Parameters
    ----------
    n_modules : int
        Number of modules n; the state has 10 n entries (I, p0, Dhat, q_r, qd_r).
    """
    w = 2 * n_modules
    entries = (
        Entry("I", MOMENTUM_UNITS, "observer integral of tau_c - N - D qd + C^T qd + r (Eq. 40)",
              size=w, default=0.0),
        Entry("p0", MOMENTUM_UNITS, "generalized momentum M qd at the first sample (Eq. 40)",
              size=w, default=0.0),
        Entry("Dhat", QDD_UNITS, "adaptation estimate (acceleration units; with "
              "adapt_torque_units: N m^2 | N m)", size=w, default=0.0),
        Entry("q_r", Q_UNITS, "impedance reference configuration (Eq. 27)", size=w, default=0.0),
        Entry("qd_r", QD_UNITS, "velocity of the impedance reference", size=w, default=0.0),
    )
    return Layout("state", "MSRM_STATE", "controller state (initial_state gives the first)",
                  entries)


@functools.lru_cache(maxsize=16)
def log(n_modules: int = 2) -> Layout:
    """Signals the controller step logs each period.

    Parameters
    ----------
    n_modules : int
        Number of modules n; the log has 31 n + 6 entries (9 blocks of 2n, 6 scalars,
        then the allocation: tension, pressure (3n each), tau_unrealised (2n), saturated,
        rank_deficient, rcond (n each), then the set-point trajectory q_des (2n)).
    """
    w = 2 * n_modules
    entries = (
        Entry("r", FORCE_UNITS, "momentum observer residual (Eq. 40)", size=w),
        Entry("tau_hat_e", FORCE_UNITS, "load estimate subtracted by the law", size=w),
        Entry("q_r", Q_UNITS, "impedance reference configuration", size=w),
        Entry("qd_r", QD_UNITS, "its velocity", size=w),
        Entry("qdd_r", QDD_UNITS, "its acceleration (Eq. 27)", size=w),
        Entry("s", QD_UNITS, "sliding variable s = lambda e_p + e_v (Eq. 12)", size=w),
        Entry("e_p", Q_UNITS, "tracking error q - q_r", size=w),
        Entry("e_p_dot", QD_UNITS, "its derivative", size=w),
        Entry("Dhat", QDD_UNITS, "adaptation estimate (as in the state)", size=w),
        Entry("vdot_eq32", "1/s (V units)", "impedance Lyapunov derivative as printed (Eq. 32)"),
        Entry("vdot_exact", "1/s (V units)", "exact derivative of the impedance Lyapunov V"),
        Entry("V2", "q units^2", "0.5 |e_p|^2 + 0.5 |s|^2"),
        Entry("M_d", "kg m^2", "impedance inertia profile M_d(t)"),
        Entry("C_d", "N m s", "impedance damping profile C_d(t)"),
        Entry("K_d", "N m", "impedance stiffness profile K_d(t)"),
        Entry("tension", "N", "allocated cable tensions (module i, cables 1-3; the step's "
              "tension output)", size=3 * n_modules),
        Entry("pressure", "Pa", "allocated chamber pressures (0 without chambers)",
              size=3 * n_modules),
        Entry("tau_unrealised", FORCE_UNITS, "demanded minus realised generalized force "
              "(saturation or rank loss)", size=w),
        Entry("saturated", "1", "per module: 1 when its demand was scaled to the limits",
              size=n_modules),
        Entry("rank_deficient", "1", "per module: 1 when its chart Jacobian lost rank "
              "(rcond < rank_tol; kappa = 0 in (kappa, phi))", size=n_modules),
        Entry("rcond", "1", "per module: reciprocal condition of the scaled chart Jacobian",
              size=n_modules),
        Entry("q_des", Q_UNITS, "set point q*(t) of the trajectory (q0 without one)", size=w),
    )
    return Layout("log", "MSRM_LOG", "signals logged by the controller step", entries)


@functools.lru_cache(maxsize=16)
def record(n_modules: int = 2) -> Layout:
    """One tick of a simulation record: time, state, torques, force, controller log.

    Parameters
    ----------
    n_modules : int
        Number of modules n; the record has 1 + 8 n + 3 + (31 n + 6) entries.
    """
    w = 2 * n_modules
    entries = (
        Entry("t", "s", "time k dt"),
        Entry("q", Q_UNITS, "configuration", size=w),
        Entry("qd", QD_UNITS, "configuration velocity", size=w),
        Entry("tau_c", FORCE_UNITS, "actuation (controller output)", size=w),
        Entry("tau_e", FORCE_UNITS, "true external load J_lin^T F", size=w),
        Entry("force", "N", "tip force F, world frame", size=3),
        Entry("log", "see log", "the controller step's log", size=log(n_modules).size),
    )
    return Layout("record", "MSRM_RECORD", "one simulation tick", entries)


@functools.lru_cache(maxsize=4)
def forces(max_pulses: int) -> Layout:
    """Force pulses on the last module's tip, active for start <= t < end.

    Parameters
    ----------
    max_pulses : int
        Number of pulse slots (:data:`MAX_PULSES`); 5 entries each.
    """
    entries = (
        Entry("start", "s", "pulse start", default=0.0),
        Entry("end", "s", "pulse end (start = end: inactive)", default=0.0),
        Entry("Fx", "N", "force along world x", default=0.0),
        Entry("Fy", "N", "force along world y", default=0.0),
        Entry("Fz", "N", "force along world z", default=0.0),
    )
    return Layout("forces", "MSRM_FORCE", "tip force pulses", entries, repeat=max_pulses,
                  repeat_what="pulse")


def all_layouts(n_modules: int, max_pulses: int) -> dict[str, Layout]:
    """Every vector layout of a structure, by vector name (manifest order).

    Parameters
    ----------
    n_modules : int
        Number of modules n.
    max_pulses : int
        Number of force pulse slots.
    """
    items = (params(n_modules), gains(), options(), actuators(), profile(),
             trajectory(n_modules), state(n_modules), log(n_modules),
             record(n_modules), forces(max_pulses))
    return {lay.name: lay for lay in items}


#: The layouts whose size depends on the number of modules.
PER_STRUCTURE: tuple[str, ...] = ("params", "trajectory", "state", "log", "record")
#: Every vector by name (the functions above; ``forces`` takes MAX_PULSES).
VECTORS: tuple[str, ...] = ("params", "gains", "options", "actuators", "profile",
                            "trajectory", "state", "log", "record", "forces")


def vector(name: str, n_modules: int = 2) -> Layout:
    """The layout of the run-time vector ``name`` (:data:`VECTORS`) for ``n_modules``.

    Parameters
    ----------
    name : str
        One of :data:`VECTORS`.
    n_modules : int
        Number of modules n (for the per-structure vectors, :data:`PER_STRUCTURE`).

    Returns
    -------
    Layout
        The vector's layout.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`VECTORS`.
    """
    if name not in VECTORS:
        raise ValueError(f"vector must be one of {list(VECTORS)}, got {name!r}")
    if name == "forces":
        return forces(MAX_PULSES)
    function = globals()[name]
    return function(n_modules) if name in PER_STRUCTURE else function()


def defaults(name: str, n_modules: int = 2) -> np.ndarray:
    """The default values of the run-time vector ``name`` (``ms.defaults("gains")``).

    Table 1 gains, Table 2's variable profile, Table 3's parameters, the default actuator
    limits, the constant set point's trajectory, ... (each entry's default in this module);
    zeros for the state and the log.

    Parameters
    ----------
    name : str
        One of :data:`VECTORS`.
    n_modules : int
        Number of modules n.

    Returns
    -------
    numpy.ndarray
        A new float vector of the layout's size.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`VECTORS`.
    """
    lay = vector(name, n_modules)
    out = np.zeros(lay.size)
    for entry in lay.entries:  # the outputs (state, log, record) have no defaults: 0
        if entry.default is not None:
            out[lay.indices(entry.name)] = entry.default
    return out
