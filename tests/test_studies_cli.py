"""The study commands as a user meets them: a resumed or replaced progress file says so, the
uncertainty level is the scenario's unless --pu is given, and --grid reads TOML arrays.

Every study here is real and tiny (2-4 runs of 0.05 s, one controller, one worker in this
process), so that an interruption can be injected by replacing ``tasks.run_one``.
"""

from __future__ import annotations

import csv
import json
import warnings

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis.studies import montecarlo, tasks
from msrm_sym.analysis.studies.store import ProgressFile, describe, study_changes
from msrm_sym.analysis.studies.tasks import StudySpec
from msrm_sym.cli import main
from msrm_sym.cli.contract import BadInput
from msrm_sym.cli.sweep import parse_grid
from msrm_sym.simulation.run_inputs import UNCERTAIN_PARAMETERS
from msrm_sym.simulation.scenario import load_scenario

TINY = ["--duration", "0.05", "--controller", "sm", "--workers", "1", "--batch-size", "1",
        "--lanes", "1", "--no-progress"]


class _StopAt:
    """Replaces tasks.run_one: raises KeyboardInterrupt at call ``stop`` (1-based)."""

    def __init__(self, real, stop):
        self.real, self.stop, self.calls = real, stop, 0

    def __call__(self, spec, task):
        self.calls += 1
        if self.calls == self.stop:
            raise KeyboardInterrupt
        return self.real(spec, task)


@pytest.fixture
def plain_figures(monkeypatch):
    """The montecarlo figures as empty ones: what is tested here is the table and the
    summary, and drawing the real ones takes most of a tiny study's time."""
    import importlib

    from matplotlib.figure import Figure

    # the module, which the package's montecarlo function shadows as an attribute
    montecarlo_module = importlib.import_module("msrm_sym.analysis.studies.montecarlo")
    for name in ("iae_boxplot", "controller_summaries"):
        monkeypatch.setattr(montecarlo_module, name, lambda *a, **k: Figure(figsize=(1, 1)))


def _summary(out) -> dict:
    return json.loads((out / "montecarlo.json").read_text())


def _factors(out, nominal: ms.RobotParams) -> np.ndarray:
    """Every sampled dynamic parameter of runs.csv over its nominal value."""
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    return np.array([float(row[f"{name}_{i + 1}"]) / getattr(nominal, name)
                     for row in rows for i in range(nominal.n_modules)
                     for name in UNCERTAIN_PARAMETERS if getattr(nominal, name) != 0])


def test_progress_of_another_study_says_what_changed_and_waits_for_it(tmp_path, monkeypatch,
                                                                     capsys, plain_figures):
    """Changing --pu silently discarded an interrupted study's saved runs. Now the line
    names the change and that this study starts anew; the other study's runs are set aside
    and resumed when it runs again (with more --runs too: run i is the same plant), and its
    table is byte for byte an uninterrupted study's."""
    out, fresh = tmp_path / "mc", tmp_path / "fresh"
    argv = ["montecarlo", "--runs", "3", *TINY, "--out", str(out)]
    monkeypatch.setattr(tasks, "run_one", _StopAt(tasks.run_one, stop=3))
    assert main([*argv, "--pu", "0.25"]) == 130
    err = capsys.readouterr().err
    assert f"interrupted (2 finished runs are saved in {out}; the same command resumes them)" \
        in err
    monkeypatch.setattr(tasks, "run_one", tasks.run_one.real)

    assert main([*argv, "--pu", "0.1"]) == 0
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert "held 2 runs of another study (uncertainty.level 0.25 -> 0.1); this study starts " \
        "anew" in err and "set aside" in err and "--out" in err
    assert _summary(out)["stats"]["resumed"] == 0 and _summary(out)["pu"] == 0.1

    more = ["montecarlo", "--runs", "4", *TINY, "--pu", "0.25"]
    assert main([*more, "--out", str(out)]) == 0
    assert "another study" not in capsys.readouterr().err
    stats = _summary(out)["stats"]
    assert (stats["resumed"], stats["executed"]) == (2, 2)
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["runs.csv", "montecarlo.json", "montecarlo_iae.png", "montecarlo_controllers.png"])
    assert main([*more, "--out", str(fresh)]) == 0
    assert (out / "runs.csv").read_bytes() == (fresh / "runs.csv").read_bytes()


def test_the_change_is_named_from_the_stored_description():
    """What differs between two studies, from describe(): scenario keys by their TOML
    names, the definition, the version; a file without a description says so."""
    spec = StudySpec(load_scenario("paper", duration=0.05))
    base = describe("montecarlo", spec, {"seed": 0})
    other = describe("montecarlo", StudySpec(load_scenario(
        "paper", duration=0.1, robot=ms.RobotParams(mass=0.3))), {"seed": 1})
    assert study_changes(base, base) == "other arguments, scenario or code"
    assert study_changes(base, other) == ("robot.mass 0.25 -> 0.3, run.duration 0.05 -> 0.1, "
                                          "seed 0 -> 1")
    assert base["fingerprint"] != other["fingerprint"]
    assert study_changes(base, {**base, "version": "99"}) == f"msrm_sym {ms.__version__} -> 99"
    assert study_changes(base, {**base, "code": "x"}) == "other code or generated C"
    assert study_changes(None, base) == "other arguments, scenario or code"
    many = describe("montecarlo", StudySpec(load_scenario(
        "paper", duration=0.1, K_I=50.0, period=2e-3, controller="pd", pu=0.2)), {"seed": 0})
    assert study_changes(base, many).endswith(" and 1 more")


def test_progress_of_other_code_is_dropped_not_set_aside(tmp_path, capsys):
    """Runs computed by other code can never be resumed: they are dropped, and the line
    says so, instead of waiting beside the file for a study that cannot come."""
    spec = StudySpec(load_scenario("paper", duration=0.05))
    now = describe("montecarlo", spec, {"seed": 0})
    before = {**now, "code": "0" * 64, "fingerprint": "f" * 64}
    path = tmp_path / ".progress.jsonl"
    old = ProgressFile(path, before)
    old.append([((0, 0, "sm"), {"IAE": 1.0})])
    old.close()
    ProgressFile(path, now).close()
    err = capsys.readouterr().err
    assert "held 1 runs of another study (other code or generated C)" in err
    assert "cannot be resumed and are dropped" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == [".progress.jsonl"]
    assert ProgressFile(path, before).done == {}  # nothing of it survives


def test_uncertainty_comes_from_the_scenario_unless_pu_is_given(tmp_path, capsys,
                                                                plain_figures):
    """``montecarlo --scenario my_robot.toml`` drew 25 % plants although the file sets no
    uncertainty. Now: the Scenario default without [uncertainty], the file's level with one,
    --pu above both; the sampled plants lie within that level (and reach beyond a smaller
    one), and the summary line names the level and where it came from."""
    plain = tmp_path / "my_robot.toml"
    plain.write_text("[robot]\nmass = 0.3\n")
    level = tmp_path / "level.toml"
    level.write_text("[robot]\nmass = 0.3\n[uncertainty]\nlevel = 0.04\n")
    nominal = ms.RobotParams(mass=0.3)
    cases = [(plain, [], ms.Scenario().uncertainty.level, "the scenario's"),
             (level, [], 0.04, "the scenario's"), (level, ["--pu", "0.3"], 0.3, "from --pu")]
    spreads = []
    for k, (scenario, extra, pu, source) in enumerate(cases):
        out = tmp_path / f"mc{k}"
        argv = ["montecarlo", "--runs", "2", *TINY, "--scenario", str(scenario), *extra,
                "--out", str(out)]
        assert main(argv) == 0
        assert f"pu {pu:g} ({source})" in capsys.readouterr().out
        assert _summary(out)["pu"] == pu
        spread = np.abs(_factors(out, nominal) - 1).max()
        assert spread <= pu
        spreads.append(spread)
    # the level reached the plants
    assert spreads[0] > 0.04 and spreads[2] > ms.Scenario().uncertainty.level


def test_pu_given_twice_is_refused(tmp_path, capsys):
    assert main(["montecarlo", "--pu", "0.1", "--set", "uncertainty.level=0.2",
                 "--out", str(tmp_path / "o")]) == 2
    assert "repeats an option" in capsys.readouterr().err
    assert main(["sweep", "--grid", "pu=[0.1, 0.2]", "--pu", "0.1",
                 "--out", str(tmp_path / "s")]) == 2
    assert "--grid pu sets a key that --pu or --set sets too" in capsys.readouterr().err
    with pytest.raises(ValueError, match="give the uncertainty level once"):
        montecarlo(runs=1, pu=0.1, progress=False, **{"uncertainty.level": 0.2})


def test_reproduce_passes_its_levels_whatever_the_scenarios(tmp_path, monkeypatch):
    """The paper's tables are at 10 % and 25 %: reproduce runs them at those levels for a
    scenario whose own level is another (simulate is a recorder: nothing runs)."""
    import msrm_sym.analysis.reproduce as reproduce_module
    from msrm_sym.simulation import SimulationDiverged

    levels = []

    def record(scenario, gains=None, **kw):
        levels.append(load_scenario(scenario, **kw).uncertainty.level)
        raise SimulationDiverged(0.0, np.zeros(8), "kappa_1", 0, float("nan"))  # not run

    monkeypatch.setattr(reproduce_module, "simulate", record)
    own = tmp_path / "own.toml"
    own.write_text("[uncertainty]\nlevel = 0.04\n[run]\nduration = 1.0\n")
    assert main(["reproduce", "--scenario", str(own), "--no-progress", "--out",
                 str(tmp_path / "r")]) == 0
    assert set(levels) == {0.10, 0.25} and levels.count(0.25) >= 3


def test_grid_values_are_toml_arrays():
    """--grid read JSON lists while --set read TOML values; now both read TOML (a JSON list
    that is not TOML, one of objects, still reads)."""
    assert parse_grid(["K_I=[100, 2e2]", "controller=['sm', \"pd\"]",
                       "impedance.profile=[{name = 'table2-variable', m0 = 5}]",
                       'actuators=[{"prioritised": 1}]', " alpha = [0.5,1_0] "]) == {
        "K_I": [100, 200.0], "controller": ["sm", "pd"],
        "impedance.profile": [{"name": "table2-variable", "m0": 5}],
        "actuators": [{"prioritised": 1}], "alpha": [0.5, 10]}
    for item, needle in (("K_I=[100, 200", "--grid K_I: '[100, 200' is not a TOML array"),
                         ("K_I=100", "--grid K_I: '100' is not a non-empty array"),
                         ("K_I=[]", "is not a non-empty array"),
                         ("controller=[sm, pd]", "is not a TOML array"),
                         ("K_I", "--grid expects KEY=[V1, V2, ...], a TOML array")):
        with pytest.raises(BadInput) as exc:
            parse_grid([item])
        assert needle in str(exc.value) and "TOML array (K_I=[100, 200]" in str(exc.value)


def test_a_sweep_over_controllers_in_toml_at_a_given_level(tmp_path, capsys):
    """A grid over controller wrote the controller column twice (pandas warned that the
    DataFrame's columns were not unique); --pu sets every point's level."""
    out = tmp_path / "s"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["sweep", "--grid", "controller=['sm', 'pd']", "--pu", "0.2",
                     "--duration", "0.05", "--workers", "1", "--no-progress",
                     "--out", str(out)]) == 0
    with open(out / "sweep.csv") as f:
        header, *rows = list(csv.reader(f))
    assert len(header) == len(set(header)) and [r[header.index("controller")]
                                                for r in rows] == ["sm", "pd"]
    mass = [float(r[header.index("mass_1")]) for r in rows]
    assert mass == [pytest.approx(ms.RobotParams().mass * 1.2, rel=1e-15)] * 2  # uniform 20 %

