"""The simulation functions are FunctionSpecs like the model's: every port has a unit and a
description, the layout vectors they carry have the layout's sizes, and the loaded library
reports them (artifacts/simulation.py)."""

from __future__ import annotations

import pytest

from msrm_sym import layout
from msrm_sym.artifacts.simulation import simulation_specs
from msrm_sym.simulation.library import simulation_library
from msrm_sym.symbolic.model_functions import Structure

#: Ports that are a whole layout vector -> that layout (n modules).
LAYOUT_PORTS = {
    "gains": lambda n: layout.gains(), "options": lambda n: layout.options(),
    "profile": lambda n: layout.profile(), "actuators": lambda n: layout.actuators(),
    "trajectory": layout.trajectory, "params": layout.params, "params_true": layout.params,
    "params_nominal": layout.params, "record": layout.record,
    "forces": lambda n: layout.forces(layout.MAX_PULSES),
}


@pytest.mark.parametrize("actuation", layout.ACTUATIONS)
@pytest.mark.parametrize("n_modules", [1, 2])
def test_every_simulation_port_has_a_unit_a_description_and_its_layouts_size(
        actuation, n_modules):
    specs = simulation_specs(Structure(n_modules=n_modules), 1, "configuration", actuation)
    assert set(specs) == {"load_torque", "plant_period", "tick", "chunk"}
    for spec in specs.values():
        assert spec.description and spec.equation and spec.role == "simulation"
        for port in (*spec.inputs, *spec.outputs):
            assert port.unit and port.description, (spec.name, port)
            if port.name in LAYOUT_PORTS:
                assert port.shape[0] == LAYOUT_PORTS[port.name](n_modules).size, port
    nq = 2 * n_modules
    assert specs["plant_period"].inputs[0].shape == (2 * nq,)  # x = [q, qd]
    assert specs["chunk"].outputs[1].shape[0] == layout.record(n_modules).size


def test_the_loaded_library_reports_units():
    lib = simulation_library(Structure(), 1, "configuration")
    units = {p.name: p.unit for p in lib.specs["tick"].inputs}
    assert units["q0"] == "1/m, rad" and units["params_true"] == "SI"
    assert lib.specs["load_torque"].outputs[0].unit == layout.FORCE_UNITS
