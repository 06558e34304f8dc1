"""Equilibria, linear models and the nonlinear plant for control design (python-control).

``equilibrium(q)`` is the actuation that holds a pose; ``to_statespace(q)`` the linearised
model there as a ``control.StateSpace`` with named signals; ``to_iosystem()`` the nonlinear
plant itself as a ``control.NonlinearIOSystem`` with the same signal names (for
``find_eqpt``, ``input_output_response``, ``interconnect``). python-control is an optional
extra: ``pip install msrm_sym[control]``.
"""

from __future__ import annotations

import numpy as np

from ..runtime.loader import load
from ..symbolic.parametrisation import get_parametrisation

#: Output groups of ``to_statespace``: configuration, velocity, tip position, cable lengths.
OUTPUT_GROUPS: tuple[str, ...] = ("q", "qd", "tip", "cables")


def _default_model(model):
    if model is not None:
        return model

    return load()


def chart_of(model) -> str:
    """The parametrisation name of a SymbolicModel or CompiledModel.

    Parameters
    ----------
    model : SymbolicModel or CompiledModel
        The model.

    Returns
    -------
    str
        E.g. "kappa_phi" or "curvature_vector".

    Raises
    ------
    TypeError
        If ``model`` is neither.
    """
    structure = getattr(model, "structure", None)
    if structure is not None:
        return structure.parametrisation
    manifest = getattr(model, "manifest", None)
    if manifest is not None:
        return manifest["structure"]["parametrisation"]
    raise TypeError(f"model must be a SymbolicModel or CompiledModel, got {type(model).__name__}")


def equilibrium(q, *, model=None, tip_force=None, params=None) -> np.ndarray:
    """Generalized actuation tau (2n,) [N m^2 | N m] that holds the pose ``q`` at rest.

    At qd = 0 the Coriolis and damping forces vanish, so Eq. 8 reduces to tau = N(q)
    (gravity and springs); a constant tip force F [N] (3,) on the last module (world frame)
    adds the load J_lin^T F, so tau = N(q) - J_lin(q)^T F.

    Parameters
    ----------
    q : array_like, shape (2n,)
        Configuration to hold.
    model : SymbolicModel or CompiledModel, optional
        Default: ``msrm_sym.load()`` (compiled, Table 3, (kappa, phi)).
    tip_force : array_like, shape (3,), optional
        External force on the last module tip [N].
    params : array_like, optional
        Parameter vector replacing the model's.

    Returns
    -------
    numpy.ndarray
        tau (2n,) [N m^2 | N m]: N(q) - J_lin(q)^T F.
    """
    model = _default_model(model)
    tau = np.asarray(model.potential_forces(q, params=params), dtype=float)
    if tip_force is not None:
        force = np.asarray(tip_force, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise ValueError(f"tip_force must be a finite (3,) force [N], got shape "
                             f"{force.shape}")
        tau = tau - model.tip_jacobian(q, params=params)[:3].T @ force
    return tau


def _control_module(function: str = "to_statespace"):
    try:
        import control
    except ImportError:
        raise ImportError(f"{function} needs python-control: pip install msrm_sym[control]"
                          ) from None
    return control


def _output_rows(outputs) -> list[str]:
    unknown = [g for g in outputs if g not in OUTPUT_GROUPS]
    if unknown or not outputs or isinstance(outputs, str):
        raise ValueError(f"outputs must be a non-empty sequence of {list(OUTPUT_GROUPS)}, "
                         f"got {outputs!r}")
    return list(outputs)


def signal_names(model) -> dict[str, list[str]]:
    """Names of the states, inputs and every output group (``OUTPUT_GROUPS``).

    Parameters
    ----------
    model : SymbolicModel or CompiledModel
        The model (its chart and number of modules n).

    Returns
    -------
    dict of str to list of str
        ``"states"`` (4n), ``"inputs"`` (2n), ``"q"``, ``"qd"`` (2n each), ``"tip"`` (3)
        and ``"cables"`` (3n).
    """
    c1, c2 = get_parametrisation(chart_of(model)).coordinate_names
    n = model.n_modules
    q = [f"{c}_{i + 1}" for i in range(n) for c in (c1, c2)]
    return {
        "states": q + [f"{name}_dot" for name in q],
        "inputs": [f"tau_{name}" for name in q],
        "q": q,
        "qd": [f"{name}_dot" for name in q],
        "tip": ["tip_x", "tip_y", "tip_z"],
        "cables": [f"cable_{i + 1}_{j + 1}" for i in range(n) for j in range(3)],
    }


def to_statespace(q, qd=None, tau=None, *, model=None, outputs=("q", "tip"), tip_force=None,
                  params=None, name: str = "msrm"):
    """The dynamics linearised at (q, qd, tau) as a ``control.StateSpace``.

    States x = (q, qd) - (q*, qd*), inputs u = tau - tau*, outputs y - y* (deviations from
    the operating point); ``D = 0``. Signal names follow the chart, e.g. ``kappa_1``,
    ``phi_1_dot``, ``tau_kappa_1``, ``tip_x``, ``cable_2_3`` (module 2, tendon 3).

    Parameters
    ----------
    q : array_like, shape (2n,)
        Configuration of the operating point.
    qd : array_like, shape (2n,), optional
        Velocity (default 0).
    tau : array_like, shape (2n,), optional
        Actuation (default ``equilibrium(q, tip_force=tip_force)``: the pose is then an
        equilibrium).
    model : SymbolicModel or CompiledModel, optional
        Default ``msrm_sym.load()``. Use the ``curvature_vector`` chart at or near the straight
        pose: in (kappa, phi) the phi columns of the tip outputs vanish at kappa = 0.
    outputs : sequence of str
        Output groups in order, from ``OUTPUT_GROUPS`` ("q", "qd", "tip" [m], "cables" [m]).
    tip_force : array_like, shape (3,), optional
        Constant tip load [N] of the operating point (only used for the default tau).
    params : array_like, optional
        Parameter vector replacing the model's.
    name : str
        System name for python-control (default ``"msrm"``).

    Returns
    -------
    control.StateSpace
        A, B of ``model.linearize``, C of the output groups, D = 0, with named states,
        inputs and outputs.
    """
    control = _control_module()
    model = _default_model(model)
    q = np.asarray(q, dtype=float)
    qd = np.zeros_like(q) if qd is None else qd
    if tau is None:
        tau = equilibrium(q, model=model, tip_force=tip_force, params=params)
    outputs = _output_rows(outputs)
    a, b = model.linearize(q, qd, tau, params=params)
    c_tip, c_cab = model.output_matrices(q, params=params)
    nq = model.n_dof
    eye = np.eye(2 * nq)
    rows = {"q": eye[:nq], "qd": eye[nq:], "tip": c_tip, "cables": c_cab}
    c = np.vstack([rows[g] for g in outputs])
    names = signal_names(model)
    return control.ss(a, b, c, np.zeros((c.shape[0], nq)), states=names["states"],
                      inputs=names["inputs"], outputs=[s for g in outputs for s in names[g]],
                      name=name)


def to_iosystem(*, model=None, outputs=("q",), tip_force=None, params=None,
                name: str = "msrm"):
    """The nonlinear plant as a python-control ``NonlinearIOSystem`` (``nlsys``).

    States x = (q, qd) (4n), inputs tau (2n) [N m^2 | N m], dynamics
    x_dot = (qd, qdd(q, qd, tau + J_lin(q)^T F)) (Eq. 8, ``model.forward_dynamics``, with the
    constant tip load F), outputs the chosen groups; the signal names are those of
    ``to_statespace`` (``kappa_1``, ``phi_1_dot``, ``tau_kappa_1``, ``tip_x``, ...), so the
    system connects by name to a ``to_statespace`` design.

    Parameters
    ----------
    model : SymbolicModel or CompiledModel, optional
        Default ``msrm_sym.load()`` (compiled, Table 3, (kappa, phi)).
    outputs : sequence of str
        Output groups in order, from ``OUTPUT_GROUPS``: ``"q"`` (2n), ``"qd"`` (2n),
        ``"tip"`` (the last module's tip position, 3) [m], ``"cables"`` (3n) [m].
    tip_force : array_like, shape (3,), optional
        Constant external force on the last module's tip, world frame [N].
    params : array_like, optional
        Parameter vector replacing the model's (params.py layout).
    name : str
        System name for python-control (default ``"msrm"``).

    Returns
    -------
    control.NonlinearIOSystem
        Continuous time, with named states, inputs and outputs.

    Raises
    ------
    ImportError
        Without python-control (``pip install msrm_sym[control]``).
    ValueError
        For an unknown output group or a ``tip_force`` that is not a finite (3,) force.
    """
    control = _control_module("to_iosystem")
    model = _default_model(model)
    outputs = _output_rows(outputs)
    force = None
    if tip_force is not None:
        force = np.asarray(tip_force, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise ValueError(f"tip_force must be a finite (3,) force [N], got shape "
                             f"{force.shape}")
    nq = model.n_dof

    def generalized_force(q, tau):
        if force is None:
            return tau
        return tau + model.tip_jacobian(q, params=params)[:3].T @ force

    def update(t, x, u, _params):
        q, qd = x[:nq], x[nq:]
        qdd = model.forward_dynamics(q, qd, generalized_force(q, np.asarray(u, dtype=float)),
                                     params=params)
        return np.concatenate([qd, qdd])

    def output(t, x, u, _params):
        q = x[:nq]
        rows = {"q": lambda: q, "qd": lambda: x[nq:],
                "tip": lambda: model.tip_pose(q, params=params)[:3, 3],
                "cables": lambda: np.ravel(model.cable_lengths(q, params=params))}
        return np.concatenate([rows[g]() for g in outputs])

    names = signal_names(model)
    return control.nlsys(update, output, states=names["states"], inputs=names["inputs"],
                         outputs=[s for g in outputs for s in names[g]], name=name)
