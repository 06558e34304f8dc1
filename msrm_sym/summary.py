"""A plain-text model summary: operation counts, and M and N at the paper's initial state."""

from __future__ import annotations

import numpy as np

from .model import SymbolicModel
from .params import RobotParams

#: The paper's initial configuration (Sec. 5): [kappa_1, phi_1, kappa_2, phi_2].
PAPER_INITIAL_STATE = np.array([0.02, -0.01, 0.01, -0.03])


def model_summary(params: RobotParams | None = None) -> str:
    """Operation count of every Function, and M, N at the paper's initial state.

    M and N at :data:`PAPER_INITIAL_STATE` are listed for n = 2 modules only.

    Parameters
    ----------
    params : RobotParams, optional
        Physical parameters and structure (default Table 3, two modules).

    Returns
    -------
    str
        The summary, one line per Function (name, operation count, inputs -> outputs).
    """
    model = SymbolicModel(params)
    lines = [
        f"msrm_sym model: {model.n_modules} modules, mass at {model.params.mass_location}, "
        f"parametrisation {model.structure.parametrisation}",
        "",
        f"{'function':<28}{'operations':>12}  inputs -> outputs",
    ]
    for name, spec in model.specs.items():
        ins = ", ".join(f"{p.name}{list(p.shape)}" for p in spec.inputs)
        outs = ", ".join(f"{p.name}{list(p.shape)}" for p in spec.outputs)
        lines.append(f"{name:<28}{spec.function.n_instructions():>12}  {ins} -> {outs}")
    if model.n_modules == 2:
        q0 = PAPER_INITIAL_STATE
        with np.printoptions(precision=6, suppress=False, linewidth=100):
            lines += [
                "",
                f"paper initial state q0 = {q0}",
                f"M(q0) =\n{model.mass_matrix(q0)}",
                f"N(q0) = {model.potential_forces(q0)}",
            ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(model_summary())
