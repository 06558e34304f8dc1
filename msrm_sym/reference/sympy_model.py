"""Independent SymPy derivation of the PCC / pseudo-rigid-body model (docs/design.md §2-3).

This module is a *second*, independent derivation of the robot model, written directly from
the equations of docs/design.md §2-3 (and the paper's Sec. 2) with SymPy, for checking the CasADi
model of :mod:`msrm_sym.symbolic`. It uses the plain closed form with ``sin``/``cos`` and divisions
by ``kappa`` (what a user would write by hand); the singularity at ``kappa = 0`` is handled
numerically by :func:`evaluate` (see there), not in the expressions.

Conventions (docs/design.md §2-3):

* ``q = [kappa_1, phi_1, ..., kappa_n, phi_n]``, ``theta_i = kappa_i l_i``.
* Module transform ``H_i = [[R, p], [0, 1]]`` with ``R = Rz(phi) Ry(theta) Rz(-phi)`` and
  ``p = [cos(phi)(1 - cos theta)/kappa, sin(phi)(1 - cos theta)/kappa, sin(theta)/kappa]``;
  chain ``T_i = T_{i-1} H_i``, base at the origin, gravity along world +z.
* Mass of module i at its tip (``"tip"``: world position of ``T_{i-1} p_i``) or at the centre
  of mass of the arc (``"arc_com"``: ``T_{i-1} (1/l) int_0^l p(s) ds``).
* ``T = sum_i 0.5 m |v_i|^2 + 0.5 J_phi phidot_i^2 + 0.5 J_psi (l kappadot_i)^2``,
  ``U = sum_i 0.5 k_phi phi_i^2 + 0.5 k_psi (l kappa_i)^2 - m g z_i``.
* ``M`` = Hessian of ``T`` in ``qd``; ``C`` from the Christoffel symbols of the first kind;
  ``N = dU/dq``; Rayleigh damping ``0.5 d_psi (l kappadot)^2 + 0.5 d_phi phidot^2``, i.e.
  ``D = diag(d_psi l^2, d_phi, ...)``; ``qdd = M^-1 (tau - C qd - N - D qd)``.

The symbolic parameters follow the run-time vector of :class:`msrm_sym.params.RobotParams`:
per module ``[r, l, m, k_psi, k_phi, J_psi, J_phi, d_psi, d_phi]``, then ``[g]``.

Layout: :mod:`~msrm_sym.reference.derivation` (``derive``, SymPy),
:mod:`~msrm_sym.reference.numeric` (``evaluate``, ``directional_derivatives``, mpmath) and
:mod:`~msrm_sym.reference.latex` (``write_latex``); this module re-exports them all.

Precision (details in :func:`evaluate`): the closed form is evaluated with mpmath at a working
precision raised by the digits that its cancellation loses (``5 |log10 theta|`` per module),
verified against a second, higher precision (raised until both agree to ``dps + 5`` digits);
``kappa = 0`` is evaluated at ``kappa = 10^-(dps + 10)`` (error ``O(kappa)``).

Run ``python -m msrm_sym.reference.sympy_model --latex docs/model.md`` to write the LaTeX
of ``M`` and ``N`` for one module.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from msrm_sym.reference.derivation import (
    ReferenceModel,
    arc_centre_of_mass,
    arc_position,
    derive,
    module_transform,
)
from msrm_sym.reference.latex import THETA, latex_one_module, simplified_one_module, write_latex
from msrm_sym.reference.numeric import (
    OUTPUT_NAMES,
    directional_derivatives,
    evaluate,
    to_float,
    working_precision,
)

__all__ = [
    "OUTPUT_NAMES",
    "THETA",
    "ReferenceModel",
    "arc_centre_of_mass",
    "arc_position",
    "derive",
    "directional_derivatives",
    "evaluate",
    "latex_one_module",
    "module_transform",
    "simplified_one_module",
    "to_float",
    "working_precision",
    "write_latex",
]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--latex", metavar="PATH", help="write the one-module LaTeX to PATH")
    args = parser.parse_args(argv)
    if args.latex:
        print(write_latex(args.latex))
    else:
        parser.print_help()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
