"""A study where the batched library is not built and no C compiler can build it."""

from __future__ import annotations

import pytest

from msrm_sym.analysis.studies import tasks as tasks_module
from msrm_sym.analysis.studies.tasks import SingleRolloutWarning, StudySpec, Task
from msrm_sym.artifacts.build import CompilerNotFoundError
from msrm_sym.simulation.engines import batched as batched_engine
from msrm_sym.simulation.scenario import load_scenario


def test_preparing_a_study_without_a_compiler_warns_instead_of_failing(monkeypatch):
    """Reproduces `msrm-sym montecarlo --runs 16` exiting 1 ("no C compiler found") from the
    wheel: the study's preparation built the batched library in the caller before any batch
    could fall back to single rollouts. It now says so once and leaves the runs to them."""

    def no_compiler(*args, **kwargs):
        raise CompilerNotFoundError("no C compiler found to build the generated code")

    monkeypatch.setattr(batched_engine, "batched_rollout", no_compiler)
    monkeypatch.setattr(tasks_module, "_WARNED_SINGLE", type(tasks_module._WARNED_SINGLE)())
    spec = StudySpec(load_scenario("paper", pu=0.25, duration=0.1), lanes=4)
    tasks = [Task(0, i, "absm", 3) for i in range(8)]
    with pytest.warns(SingleRolloutWarning, match="one at a time") as caught:
        tasks_module.prepare(spec, tasks)
    assert len([w for w in caught if w.category is SingleRolloutWarning]) == 1
    assert "no C compiler" in str(caught[0].message)
