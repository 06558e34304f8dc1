"""Figures 5-13 of the paper's results section, drawn from simulation results (matplotlib)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..simulation.result import SimulationResult  # noqa: E402

Q_LABELS = (r"$\kappa_1$", r"$\phi_1$", r"$\kappa_2$", r"$\phi_2$")
Q_UNITS = ("1/m", "rad", "1/m", "rad")
#: Units of the generalized forces: on a curvature kappa [1/m] N m^2 (their product with
#: kappa_dot is a power), on a bending-plane angle phi [rad] N m.
TAU_UNITS = ("N m$^2$", "N m", "N m$^2$", "N m")
COLORS = {"ABSM": "tab:green", "SM": "tab:blue", "PD": "tab:red"}


def _save(fig, out: Path, name: str, layout: bool = True) -> Path:
    """Write ``fig`` to ``out/name`` and close it; ``layout=False`` keeps the figure's own
    layout (drawn by a function that placed a caption)."""
    path = out / name
    if layout:
        fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig05_forces(run: SimulationResult, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 3))
    for k, axis in enumerate("xyz"):
        ax.plot(run.t, run.force[:, k], label=f"$F_{axis}$")
    ax.set(xlabel="time [s]", ylabel="tip force [N]", title="Fig. 5: external force pulses")
    ax.legend()
    return _save(fig, out, "fig05_forces.png")


def _q_label(k: int) -> str:
    """Label of generalized coordinate k: kappa_i for even k, phi_i for odd k (module i)."""
    return rf"$\{'kappa' if k % 2 == 0 else 'phi'}_{k // 2 + 1}$"


def _first_load_time(run: SimulationResult) -> float:
    """Start of the run's first force pulse [s] (the end of the run when it has none)."""
    starts = [pulse.start for pulse in run.scenario.forces]
    return min(starts) if starts else float(run.t[-1])


def draw_fig06_estimated_loads(runs: dict[str, SimulationResult]) -> Figure:
    """Fig. 6: the momentum observer's estimate of every run against that run's own load.

    Each run's true load tau_e = J^T F depends on the configuration the run follows, so the
    runs (e.g. K_I = 50, 200, 1000) have different true loads; every estimate is drawn and
    differenced against its own. Top row: true load (dashed) and estimate (solid) per
    coordinate, one colour per run; bottom row: estimation error tau_e_hat - tau_e. Lines
    carry the gid ``"<kind>|<run label>|<coordinate>"`` (kind: true, estimate, error).

    The excursion right after t = 0 is annotated: with no load yet, the observer sees the
    model mismatch D (the plant has the scenario's parametric uncertainty, the controller's
    model is nominal) while the controller drives the robot from its bent initial
    configuration to the set point; the observer estimates tau_e - D, not a load. It vanishes
    with pu = 0 or a start at the set point (tests/test_figures.py checks both).

    Parameters
    ----------
    runs : dict of str to SimulationResult
        Label (legend) to run; series used: t (N,), tau_e and tau_e_hat (N, 2n).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (the caller saves or closes it).
    """
    first = next(iter(runs.values()))
    n = first.tau_e.shape[1]
    fig, axes = plt.subplots(2, n, figsize=(2.9 * n, 6.2), sharex=True, squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    spike = None  # (|error|, coordinate, t, error, label) of the largest pre-load excursion
    for j, (label, run) in enumerate(runs.items()):
        color = colors[j % len(colors)]
        error = run.tau_e_hat - run.tau_e
        for k in range(n):
            axes[0, k].plot(run.t, run.tau_e[:, k], "--", color=color, lw=1.6,
                            gid=f"true|{label}|{k}", label=f"{label}: true load")
            axes[0, k].plot(run.t, run.tau_e_hat[:, k], color=color, lw=0.9,
                            gid=f"estimate|{label}|{k}", label=f"{label}: estimate")
            axes[1, k].plot(run.t, error[:, k], color=color, lw=0.9, gid=f"error|{label}|{k}",
                            label=label)
        before = run.t < _first_load_time(run)
        if before.any():
            i, k = np.unravel_index(np.argmax(np.abs(error[before])), error[before].shape)
            if spike is None or abs(error[i, k]) > spike[0]:
                spike = (abs(error[i, k]), int(k), float(run.t[i]), float(error[i, k]), label)
    for k in range(n):
        unit = TAU_UNITS[k % len(TAU_UNITS)]
        axes[0, k].set(title=_q_label(k), ylabel=f"load [{unit}]")
        axes[1, k].set(xlabel="time [s]", ylabel=f"estimate - true [{unit}]")
    if spike is not None and spike[0] > 0:
        _, k, t_peak, value, label = spike
        axes[1, k].annotate(
            "model mismatch D\nwhile moving from\nq(0) to the set\npoint (not a load)",
            xy=(t_peak, value), xytext=(0.3, 0.3 if value > 0 else 0.7),
            textcoords="axes fraction", fontsize=7, arrowprops={"arrowstyle": "->", "lw": 0.8})
    axes[0, 0].legend(fontsize=7)
    pu = first.scenario.pu
    fig.suptitle("Fig. 6: estimated external load (momentum observer), each run against "
                 "its own true load")
    fig.text(0.01, 0.005,
             f"Before the first pulse the true load is 0. The estimates' excursion after t = 0 "
             f"is the model mismatch D (plant {pu:.0%} off the nominal model, "
             f"{first.scenario.uncertainty_mode}) while the robot moves from its initial "
             "configuration to the set point:\nthe observer estimates tau_e - D. It is absent "
             "with pu = 0 or when the run starts at the set point; a larger K_I follows it "
             "faster.", fontsize=7, va="bottom")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def fig06_estimated_loads(runs: dict[str, SimulationResult], out: Path) -> Path:
    """Draw Fig. 6 (:func:`draw_fig06_estimated_loads`) into ``out/fig06_estimated_loads.png``."""
    return _save(draw_fig06_estimated_loads(runs), out, "fig06_estimated_loads.png",
                 layout=False)


def _scale_groups(runs: dict) -> list[list[str]]:
    """PD in its own group (its error is ~50x the others'), SM and ABSM in the other, so
    each is drawn on a scale where it can be read (issue 18 item 4)."""
    groups = [[k for k in runs if k == "PD"], [k for k in runs if k != "PD"]]
    return [g for g in groups if g]


def fig07_task_errors(runs: dict[str, SimulationResult], out: Path) -> Path:
    groups = _scale_groups(runs)
    fig, axes = plt.subplots(3, len(groups), figsize=(5 * len(groups), 6), sharex=True,
                             squeeze=False)
    for j, group in enumerate(groups):
        for k in range(3):
            ax = axes[k, j]
            for label in group:
                run = runs[label]
                ax.plot(run.t, 1e3 * run.tip_error[:, k], color=COLORS.get(label), label=label)
            ax.set(ylabel=f"{'xyz'[k]} error [mm]")
        axes[-1, j].set_xlabel("time [s]")
        axes[0, j].legend()
    fig.suptitle("Fig. 7: tip position error in task space (own scale per column)")
    return _save(fig, out, "fig07_task_errors.png")


def fig08_rmse(runs: dict[str, SimulationResult], out: Path) -> Path:
    """Running RMSE of the curvature error against q_r (Eq. 48 up to time t), defined as in
    the tables (analysis/metrics.py): the sum over kappa_1, kappa_2 of each coordinate's
    RMSE, with the trapezoidal ISE, so its value at the end is the tables' RMSE."""
    fig, ax = plt.subplots(figsize=(7, 3.2))
    for label, run in runs.items():
        rmse = running_rmse(run.t, run.curvature_error_vs_reference)
        ax.semilogy(run.t[1:], rmse, color=COLORS.get(label), label=label)
    ax.set(xlabel="time [s]", ylabel="RMSE of curvature error [1/m]",
           title="Fig. 8: running RMSE (Eq. 48)")
    ax.legend()
    return _save(fig, out, "fig08_rmse.png")


def running_rmse(t: np.ndarray, e: np.ndarray) -> np.ndarray:
    """sum_k sqrt(ISE_k(t) / (t - t_0)) for t = t_1 .. t_(N-1), (N - 1,): the running form
    of the tables' summed RMSE (trapezoidal ISE per column of e (N, k))."""
    e2 = np.asarray(e, float) ** 2
    e2 = e2[:, None] if e2.ndim == 1 else e2
    ise = np.cumsum(0.5 * (e2[1:] + e2[:-1]) * np.diff(t)[:, None], axis=0)
    return np.sum(np.sqrt(ise / (t[1:] - t[0])[:, None]), axis=1)


def fig09_cables(run: SimulationResult, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    n = run.cables.shape[1]
    for i in range(n):
        for j in range(3):
            ax.plot(run.t, 1e3 * run.cables[:, i, j], label=f"module {i + 1}, cable {j + 1}")
    ax.set(xlabel="time [s]", ylabel="cable length [mm]", title="Fig. 9: cable lengths (ABSM)")
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, out, "fig09_cables.png")


def fig10_vdot(run: SimulationResult, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(run.t, run.vdot_eq32, label="Vdot as printed (Eq. 32)")
    ax.plot(run.t, run.vdot_exact, "--", label="exact dV/dt along the filter (load included)")
    ax.set(xlabel="time [s]", ylabel="Vdot [J/s equiv.]",
           title="Fig. 10: impedance Lyapunov derivative (ABSM, variable impedance)")
    ax.legend()
    return _save(fig, out, "fig10_vdot.png")


def fig11_phase(runs: dict[str, SimulationResult], out: Path) -> Path:
    groups = _scale_groups(runs)  # one row per scale: PD, then SM and ABSM
    fig, axes = plt.subplots(len(groups), 2, figsize=(9, 3.6 * len(groups)), squeeze=False)
    for i, group in enumerate(groups):
        ax_a, ax_b = axes[i]
        for label in group:
            run = runs[label]
            vel = np.gradient(run.tip_error[:, 0], run.t)
            ax_a.plot(1e3 * run.tip_error[:, 0], 1e3 * vel, color=COLORS.get(label),
                      label=label)
            ax_b.plot(run.q[:, 0], run.qd[:, 0], color=COLORS.get(label), label=label)
        ax_a.set(xlabel="tip x error [mm]", ylabel="tip x error rate [mm/s]",
                 title=f"(a) task space: {', '.join(group)}")
        ax_b.set(xlabel=r"$\kappa_1$ [1/m]", ylabel=r"$\dot\kappa_1$ [1/(m s)]",
                 title=f"(b) configuration space: {', '.join(group)}")
        ax_a.legend()
    fig.suptitle("Fig. 11: phase portraits (own scale per row)")
    return _save(fig, out, "fig11_phase.png")


def fig12_torques(variable: SimulationResult, invariable: SimulationResult, out: Path):
    fig, axes = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True)
    for k, ax in enumerate(axes.flat):
        ax.plot(variable.t, variable.tau_c[:, k], label="variable impedance")
        ax.plot(invariable.t, invariable.tau_c[:, k], "--", label="invariable impedance")
        ax.set(ylabel=f"torque on {Q_LABELS[k]} [{TAU_UNITS[k]}]")
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Fig. 12: actuation torque (ABSM)")
    return _save(fig, out, "fig12_torques.png")


def fig13_torque_stats(variable: SimulationResult, invariable: SimulationResult, out: Path):
    fig, (ax_s, ax_m) = plt.subplots(1, 2, figsize=(9, 3.5))
    x = np.arange(variable.tau_c.shape[1])
    for offset, (label, run) in zip((-0.2, 0.2), (("variable", variable),
                                                  ("invariable", invariable))):
        ax_s.bar(x + offset, run.tau_c.std(axis=0), width=0.4, label=label)
        ax_m.bar(x + offset, run.tau_c.mean(axis=0), width=0.4, label=label)
    for ax, title in ((ax_s, r"standard deviation $S_{\tau_c}$"), (ax_m, r"mean $MV_{\tau_c}$")):
        ax.set_xticks(x, Q_LABELS)
        ax.set(ylabel=r"generalized force [N m$^2$ on $\kappa$, N m on $\phi$]", title=title)
        ax.legend()
    fig.suptitle("Fig. 13: torque statistics, variable vs invariable impedance")
    return _save(fig, out, "fig13_torque_stats.png")
