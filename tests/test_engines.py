"""The engines behind one contract (simulation/engines/): one place decides, each engine
runs a plan, and a new engine is added through the three files docs/design.md names."""

from __future__ import annotations

import inspect
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from emitter_cases import LIBM_RTOL, worst_relative

import msrm_sym as ms
from msrm_sym.simulation import engines, run_inputs
from msrm_sym.simulation.engines.plan import (
    ENGINES,
    Chunk,
    Engine,
    chunk_for,
    plan_run,
)
from msrm_sym.simulation.library import shared_library, simulation_library
from msrm_sym.simulation.scenario import load_scenario
from msrm_sym.symbolic.model_functions import Structure

ROOT = Path(__file__).resolve().parents[1]


def test_every_engine_has_one_runner_with_the_contract_signature():
    assert set(engines.RUNNERS) == set(Engine)
    for runner in engines.RUNNERS.values():
        assert list(inspect.signature(runner).parameters) == ["plan", "x0", "state0", "inputs"]
    assert ENGINES == ("fused", "python")  # what simulate(engine=...) takes


def _paper_inputs(pu: float):
    sc = load_scenario("paper", controller="absm", pu=pu, duration=0.3)
    nominal = ms.RobotParams()
    model = ms.load(nominal)
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, model,
                                            run_inputs.plant_parameters(sc, nominal))
    return sc, model, x0, st0, inputs


@pytest.mark.parametrize(("pu", "chunk"), [(0.0, Chunk.SHARED), (0.1, Chunk.GEOMETRY)])
def test_the_plan_picks_the_chunk_and_every_engine_gives_the_same_records(pu, chunk):
    """plan_run decides the compiled tick from the plant (the model itself, or the model's
    geometry under the paper's uniform error); the Python loop and the fused engine, run
    through engines.run, give the same records to LIBM_RTOL (the fused engine's chunks
    take sincos.py's sin and cos, the Python loop's compiled step, the committed C,
    libm's)."""
    sc, model, x0, st0, inputs = _paper_inputs(pu)
    lib = simulation_library(Structure(), 1, "configuration")
    shared_library(Structure(), 1, "configuration", chunk.share)  # built, so the plan takes it
    fused = plan_run("fused", lib, sc, inputs)
    assert (fused.engine, fused.chunk) == (Engine.FUSED, chunk) == (Engine.FUSED,
                                                                    chunk_for(lib, inputs))
    python = plan_run("python", lib, sc, inputs, model=model)
    rec_f, final_f = engines.run(fused, x0, st0, inputs)
    rec_p, final_p = engines.run(python, x0, st0, inputs)
    np.testing.assert_allclose(final_f, final_p, rtol=0,
                               atol=LIBM_RTOL * np.abs(final_p).max())
    assert worst_relative(rec_f, rec_p) < LIBM_RTOL


def test_the_plan_refuses_what_an_engine_cannot_run():
    sc, _, _, _, inputs = _paper_inputs(0.1)
    lib = simulation_library(Structure(), 1, "configuration")
    with pytest.raises(ValueError, match=r"engine must be one of \['fused', 'python'\]"):
        plan_run("batched", lib, sc, inputs)
    with pytest.raises(ValueError, match="controller_step needs engine='python'"):
        plan_run("fused", lib, sc, inputs, step=lambda *a, **k: None)


ECHO_ENGINE = '''"""A test engine: the fused engine's chunks, counted."""

import dataclasses

from . import fused
from .plan import chunk_for

RUNS = []


def run(plan, x0, state0, inputs):
    RUNS.append(plan.scenario.n_ticks)
    return fused.run(dataclasses.replace(plan, chunk=chunk_for(plan.library, inputs)),
                     x0, state0, inputs)
'''


def test_a_new_engine_is_three_files(tmp_path):
    """docs/design.md, "How to add ... an engine": a module in engines/, a member of Engine
    (in ENGINES, so simulate takes it) and its runner in RUNNERS. A copy of the package with
    exactly those edits runs the paper scenario with the new engine, to the fused engine's
    bits."""
    copy = tmp_path / "repo"
    shutil.copytree(ROOT / "msrm_sym", copy / "msrm_sym",
                    ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("generated", "examples"):
        (copy / name).symlink_to(ROOT / name)
    eng = copy / "msrm_sym" / "simulation" / "engines"
    (eng / "echo.py").write_text(ECHO_ENGINE)
    plan = (eng / "plan.py").read_text()
    assert plan.count('    BATCHED = "batched"\n') == 1
    (eng / "plan.py").write_text(plan.replace('    BATCHED = "batched"\n',
                                              '    BATCHED = "batched"\n    ECHO = "echo"\n'))
    init = (eng / "__init__.py").read_text()
    for old, new in (("from . import batched, fused, python_loop",
                      "from . import batched, echo, fused, python_loop"),
                     ("Engine.BATCHED: batched.run}", "Engine.BATCHED: batched.run, "
                      "Engine.ECHO: echo.run}")):
        assert old in init
        init = init.replace(old, new)
    (eng / "__init__.py").write_text(init)
    code = ("import numpy as np, msrm_sym as ms\n"
            "from msrm_sym.simulation.engines import echo\n"
            "a = ms.simulate('paper', engine='echo', duration=0.5)\n"
            "b = ms.simulate('paper', engine='fused', duration=0.5)\n"
            "print(echo.RUNS, np.array_equal(a.q, b.q), np.array_equal(a.final_state, "
            f"b.final_state), ms.__file__.startswith({str(copy)!r}))")
    env = {**os.environ, "PYTHONPATH": str(copy)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["[500]", "True", "True", "True"]
