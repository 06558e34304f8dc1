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
from . import (
    charts_report,
    compliance,
    convergence,
    figures,
    figures_claims,
    findings,
    tracking,
    variants,
)
from .report import CONTROLLERS, is_paper_scenario, report_text
from .shape import shape_snapshots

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


def _metrics(run, key):
    if isinstance(run, SimulationDiverged):
        return {m: None for m in METRICS} | {"diverged_at": run.t}
    return {m: run.metrics[key]["sum"][m] for m in METRICS}


def _observer_error(run) -> dict:
    """RMS over the run of each run's observer estimate against its own true load (Fig. 6),
    per coordinate [N m^2 | N m]; None for a diverged run."""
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
    """Run the paper's comparisons; write tables, figures and the report to ``out``.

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

    Raises
    ------
    ValueError
        For an unknown ``fmt`` or an override of a key in ``SETS_ITSELF``.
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
    bar = tqdm(total=N_RUNS + 1 - (N_FINE_RUNS if paper else 0) + len(rhos) - len(TASK_RHOS)
               + (tracking.n_step_runs() if paper else 0),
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
        # Tables 4-5 at the continuous limit (analysis/convergence.py).
        studies = _continuous_limit(scenario)
        tables["continuous_limit"] = {level: s.limit_json() for level, s in studies.items()}
        tables["convergence"] = {level: s.to_json() for level, s in studies.items()}
        # The readings the paper leaves open, as named scenario variants.
        tables["variants"] = variants.run_variants(
            variants.shipped_variants(), dict(CONTROLLERS), {"pu=0.10": 0.10, "pu=0.25": 0.25},
            scenario)
    else:
        # A user scenario: the 1 kHz zero-order hold against a 10 kHz controller only (the
        # continuous limit, the variants and the claims are studies of the paper's scenario).
        fine = {name: _run(bar, scenario=scenario, controller=c, pu=0.10, period=1e-4)
                for name, c in CONTROLLERS}
        tables["period=1e-4"] = {name: _metrics(r, "vs_reference") for name, r in fine.items()}
    tables["observer_K_I_pu=0.10"] = {key: _observer_error(r) for key, r in sweep.items()}
    # Task-space impedance (Eq. 45-47): the result depends on the regularisation rho. The
    # observer gain stays the scenario's (simulate refuses gains that disagree with it).
    base_gains = load_scenario(scenario, **overrides).controller.gains  # its own gains and K_I
    task = {f"rho={rho:g}": _run(bar, scenario=scenario, controller="absm", pu=0.10,
                                 impedance_form="task",
                                 gains=dataclasses.replace(base_gains, rho=rho), **overrides)
            for rho in rhos}
    tables["task_space_absm_pu=0.10"] = {
        key: {"vs_reference": _metrics(r, "vs_reference"),
              "vs_setpoint": _metrics(r, "vs_setpoint"),
              "max_abs_kappa_r": None if isinstance(r, SimulationDiverged)
              else float(abs(curvature(r.q_r, scenario.model.parametrisation)).max())}
        for key, r in task.items()}
    tables["vs_setpoint"] = {level: {name: _metrics(r, "vs_setpoint") for name, r in by.items()}
                             for level, by in runs.items()}
    claims = _claims(scenario, runs, invariable, tables) if paper else {}
    if paper:  # the same comparison in both charts, and a y-only pulse
        bar.set_description("reproduce: both charts")
        tables["charts"] = charts_report.chart_comparison(scenario)
        bar.set_description("reproduce: steps and tracking")
        tables["tracking"], circle_run = tracking.tracking_study(bar, longest=scenario.run.duration)
    (out / "tables.json").write_text(json.dumps(tables, indent=2) + "\n")
    bar.set_description("reproduce: figures")
    written = _draw(out, runs["pu=0.10"], invariable, sweep, fmt, dpi)
    if paper:
        written += _draw_claims(out, runs, claims)
        written += tracking.draw(out, tables["tracking"], circle_run, fmt, dpi)
    bar.update()
    bar.close()
    elapsed = time.perf_counter() - start
    (out / "report.md").write_text(report_text(tables, runs, invariable, elapsed, written,
                                               scenario, studies, _saved_validation(out)))
    return tables


def _saved_validation(out: Path) -> dict | None:
    """The ``msrm-sym validate`` result saved in ``out/validation/`` (None without one, or
    when it cannot be read)."""
    try:
        return json.loads((out / "validation" / "validation.json").read_text())
    except (OSError, ValueError):
        return None


def _continuous_limit(scenario) -> dict:
    """Per level, the controller period halved from the scenario's (the
    firmware rate) until every controller's IAE changes < 1 % (convergence.refine_period)."""
    def run(**kw):
        return _metrics(_run(scenario=scenario, **kw), "vs_reference")

    return {level: convergence.refine_period(run, dict(CONTROLLERS), pu, scenario.run.period,
                                             scenario.run.duration)
            for level, pu in (("pu=0.10", 0.10), ("pu=0.25", 0.25))}


def _claims(scenario, runs, invariable, tables) -> dict:
    """The impedance claim on Table 2 and on the soft profile
    (compliance.py), the adaptation ringing per eta, PD's k_phi threshold and Fig. 9
    measured (findings.py); their numbers go into ``tables``, the runs are returned."""
    cases = {}
    absm = runs["pu=0.10"].get("ABSM")
    if not isinstance(absm, SimulationDiverged) and not isinstance(invariable,
                                                                   SimulationDiverged):
        table2 = get_profile(scenario.impedance.profile, alpha=scenario.impedance.alpha)
        cases[compliance.TABLE2] = (absm, invariable, table2)
    soft = compliance.soft_variant()
    pair = [_run_profile(soft.scenario(scenario), compliance.variant_profile(soft, constant))
            for constant in (False, True)]
    if not any(isinstance(r, SimulationDiverged) for r in pair):
        cases[soft.name] = (*pair, compliance.variant_profile(soft))
    tables["compliance"] = {name: compliance.summary(*case) for name, case in cases.items()}
    K_I, nominal = scenario.controller.K_I, scenario.robot
    etas = {eta: (absm if eta == Gains().eta else _run(
        scenario=scenario, controller="absm", pu=0.10, gains=Gains(eta=eta, K_I=K_I)))
        for eta in findings.ETAS}
    tables["adaptation_ringing"] = findings.ringing(_ok(etas))
    tables["pd_k_phi"] = findings.pd_k_phi_study(scenario, nominal)
    if not isinstance(absm, SimulationDiverged):
        tables["fig09_cables"] = findings.cable_ringing(absm)
        tables["fig10_vdot"] = findings.vdot_during_pulses(absm)
    return cases


def _run_profile(scenario, profile):
    try:
        return compliance.run_with_profile(scenario, profile, controller="absm", pu=0.10)
    except SimulationDiverged as exc:
        return exc


def _draw_claims(out: Path, runs, cases) -> list[str]:
    """The impedance claim, the configuration-space error at both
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
        written += [figures.fig07_task_errors(ok, sub, numbered=True),
                    figures.fig08_rmse(ok, sub, numbered=True),
                    figures.fig11_phase(ok, sub, numbered=True)]
    return [str(Path(p).relative_to(out)) for p in written]


def _ok(runs: dict):
    return {k: v for k, v in runs.items() if not isinstance(v, SimulationDiverged)}


def _draw(out: Path, runs, invariable, sweep, fmt: str = "png",
          dpi: int = figures.DEFAULT_DPI) -> list[str]:
    ok = _ok(runs)
    written = []
    kw = {"fmt": fmt, "dpi": dpi, "numbered": True}  # the paper's figure numbers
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

        written.append(shape_snapshots(ok, out, name=f"shape_snapshots.{fmt}"))
    return sorted(Path(p).name for p in written)
