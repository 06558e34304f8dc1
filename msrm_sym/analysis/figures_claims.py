"""Figures that show the paper's claims where they can be tested.

* :func:`fig_impedance_claim` (``claim_impedance.png``): q, q_r and q_0 through the load
  pulses, the apparent stiffness tau_hat_e / (q_r - q_0) against K_d(t), and variable minus
  invariable impedance, for Table 2 and for the soft demonstration profile side by side.
* :func:`fig_configuration_errors` (``configuration_errors.png``): the configuration-space
  error q - q_r per coordinate, PD on its own axes beside SM and ABSM.

Units: generalized forces on a curvature kappa [1/m] are in N m^2 (their product with
kappa_dot is a power), on a bending-plane angle phi [rad] in N m.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..control.profiles import ParametricProfile  # noqa: E402
from ..simulation.result import SimulationResult  # noqa: E402
from . import compliance  # noqa: E402
from .figures import COLORS, _save, q_label, q_unit  # noqa: E402


def _shade_pulses(ax, run: SimulationResult) -> None:
    """Shade each load pulse of ``run`` on ``ax``, as far as the run reaches: a pulse that
    starts after its last sample (a shortened run) is not drawn."""
    end = float(run.t[-1])
    for pulse in run.scenario.forces:
        if pulse.start < end:
            ax.axvspan(pulse.start, min(pulse.end, end), color="0.92", lw=0)


def fig_impedance_claim(cases: dict[str, tuple[SimulationResult, SimulationResult,
                                               ParametricProfile]], out: Path) -> Path:
    """The impedance claim, one column per profile.

    Parameters
    ----------
    cases : dict
        Column title -> (variable run, invariable run, the variable profile); kappa_1 shown.
    out : Path
        Folder of ``claim_impedance.png``.

    Returns
    -------
    Path
        The written file.
    """
    fig, axes = plt.subplots(3, len(cases), figsize=(5.2 * len(cases), 8.4), squeeze=False,
                             sharex=True)
    for j, (title, (variable, invariable, profile)) in enumerate(cases.items()):
        t = variable.t
        q0 = np.asarray(variable.scenario.run.set_point)[0]
        ax = axes[0, j]
        _shade_pulses(ax, variable)
        ax.plot(t, variable.q[:, 0], label=r"$\kappa_1$ (robot)")
        ax.plot(t, variable.q_r[:, 0], "--", label=r"$\kappa_{r,1}$ (impedance reference)")
        ax.axhline(q0, color="k", lw=0.8, label=r"$\kappa_{0,1}$ (set point)")
        ax.set(title=title, ylabel=r"$\kappa_1$ [1/m]")
        ax.legend(fontsize=7)
        ax = axes[1, j]
        _shade_pulses(ax, variable)
        filt, robot = compliance.apparent_stiffness(variable, 0)
        ax.plot(t, compliance.stiffness_of(profile, t), "k", lw=1.0, label=r"$K_d(t)$")
        ax.plot(t, filt, ".", ms=1.5, label=r"$\hat\tau_e / (\kappa_r - \kappa_0)$")
        ax.plot(t, robot, ".", ms=1.5, label=r"$\tau_e / (\kappa - \kappa_0)$ (robot)")
        k_max = float(np.max(compliance.stiffness_of(profile, t)))
        # the robot's own ratio divides by its ringing deflection where q_r barely moves
        ax.set(ylabel=r"stiffness on $\kappa_1$ [N m$^2$ per 1/m]", ylim=(0, 2.5 * k_max))
        ax.legend(fontsize=7, markerscale=6)
        ax = axes[2, j]
        _shade_pulses(ax, variable)
        ax.plot(t, variable.q_r[:, 0] - invariable.q_r[:, 0], label=r"$\Delta\kappa_{r,1}$ [1/m]")
        twin = ax.twinx()
        twin.plot(t, variable.tau_c[:, 0] - invariable.tau_c[:, 0], color="tab:red", lw=0.8)
        twin.set_ylabel(r"$\Delta\tau_{c,\kappa_1}$ [N m$^2$]", color="tab:red")
        ax.set(xlabel="time [s] (grey: load pulses)",
               ylabel=r"variable $-$ invariable: $\Delta\kappa_{r,1}$ [1/m]")
    fig.suptitle("The impedance claim (ABSM): left the paper's Table 2, right a soft profile "
                 "that is NOT the paper's", fontsize=10)
    return _save(fig, out, "claim_impedance.png")


def fig_configuration_errors(runs: dict[str, SimulationResult], out: Path,
                             name: str = "configuration_errors.png") -> Path:
    """Configuration-space error q - q_r per coordinate, PD in its own column.

    PD in its own column (its error is ~50x the others'), SM and ABSM beside it on their own
    scale.

    Parameters
    ----------
    runs : dict of str to SimulationResult
        Controller label -> run.
    out : Path
        Folder of the figure.
    name : str
        File name.

    Returns
    -------
    Path
        The written file.
    """
    n = next(iter(runs.values())).q.shape[1]
    groups = [[k for k in runs if k == "PD"], [k for k in runs if k != "PD"]]
    groups = [g for g in groups if g]
    fig, axes = plt.subplots(n, len(groups), figsize=(5.2 * len(groups), 1.9 * n + 0.8),
                             sharex=True, squeeze=False)
    for j, group in enumerate(groups):
        for k in range(n):
            ax = axes[k, j]
            for label in group:
                run = runs[label]
                ax.plot(run.t, run.q[:, k] - run.q_r[:, k], color=COLORS.get(label),
                        lw=0.9, label=label)
            chart = run.scenario.model.parametrisation
            ax.set_ylabel(f"{q_label(k, chart)} - ref [{q_unit(k, chart)}]")
        axes[0, j].legend(fontsize=8)
        axes[0, j].set_title(" and ".join(group))
        axes[-1, j].set_xlabel("time [s]")
    pu = next(iter(runs.values())).scenario.uncertainty.level
    fig.suptitle(f"Configuration-space error q - q_r ({pu:.0%} PU)", fontsize=10)
    return _save(fig, out, name)
