"""Reproduce the paper's results section: Tables 4-5, Figures 5-13 and a report.

``reproduce(out)`` runs PD, SM and ABSM at 10 % and 25 % parametric uncertainty with variable
impedance, the invariable impedance case (Figs. 12-13) and a K_I sweep (Fig. 6), and writes
``tables.json``, ``report.md`` and ``fig05_forces.png`` ... ``fig13_torque_stats.png``.

Any scenario works: the figures and the report name the 2n coordinates of its robot, and a
scenario other than the paper's (``is_paper_scenario``) is reported as a user scenario: its
own forces are described and nothing is compared with the paper's Tables 4-5.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from ..control.gains import Gains
from ..control.profiles import get_profile
from ..simulation import SimulationDiverged, load_scenario, simulate
from ..simulation.charts import curvature
from . import charts_report, compliance, convergence, figures, figures_claims, findings, variants

#: Tables 4 (10 % PU) and 5 (25 % PU) as printed in the paper (summed curvature error).
PAPER_TABLES = {
    "pu=0.10": {"PD": {"IAE": 0.49214, "ITAE": 1.76307, "ISE": 0.20928},
                "SM": {"IAE": 0.25828, "ITAE": 0.19254, "ISE": 0.13841},
                "ABSM": {"IAE": 0.05097, "ITAE": 0.00231, "ISE": 0.05054}},
    "pu=0.25": {"PD": {"IAE": 0.45367, "ITAE": 1.5532, "ISE": 0.20492},
                "SM": {"IAE": 0.2660, "ITAE": 0.1937, "ISE": 0.12459},
                "ABSM": {"IAE": 0.05091, "ITAE": 0.00234, "ISE": 0.05210}},
}  # fmt: skip
CONTROLLERS = (("PD", "pd"), ("SM", "sm"), ("ABSM", "absm"))
METRICS = ("IAE", "ITAE", "ISE", "RMSE")
K_I_SWEEP = (50.0, 200.0, 1000.0)
TASK_RHOS = (1e-5, 1e-4, 1e-3, 1e-2)
#: Scenario keys that every run of ``reproduce`` sets itself (Tables 4-5: each controller at
#: 10 % and 25 %); an override of them would be replaced silently, so it is refused.
SETS_ITSELF = {"controller": "PD, SM and ABSM", "pu": "10 % and 25 %"}


#: Runs of one reproduce: 2 levels x 3 controllers, invariable, K_I sweep, 10 kHz, rho.
N_RUNS = 2 * len(CONTROLLERS) + 1 + len(K_I_SWEEP) + len(CONTROLLERS) + len(TASK_RHOS)
#: The 10 kHz runs are a user scenario's; the paper's scenario has the continuous-limit,
#: variant and claim studies instead (not counted: their number depends on convergence).
N_FINE_RUNS = len(CONTROLLERS)


def _run(progress=None, **kw):
    try:
        return simulate(**kw)
    except SimulationDiverged as exc:
        return exc
    finally:
        if progress is not None:
            progress.update()


def is_paper_scenario(scenario) -> bool:
    """Whether ``scenario`` is the paper's (msrm_sym/data/paper.toml), whatever its duration
    (a shortened paper run is still compared with Tables 4-5)."""
    paper = load_scenario("paper")
    return dataclasses.replace(scenario, duration=paper.duration) == paper


def _coordinates(n: int, chart: str = "kappa_phi") -> list[str]:
    names = ("kappa_x", "kappa_y") if chart == "curvature_vector" else ("kappa", "phi")
    return [f"{c}_{i + 1}" for i in range(n) for c in names]


def _describe_forces(scenario) -> str:
    if not scenario.forces:
        return "no external force"
    pulses = "; ".join(f"[{p.start:g}, {p.end:g}) s: F = ({', '.join(f'{v:g}' for v in p.force)}"
                       ") N" for p in scenario.forces)
    return f"{len(scenario.forces)} tip force pulse(s) in the world frame: {pulses}"


def _metrics(run, key):
    if isinstance(run, SimulationDiverged):
        return {m: None for m in METRICS} | {"diverged_at": run.t}
    return {m: run.metrics[key]["sum"][m] for m in METRICS}


def _observer_error(run) -> dict:
    """RMS over the run of each run's observer estimate against its own true load (Fig. 6),
    per coordinate [N m]; None for a diverged run."""
    if isinstance(run, SimulationDiverged):
        return {"rms_error": None, "diverged_at": run.t}
    error = run.tau_e_hat - run.tau_e
    first_load = min((p.start for p in run.scenario.forces), default=float(run.t[-1]))
    before = run.t < first_load
    early = np.abs(error[before]).max(axis=0) if before.any() else np.zeros(error.shape[1])
    return {"rms_error": [float(v) for v in np.sqrt(np.mean(error**2, axis=0))],
            "peak_before_load": [float(v) for v in early]}


def reproduce(out: str | Path, scenario="paper", *, fmt: str = "png",
              dpi: int = figures.DEFAULT_DPI, progress: bool = True, **overrides) -> dict:
    """Run the paper's comparisons and write tables, figures and the report into ``out``.

    Parameters
    ----------
    out : str or Path
        Output directory (created).
    scenario : str, Path or Scenario
        The base scenario (``"paper"``, a TOML file, a Scenario), any number of modules.
    fmt : {"png", "pdf", "svg"}
        Format of the figure files.
    dpi : int
        Resolution of the figure files.
    progress : bool
        A tqdm progress bar on stderr (shown on a terminal only).
    **overrides : dict
        Scenario keys but ``SETS_ITSELF``: they change the base scenario that every study
        then varies (K_I for Fig. 6, the period, the profile, the impedance form).

    Returns
    -------
    dict
        The tables (also written to ``tables.json``).
    """
    from tqdm.auto import tqdm

    if fmt not in figures.FORMATS:
        raise ValueError(f"fmt must be one of {list(figures.FORMATS)}, got {fmt!r}")
    refused = sorted(set(overrides) & set(SETS_ITSELF))
    if refused:
        raise ValueError(f"reproduce sets {', '.join(refused)} itself "
                         f"({'; '.join(SETS_ITSELF[k] for k in refused)}); leave them out")
    # Applied once, so that a study's own value (K_I = 50, period = 1e-4) replaces the
    # override instead of clashing with it as a second keyword argument.
    scenario, overrides = load_scenario(scenario, **overrides), {}
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    paper = is_paper_scenario(scenario)
    rhos = charts_report.task_rhos(scenario, TASK_RHOS)
    bar = tqdm(total=N_RUNS + 1 - (N_FINE_RUNS if paper else 0) + len(rhos) - len(TASK_RHOS),
               desc="reproduce", unit="run",
               leave=False,
               disable=None if progress else True)
    runs = {level: {name: _run(bar, scenario=scenario, controller=c, pu=pu, **overrides)
                    for name, c in CONTROLLERS}
            for level, pu in (("pu=0.10", 0.10), ("pu=0.25", 0.25))}
    invariable = _run(bar, scenario=scenario, controller="absm", pu=0.10,
                      profile="table2-invariable", **overrides)
    sweep = {f"K_I = {k:g}": _run(bar, scenario=scenario, controller="absm", pu=0.10, K_I=k,
                                  **overrides) for k in K_I_SWEEP}
    tables = {level: {name: _metrics(r, "vs_reference") for name, r in by.items()}
              for level, by in runs.items()}
    studies = None
    if paper:
        bar.set_description("reproduce: continuous limit, variants")
        # Issue 18 item 1: Tables 4-5 at the continuous limit (analysis/convergence.py).
        studies = _continuous_limit(scenario)
        tables["continuous_limit"] = {level: s.limit_json() for level, s in studies.items()}
        tables["convergence"] = {level: s.to_json() for level, s in studies.items()}
        # Issue 18 item 2: the readings the paper leaves open, as named scenario variants.
        tables["variants"] = variants.run_variants(
            variants.shipped_variants(), dict(CONTROLLERS), {"pu=0.10": 0.10, "pu=0.25": 0.25},
            scenario)
    else:
        # A user scenario: the 1 kHz zero-order hold against a 10 kHz controller only (the
        # paper's studies of items 1-3 of issue 18 are about the paper's scenario).
        fine = {name: _run(bar, scenario=scenario, controller=c, pu=0.10, period=1e-4)
                for name, c in CONTROLLERS}
        tables["period=1e-4"] = {name: _metrics(r, "vs_reference") for name, r in fine.items()}
    tables["observer_K_I_pu=0.10"] = {key: _observer_error(r) for key, r in sweep.items()}
    # Task-space impedance (Eq. 45-47): the result depends on the regularisation rho. The
    # observer gain stays the scenario's (simulate refuses gains that disagree with it).
    base_gains = load_scenario(scenario, **overrides).resolved_gains  # its own gains and K_I
    task = {f"rho={rho:g}": _run(bar, scenario=scenario, controller="absm", pu=0.10,
                                 impedance_form="task",
                                 gains=dataclasses.replace(base_gains, rho=rho), **overrides)
            for rho in rhos}
    tables["task_space_absm_pu=0.10"] = {
        key: {"vs_reference": _metrics(r, "vs_reference"),
              "vs_setpoint": _metrics(r, "vs_setpoint"),
              "max_abs_kappa_r": None if isinstance(r, SimulationDiverged)
              else float(abs(curvature(r.q_r, scenario.parametrisation)).max())}
        for key, r in task.items()}
    tables["vs_setpoint"] = {level: {name: _metrics(r, "vs_setpoint") for name, r in by.items()}
                             for level, by in runs.items()}
    claims = _claims(scenario, runs, invariable, tables) if paper else {}  # 18 items 3, 5
    if paper:  # issue 14 item 5: the same comparison in both charts, and a y-only pulse
        bar.set_description("reproduce: both charts")
        tables["charts"] = charts_report.chart_comparison(scenario)
    (out / "tables.json").write_text(json.dumps(tables, indent=2) + "\n")
    bar.set_description("reproduce: figures")
    written = _draw(out, runs["pu=0.10"], invariable, sweep, fmt, dpi)
    if paper:
        written += _draw_claims(out, runs, claims)  # issue 18 items 3-4
    bar.update()
    bar.close()
    elapsed = time.perf_counter() - start
    (out / "report.md").write_text(_report(tables, runs, invariable, elapsed, written,
                                           scenario, studies))
    return tables


def _continuous_limit(scenario) -> dict:
    """Issue 18 item 1: per level, the controller period halved from the scenario's (the
    firmware rate) until every controller's IAE changes < 1 % (convergence.refine_period)."""
    def run(**kw):
        return _metrics(_run(scenario=scenario, **kw), "vs_reference")

    return {level: convergence.refine_period(run, dict(CONTROLLERS), pu, scenario.period,
                                             scenario.duration)
            for level, pu in (("pu=0.10", 0.10), ("pu=0.25", 0.25))}


def _claims(scenario, runs, invariable, tables) -> dict:
    """Issue 18 items 3 and 5: the impedance claim on Table 2 and on the soft profile
    (compliance.py), the adaptation ringing per eta, PD's k_phi threshold and Fig. 9
    measured (findings.py); their numbers go into ``tables``, the runs are returned."""
    cases = {}
    absm = runs["pu=0.10"].get("ABSM")
    if not isinstance(absm, SimulationDiverged) and not isinstance(invariable,
                                                                   SimulationDiverged):
        table2 = get_profile(scenario.profile, alpha=scenario.alpha)
        cases[compliance.TABLE2] = (absm, invariable, table2)
    soft = compliance.soft_variant()
    pair = [_run_profile(soft.scenario(scenario), compliance.variant_profile(soft, constant))
            for constant in (False, True)]
    if not any(isinstance(r, SimulationDiverged) for r in pair):
        cases[soft.name] = (*pair, compliance.variant_profile(soft))
    tables["compliance"] = {name: compliance.summary(*case) for name, case in cases.items()}
    K_I, nominal = scenario.K_I, scenario.robot
    etas = {eta: (absm if eta == Gains().eta else _run(
        scenario=scenario, controller="absm", pu=0.10, gains=Gains(eta=eta, K_I=K_I)))
        for eta in findings.ETAS}
    tables["adaptation_ringing"] = findings.ringing(_ok(etas))
    tables["pd_k_phi"] = findings.pd_k_phi_study(scenario, nominal)
    if not isinstance(absm, SimulationDiverged):
        tables["fig09_cables"] = findings.cable_ringing(absm)
    return cases


def _run_profile(scenario, profile):
    try:
        return compliance.run_with_profile(scenario, profile, controller="absm", pu=0.10)
    except SimulationDiverged as exc:
        return exc


def _draw_claims(out: Path, runs, cases) -> list[str]:
    """Issue 18 items 3-4: the impedance claim, the configuration-space error at both
    levels, and Figs. 7, 8, 11 at 25 % PU (in ``out/pu25``)."""
    written = []
    if cases:
        written.append(figures_claims.fig_impedance_claim(cases, out))
    for level, name in (("pu=0.10", "configuration_errors.png"),
                        ("pu=0.25", "configuration_errors_pu25.png")):
        if _ok(runs[level]):
            written.append(figures_claims.fig_configuration_errors(_ok(runs[level]), out,
                                                                   name))
    ok = _ok(runs["pu=0.25"])
    if ok:
        sub = out / "pu25"
        sub.mkdir(exist_ok=True)
        written += [figures.fig07_task_errors(ok, sub), figures.fig08_rmse(ok, sub),
                    figures.fig11_phase(ok, sub)]
    return [str(Path(p).relative_to(out)) for p in written]


#: The keys of ``tables.json`` (printed in the report; issue 18: one place documents them).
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
}


def _keys_section() -> list[str]:
    return ["## tables.json keys", "", *[f"* `{key}`: {text}" for key, text in
                                         TABLES_KEYS.items()], ""]


def _ok(runs: dict):
    return {k: v for k, v in runs.items() if not isinstance(v, SimulationDiverged)}


def _draw(out: Path, runs, invariable, sweep, fmt: str = "png",
          dpi: int = figures.DEFAULT_DPI) -> list[str]:
    ok = _ok(runs)
    written = []
    kw = {"fmt": fmt, "dpi": dpi}
    if "ABSM" in ok:
        absm = ok["ABSM"]
        written += [figures.fig05_forces({"ABSM": absm}, out, **kw),
                    figures.fig09_cables({"ABSM": absm}, out, **kw),
                    figures.fig10_vdot({"ABSM": absm}, out, **kw)]
        if not isinstance(invariable, SimulationDiverged):
            pair = {"variable impedance": absm, "invariable impedance": invariable}
            written += [figures.fig12_torques(pair, out, **kw),
                        figures.fig13_torque_stats(pair, out, **kw)]
    if _ok(sweep):
        written.append(figures.fig06_estimated_loads(_ok(sweep), out, **kw))
    if ok:
        written += [figures.fig07_task_errors(ok, out, **kw), figures.fig08_rmse(ok, out, **kw),
                    figures.fig11_phase(ok, out, **kw)]
        from .shape import shape_snapshots  # issue 15: the robot's shape in each run

        written.append(shape_snapshots(ok, out, name=f"shape_snapshots.{fmt}"))
    return sorted(Path(p).name for p in written)


def _fmt(x) -> str:
    return "diverged" if x is None else f"{x:.5g}"


def _ratio(a, b) -> str:
    return "-" if a is None or b in (None, 0) else f"{a / b:.3g}"


def _fig06_section(errors: dict) -> list[str]:
    """Report text for Fig. 6: the observer error per K_I and what the t = 0 excursion is."""
    n = max((len(r["rms_error"]) for r in errors.values() if r["rms_error"]), default=4)
    names = [f"{'kappa' if k % 2 == 0 else 'phi'}_{k // 2 + 1}" for k in range(n)]
    lines = ["## Fig. 6: momentum observer gain K_I", "",
             "ABSM, 10 % PU. Each estimate is compared with its own run's true load (the "
             "loads differ between runs because the load J^T F depends on the configuration "
             "each run follows). RMS of tau_e_hat - tau_e over the run [N m^2 on kappa, N m on "
             "phi]:", "",
             "| K_I | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for key, row in errors.items():
        cells = (["diverged"] * len(names) if row["rms_error"] is None
                 else [f"{v:.3g}" for v in row["rms_error"]])
        lines.append(f"| {key.split('=')[1].strip()} | " + " | ".join(cells) + " |")
    peaks = [r["peak_before_load"] for r in errors.values() if r.get("peak_before_load")]
    where = ""
    if peaks:
        worst = int(np.argmax(np.max(np.abs(np.array(peaks)), axis=0)))
        where = f" (largest on {names[worst]}, in these runs)"
    lines += ["", f"The excursion of the estimates right after t = 0{where} is no "
              "load: before the first pulse the true load is zero, and the observer, which "
              "uses the nominal model, estimates tau_e - D. The model mismatch D is non-zero "
              "while the controller drives the robot from its bent initial configuration to "
              "the set point, and vanishes with pu = 0 or a start at the set point "
              "(tests/test_figures.py). A larger K_I follows load steps faster.", ""]
    return lines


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


def _user_scenario_section(scenario, ranking: dict, holds: bool) -> list[str]:
    robot = scenario.robot
    prof = scenario.impedance_profile
    order = "; ".join(f"{k}: " + " < ".join(v) for k, v in ranking.items())
    return [
        "## The user scenario", "",
        f"* Robot: {robot.n_modules} module(s), mass at the {robot.mass_location}, l = "
        f"{robot.length:g} m, m = {robot.mass:g} kg, k_psi = {robot.k_psi:g} N m/rad, "
        f"k_phi = {robot.k_phi:g} N m/rad; coordinates "
        f"{', '.join(_coordinates(robot.n_modules, scenario.parametrisation))}.",
        f"* Impedance: {scenario.impedance_form} space, profile "
        f"{getattr(prof, 'describe', lambda: str(prof))()}.",
        f"* Loads: {_describe_forces(scenario)}.",
        f"* {scenario.duration:g} s at a {scenario.period:g} s controller period; the "
        "uncertainty level is set by each study (10 % and 25 %).",
        f"* Ranking of the controllers by IAE: {order}"
        f" ({'ABSM < SM < PD' if holds else 'not ABSM < SM < PD'}).",
        "* Nothing here is compared with the paper's Tables 4-5: they belong to the paper's "
        "robot and pulses.", "",
    ]


def _report(tables, runs, invariable, elapsed, written, scenario=None, studies=None) -> str:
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
    for level, number in (("pu=0.10", 4), ("pu=0.25", 5)) if paper else ():  # 18 item 1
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
    lines += ["## Task-space impedance (Eq. 45-47) depends on rho", "",
              "ABSM, 10 % PU, Table 2 profiles read as task-space matrices (N/m and N m/rad "
              "alike, as the paper's I6 does), M_c = J^T M_d J + rho I etc.:", "",
              "| rho | IAE vs q_r | IAE vs q_0 | max kappa_r [1/m] |", "|---|---|---|---|"]
    for key, row in tables["task_space_absm_pu=0.10"].items():
        kr = "diverged" if row["max_abs_kappa_r"] is None else f"{row['max_abs_kappa_r']:.3g}"
        lines.append(f"| {key.split('=')[1]} | {_fmt(row['vs_reference']['IAE'])} | "
                     f"{_fmt(row['vs_setpoint']['IAE'])} | {kr} |")
    lines += ["", "A task-space stiffness of 30 N/m lets 3.5 N move the tip by ~0.1 m, so the "
              "reference bends far (kappa_r of several 1/m); "
              + ("in the curvature vector J has full column rank at the straight pose, so "
                 "rho = 0 is regular and the first row has no regularisation at all."
                 if scenario.parametrisation == "curvature_vector" else
                 "the phi columns of J vanish at kappa = 0, so without rho M_c is singular "
                 "at the set point."), ""]
    if "charts" in tables:
        lines += charts_report.report_lines(tables["charts"])
    lines += _fig06_section(tables["observer_K_I_pu=0.10"])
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
        "",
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
        "torques peak near 0.12 N m (scenario file msrm_sym/data/paper.toml).",
        "",
        *_keys_section(),
        "## Files", "", "* tables.json", *[f"* {name}" for name in written],
    ]
    if isinstance(invariable, SimulationDiverged):
        lines.append(f"\nThe invariable-impedance run diverged: {invariable}")
    return "\n".join(lines) + "\n"
