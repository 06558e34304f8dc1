"""Run inside the issue-17 baseline's source tree (benchmarks/baseline.py starts it with that
tree first on ``sys.path``): builds that code's fused paper chunk and prints, as one JSON line,
what the benchmark needs to call it through ctypes (library, symbol, ports, work sizes, input
values) and that code's own final state. Written against the API of commit
``baseline.BASELINE_COMMIT``; it is never imported by the current package.
"""

import json

import numpy as np

import msrm_sym
from msrm_sym.simulation import engine, simulate
from msrm_sym.simulation.library import CHUNK_TICKS, simulation_library
from msrm_sym.simulation.scenario import load_scenario
from msrm_sym.symbolic.model_functions import Structure

sc = load_scenario("paper", controller="absm")
nominal = msrm_sym.RobotParams(n_modules=sc.n_modules)
model = msrm_sym.load(nominal)
p_true = engine.plant_parameters(sc, nominal)
x0, st0, inputs = engine.run_inputs(sc, nominal, model, p_true)
lib = simulation_library(Structure.of(nominal), sc.rk4_substeps, sc.impedance_form)
spec = lib.specs["chunk"]
values = {p.name: np.zeros(int(np.prod(p.shape))).tolist() for p in spec.inputs}
for name, value in inputs.items():
    values[name] = np.asarray(value, float).ravel().tolist()
values["z"] = np.concatenate([[0.0], x0, st0]).tolist()
print(json.dumps({
    "package": msrm_sym.__file__,
    "library": lib._lib._name,
    "symbol": spec.symbol,
    "inputs": [{"name": p.name, "size": int(np.prod(p.shape))} for p in spec.inputs],
    "outputs": [{"name": p.name, "size": int(np.prod(p.shape))} for p in spec.outputs],
    "work": spec.work,
    "values": values,
    "n_chunks": sc.n_ticks // CHUNK_TICKS,
    "final_state": simulate("paper", controller="absm", engine="fused").final_state.tolist(),
}))
