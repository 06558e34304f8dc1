"""The paper's scenario in both charts, side by side, for ``reproduce``.

* **Controllers in both charts**: PD, SM and ABSM with configuration-space impedance in the
  paper's chart (kappa, phi) and in the curvature vector (kappa_x, kappa_y), from the same
  robot state (simulation/charts.py maps the start and the set point), plus ABSM with
  task-space impedance in the curvature vector at rho = 0 (its M_c is regular at the straight
  pose, unlike (kappa, phi)'s). The IAE is on each module's curvature |kappa| in both charts
  (``SimulationResult.metrics``), so the numbers compare directly; the ranking
  ABSM < SM < PD is checked per chart.
* **A y-only force at the straight pose**: the robot starts straight at its set point and a
  force along world y pushes the tip. In (kappa, phi) the tip Jacobian's columns there are
  all along x (kappa at phi = 0) or zero (phi), so the generalized load J^T F is zero: the
  paper's model does not see the force, and its robot stays straight. In the curvature vector
  the kappa_y columns take it, and the controller resists a real deflection.

* **Down to the tendons**: every run's step allocates its generalized force to the cables
  (control/allocation.py), so each row carries the peak and RMS cable tension and the time in
  saturation and in rank loss (:data:`EXTRA_COLUMNS`, from analysis/tension_metrics.py). The
  same three controllers then run tendon-driven (``actuation = "tendons"``: the plant feels
  the pull-only, bounded tensions, not the demanded force) in both charts, and the ranking is
  checked again.

Per-run columns beyond the IAE come from ``extra_columns`` (name -> (unit, function of a
SimulationResult)).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from ..layout import ACTUATIONS
from ..layout import TABLE_CONTROLLERS as CONTROLLERS
from ..runtime.loader import load
from ..simulation import SimulationDiverged, load_scenario, simulate
from ..simulation.charts import CHARTS, curvature
from ..simulation.metrics import error_metrics
from .anisotropy import anisotropy_table
from .tension_metrics import TENSION_COLUMNS, tension_metrics


def _tension_column(name: str) -> tuple[str, Callable]:
    return TENSION_COLUMNS[name], lambda run: tension_metrics(run)[name]


def vector_iae(run, reference: np.ndarray | None = None) -> float:
    """IAE [s/m] of the curvature-vector error, summed over the modules.

    The integral of |k_i - k_r,i| with k = kappa (cos phi, sin phi) (both charts alike), k_r
    from ``reference`` (N, 2n) in the run's chart (default: the impedance reference q_r).
    Unlike the report's IAE on |kappa| - |kappa_r|, it sees an error of direction.

    Parameters
    ----------
    run : SimulationResult
        The run, in either chart.
    reference : numpy.ndarray, optional
        Reference configurations in the run's chart, (N, 2n) (default: ``run.q_r``).

    Returns
    -------
    float
        The IAE summed over the modules [s/m].
    """
    def vector(q):  # (N, 2n) in the run's chart -> (kappa_x, kappa_y) per module
        if run.scenario.model.parametrisation == "curvature_vector":
            return np.asarray(q, float)
        out = np.empty_like(q)
        out[:, 0::2] = q[:, 0::2] * np.cos(q[:, 1::2])
        out[:, 1::2] = q[:, 0::2] * np.sin(q[:, 1::2])
        return out

    k, k_r = vector(run.q), vector(run.q_r if reference is None else reference)
    e = np.hypot(k[:, 0::2] - k_r[:, 0::2], k[:, 1::2] - k_r[:, 1::2])
    return float(error_metrics(run.t, e)["sum"]["IAE"])


#: name -> (unit, value of one run): extra columns of the side-by-side table, the vector
#: error's IAE and the tendon allocation's.
EXTRA_COLUMNS: dict[str, tuple[str, Callable]] = {
    "IAE_vector": ("s/m", vector_iae),
    **{name: _tension_column(name)
       for name in ("peak_tension", "rms_tension", "time_saturated", "time_rank_deficient")}}
#: The actuations each chart's controllers run with: the demanded generalized force itself,
#: and the plant driven by the allocated tensions.
#: The y-only pulse: force [N] along world y on the tip of the last module, start, end [s].
Y_PULSE_FORCE = 2.0
Y_PULSE_WINDOW = (0.5, 1.5)
Y_PULSE_DURATION = 3.0

JSON_KEYS: dict[str, str] = {
    "charts": "per chart (kappa_phi, curvature_vector) and controller the IAE vs "
              "q_r [s/m] (and any extra columns), 'ranking_holds' per chart, the "
              "curvature-vector task-space ABSM at rho = 0, and 'y_pulse': the generalized "
              "load each chart sees from a y-only tip force at the straight pose and the "
              "peak tip deflection it causes",
}


def is_paper_in_other_chart(scenario) -> bool:
    """Whether ``scenario`` is the paper's restated in another chart.

    As ``reproduce --parametrisation curvature_vector`` makes it, whatever its duration.

    Parameters
    ----------
    scenario : Scenario
        The scenario to test.

    Returns
    -------
    bool
        True if it is the paper's scenario in a chart other than the paper's.
    """
    paper = load_scenario("paper")
    if scenario.model.parametrisation == paper.model.parametrisation:
        return False
    moved = paper.replace(parametrisation=scenario.model.parametrisation,
                          duration=scenario.run.duration)
    return moved == scenario


def curvature_names(scenario) -> list[str]:
    """Names of the curvatures the metrics sum over.

    kappa_i, or |kappa_i| of the curvature vector.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its chart and number of modules).

    Returns
    -------
    list of str
        One name per module.
    """
    n = scenario.n_modules
    if scenario.model.parametrisation == "curvature_vector":
        return [f"|(kappa_x_{i + 1}, kappa_y_{i + 1})|" for i in range(n)]
    return [f"kappa_{i + 1}" for i in range(n)]


def task_rhos(scenario, rhos: tuple[float, ...]) -> tuple[float, ...]:
    """The rho values of reproduce's task-space study.

    The curvature vector's M_c is regular at the straight pose, so it runs at rho = 0 too.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its chart).
    rhos : tuple of float
        The study's regularisation values rho.

    Returns
    -------
    tuple of float
        ``rhos``, with 0 in front in the curvature vector.
    """
    return (0.0, *rhos) if scenario.model.parametrisation == "curvature_vector" else rhos


def _run(**kw):
    try:
        return simulate(**kw)
    except SimulationDiverged as exc:
        return exc


def _iae(run) -> float | None:
    return None if isinstance(run, SimulationDiverged) else float(
        run.metrics["vs_reference"]["sum"]["IAE"])


def _row(run, extra_columns: dict[str, tuple[str, Callable]]) -> dict:
    row = {"IAE": _iae(run)}
    for name, (_, fn) in extra_columns.items():
        row[name] = None if isinstance(run, SimulationDiverged) else float(fn(run))
    if isinstance(run, SimulationDiverged):
        row["diverged_at"] = run.t
    return row


def chart_comparison(scenario="paper", pu: float = 0.10,
                     extra_columns: dict[str, tuple[str, Callable]] | None = None,
                     **overrides) -> dict:
    """The paper's comparison in both charts from the same robot state.

    Parameters
    ----------
    scenario : str, Path or Scenario
        The base scenario, in the paper's chart or the curvature vector (it is mapped into
        each chart, simulation/charts.py).
    pu : float
        Parametric uncertainty level of every run.
    extra_columns : dict, optional
        name -> (unit, function of a SimulationResult -> float): more columns per run
        (default :data:`EXTRA_COLUMNS`).
    **overrides : dict
        More scenario keys (``duration=2.0``).

    Returns
    -------
    dict
        ``{chart: {controller: {"IAE": ..., <extra>: ...}}, "ranking_holds": {chart: bool},
        "tendons": {chart: {controller: {...}}}, "ranking_holds_tendons": {chart: bool},
        "task_space_rho0": {"IAE": ...}, "y_pulse": y_pulse_study(...),
        "columns": {name: unit}}``; the first two with the demanded force acting on the
        plant, the ``tendons`` ones tendon-driven.
    """
    extra = EXTRA_COLUMNS if extra_columns is None else extra_columns
    base = load_scenario(scenario, **overrides)
    table: dict = {"columns": {"IAE": "s/m", **{k: u for k, (u, _) in extra.items()}}}
    table["tendons"] = {}
    for actuation in ACTUATIONS:
        holds = {}
        for chart in CHARTS:
            sc = base.replace(parametrisation=chart, actuation=actuation)
            rows = {name: _row(_run(scenario=sc, controller=c, pu=pu), extra)
                    for name, c in CONTROLLERS}
            (table if actuation == "torque" else table["tendons"])[chart] = rows
            iae = [rows[n]["IAE"] for n in ("ABSM", "SM", "PD")]
            holds[chart] = None not in iae and iae[0] < iae[1] < iae[2]
        table["ranking_holds" if actuation == "torque" else "ranking_holds_tendons"] = holds
    cv = base.replace(parametrisation="curvature_vector")
    gains = dataclasses.replace(cv.controller.gains, rho=0.0)
    table["task_space_rho0"] = _row(_run(scenario=cv, controller="absm", pu=pu,
                                         impedance_form="task", gains=gains), extra)
    table["y_pulse"] = y_pulse_study(base)
    table["anisotropy"] = anisotropy_table(base.robot)
    return table


def y_pulse_study(scenario="paper", force: float = Y_PULSE_FORCE) -> dict:
    """A y-only tip force at the straight pose in both charts (module doc).

    Parameters
    ----------
    scenario : str, Path or Scenario
        The base scenario (robot, controller gains); its start, set point, forces and
        duration are replaced: straight start at the set point 0, one pulse of ``force`` [N]
        along world y over ``Y_PULSE_WINDOW``, ``Y_PULSE_DURATION`` s, ABSM at 10 % PU.
    force : float
        The pulse along world y [N].

    Returns
    -------
    dict
        Per chart: ``load_at_straight`` (J^T F at q = 0, (2n,), N m^2 | N m),
        ``peak_load`` (largest |tau_e| entry during the run), ``peak_tip_deflection`` [m]
        (largest distance of the tip from its straight position), ``final_tip_deflection``
        [m] and ``peak_kappa`` [1/m]; or ``diverged_at``.
    """
    base = load_scenario(scenario)
    n = base.n_modules
    zeros = tuple([0.0] * (2 * n))
    pulse = [{"start": Y_PULSE_WINDOW[0], "end": Y_PULSE_WINDOW[1], "force": [0.0, force, 0.0]}]
    out = {"force": [0.0, force, 0.0], "window": list(Y_PULSE_WINDOW)}
    for chart in CHARTS:
        sc = base.replace(parametrisation=chart, initial_q=zeros, initial_qd=zeros,
                          set_point=zeros, forces=pulse, duration=Y_PULSE_DURATION)
        model = load(sc.robot, parametrisation=chart)
        jac = model.tip_jacobian(np.zeros(2 * n))[:3]
        entry = {"load_at_straight": [float(v) for v in jac.T @ np.array([0.0, force, 0.0])]}
        run = _run(scenario=sc, controller="absm", pu=0.10)
        if isinstance(run, SimulationDiverged):
            entry["diverged_at"] = run.t
        else:
            straight = model.tip_pose(np.zeros(2 * n))[:3, 3]
            tips = np.array([model.tip_pose(q)[:3, 3] for q in run.q[::10]])
            deflection = np.linalg.norm(tips - straight, axis=1)
            entry.update(peak_load=float(np.abs(run.tau_e).max()),
                         peak_tip_deflection=float(deflection.max()),
                         final_tip_deflection=float(deflection[-1]),
                         peak_kappa=float(curvature(run.q, chart).max()))
        out[chart] = entry
    return out


def _cell(value) -> str:
    return "diverged" if value is None else f"{value:.5g}"


def report_lines(table: dict) -> list[str]:
    """The report's section on the two charts (``chart_comparison``'s result).

    Parameters
    ----------
    table : dict
        The result of :func:`chart_comparison`.

    Returns
    -------
    list of str
        Markdown lines.
    """
    cols = list(table["columns"])
    head = " | ".join(f"{c} [{u}]" for c, u in table["columns"].items())
    lines = ["## The same robot in two charts", "",
             "PD, SM and ABSM at 10 % PU with configuration-space impedance, from the same "
             "robot state in the paper's chart (kappa, phi) and in the curvature vector "
             "(kappa_x, kappa_y) = kappa (cos phi, sin phi) (docs/model.md, 'Two charts'). "
             "The IAE is on each module's curvature |kappa| in both charts, so the numbers "
             "compare directly; it is blind to the direction of the bending, which "
             "IAE_vector (on the curvature-vector error |k - k_r| per module) sees.", "",
             "The tension columns are the allocation's (docs/actuation.md): with actuation "
             "'torque' the plant feels the demanded force and the tensions are what the "
             "cables would have to pull; with 'tendons' the plant feels the pull-only, "
             "bounded tensions.", "",
             f"| controller | chart | actuation | {head} |",
             "|---|---|---|" + "---|" * len(cols)]
    tendons = table.get("tendons", {})
    for name, _ in CONTROLLERS:
        for chart in CHARTS:
            for actuation, rows in (("torque", table[chart]), ("tendons", tendons.get(chart))):
                if rows is None:
                    continue
                lines.append(f"| {name} | {chart} | {actuation} | "
                             + " | ".join(_cell(rows[name].get(c)) for c in cols) + " |")
    task = table["task_space_rho0"]
    lines.append("| ABSM, task space, rho = 0 | curvature_vector | torque | "
                 + " | ".join(_cell(task.get(c)) for c in cols) + " |")
    lines.append("")
    for key, label in (("ranking_holds", "torque"), ("ranking_holds_tendons", "tendons")):
        for chart in CHARTS:
            if chart in table.get(key, {}):
                word = "holds" if table[key][chart] else "does NOT hold"
                lines.append(f"* {chart}, {label}: ABSM < SM < PD in IAE **{word}**.")
    broken = [c for c in CHARTS if not table.get("ranking_holds_tendons", {}).get(c, True)]
    if broken:
        lines.append(
            f"* Why not ({', '.join(broken)}, tendon-driven): near the straight pose, the "
            "set point, the (kappa, phi) cable-length Jacobian loses rank (its phi column is "
            "proportional to kappa; time_rank_deficient), so the phi torques the controllers "
            "demand there need unbounded tensions; the allocation scales them into the "
            "bounds (time_saturated) and the plant no longer receives the force the law "
            "was designed for. The curvature vector has no such pose (its map is constant "
            "and full rank).")
    lines += ["* The task-space impedance runs at rho = 0 in the curvature vector: its "
              "M_c = J^T M_d J is regular at the straight pose (J has full column rank "
              "there), so no regularisation enters the result.", ""]
    yp = table["y_pulse"]
    lines += ["### A y-only tip force at the straight pose", "",
              f"The robot starts straight at its set point; F = (0, {yp['force'][1]:g}, 0) N "
              f"acts on the tip over [{yp['window'][0]:g}, {yp['window'][1]:g}) s, ABSM, "
              "10 % PU.", "",
              "| chart | generalized load J^T F at q = 0 | peak abs(tau_e) | peak tip "
              "deflection [m] | final tip deflection [m] |", "|---|---|---|---|---|"]
    for chart in CHARTS:
        e = yp[chart]
        load = ", ".join(f"{v:.3g}" for v in e["load_at_straight"])
        if "diverged_at" in e:
            lines.append(f"| {chart} | {load} | diverged | diverged | diverged |")
            continue
        lines.append(f"| {chart} | ({load}) | {e['peak_load']:.3g} | "
                     f"{e['peak_tip_deflection']:.3g} | {e['final_tip_deflection']:.3g} |")
    lines += ["", "In (kappa, phi) the tip Jacobian at kappa = 0 has its kappa columns along "
              "x (phi = 0) and its phi columns zero, so J^T F = 0 for a force along y: the "
              "paper's model does not see the load and its robot stays straight. The "
              "curvature vector's kappa_y columns take it, the tip deflects and the "
              "controller and the impedance loop bring it back.", ""]
    lines += anisotropy_lines(table["anisotropy"])
    return lines


def anisotropy_lines(table: dict) -> list[str]:
    """The report's section on which chart is the robot (``anisotropy_table``).

    Parameters
    ----------
    table : dict
        The result of :func:`~msrm_sym.analysis.anisotropy.anisotropy_table`.

    Returns
    -------
    list of str
        Markdown lines.
    """
    lines = ["### Which chart is the robot", "",
             "The Jacobian is not the whole story: the (kappa, phi) model gives each module a "
             "spring 1/2 k_phi phi^2 on its bending-plane angle, which a no-twist PCC module "
             "does not have, so that model is an anisotropic robot. Unactuated, held by its "
             "own potential forces at (kappa, phi) = (1e-3, 0) per module, under a constant "
             "2 N tip force for 0.5 s (largest tip displacement):", "",
             "| chart | force along x [mm] | force along y [mm] | linear modes [Hz] |",
             "|---|---|---|---|"]
    for chart, e in table.items():
        modes = ", ".join(f"{f:.3g}" for f in e["modes_hz"])
        lines.append(f"| {chart} | {e['deflection_x_mm']:.3g} | {e['deflection_y_mm']:.3g} | "
                     f"{modes} |")
    lines += ["", "A real robot feels the y force as it feels the x force. The (kappa, phi) "
              "linearisation also has a mode near sqrt(k_phi / J_phi) / 2 pi that no "
              "isotropic module has, where the curvature vector has equal pairs. **The "
              "(kappa, phi) chart is the paper-faithful one; the curvature-vector chart is "
              "the one for a physical robot** (and the one whose generated step firmware "
              "should run: generated/curvature_vector/).", ""]
    return lines
