"""Monte Carlo and sweeps run their plants through the batched rollout, and
every run's row is bit-identical to the same study run one rollout per run."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from msrm_sym.analysis.studies import montecarlo, sweep
from msrm_sym.analysis.studies.runner import auto_batch_size
from msrm_sym.simulation.engines import batched as batched_engine
from msrm_sym.simulation.engines import plan

#: montecarlo(seed=4): its second random 25 % plant makes PD wind phi and diverge
#: (tests/test_montecarlo_lifecycle.py), the others regulate.
WINDING_MC_SEED = 4


def _same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    assert list(a.columns) == list(b.columns)
    assert a.equals(b)  # exact values, NaN in the same places


def test_monte_carlo_with_a_diverging_lane_equals_single_rollouts(batched_calls):
    """A diverged lane (PD winding phi) does not poison the lanes beside it: every run of
    the batched study, metrics and divergence record, equals the single-rollout study."""
    kw = dict(runs=4, pu=0.25, controllers=("absm", "pd"), seed=WINDING_MC_SEED, workers=1,
              progress=False)
    single = montecarlo(lanes=1, **kw)
    assert batched_calls == []
    batched = montecarlo(lanes=8, batch_size=8, **kw)
    assert batched_calls and max(batched_calls) >= plan.min_fill(8)
    _same(single.table, batched.table)
    pd_rows = batched.table[batched.table.controller == "pd"]
    assert pd_rows.diverged.tolist().count(True) >= 1  # the winding plant is in a lane
    assert (~batched.table.diverged).sum() >= 5  # and regulating runs beside it


@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
def test_sweep_groups_by_tick_count_and_judges_each_lane_by_its_own_limits(batched_calls,
                                                                          chart):
    """Grid points of two durations form two groups; a tiny rate bound at some points (below
    what the first pulse causes) makes exactly those lanes diverge; the table equals the
    one-rollout-per-run sweep. In both charts: the lanes' bounds come from each lane's
    largest magnitudes, exact in (kappa, phi), conservative in the curvature vector (a lane
    near a bound is judged on its whole records)."""
    grid = {"duration": [2.5, 3.0], "kappa_rate_limit": [0.5, 1e3],
            "parametrisation": [chart]}
    kw = dict(runs=3, controllers=("absm",), seed=2, workers=1, progress=False,
              batch_size=12)
    single = pd.DataFrame(sweep("paper", grid, lanes=1, **kw))
    batched = pd.DataFrame(sweep("paper", grid, lanes=4, **kw))
    # The first run is the runner's timed probe; of 5 left at 2.5 s: 4 lanes + 1 alone, of 6
    # at 3 s: 4 lanes + 2 alone (fewer than lanes.min_fill(4) = 3).
    assert batched_calls == [4, 4]
    _same(single, batched)
    tight = batched.kappa_rate_limit == 0.5
    assert batched.diverged[tight].all() and not batched.diverged[~tight].any()


def test_lanes_argument_is_checked():
    """lanes must be None or a power of two >= 1 (ValueError naming it)."""
    for bad in (0, 3, 2.0, True):
        with pytest.raises(ValueError, match="lanes"):
            montecarlo(runs=1, lanes=bad, progress=False)


def test_batch_size_is_whole_groups_of_lanes():
    """The automatic batch size rounds up to a multiple of the lanes (no part-filled group
    at the end of each batch), and is unchanged for one rollout per run."""
    assert auto_batch_size(0.03, 1000, 2, 1) == 17
    assert auto_batch_size(0.03, 1000, 2, 8) == 24
    assert auto_batch_size(10.0, 1000, 2, 8) == 8
    assert np.all([auto_batch_size(0.01, n, 2, 4) % 4 == 0 for n in (1, 7, 100, 5000)])


@pytest.mark.parametrize("key, value", [("actuation", "tendons"),
                                        ("parametrisation", "curvature_vector")])
def test_batched_studies_keep_the_scenarios_actuation_and_chart(tmp_path, batched_calls, key,
                                                                 value):
    """Reproduces the merge of batched studies with tendons and the second chart: the lanes
    ran every run through the torque-driven (kappa, phi) batched tick, so a tendon-driven or a
    curvature-vector Monte Carlo silently ran another loop. A tendon study now runs alone
    (the batched tick has no tension input); a curvature-vector study batches in its own
    chart. Either way every row equals the one-rollout-per-run study."""
    from msrm_sym.simulation.scenario import load_scenario

    path = tmp_path / "s.toml"
    path.write_text(load_scenario("paper", duration=0.5, **{key: value}).to_toml())
    kw = dict(runs=8, pu=0.25, controllers=("absm",), seed=1, workers=1, progress=False,
              scenario=str(path))
    single = montecarlo(lanes=1, **kw)
    batched = montecarlo(lanes=8, batch_size=8, **kw)
    assert bool(batched_calls) == (key == "parametrisation")
    _same(single.table, batched.table)


def test_a_batchs_rows_equal_each_run_alone():
    """run_batch shares the run-independent inputs of one controller (and grid point) between
    its runs and batches them; every row must still equal run_one of that task alone, which
    builds all its inputs itself (it would not if a random plant changed more than
    params_true)."""
    from msrm_sym.analysis.studies.tasks import StudySpec, Task, run_batch, run_one
    from msrm_sym.simulation.scenario import load_scenario

    spec = StudySpec(load_scenario("paper", pu=0.25, duration=0.5), lanes=4)
    tasks = [Task(0, i, c, 3) for i in range(5) for c in ("absm", "pd")]
    rows = dict(run_batch(spec, tasks)["rows"])
    for task in tasks:
        assert rows[task.key] == run_one(spec, task)[0], task


def test_a_small_study_runs_no_probe_and_every_run_batched(batched_calls):
    """Reproduces a 2-core study spending its first run alone in the caller (the timed probe:
    one fused rollout, the other core idle) although balance alone sized its batches: a
    study whose balanced batches hold at most PROBE_FREE_RUNS runs all its runs in batches
    of whole lane groups."""
    from msrm_sym.analysis.studies.runner import PROBE_FREE_RUNS

    # 8 lanes given: the default is the target's (4 on AVX2 without AVX-512)
    result = montecarlo(runs=20, controllers=("absm",), seed=5, workers=1, progress=False,
                        duration=0.2, lanes=8)
    assert result["stats"]["batch_size"] == 8 <= PROBE_FREE_RUNS
    assert result["stats"]["batches"] == 3  # 8 + 8 + 4: all 20 runs, none probed alone
    assert batched_calls == [8, 8]  # the last 4 (fewer than min_fill(8)) alone


def test_without_a_compiler_for_the_batched_library_a_study_runs_one_plant_at_a_time(
        monkeypatch):
    """From a wheel without a compiler, ``msrm-sym montecarlo`` exited 1 ("no C compiler
    found"): the batched library is not prebuilt, and nothing fell back. Now the batch runs
    its plants one at a time with one SingleRolloutWarning, and the rows are those of the
    batched run bit for bit."""
    from msrm_sym.analysis.studies import tasks as tasks_module
    from msrm_sym.analysis.studies.tasks import (
        SingleRolloutWarning,
        StudySpec,
        Task,
        run_batch,
    )
    from msrm_sym.artifacts.build import CompilerNotFoundError
    from msrm_sym.simulation.scenario import load_scenario

    spec = StudySpec(load_scenario("paper", pu=0.25, duration=0.3), lanes=4)
    tasks = [Task(0, i, "absm", 3) for i in range(4)]
    batched = dict(run_batch(spec, tasks)["rows"])

    def no_compiler(*args, **kwargs):
        raise CompilerNotFoundError("no C compiler found to build the generated code")

    monkeypatch.setattr(batched_engine, "batched_rollout", no_compiler)
    monkeypatch.setattr(tasks_module, "_WARNED_SINGLE", type(tasks_module._WARNED_SINGLE)())
    with pytest.warns(SingleRolloutWarning, match="one at a time") as caught:
        alone = dict(run_batch(spec, tasks)["rows"])
        run_batch(spec, tasks)  # warned once per process
    assert len([w for w in caught if w.category is SingleRolloutWarning]) == 1
    assert alone == batched


def test_the_command_line_takes_lanes(tmp_path, capsys):
    """montecarlo and sweep have --lanes (1: no batched library needed)."""
    from msrm_sym.cli import main

    assert main(["montecarlo", "--runs", "2", "--controller", "absm", "--duration", "0.1",
                 "--lanes", "1", "--workers", "1", "--no-progress",
                 "--out", str(tmp_path / "mc")]) == 0
    with pytest.raises(SystemExit) as info:  # argparse: one line, status 2
        main(["montecarlo", "--lanes", "0", "--out", str(tmp_path / "x")])
    assert info.value.code == 2 and "--lanes" in capsys.readouterr().err
