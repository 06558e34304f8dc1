"""Figures 5-13 of the paper's results section, and the common views of one run.

Every figure function takes any number of runs (one SimulationResult, a list, or a dict
label -> run; labels default to the controller's name) and builds its panels and labels from
the robot's n (one row per module, kappa_i and phi_i side by side). With ``out=None`` it
returns the matplotlib Figure (the caller shows, saves or closes it); with an output
directory it writes ``<name>.<fmt>`` at ``dpi`` and returns the path.
``ms.plot_result(run, kind)`` draws the common views of a run (:func:`plot_result`).

A figure is titled by its runs and their scenario (:func:`describe_runs`); the paper's
figure number titles it only with ``numbered=True``, which the reproduction passes. Every
figure ends with :func:`~msrm_sym.analysis.drawing.finish_layout` (complete tick labels, no
offset text, no overprinted ticks).
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterable, Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.font_manager import FontProperties  # noqa: E402

from ..simulation.result import COORDINATE_UNITS, SimulationResult  # noqa: E402
from .drawing import finish_layout  # noqa: E402


#: Units of the generalized forces: on a curvature kappa [1/m] N m^2 (their product with
#: kappa_dot is a power), on a bending-plane angle phi [rad] N m.
def tau_unit(k: int, chart: str = "kappa_phi") -> str:
    """TeX unit of generalized-force coordinate k: N m^2 on a curvature, N m on phi.

    q = [kappa_1, phi_1, ...]; in the curvature vector every coordinate is a curvature, so
    N m^2.

    Parameters
    ----------
    k : int
        Index of the coordinate, 0 to 2n - 1.
    chart : str
        "kappa_phi" or "curvature_vector".

    Returns
    -------
    str
        ``"N m$^2$"`` or ``"N m"``.
    """
    return "N m$^2$" if k % 2 == 0 or chart == "curvature_vector" else "N m"


def chart_of(runs: dict) -> str:
    """The chart (parametrisation) of the first of ``runs`` (label -> run).

    Parameters
    ----------
    runs : dict of str to SimulationResult
        Label -> run.

    Returns
    -------
    str
        "kappa_phi" or "curvature_vector".
    """
    return next(iter(runs.values())).scenario.model.parametrisation


COLORS = {"ABSM": "tab:green", "SM": "tab:blue", "PD": "tab:red"}
#: Output formats of the figure files (matplotlib's savefig backends).
FORMATS: tuple[str, ...] = ("png", "pdf", "svg")
DEFAULT_DPI = 110
#: The views of :func:`plot_result` (``ms.plot_result(run, kind)``).
PLOT_KINDS: tuple[str, ...] = ("q", "tip_error", "torques", "loads", "cables")

Runs = SimulationResult | Iterable[SimulationResult] | Mapping[str, SimulationResult]


def as_runs(runs: Runs) -> dict[str, SimulationResult]:
    """Label -> run for one run, a list of runs or a dict (kept as given).

    List labels are the controllers' names, numbered where they repeat.

    Parameters
    ----------
    runs : SimulationResult, iterable of SimulationResult or mapping of str to it
        The runs.

    Returns
    -------
    dict of str to SimulationResult
        Label -> run.

    Raises
    ------
    ValueError
        If there is no run.
    """
    if isinstance(runs, Mapping):
        out = dict(runs)
    else:
        items = [runs] if hasattr(runs, "scenario") else list(runs)
        out = {}
        for run in items:
            label = str(run.scenario.controller.name).upper()
            k = 2
            while label in out:
                label = f"{str(run.scenario.controller.name).upper()} ({k})"
                k += 1
            out[label] = run
    if not out:
        raise ValueError("figures need at least one run")
    return out


def q_label(k: int, chart: str = "kappa_phi") -> str:
    """TeX label of generalized coordinate k.

    kappa_i for even k, phi_i for odd k (module i); in the curvature vector kappa_x,i and
    kappa_y,i.

    Parameters
    ----------
    k : int
        Index of the coordinate, 0 to 2n - 1.
    chart : str
        "kappa_phi" or "curvature_vector".

    Returns
    -------
    str
        The label, in TeX math.
    """
    if chart == "curvature_vector":
        return rf"$\kappa_{{{'x' if k % 2 == 0 else 'y'},{k // 2 + 1}}}$"
    return rf"$\{'kappa' if k % 2 == 0 else 'phi'}_{k // 2 + 1}$"


_q_label = q_label  # the name draw_fig06_estimated_loads uses


def q_unit(k: int, chart: str = "kappa_phi") -> str:
    """Unit of coordinate k: 1/m for a curvature, rad for phi.

    1/m for kappa and both curvature-vector components, rad for phi.

    Parameters
    ----------
    k : int
        Index of the coordinate, 0 to 2n - 1.
    chart : str
        "kappa_phi" or "curvature_vector".

    Returns
    -------
    str
        The unit (:data:`~msrm_sym.simulation.result.COORDINATE_UNITS`).
    """
    return COORDINATE_UNITS["kappa" if k % 2 == 0 or chart == "curvature_vector" else "phi"]


def _save(fig, out: Path, name: str, layout: bool = True, dpi: int = DEFAULT_DPI) -> Path:
    """Write ``fig`` to ``out/name`` and close it; ``layout=False`` keeps the figure's own
    layout (drawn by a function that placed a caption)."""
    path = Path(out) / name
    finish_layout(fig, layout)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _finish(fig: Figure, out, stem: str, fmt: str, dpi: int, layout: bool = True):
    if fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {list(FORMATS)}, got {fmt!r}")
    if isinstance(dpi, bool) or not isinstance(dpi, (int, float)) or not 10 <= dpi <= 2400:
        raise ValueError(f"dpi must be a number in [10, 2400], got {dpi!r}")
    if out is None:
        finish_layout(fig, layout)
        return fig
    return _save(fig, out, f"{stem}.{fmt}", layout, dpi)


def _title(number: int, text: str, numbered: bool, runs: dict | None = None) -> str:
    """``Fig. <number>: <text>`` in the reproduction (``numbered``); a user's run is titled
    by its own runs and scenario instead (:func:`describe_runs`), on a second line."""
    if numbered:
        return f"Fig. {number}: {text}"
    head = f"{text[0].upper()}{text[1:]}"
    return f"{head}\n{describe_runs(runs)}" if runs else head


def describe_runs(runs: dict[str, SimulationResult]) -> str:
    """The runs' labels and controllers, and the scenario they share, in a few words.

    E.g. ``"SM; 3-module robot, 10% parametric uncertainty, no external force"``; the
    scenario part is left out when the runs' scenarios differ in those respects.

    Parameters
    ----------
    runs : dict of str to SimulationResult
        Label -> run.

    Returns
    -------
    str
        One line of text.
    """
    names = []
    for label, run in runs.items():
        controller = str(run.scenario.controller.name).upper()
        same = label == controller or label.startswith(f"{controller} (")
        names.append(label if same else f"{label} ({controller})")
    scenes = {(run.scenario.robot.n_modules, float(run.scenario.uncertainty.level),
               len(run.scenario.forces)) for run in runs.values()}
    text = ", ".join(names)
    if len(scenes) == 1:
        n, pu, pulses = scenes.pop()
        loads = ("no external force" if pulses == 0 else
                 f"{pulses} tip force pulse{'s' if pulses > 1 else ''}")
        text += f"; {n}-module robot, {100 * pu:g}% parametric uncertainty, {loads}"
    return text


def _wrap(text: str, width_in: float, fontsize: float) -> str:
    """``text`` wrapped, line by line, to ``width_in`` inches at ``fontsize`` points."""
    chars = max(20, int(0.92 * width_in * 72.0 / (0.6 * fontsize)))
    return "\n".join(textwrap.fill(line, chars) for line in text.split("\n"))


def _suptitle(fig: Figure, text: str) -> None:
    """The figure's title, wrapped to its width."""
    size = matplotlib.rcParams["figure.titlesize"]
    points = FontProperties(size=size).get_size_in_points()
    fig.suptitle(_wrap(text, fig.get_figwidth(), points))


def _axes_title(ax, text: str) -> None:
    """The title of a figure's only axes, wrapped to the axes' width."""
    size = matplotlib.rcParams["axes.titlesize"]
    points = FontProperties(size=size).get_size_in_points()
    width = ax.get_position().width * ax.figure.get_figwidth()
    ax.set_title(_wrap(text, width, points))


def _module_grid(n: int, height: float = 2.2):
    """n rows (modules) x 2 columns (kappa_i, phi_i), shared time axis."""
    fig, axes = plt.subplots(n, 2, figsize=(9, 1.0 + height * n), sharex=True, squeeze=False)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    return fig, axes


def _n_of(runs: dict) -> int:
    ns = {run.q.shape[1] // 2 for run in runs.values()}
    if len(ns) != 1:
        raise ValueError(f"the runs of one figure must have the same number of modules, got "
                         f"{sorted(ns)}")
    return ns.pop()


def fig05_forces(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
                 numbered: bool = False):
    """Fig. 5: the tip force pulses of each run [N].

    A note instead of flat lines when no run has a force (and no y axis: there is nothing
    to read on it).

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig05_forces.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.set_xlabel("time [s]")
    if not any(run.scenario.forces for run in runs.values()):
        ax.text(0.5, 0.5, "no external force in this scenario", ha="center", va="center",
                transform=ax.transAxes)
        ax.set_xlim(min(run.t[0] for run in runs.values()),
                    max(run.t[-1] for run in runs.values()))
        ax.set_yticks([])
        _axes_title(ax, _title(5, "external force", numbered, runs))
        return _finish(fig, out, "fig05_forces", fmt, dpi)
    styles = ("-", "--", ":", "-.")
    for j, (label, run) in enumerate(runs.items()):
        for k, axis in enumerate("xyz"):
            name = f"$F_{axis}$" + (f" ({label})" if len(runs) > 1 else "")
            ax.plot(run.t, run.force[:, k], styles[j % 4], color=f"C{k}", label=name)
    ax.set_ylabel("tip force [N]")
    _axes_title(ax, _title(5, "external force pulses", numbered, runs))
    ax.legend(fontsize=7)
    return _finish(fig, out, "fig05_forces", fmt, dpi)


def _first_load_time(run: SimulationResult) -> float:
    """Start of the run's first force pulse [s] (the end of the run when it has none)."""
    starts = [pulse.start for pulse in run.scenario.forces]
    return min(starts) if starts else float(run.t[-1])


def draw_fig06_estimated_loads(runs: dict[str, SimulationResult], *,
                               numbered: bool = False) -> Figure:
    """Fig. 6: the momentum observer's estimate of every run against its own load.

    Each run's true load tau_e = J^T F depends on the configuration the run follows, so the
    runs (e.g. K_I = 50, 200, 1000) have different true loads; every estimate is drawn and
    differenced against its own. Top row: true load (dashed) and estimate (solid) per
    coordinate, one colour per run; bottom row: estimation error tau_e_hat - tau_e. Lines
    carry the gid ``"<kind>|<run label>|<coordinate>"`` (kind: true, estimate, error).

    The excursion right after t = 0 is annotated: with no load yet, the observer sees the
    model mismatch D (the plant has the scenario's parametric uncertainty, the controller's
    model is nominal) while the controller drives the robot from its bent initial
    configuration to the set point; the observer estimates tau_e - D, not a load. It vanishes
    with pu = 0 or a start at the set point (tests/test_figures.py checks both). The caption
    says so in the runs' own terms: before the first pulse, or throughout for a scenario
    without forces.

    Parameters
    ----------
    runs : SimulationResult, list or dict of str to SimulationResult
        The runs (a dict: label (legend) to run); series used: t (N,), tau_e and
        tau_e_hat (N, 2n).
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (the caller saves or closes it).
    """
    runs = as_runs(runs)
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
    chart = chart_of(runs)
    for k in range(n):
        unit = tau_unit(k, chart)
        axes[0, k].set(title=_q_label(k, chart), ylabel=f"load [{unit}]")
        axes[1, k].set(xlabel="time [s]", ylabel=f"estimate - true [{unit}]")
    moving = any(not np.allclose(run.scenario.run.initial_q, run.scenario.run.set_point)
                 for run in runs.values())
    if spike is not None and spike[0] > 0:
        _, k, t_peak, value, label = spike
        axes[1, k].annotate(
            "model mismatch D\nwhile moving from\nq(0) to the set\npoint (not a load)"
            if moving else "model mismatch D\n(not a load)",
            xy=(t_peak, value), xytext=(0.3, 0.3 if value > 0 else 0.7),
            textcoords="axes fraction", fontsize=7, arrowprops={"arrowstyle": "->", "lw": 0.8})
    axes[0, 0].legend(fontsize=7)
    _suptitle(fig, _title(6, "estimated external load (momentum observer), each run against "
                             "its own true load", numbered, runs))
    size = 7.0
    caption = _wrap(_fig06_caption(runs, moving), fig.get_figwidth(), size)
    fig.text(0.01, 0.005, caption, fontsize=size, va="bottom")
    lines = caption.count("\n") + 1
    fig.tight_layout(rect=(0, (lines * 1.3 * size / 72.0 + 0.1) / fig.get_figheight(), 1, 1))
    return fig


def _fig06_caption(runs: dict, moving: bool) -> str:
    """Fig. 6's caption: what the estimates show before any load, in the runs' own terms."""
    first = next(iter(runs.values()))
    loaded = any(run.scenario.forces for run in runs.values())
    plant = first.scenario.uncertainty
    mismatch = (f"the model mismatch D (plant {plant.level:.0%} off the nominal model, "
                f"{plant.mode})")
    where = (" while the robot moves from its initial configuration to the set point"
             if moving else "")
    if loaded:
        text = (f"Before the first pulse the true load is 0. The estimates' excursion after "
                f"t = 0 is {mismatch}{where}: the observer estimates tau_e - D. It is absent "
                "with pu = 0" + (" or when the run starts at the set point" if moving else "")
                + ".")
    else:
        text = (f"No external force acts in this scenario: the true load is 0 throughout, and "
                f"the estimate is {mismatch}{where}: the observer estimates tau_e - D = -D. It "
                "scales with the parametric uncertainty and is absent with pu = 0.")
    if len({float(run.scenario.controller.K_I) for run in runs.values()}) > 1:
        text += " A larger K_I follows it faster."
    return text


def fig06_estimated_loads(runs: Runs, out=None, *, fmt: str = "png",
                          dpi: int = DEFAULT_DPI, numbered: bool = False):
    """Fig. 6: the observer's estimates against the true loads.

    Drawn by :func:`draw_fig06_estimated_loads`.

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig06_estimated_loads.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    return _finish(draw_fig06_estimated_loads(runs, numbered=numbered), out,
                   "fig06_estimated_loads", fmt, dpi, layout=False)


def _scale_groups(runs: dict) -> list[list[str]]:
    """PD in its own group (its error is ~50x the others'), SM and ABSM in the other, so
    each is drawn on a scale where it can be read."""
    groups = [[k for k in runs if k == "PD"], [k for k in runs if k != "PD"]]
    return [g for g in groups if g]


def fig07_task_errors(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
                      numbered: bool = False):
    """Fig. 7: tip position error against the tip at the set point [mm], x, y, z.

    PD on its own scale (a column of its own), SM and ABSM on theirs.

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig07_task_errors.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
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
    _suptitle(fig, _title(7, "tip position error in task space (own scale per column)"
                          if len(groups) > 1 else "tip position error in task space",
                          numbered, runs))
    return _finish(fig, out, "fig07_task_errors", fmt, dpi)


def fig08_rmse(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
               numbered: bool = False):
    """Fig. 8: running RMSE of the curvature error against q_r [1/m].

    Eq. 48 up to time t, defined as in the tables (simulation/metrics.py): the sum over the
    n curvatures of each coordinate's RMSE, with the trapezoidal ISE, so its value at the end
    is the tables' RMSE.

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig08_rmse.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
    fig, ax = plt.subplots(figsize=(7, 3.2))
    for label, run in runs.items():
        rmse = running_rmse(run.t, run.curvature_error_vs_reference)
        ax.semilogy(run.t[1:], rmse, color=COLORS.get(label), label=label)
    ax.set(xlabel="time [s]", ylabel="RMSE of curvature error [1/m]")
    _axes_title(ax, _title(8, "running RMSE (Eq. 48)", numbered, runs))
    ax.legend()
    return _finish(fig, out, "fig08_rmse", fmt, dpi)


def running_rmse(t: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Running form of the tables' summed RMSE of the error ``e``.

    sum_k sqrt(ISE_k(t) / (t - t_0)) for t = t_1 .. t_(N-1), (N - 1,), with the trapezoidal
    ISE per column of e (N, k).

    Parameters
    ----------
    t : numpy.ndarray
        Times [s], (N,).
    e : numpy.ndarray
        Errors, (N,) or (N, k).

    Returns
    -------
    numpy.ndarray
        The running summed RMSE at t_1 .. t_(N-1), (N - 1,), in the unit of ``e``.
    """
    e2 = np.asarray(e, float) ** 2
    e2 = e2[:, None] if e2.ndim == 1 else e2
    ise = np.cumsum(0.5 * (e2[1:] + e2[:-1]) * np.diff(t)[:, None], axis=0)
    return np.sum(np.sqrt(ise / (t[1:] - t[0])[:, None]), axis=1)


def fig09_cables(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
                 numbered: bool = False):
    """Fig. 9: cable lengths [mm], one row per module, cables 1-3 of each run.

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig09_cables.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
    n = _n_of(runs)
    fig, axes = plt.subplots(n, 1, figsize=(7, 1.2 + 2.0 * n), sharex=True, squeeze=False)
    styles = ("-", "--", ":", "-.")
    for j, (label, run) in enumerate(runs.items()):
        for i in range(n):
            for c in range(3):
                axes[i, 0].plot(run.t, 1e3 * run.cables[:, i, c], styles[j % 4], color=f"C{c}",
                                label=f"cable {c + 1}" + (f" ({label})" if len(runs) > 1
                                                          else ""))
    for i in range(n):
        axes[i, 0].set(ylabel=f"module {i + 1} [mm]")  # _finish: no "+1.2e2" offset
    axes[0, 0].legend(fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("time [s]")
    _suptitle(fig, _title(9, f"cable lengths ({', '.join(runs)})", numbered) if numbered
              else _title(9, "cable lengths", numbered, runs))
    return _finish(fig, out, "fig09_cables", fmt, dpi)


def fig10_vdot(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
               numbered: bool = False):
    """Fig. 10: the impedance Lyapunov derivative, as printed (Eq. 32) and exact [W].

    V (Eq. 29) is in J: the profile's M_d, C_d, K_d map each coordinate to its generalized
    force (N m^2 on a curvature, N m on phi), so every term of V is a work
    (docs/design.md §5).

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig10_vdot.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
    fig, ax = plt.subplots(figsize=(7, 3.2))
    for label, run in runs.items():
        tag = f" ({label})" if len(runs) > 1 else ""
        ax.plot(run.t, run.vdot_eq32, label="Vdot as printed (Eq. 32)" + tag)
        ax.plot(run.t, run.vdot_exact, "--",
                label="exact dV/dt along the filter (load included)" + tag)
    ax.set(xlabel="time [s]", ylabel="dV/dt [W]")
    _axes_title(ax, _title(10, "impedance Lyapunov derivative", numbered, runs))
    ax.legend(fontsize=7)
    return _finish(fig, out, "fig10_vdot", fmt, dpi)


def fig11_phase(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
                numbered: bool = False):
    """Fig. 11: phase portraits of the tip x error and of kappa_1.

    One row per scale: PD, then SM and ABSM.

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig11_phase.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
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
    _suptitle(fig, _title(11, "phase portraits (own scale per row)", numbered, runs))
    return _finish(fig, out, "fig11_phase", fmt, dpi)


def _per_coordinate(runs: dict, series: str, ylabel, title: str, styles=("-", "--", ":", "-.")):
    """n x 2 panels of one (N, 2n) series of every run (one row per module)."""
    n = _n_of(runs)
    fig, axes = _module_grid(n)
    for j, (label, run) in enumerate(runs.items()):
        values = getattr(run, series)
        for k in range(2 * n):
            axes[k // 2, k % 2].plot(run.t, values[:, k], styles[j % len(styles)], label=label)
    for k in range(2 * n):
        axes[k // 2, k % 2].set(ylabel=ylabel(k))
    axes[0, 0].legend(fontsize=7)
    _suptitle(fig, title)
    return fig


def fig12_torques(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
                  numbered: bool = False):
    """Fig. 12: actuation torque tau_c on every coordinate, one row per module.

    [N m^2 on kappa, N m on phi; N m^2 on both curvature-vector components]; in the paper,
    ABSM with the variable against the invariable impedance.

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig12_torques.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
    chart = chart_of(runs)
    fig = _per_coordinate(runs, "tau_c",
                          lambda k: f"torque on {q_label(k, chart)} [{tau_unit(k, chart)}]",
                          _title(12, "actuation torque", numbered, runs))
    return _finish(fig, out, "fig12_torques", fmt, dpi)


def fig13_torque_stats(runs: Runs, out=None, *, fmt: str = "png", dpi: int = DEFAULT_DPI,
                       numbered: bool = False):
    """Fig. 13: standard deviation and mean of the torque per coordinate and run.

    One panel per coordinate and statistic, each on its own scale (a coordinate's torque can
    be 100x another's), one bar per run in it.

    Parameters
    ----------
    runs : SimulationResult, list of SimulationResult or dict of str to SimulationResult
        The runs (a dict: label to run; list labels are the controllers' names).
    out : str or Path, optional
        Output directory; None returns the Figure instead of writing it.
    fmt : {"png", "pdf", "svg"}
        File format.
    dpi : int
        Resolution of the file [dots per inch], 10 to 2400.
    numbered : bool
        Title by the paper's figure number, as the reproduction does (default: by the
        runs and their scenario, :func:`describe_runs`).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The Figure (``out=None``), or the path of the written ``fig13_torque_stats.<fmt>``.

    Raises
    ------
    ValueError
        For no run, an unknown ``fmt`` or a ``dpi`` out of range.
    """
    runs = as_runs(runs)
    n = _n_of(runs)
    chart = chart_of(runs)
    fig, axes = plt.subplots(2, 2 * n, figsize=(max(5.0, 1.7 * 2 * n), 5.2), squeeze=False)
    x = np.arange(len(runs))
    colors = [f"C{j % 10}" for j in range(len(runs))]
    stats = ((r"standard deviation $S_{\tau_c}$", lambda v: v.std(axis=0)),
             (r"mean $MV_{\tau_c}$", lambda v: v.mean(axis=0)))
    for row, (name, stat) in enumerate(stats):
        values = np.array([stat(run.tau_c) for run in runs.values()])  # (runs, 2n)
        for k in range(2 * n):
            ax = axes[row, k]
            bars = ax.bar(x, values[:, k], width=0.8, color=colors)
            for bar, label in zip(bars, runs):
                bar.set_label(label)
            ax.axhline(0.0, color="k", lw=0.6)
            ax.set_xticks([])
            if row == 0:
                ax.set_title(f"{q_label(k, chart)} [{tau_unit(k, chart)}]")
        axes[row, 0].set_ylabel(name)
    ncol = min(len(runs), 4)
    fig.legend(list(axes[0, 0].patches), list(runs), loc="lower center", ncol=ncol,
               fontsize=8)
    _suptitle(fig, _title(13, "torque statistics (own scale per coordinate)", numbered, runs))
    rows = -(-len(runs) // ncol)  # legend rows below the panels
    fig.tight_layout(rect=(0, (0.12 + 0.2 * rows) / fig.get_figheight(), 1, 1))
    return _finish(fig, out, "fig13_torque_stats", fmt, dpi, layout=False)


def plot_result(run: SimulationResult, kind: str = "q") -> Figure:
    """A common view of one run (``ms.plot_result``), as a matplotlib Figure.

    Parameters
    ----------
    run : SimulationResult
        The run.
    kind : {"q", "tip_error", "torques", "loads", "cables"}
        ``q``: q (solid) and q_r (dashed) against time, one row per module; ``tip_error``:
        the layout of Fig. 7; ``torques``: tau_c (Fig. 12's); ``loads``: true load tau_e and
        the observer's estimate; ``cables``: Fig. 9's. Titled by the run's controller and
        scenario (:func:`describe_runs`), with no paper figure number.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (the caller shows, saves or closes it).

    Raises
    ------
    ValueError
        For an unknown ``kind``.
    """
    if kind not in PLOT_KINDS:
        raise ValueError(f"kind must be one of {list(PLOT_KINDS)}, got {kind!r}")
    if kind == "tip_error":
        return fig07_task_errors(run, numbered=False)
    if kind == "torques":
        return fig12_torques(run, numbered=False)
    if kind == "cables":
        return fig09_cables(run, numbered=False)
    n = run.q.shape[1] // 2
    fig, axes = _module_grid(n)
    pairs = {"q": (("q", "-", "q"), ("q_r", "--", "q_r")),
             "loads": (("tau_e", "--", "true load"), ("tau_e_hat", "-", "estimate"))}[kind]
    for series, style, name in pairs:
        values = getattr(run, series)
        for k in range(2 * n):
            axes[k // 2, k % 2].plot(run.t, values[:, k], style, label=name)
    chart = run.scenario.model.parametrisation
    for k in range(2 * n):
        unit = q_unit(k, chart) if kind == "q" else tau_unit(k, chart)
        axes[k // 2, k % 2].set(ylabel=f"{q_label(k, chart)} [{unit}]")
    axes[0, 0].legend(fontsize=7)
    text = {"q": "configuration q and impedance reference q_r",
            "loads": "external load: true J^T F and observer estimate"}[kind]
    _suptitle(fig, _title(0, text, False, as_runs(run)))
    return _finish(fig, None, "", "png", DEFAULT_DPI)
