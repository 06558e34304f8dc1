"""Set-point steps and trajectory tracking beyond the paper's 0.02 1/m task, for ``reproduce``.

* **Step study** (:func:`step_study`): from a bent pose, a step of the set point of each
  module's curvature by ``size`` (0.1 to 3 1/m) along the paper's direction, in both charts,
  torque- and tendon-driven, with the paper's literal law or the ``robust`` preset and with
  uniform or prioritised allocation (a torque-driven run allocates nothing, so it has one
  allocation column). Per run: the convergence time (from the step until |q - q*| stays
  below :data:`TOLERANCE`; None when it never does), the final error, the peak cable tension
  of the step's allocation and, for a run that diverged, when. No perfect model: PU 0.10.
* **Circle** (:func:`circle_study`): the shipped ``circle`` scenario (curvature-vector chart,
  tendons, ``robust`` preset, a circle of both modules' curvature vectors fed forward through
  the impedance filter): tip RMS error against the model's tip at q*(t), IAE against q*(t)
  and the peak tension; the same run torque-driven beside it.

The steps are those of docs/design.md §4 (Beyond the paper's task): the curvature vector
(1, -0.5) per module plus ``size`` along (2, -1)/sqrt(5), and in (kappa, phi) the same robot
state, kappa from 1.118 to 1.118 + size at phi = -0.464 rad.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..layout import CHARTS
from ..simulation import SimulationDiverged, load_scenario, simulate
from ..simulation.presets import preset
from .charts_report import vector_iae
from .drawing import DRAWING, subplots
from .tension_metrics import tension_metrics

#: Step sizes [1/m] of the study (per module, the norm of the curvature-vector change).
STEP_SIZES: tuple[float, ...] = (0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 2.24, 2.5, 3.0)
#: Converged: |q - q*| (all coordinates) below this for the rest of the run.
TOLERANCE = 1e-2
#: Length of one step run [s] and the uncertainty of its plant.
STEP_DURATION = 3.0
STEP_PU = 0.10
#: The start of every step: the curvature vector (1, -0.5) of each module [1/m].
STEP_START = (1.0, -0.5)
#: (law, allocation) -> scenario keys on top of the paper scenario.
CONFIGURATIONS: dict[tuple[str, str], dict] = {
    ("paper", "uniform"): {},
    ("paper", "prioritised"): {"actuators.prioritised": 1},
    ("robust", "uniform"): {**preset("robust"), "actuators.prioritised": 0},
    ("robust", "prioritised"): preset("robust"),
}
JSON_KEYS: dict[str, str] = {
    "tracking": "set-point steps of 0.1 to 3 1/m in both charts, torque and tendons, the "
                "literal law and the robust preset, uniform and prioritised allocation: "
                "convergence time [s] (None: not within |q - q*| < 1e-2), final error, "
                "peak tension [N], diverged_at [s]; and the circle-tracking scenario: tip "
                "RMS error [mm], IAE vs q*(t) [s/m], peak tension [N]",
}


def step_points(size: float, chart: str, n_modules: int = 2) -> tuple[list, list]:
    """(start, set point) of a step of ``size`` [1/m] per module in ``chart``.

    Parameters
    ----------
    size : float
        Step of each module's curvature [1/m] (the norm of the curvature-vector change).
    chart : str
        "kappa_phi" or "curvature_vector".
    n_modules : int
        Number of modules n.

    Returns
    -------
    tuple of list
        The start and the set point, (2n,) each, in ``chart``.
    """
    kx, ky = STEP_START
    norm = math.hypot(kx, ky)
    ux, uy = kx / norm, ky / norm
    if chart == "curvature_vector":
        start, end = [kx, ky], [kx + size * ux, ky + size * uy]
    else:
        phi = math.atan2(ky, kx)
        start, end = [norm, phi], [norm + size, phi]
    return start * n_modules, end * n_modules


def _convergence(run, target: np.ndarray) -> tuple[float | None, float]:
    error = np.abs(run.q - target).max(axis=1)
    outside = np.nonzero(error >= TOLERANCE)[0]
    if outside.size == 0:
        return 0.0, float(error[-1])
    last = outside[-1]
    if last == error.size - 1:
        return None, float(error[-1])
    return float(run.t[last + 1]), float(error[-1])


def _step_run(size: float, chart: str, actuation: str, keys: dict, duration: float) -> dict:
    start, end = step_points(size, chart)
    try:
        run = simulate("paper", duration=duration, pu=STEP_PU, forces=[],
                       **{"model.parametrisation": chart, "run.initial_q": start,
                          "run.set_point": end, "run.actuation": actuation}, **keys)
    except SimulationDiverged as exc:
        return {"converged_s": None, "final_error": None, "peak_tension": None,
                "diverged_at": float(exc.t)}
    converged, final = _convergence(run, np.asarray(end))
    return {"converged_s": converged, "final_error": final,
            "peak_tension": tension_metrics(run)["peak_tension"], "diverged_at": None}


def case_name(chart: str, actuation: str, law: str, allocation: str) -> str:
    """The key of one configuration of the step study.

    Parameters
    ----------
    chart : str
        "kappa_phi" or "curvature_vector".
    actuation : str
        "torque" or "tendons".
    law : str
        "paper" or "robust".
    allocation : str
        "uniform" or "prioritised" (part of the key for ``actuation="tendons"`` only).

    Returns
    -------
    str
        ``"<chart>/<actuation>/<law>"``, with ``"/<allocation>"`` for tendons.
    """
    return f"{chart}/{actuation}/{law}" + (f"/{allocation}" if actuation == "tendons" else "")


def step_study(sizes: tuple[float, ...] = STEP_SIZES, progress=None,
               duration: float = STEP_DURATION) -> dict:
    """Every step of ``sizes`` in every configuration of the step study (module doc).

    Parameters
    ----------
    sizes : tuple of float
        Step sizes [1/m].
    progress : tqdm.tqdm, optional
        A progress bar advanced per run.
    duration : float
        Length of each run [s].

    Returns
    -------
    dict
        Case name (:func:`case_name`) -> size (text) -> the run's row (``converged_s``,
        ``final_error``, ``peak_tension``, ``diverged_at``).
    """
    out: dict = {}
    for chart in CHARTS:
        for actuation in ("torque", "tendons"):
            for (law, allocation), keys in CONFIGURATIONS.items():
                if actuation == "torque" and allocation == "prioritised":
                    continue  # a torque-driven plant never feels the allocation
                rows = {}
                for size in sizes:
                    rows[f"{size:g}"] = _step_run(size, chart, actuation, keys, duration)
                    if progress is not None:
                        progress.update()
                out[case_name(chart, actuation, law, allocation)] = rows
    return out


def n_step_runs(sizes: tuple[float, ...] = STEP_SIZES) -> int:
    """Runs of :func:`step_study`.

    Parameters
    ----------
    sizes : tuple of float
        Step sizes [1/m].

    Returns
    -------
    int
        The number of runs.
    """
    return len(CHARTS) * 3 * 2 * len(sizes)


def circle_row(run) -> dict:
    """The circle study's numbers of one run.

    Tip RMS and largest error [mm] against the model's tip at q*(t), IAE vs q*(t) on
    |kappa| and on the curvature vector [s/m] (charts_report.vector_iae), peak tension [N].

    Parameters
    ----------
    run : SimulationResult
        A run of the ``circle`` scenario.

    Returns
    -------
    dict
        ``tip_rms_mm``, ``tip_max_mm``, ``IAE_vs_trajectory``, ``IAE_vector_vs_trajectory``
        and ``peak_tension``.
    """
    tip = np.linalg.norm(run.tip_error, axis=1)
    return {"tip_rms_mm": float(1e3 * np.sqrt(np.mean(tip**2))),
            "tip_max_mm": float(1e3 * tip.max()),
            "IAE_vs_trajectory": float(run.metrics["vs_setpoint"]["sum"]["IAE"]),
            "IAE_vector_vs_trajectory": vector_iae(run, run.set_point_series),
            "peak_tension": tension_metrics(run)["peak_tension"]}


def circle_study(duration: float | None = None) -> tuple[dict, object]:
    """The ``circle`` scenario tendon-driven (as shipped) and torque-driven.

    Parameters
    ----------
    duration : float, optional
        Length of the runs [s] (None: the scenario's).

    Returns
    -------
    tuple
        (actuation -> :func:`circle_row` or ``{"diverged_at": t}``, the tendon-driven run
        or None where it diverged, for :func:`draw`).
    """
    out, shipped = {}, None
    keys = {} if duration is None else {"duration": duration}
    for actuation in ("tendons", "torque"):
        try:
            run = simulate("circle", **{"run.actuation": actuation}, **keys)
        except SimulationDiverged as exc:
            out[actuation] = {"diverged_at": float(exc.t)}
            continue
        out[actuation] = circle_row(run)
        if actuation == "tendons":
            shipped = run
    return out, shipped


def tracking_study(progress=None, longest: float | None = None) -> tuple[dict, object]:
    """The step study and the circle study, for ``reproduce``.

    Parameters
    ----------
    progress : tqdm.tqdm, optional
        A progress bar advanced per step run.
    longest : float, optional
        Shortens the runs to at most that [s] (a shortened paper scenario).

    Returns
    -------
    tuple
        (``{"steps": step_study(), "circle": ..., "tolerance": TOLERANCE, ...}``, the
        tendon-driven circle run or None, which :func:`draw` draws).
    """
    duration = STEP_DURATION if longest is None else min(STEP_DURATION, longest)
    circle = None if longest is None else min(load_scenario("circle").run.duration, longest)
    rows, run = circle_study(circle)
    return {"steps": step_study(progress=progress, duration=duration), "circle": rows,
            "tolerance": TOLERANCE, "duration": duration, "pu": STEP_PU}, run


# --------------------------------------------------------------------------- report
def _cell(row: dict) -> str:
    if row["diverged_at"] is not None:
        return f"div. {row['diverged_at']:.2f} s"
    if row["converged_s"] is None:
        return f"no ({row['final_error']:.2g})"
    return f"{row['converged_s']:.2f} s"


def report_lines(table: dict) -> list[str]:
    """The report section of :func:`tracking_study`'s table.

    Parameters
    ----------
    table : dict
        The first item of :func:`tracking_study`'s result.

    Returns
    -------
    list of str
        Markdown lines.
    """
    steps, circle = table["steps"], table["circle"]
    sizes = list(next(iter(steps.values())))
    lines = ["## Set-point steps and tracking beyond the paper's task", "",
             f"From the curvature vector {STEP_START} 1/m of each module, the set point steps "
             f"by the size in the header along the same direction (PU {table['pu']:g}, "
             f"{table['duration']:g} s, no load). A cell is the time from the step until "
             f"|q - q*| stays below {table['tolerance']:g}; 'no (e)' did not converge in the "
             "run (final error e), 'div.' diverged. 'paper' is the literal law, 'robust' the "
             "preset (docs/design.md §4).", "",
             "| configuration | " + " | ".join(f"{s} 1/m" for s in sizes) + " |",
             "|---|" + "---|" * len(sizes)]
    for name, rows in steps.items():
        lines.append(f"| {name} | " + " | ".join(_cell(rows[s]) for s in sizes) + " |")
    robust_kp = steps.get("kappa_phi/tendons/robust/prioritised", {})
    failed = [s for s, row in robust_kp.items() if row["converged_s"] is None]
    robust_cv = steps.get("curvature_vector/tendons/robust/prioritised", {})
    cv_ok = all(row["converged_s"] is not None for row in robust_cv.values())
    if failed:
        lines += ["", f"Tendon-driven in (kappa, phi), the robust preset does not converge on "
                  f"the steps of {', '.join(failed)} 1/m: holding phi = -0.46 rad against the "
                  "chart's k_phi spring takes about k_phi |phi| = 0.46 N m of bending-plane "
                  "force, which the cables produce only through a lever that grows with "
                  "kappa, so at the smaller curvatures they saturate at T_max and the module "
                  "collapses; the larger steps end at a curvature where they can hold it. A "
                  "no-twist module has no such spring (docs/model.md, the chart that is the "
                  "robot)" + ("; in the curvature vector every step converges." if cv_ok
                              else ".")]
    lines += ["", "Peak cable tension [N] of the tendon-driven steps (T_max = 60 N; '-': "
              "diverged):", "",
              "| configuration | " + " | ".join(f"{s} 1/m" for s in sizes) + " |",
              "|---|" + "---|" * len(sizes)]
    for name, rows in steps.items():
        if "/tendons/" in name:
            lines.append(f"| {name} | " + " | ".join(
                "-" if rows[s]["peak_tension"] is None else f"{rows[s]['peak_tension']:.1f}"
                for s in sizes) + " |")
    lines += ["", "Circle tracking (the shipped `circle` scenario: curvature-vector chart, "
              "robust preset, both modules' curvature vectors on a circle fed forward "
              "through the impedance filter):", "",
              "| actuation | tip RMS error [mm] | tip max error [mm] | IAE vs q*(t) [s/m] | "
              "IAE_vector vs q*(t) [s/m] | peak tension [N] |", "|---|---|---|---|---|---|"]
    for actuation, row in circle.items():
        if "diverged_at" in row:
            lines.append(f"| {actuation} | diverged at {row['diverged_at']:.2f} s | | | | |")
            continue
        lines.append(f"| {actuation} | {row['tip_rms_mm']:.3f} | {row['tip_max_mm']:.3f} | "
                     f"{row['IAE_vs_trajectory']:.4g} | {row['IAE_vector_vs_trajectory']:.4g} | "
                     f"{row['peak_tension']:.1f} |")
    return [*lines, ""]


def draw_steps(table: dict, path, dpi: int = 120) -> None:
    """Draw convergence time against step size, one panel per chart, into ``path``.

    One line per configuration; a cross at the top marks a step that did not converge or
    diverged.

    Parameters
    ----------
    table : dict
        The first item of :func:`tracking_study`'s result.
    path : str or Path
        The file written.
    dpi : int
        Resolution [dots per inch].
    """
    steps = table["steps"]
    with DRAWING:
        fig, axes = subplots(1, len(CHARTS), figsize=(11, 4.2), sharey=True)
        ceiling = table["duration"]
        for ax, chart in zip(axes, CHARTS):
            for name, rows in steps.items():
                if not name.startswith(chart + "/"):
                    continue
                sizes = np.array([float(s) for s in rows])
                times = np.array([ceiling if r["converged_s"] is None else r["converged_s"]
                                  for r in rows.values()])
                failed = np.array([r["converged_s"] is None for r in rows.values()])
                label = name.split("/", 1)[1]
                line, = ax.plot(sizes, times, marker="o", ms=3, lw=1.2, label=label)
                ax.plot(sizes[failed], times[failed], "x", color=line.get_color(), ms=8)
            ax.set_title(chart.replace("_", " "))
            ax.set_xlabel("step size [1/m]")
            ax.axhline(ceiling, color="k", lw=0.6, ls=":")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel(f"time to |q - q*| < {table['tolerance']:g} [s] (x: never)")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
        fig.suptitle("Set-point steps: literal law vs robust preset, torque vs tendons "
                     "(coinciding lines: the same runs)")
        fig.tight_layout(rect=(0, 0.12, 1, 1))
        fig.savefig(path, dpi=dpi)


def draw_circle(run, path, dpi: int = 120) -> None:
    """Draw the circle run's tip path (x, y) and tip error into ``path``.

    The tip path against the model's tip at q*(t), and the tip error |tip - tip(q*)| over
    time.

    Parameters
    ----------
    run : SimulationResult
        A run of the ``circle`` scenario.
    path : str or Path
        The file written.
    dpi : int
        Resolution [dots per inch].
    """
    desired = run.model.tip_pose(run.set_point_series)[:, :3, 3]
    actual = run.model.tip_pose(run.q, params=run.plant_params)[:, :3, 3]
    with DRAWING:
        fig, (ax, err) = subplots(1, 2, figsize=(10, 4.6))
        ax.plot(1e3 * desired[:, 0], 1e3 * desired[:, 1], "k--", lw=1, label="tip at q*(t)")
        ax.plot(1e3 * actual[:, 0], 1e3 * actual[:, 1], lw=1.2, alpha=0.8, label="robot tip")
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.legend(fontsize=8)
        ax.set_title(f"Circle tracking ({run.scenario.run.actuation})")
        err.plot(run.t, 1e3 * np.linalg.norm(run.tip_error, axis=1), lw=1)
        err.set_xlabel("t [s]")
        err.set_ylabel("|tip - tip at q*(t)| [mm]")
        err.grid(alpha=0.3)
        err.set_title("Tip error")
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)


def draw(out: Path, table: dict, circle_run=None, fmt: str = "png",
         dpi: int = 120) -> list[str]:
    """Write the step figure and, given its run, the circle's tip path into ``out``.

    Parameters
    ----------
    out : Path
        Output directory.
    table : dict
        The first item of :func:`tracking_study`'s result.
    circle_run : SimulationResult, optional
        The tendon-driven circle run (:func:`tracking_study`'s second item).
    fmt : str
        File format ("png", "pdf", "svg").
    dpi : int
        Resolution [dots per inch].

    Returns
    -------
    list of str
        The file names written.
    """
    written = [f"tracking_steps.{fmt}"]
    draw_steps(table, out / written[0], dpi)
    if circle_run is not None:
        written.append(f"tracking_circle.{fmt}")
        draw_circle(circle_run, out / written[1], dpi)
    return written
