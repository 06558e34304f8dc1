"""The Euler-Lagrange equations as a regressor, linear in the dynamic parameters (Eq. 8).

With the geometry fixed (module lengths, tendon radii, gravity), the generalized force
``tau = M(q) qdd + h(q, qd)`` is linear in every module's mass, stiffnesses, inertias and
damping coefficients (:data:`DYNAMIC_PARAMETERS`): masses and inertias enter M and the
Coriolis terms linearly, the mass the gravity forces, the stiffnesses the springs and the
damping coefficients the viscous forces. So ``tau = Y(q, qd, qdd) theta + tau_0`` with
``theta`` those parameters of every module, module after module, and ``tau_0`` the rest
(zero for this model; kept so that the identity is exact whatever the model holds).
``Y = d tau / d theta`` by CasADi AD of the same dynamics the simulator integrates.
"""

from __future__ import annotations

import functools

import casadi as ca

from .. import layout
from ..params import dynamic_indices
from .model_functions import Structure, model_functions


@functools.lru_cache(maxsize=8)
def regressor_function(structure: Structure) -> ca.Function:
    """The dynamics' regressor, linear in the dynamic parameters.

    ``regressor(q, qd, qdd, params) -> (Y (2n, 7n), tau_0 (2n,))`` with
    ``M(q) qdd + h(q, qd) = Y theta + tau_0``, theta = params[dynamic_indices(n)]; the
    geometry entries of ``params`` are used, its dynamic entries are not (Y does not depend
    on them).

    Parameters
    ----------
    structure : Structure
        The robot structure (number of modules, mass location, chart).

    Returns
    -------
    casadi.Function
        ``regressor`` with inputs q, qd, qdd (2n,) and params, outputs Y and tau_0.
    """
    n = structure.n_modules
    nq = 2 * n
    model = model_functions(structure)
    q, qd, qdd = (ca.SX.sym(name, nq) for name in ("q", "qd", "qdd"))
    params = ca.SX.sym("params", layout.params(n).size)
    index = dynamic_indices(n)
    theta = ca.SX.sym("theta", len(index))
    full = ca.SX(params)
    for k, i in enumerate(index):
        full[i] = theta[k]
    tau = model["mass_matrix"].function(q, full) @ qdd + model["bias_forces"].function(
        q, qd, full)
    y = ca.jacobian(tau, theta)
    tau_0 = ca.substitute(tau, theta, ca.SX.zeros(theta.numel()))
    return ca.Function("regressor", [q, qd, qdd, params], [y, tau_0],
                       ["q", "qd", "qdd", "params"], ["Y", "tau_0"])
