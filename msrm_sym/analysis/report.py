"""The report.md of ``reproduce`` (analysis/reproduce.py): its sections, written from the tables
and runs that reproduce computed, and the paper's printed Tables 4-5 it compares them with.

Nothing here runs a simulation: reproduce runs the studies and draws the figures, this module
only writes text (and documents the keys of tables.json, which the report prints).
"""

from __future__ import annotations

import numpy as np

from ..control.gains import Gains
from ..layout import TABLE_CONTROLLERS as CONTROLLERS
from ..simulation import SimulationDiverged, load_scenario
from ..simulation.result import series_columns
from . import charts_report, compliance, convergence, findings, tracking, variants
from .validation.report import summary_lines as validation_summary

#: Tables 4 (10 % PU) and 5 (25 % PU) as printed in the paper (summed curvature error).
PAPER_TABLES = {
    "pu=0.10": {"PD": {"IAE": 0.49214, "ITAE": 1.76307, "ISE": 0.20928},
                "SM": {"IAE": 0.25828, "ITAE": 0.19254, "ISE": 0.13841},
                "ABSM": {"IAE": 0.05097, "ITAE": 0.00231, "ISE": 0.05054}},
    "pu=0.25": {"PD": {"IAE": 0.45367, "ITAE": 1.5532, "ISE": 0.20492},
                "SM": {"IAE": 0.2660, "ITAE": 0.1937, "ISE": 0.12459},
                "ABSM": {"IAE": 0.05091, "ITAE": 0.00234, "ISE": 0.05210}},
}  # fmt: skip


def is_paper_scenario(scenario) -> bool:
    """Whether ``scenario`` is the paper's (data/paper.toml), whatever its duration.

    A shortened paper run is still compared with Tables 4-5.

    Parameters
    ----------
    scenario : Scenario
        The scenario to test.

    Returns
    -------
    bool
        True if it equals the paper's scenario up to its duration.
    """
    paper = load_scenario("paper")
    return scenario.replace(duration=paper.run.duration) == paper


def coordinate_names(n: int, chart: str = "kappa_phi") -> list[str]:
    """The 2n coordinate names of an n-module robot in ``chart``.

    Parameters
    ----------
    n : int
        Number of modules.
    chart : str
        "kappa_phi" or "curvature_vector".

    Returns
    -------
    list of str
        ``kappa_1, phi_1, ...`` or ``kappa_x_1, kappa_y_1, ...``.
    """
    names = ("kappa_x", "kappa_y") if chart == "curvature_vector" else ("kappa", "phi")
    return [f"{c}_{i + 1}" for i in range(n) for c in names]


def describe_forces(scenario) -> str:
    """The scenario's tip force pulses in one line of the report.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its force pulses).

    Returns
    -------
    str
        The line, without a final period.
    """
    if not scenario.forces:
        return "no external force"
    pulses = "; ".join(f"[{p.start:g}, {p.end:g}) s: F = ({', '.join(f'{v:g}' for v in p.force)}"
                       ") N" for p in scenario.forces)
    return f"{len(scenario.forces)} tip force pulse(s) in the world frame: {pulses}"


#: The keys of ``tables.json`` (printed in the report; one place documents them).
TABLES_KEYS: dict[str, str] = {
    "pu=0.10, pu=0.25": "Tables 4-5 at the scenario's period (the firmware rate, 1 kHz "
                        "zero-order hold): controller -> {IAE [s/m], ITAE [s^2/m], ISE "
                        "[s/m^2], RMSE [1/m]}, summed curvature error against q_r",
    "vs_setpoint": "the same against the set point q_0",
    **convergence.JSON_KEYS,
    **variants.JSON_KEYS,
    "observer_K_I_pu=0.10": "Fig. 6: per K_I, rms_error of tau_e_hat - tau_e per coordinate",
    "task_space_absm_pu=0.10": "per rho: vs_reference, vs_setpoint metrics, max_abs_kappa_r",
    **compliance.JSON_KEYS,
    **findings.JSON_KEYS,
    **charts_report.JSON_KEYS,
    **tracking.JSON_KEYS,
}


def _keys_section() -> list[str]:
    return ["## tables.json keys", "", *[f"* `{key}`: {text}" for key, text in
                                         TABLES_KEYS.items()], ""]


def _fmt(x) -> str:
    return "diverged" if x is None else f"{x:.5g}"


def _ratio(a, b) -> str:
    return "-" if a is None or b in (None, 0) else f"{a / b:.3g}"


def _fig10_lines(pulses: list | None) -> list[str]:
    """The 'does not match' bullet of Fig. 10 (findings.vdot_during_pulses), if measured."""
    if not pulses or any(p["max_vdot_exact"] is None for p in pulses):
        return []
    positive = [p for p in pulses if p["max_vdot_exact"] > 0]
    cells = ", ".join(f"{p['start']:g}-{p['end']:g} s: max {p['max_vdot_exact']:.2g} "
                      f"({p['positive_share']:.0%} of its samples > 0)" for p in pulses)
    verdict = ("**does not match**: the exact dV/dt is positive during "
               + ("every load pulse" if len(positive) == len(pulses)
                  else f"{len(positive)} of {len(pulses)} load pulses")
               ) if positive else "matches: dV/dt stays <= 0 in every pulse"
    return [f"* Fig. 10 (the paper: the impedance Lyapunov derivative stays negative) "
            f"{verdict} ({cells}, ABSM, 10 % PU): while a pulse acts the load does work "
            "on the impedance filter and V grows."]


def _fig06_section(errors: dict, chart: str = "kappa_phi", scenario=None) -> list[str]:
    """Report text for Fig. 6: the observer error per K_I and what the t = 0 excursion is;
    the columns are ``chart``'s coordinates, each with its generalized force's unit. A user
    ``scenario`` is described in its own terms (its loads, its start), the paper's by
    default."""
    n = max((len(r["rms_error"]) for r in errors.values() if r["rms_error"]), default=4)
    names = coordinate_names(n // 2, chart)
    prefix = "tau_e_hat_"  # series_columns: "tau_e_hat_kappa_1 [N m^2]", ...
    heads = [c.removeprefix(prefix) for c in series_columns("tau_e_hat", n // 2, chart)]
    loaded = scenario is None or bool(scenario.forces)
    why = ("the loads differ between runs because the load J^T F depends on the configuration "
           "each run follows" if loaded else
           "here every true load is zero: the scenario applies no external force")
    lines = ["## Fig. 6: momentum observer gain K_I", "",
             f"ABSM, 10 % PU. Each estimate is compared with its own run's true load ({why}). "
             "RMS of tau_e_hat - tau_e over the run, per coordinate of the "
             f"{chart} chart (its unit in the column head):", "",
             "| K_I | " + " | ".join(heads) + " |", "|---" * (len(names) + 1) + "|"]
    for key, row in errors.items():
        cells = (["diverged"] * len(names) if row["rms_error"] is None
                 else [f"{v:.3g}" for v in row["rms_error"]])
        lines.append(f"| {key.split('=')[1].strip()} | " + " | ".join(cells) + " |")
    peaks = [r["peak_before_load"] for r in errors.values() if r.get("peak_before_load")]
    where = ""
    if peaks:
        worst = int(np.argmax(np.max(np.abs(np.array(peaks)), axis=0)))
        where = f" (largest on {names[worst]}, in these runs)"
    if scenario is None:  # the paper's scenario
        return [*lines, "", f"The excursion of the estimates right after t = 0{where} is no "
                "load: before the first pulse the true load is zero, and the observer, which "
                "uses the nominal model, estimates tau_e - D. The model mismatch D is non-zero "
                "while the controller drives the robot from its bent initial configuration to "
                "the set point, and vanishes with pu = 0 or a start at the set point "
                "(tests/test_figures.py). A larger K_I follows load steps faster.", ""]
    moving = not np.allclose(scenario.run.initial_q, scenario.run.set_point)
    zero = ("before the first pulse the true load is zero" if loaded else
            "the scenario applies no external force, so the true load is zero throughout")
    start = (" while the controller drives the robot from its initial configuration to the "
             "set point" if moving else "")
    return [*lines, "", f"The excursion of the estimates right after t = 0{where} is no "
            f"load: {zero}, and the observer, which uses the nominal model, estimates "
            f"tau_e - D. The model mismatch D is non-zero{start}, and vanishes with pu = 0. "
            + ("A larger K_I follows load steps faster." if loaded else
               "A larger K_I follows the mismatch faster."), ""]


def _task_space_lines(scenario, rows: dict) -> list[str]:
    """What the task-space study of a user scenario shows, in the scenario's own terms: its
    profile's stiffness, its largest force, the largest kappa_r of the runs."""
    prof = scenario.impedance.resolved_profile
    try:
        k = compliance.stiffness_of(prof, np.linspace(0.0, scenario.run.duration, 201))
    except (AttributeError, TypeError, ValueError):  # a profile outside the parametric family
        k = None
    if k is None:
        stiffness = "the profile's task-space stiffness"
    elif np.ptp(k) <= 1e-12 * max(1.0, abs(float(k.mean()))):
        stiffness = f"A task-space stiffness of {float(k.mean()):.3g} N/m"
    else:
        stiffness = (f"A task-space stiffness of {float(k.min()):.3g} to {float(k.max()):.3g} "
                     f"N/m (mean {float(k.mean()):.3g})")
    forces = [float(np.linalg.norm(p.force)) for p in scenario.forces]
    if not forces:
        load = ("The scenario applies no external force: the reference q_r moves only with the "
                "observer's estimate, which without a load is the model mismatch (the "
                "observer section below).")
    elif k is None:
        load = f"The largest force pulse is {max(forces):.3g} N."
    else:
        load = (f"{stiffness} lets the largest force pulse ({max(forces):.3g} N) move the tip "
                f"by ~{max(forces) / float(k.mean()):.2g} m.")
    peaks = [r["max_abs_kappa_r"] for r in rows.values() if r["max_abs_kappa_r"] is not None]
    bend = (f" The largest |kappa_r| of these runs is {max(peaks):.3g} 1/m." if peaks else "")
    if scenario.model.parametrisation == "curvature_vector":
        chart = ("In the curvature vector J has full column rank at the straight pose, so "
                 "rho = 0 is regular and the first row has no regularisation at all.")
    else:
        straight = np.allclose(np.asarray(scenario.run.set_point, float)[0::2], 0.0)
        chart = ("The phi columns of J vanish at kappa = 0, so without rho M_c is singular at "
                 "a straight pose" + (", such as this scenario's set point." if straight
                                      else "."))
    return [load + bend + " " + chart, ""]


def _user_tables(tables) -> list[str]:
    """The two uncertainty levels of a user scenario: ours only (no paper to compare with)."""
    lines = []
    for level in ("pu=0.10", "pu=0.25"):
        pct = float(level.split("=")[1])
        lines += [f"## {pct:.0%} parametric uncertainty (user scenario)", "",
                  "| controller | IAE | ITAE | ISE | RMSE |", "|---|---|---|---|---|"]
        for name, _ in CONTROLLERS:
            o = tables[level][name]
            lines.append(f"| {name} | {_fmt(o['IAE'])} | {_fmt(o['ITAE'])} | {_fmt(o['ISE'])} "
                         f"| {_fmt(o['RMSE'])} |")
        lines += ["", "| ratio | IAE | ITAE | ISE |", "|---|---|---|---|"]
        for num in ("PD", "SM"):
            o = tables[level]
            lines.append(f"| {num}/ABSM | " + " | ".join(
                _ratio(o[num][m], o["ABSM"][m]) for m in ("IAE", "ITAE", "ISE")) + " |")
        lines.append("")
    return lines


def _describe_profile(scenario) -> str:
    prof = scenario.impedance.resolved_profile
    return getattr(prof, "describe", lambda: str(prof))()


def _user_scenario_section(scenario, ranking: dict, holds: bool) -> list[str]:
    robot = scenario.robot
    order = "; ".join(f"{k}: " + " < ".join(v) for k, v in ranking.items())
    return [
        "## The user scenario", "",
        f"* Robot: {robot.n_modules} module(s), mass at the {robot.mass_location}, l = "
        f"{robot.length:g} m, m = {robot.mass:g} kg, k_psi = {robot.k_psi:g} N m/rad, "
        f"k_phi = {robot.k_phi:g} N m/rad; coordinates "
        f"{', '.join(coordinate_names(robot.n_modules, scenario.model.parametrisation))}.",
        f"* Impedance: {scenario.impedance.form} space, profile {_describe_profile(scenario)}.",
        f"* Loads: {describe_forces(scenario)}.",
        f"* {scenario.run.duration:g} s at a {scenario.run.period:g} s controller period; the "
        "uncertainty level is set by each study (10 % and 25 %).",
        f"* Ranking of the controllers by IAE: {order}"
        f" ({'ABSM < SM < PD' if holds else 'not ABSM < SM < PD'}).",
        "* Nothing here is compared with the paper's Tables 4-5: they belong to the paper's "
        "robot and pulses.", "",
    ]


def constant_curvature_section(validation: dict | None) -> list[str]:
    """The report's section on how good the constant-curvature model is.

    Parameters
    ----------
    validation : dict or None
        A saved ``msrm-sym validate`` result (its validation.json); None: the section says
        how to make one.

    Returns
    -------
    list of str
        Markdown lines, ending with a blank one.
    """
    lines = [
        "## How good is constant curvature", "",
        "Every number above rests on the piecewise-constant-curvature model. "
        "`msrm-sym validate --out DIR` compares it with a Cosserat rod (PyElastica; "
        "`pip install msrm_sym[validation]`): a pure tip moment (PCC exact), tip-force sweeps "
        "in and out of the bending plane, gravity at several base orientations, free "
        "vibration, a force pulse and the first bending frequencies of both charts. "
        "docs/model.md (\"Validation against a Cosserat rod\") states up to which load and "
        "bending angle PCC's tip error stays within 1 %, 5 % and 10 % of the module length.",
        ""]
    if validation is None:
        return [*lines, "Run `msrm-sym validate --out OUT/validation` before `msrm-sym "
                "reproduce --out OUT` and this section summarises it.", ""]
    return [*lines, "The validation saved in this output's validation/ (`msrm-sym validate "
            "--out OUT/validation`):", "", *validation_summary(validation), ""]


def report_text(tables, runs, invariable, elapsed, written, scenario=None,
                studies=None, validation=None) -> str:
    """The text of report.md of a ``reproduce`` (analysis/reproduce.py).

    Parameters
    ----------
    tables : dict
        The tables as written to tables.json (:data:`TABLES_KEYS`).
    runs : dict
        {level: {controller: SimulationResult or SimulationDiverged}}.
    invariable : SimulationResult or SimulationDiverged
        The invariable impedance run.
    elapsed : float
        The seconds the reproduction took [s].
    written : list of str
        The names of the figure files written.
    scenario : Scenario, optional
        The reproduced scenario (default: the paper's).
    studies : dict of str to PeriodConvergence, optional
        For the paper's scenario: level -> the continuous-limit study.
    validation : dict or None, optional
        A saved ``msrm-sym validate`` result (its validation.json), summarised in the
        constant-curvature section; None: the section says how to make one.

    Returns
    -------
    str
        The Markdown text, ending in a newline.
    """
    scenario = load_scenario("paper") if scenario is None else scenario
    paper = is_paper_scenario(scenario)
    title = ("# Reproduction of the paper's results (Sec. 5)" if paper else
             "# The paper's scenario in the curvature-vector chart (kappa_x, kappa_y)"
             if charts_report.is_paper_in_other_chart(scenario) else
             "# The paper's studies on a user scenario")
    lines = [title, "",
             f"Generated by `msrm-sym reproduce` in {elapsed:.1f} s. Errors are the curvature "
             f"errors summed over {', '.join(charts_report.curvature_names(scenario))} "
             "(Eq. 48), against the tracked "
             "reference q_r (the tables below; `tables.json` also holds them against the set "
             "point q_0 under `vs_setpoint`).", ""]
    if charts_report.is_paper_in_other_chart(scenario):
        lines += ["The paper's robot, start (mapped: docs/model.md, 'Two charts'), impedance "
                  "and pulses in the singularity-free chart. Its tables are reported as a user "
                  "scenario's; the paper chart's report (`msrm-sym reproduce`) compares both "
                  "charts side by side ('The same robot in two charts').", ""]
    if not paper:
        lines += _user_tables(tables)
    for level, number in (("pu=0.10", 4), ("pu=0.25", 5)) if paper else ():
        lines += convergence.headline_lines(number, level, studies[level],
                                            PAPER_TABLES[level])
    ranking = {level: [n for n, _ in sorted(
        ((name, tables[level][name]["IAE"]) for name, _ in CONTROLLERS),
        key=lambda kv: float("inf") if kv[1] is None else kv[1])] for level in runs}
    holds = all(r == ["ABSM", "SM", "PD"] for r in ranking.values())
    if paper:
        lines += convergence.convergence_lines(studies)
        lines += variants.report_lines(tables["variants"], PAPER_TABLES)
        if tables.get("compliance"):
            lines += compliance.report_lines(tables["compliance"])
        if "fig09_cables" in tables:
            lines += findings.report_lines(tables)
    else:
        lines += ["## Discretisation: 1 kHz zero-order hold vs a 10 kHz controller", "",
                  "The controller states (observer, adaptation, impedance filter) are updated once "
                  "per period, as firmware does. Against the same loop at 10 kHz (close to the "
                  "continuous-time controller), 10 % PU:", "",
                  "| controller | IAE at 1 kHz | IAE at 10 kHz | relative difference |",
                  "|---|---|---|---|"]
        for name, _ in CONTROLLERS:
            a, b = tables["pu=0.10"][name]["IAE"], tables["period=1e-4"][name]["IAE"]
            rel = "-" if a is None or b is None else f"{(a - b) / b:+.2%}"
            lines.append(f"| {name} | {_fmt(a)} | {_fmt(b)} | {rel} |")
        lines.append("")
    profiles = ("Table 2 profiles" if paper or str(scenario.impedance.profile).startswith("table2")
                else f"the scenario's profile ({_describe_profile(scenario)})")
    lines += ["## Task-space impedance (Eq. 45-47) depends on rho", "",
              f"ABSM, 10 % PU, {profiles} read as task-space matrices (N/m and N m/rad "
              "alike, as the paper's I6 does), M_c = J^T M_d J + rho I etc.:", "",
              "| rho | IAE vs q_r | IAE vs q_0 | max kappa_r [1/m] |", "|---|---|---|---|"]
    for key, row in tables["task_space_absm_pu=0.10"].items():
        kr = "diverged" if row["max_abs_kappa_r"] is None else f"{row['max_abs_kappa_r']:.3g}"
        lines.append(f"| {key.split('=')[1]} | {_fmt(row['vs_reference']['IAE'])} | "
                     f"{_fmt(row['vs_setpoint']['IAE'])} | {kr} |")
    lines.append("")
    if paper or charts_report.is_paper_in_other_chart(scenario):
        lines += ["A task-space stiffness of 30 N/m lets 3.5 N move the tip by ~0.1 m, so the "
                  "reference bends far (kappa_r of several 1/m); "
                  + ("in the curvature vector J has full column rank at the straight pose, so "
                     "rho = 0 is regular and the first row has no regularisation at all."
                     if scenario.model.parametrisation == "curvature_vector" else
                     "the phi columns of J vanish at kappa = 0, so without rho M_c is singular "
                     "at the set point."), ""]
    else:
        lines += _task_space_lines(scenario, tables["task_space_absm_pu=0.10"])
    if "charts" in tables:
        lines += charts_report.report_lines(tables["charts"])
    if "tracking" in tables:
        lines += tracking.report_lines(tables["tracking"])
    lines += _fig06_section(tables["observer_K_I_pu=0.10"], scenario.model.parametrisation,
                            None if paper or charts_report.is_paper_in_other_chart(scenario)
                            else scenario)
    if not paper:
        lines += _user_scenario_section(scenario, ranking, holds)
        lines += ["## Files", "", "* tables.json", *[f"* {name}" for name in written]]
        if isinstance(invariable, SimulationDiverged):
            lines.append(f"\nThe invariable-impedance run diverged: {invariable}")
        return "\n".join(lines) + "\n"
    lines += [
        "## What matches and what does not", "",
        f"* Ranking ABSM < SM < PD in IAE: **{'holds' if holds else 'does NOT hold'}** "
        f"({'; '.join(f'{k}: ' + ' < '.join(v) for k, v in ranking.items())}).",
        "* ABSM's IAE is of the paper's order (~0.05); the metrics barely change from 10 % to "
        "25 % with uniform uncertainty, as in the paper, because the plant is a scaled copy of "
        "the model.",
        "* PD is much worse than in the paper: the printed PD (Eq. 25) has no load "
        "compensation and its gains act in acceleration units, so its torque stiffness is "
        "only about K_P * M ~ 0.05 N m^2 per 1/m; a curvature load of 0.12 (the paper's "
        "'N.m'; N m^2 on a curvature, Fig. 6) then "
        "bends the robot by kappa ~ 2 1/m. The paper does not give its force magnitudes; "
        "with the load compensated (variant pd-load-compensated) PD comes to the paper's "
        "order (see 'Readings as named variants').",
        "* The paper's ABSM ITAE (0.0023) leaves no room for any error after 2 s while its ISE "
        "(~IAE) needs a peak error near 1: Tables 4-5 are not internally consistent "
        "(docs/design.md §5); we print them beside ours and tune nothing to match them.",
        "* A force along y at the straight pose with phi ~ 0 produces almost no generalized "
        "load in (kappa, phi): the phi columns of the tip Jacobian vanish at kappa = 0 "
        "(docs/design.md §5b), so the scenario's pulses all have an x component.",
        "* SM and ABSM compensate the observer estimate r, which with a nominal model "
        "estimates tau_e - D: r and the adaptation Dhat partly cancel the same thing.",
        *_fig10_lines(tables.get("fig10_vdot")),
        "",
        *constant_curvature_section(validation),
        "## Decisions used (docs/design.md §4-5)", "",
        f"* Table 1 gains; Eq. 22: {Gains().check_stability_condition()}.",
        "* Sign convention Mbar qdd + Cbar qd + Nbar + D = tau_c + tau_e; the control adds "
        "+Dhat and subtracts tau_hat_e.",
        "* Adaptation in acceleration units (Dhat_a_dot = -eta s, tau += Mbar Dhat_a); the "
        "paper's torque-unit law diverges (tests/test_simulation.py shows it).",
        "* Momentum observer with the C^T qd term, K_I = 200 (not given in the paper); Fig. 6 "
        "shows K_I = 50, 200, 1000.",
        "* Variable impedance as an admittance outer loop in configuration space, Table 2 "
        "profiles, C_d = Mdot_d + alpha M_d with alpha = 1.",
        "* Controller at 1 kHz with zero-order hold, plant by fixed-step RK4; Tables 4-5 also "
        "give the continuous limit (the period refined until IAE changes < 1 %).",
        "* Uncertainty: uniform scaling of mass, inertias, stiffnesses (and damping) by "
        "1 + PU; the geometry (l, r) is not scaled, so M, C, N scale exactly by 1 + PU.",
        "* Three lateral tip force pulses between 2 s and 8 s chosen so that the curvature "
        "torques peak near 0.12 N m^2 (scenario file msrm_sym/data/paper.toml).",
        "",
        *_keys_section(),
        "## Files", "", "* tables.json", *[f"* {name}" for name in written],
    ]
    if isinstance(invariable, SimulationDiverged):
        lines.append(f"\nThe invariable-impedance run diverged: {invariable}")
    return "\n".join(lines) + "\n"
