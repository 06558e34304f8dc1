"""Handles of the compiled runtime: private method buffers, prefilled handles, ports by name,
safe binding, and the library checked against its manifest."""

from __future__ import annotations

import copy
import threading

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.runtime.compiled import CompiledModel
from msrm_sym.runtime.handle import LibraryMismatchError, UnknownPortError

Q = np.array([0.3, 0.1, -0.2, 2.0])


@pytest.fixture(scope="module")
def compiled():
    return ms.load()


# ----------------------------------------------------------------------- item 1
def test_writing_params_through_a_handle_does_not_change_the_methods(compiled, model2):
    """The handle from handle() was the per-thread handle the methods use,
    and they skipped re-copying params, so 2 x params written through it made a later
    mass_matrix(q) return the doubled robot's M (26x off)."""
    expected = model2.mass_matrix(Q)  # the CasADi interpreter
    compiled.mass_matrix(Q)  # the methods' own buffers now hold the default vector
    h = compiled.handle("mass_matrix")
    h.inputs[0][:] = Q
    h.inputs[1][:] = 2 * compiled.param_vector
    h()
    np.testing.assert_allclose(compiled.mass_matrix(Q), expected, rtol=1e-14, atol=0)
    doubled = model2.mass_matrix(Q, params=2 * compiled.param_vector)
    np.testing.assert_allclose(h.outputs[0], doubled, rtol=1e-14, atol=0)


def test_every_handle_is_the_callers_alone(compiled):
    """``handle()`` returned one shared handle per thread; now each call gives
    new buffers, in this thread and in others."""
    a, b = compiled.handle("mass_matrix"), compiled.handle("mass_matrix")
    assert a is not b and not np.shares_memory(a["q"], b["q"])
    a["q"][:] = Q
    assert not b["q"].any()
    other: list = []
    t = threading.Thread(target=lambda: other.append(compiled.handle("mass_matrix")))
    t.start()
    t.join()
    assert not np.shares_memory(other[0]["M"], a["M"])
    assert compiled.new_handle("mass_matrix") is not compiled.new_handle("mass_matrix")


# ----------------------------------------------------------------------- item 2
def test_a_fresh_handle_holds_the_models_parameters(model2):
    """A new handle had params = 0, so the README's
    h.inputs[0][:] = q; h(); h.outputs[0] printed [nan nan nan nan]."""
    fast = ms.load()
    h = fast.handle("forward_dynamics")
    h.inputs[0][:] = Q
    h()
    expected = model2.forward_dynamics(Q, np.zeros(4), np.zeros(4))
    np.testing.assert_allclose(h.outputs[0], expected, rtol=1e-13, atol=1e-14)
    assert not h["qd"].any() and not h["tau"].any()  # no value of the model's: zero


def test_a_fresh_handle_holds_its_own_models_parameters_in_every_batch_item():
    """A model with other parameters prefills its handles with them."""
    params = ms.RobotParams(mass=0.4, k_psi=0.7)
    fast = ms.load(params)
    reference = ms.SymbolicModel(params)
    h = fast.handle("potential_forces", batch=True)
    assert h["params"].shape == (fast.batch_size, params.to_vector().size)
    np.testing.assert_array_equal(h["params"], np.tile(params.to_vector(), (fast.batch_size, 1)))
    h["q"][:] = Q
    h()
    np.testing.assert_allclose(h["N"][-1], reference.potential_forces(Q), rtol=1e-13)


# ----------------------------------------------------------------------- item 3
def test_ports_by_name_are_the_same_buffers_as_by_position(compiled):
    """Handles had positional ports only (h.inputs[k + 1]); names are
    resolved once and give the very arrays C reads and writes."""
    h = compiled.handle("forward_dynamics")
    assert h.inputs.keys() == ("q", "qd", "tau", "params")
    assert h.outputs.keys() == ("qdd",)
    for k, name in enumerate(h.inputs.keys()):
        assert h[name] is h.inputs[name] is h.inputs[k]
    assert h["qdd"] is h.outputs["qdd"] is h.outputs[0]
    qd, tau = np.array([0.1, -0.2, 0.3, 0.0]), np.array([0.01, 0.0, -0.02, 0.001])
    h.set("q", Q)
    h["qd"][:] = qd
    h.set("tau", tau)
    h()
    np.testing.assert_array_equal(h["qdd"], compiled.forward_dynamics(Q, qd, tau))
    tau_out, state_next, log, tension, pressure = compiled.handle("step").outputs  # port order
    assert (tension.shape, pressure.shape) == ((6,), (6,))
    assert (tau_out.shape, "state" in compiled.handle("step").inputs) == ((4,), True)


def test_unknown_ports_name_the_function_and_the_choices(compiled):
    """A wrong name or position is a clear error listing the ports."""
    h = compiled.handle("mass_matrix")
    with pytest.raises(KeyError, match=r"unknown port 'x' of mass_matrix; available: "
                                       r"inputs q, params; outputs M"):
        h["x"]
    with pytest.raises(UnknownPortError, match="unknown input port 'M' of mass_matrix; "
                                               "available: q, params"):
        h.set("M", np.zeros((4, 4)))
    with pytest.raises(IndexError, match=r"position 2 out of range for mass_matrix: 0 \.\. 1"):
        h.inputs[2]
    with pytest.raises(ValueError, match=r"input q must have shape \(4,\), got \(3,\)"):
        h.set("q", np.zeros(3))
    with pytest.raises(TypeError, match="h.bind"):
        h.inputs["q"] = Q  # would silently replace a list entry that C never reads
    with pytest.raises(KeyError, match="unknown function 'mass'; available: tip_pose"):
        compiled.handle("mass")


# ----------------------------------------------------------------------- item 4
def test_binding_a_matrix_in_the_layout_c_reads(compiled, model2):
    """``bind_input`` on the (2, 3) cable port read a C-ordered array
    transposed (configuration_from_cables returned [0.0153, -2.937, ...] instead of q).
    A column-major array is read right; a C-ordered one is refused."""
    q = np.array([0.4, 0.3, 1.2, -2.0])
    cables = model2.cable_lengths(q)  # the interpreter's forward map, (2, 3)
    h = compiled.handle("configuration_from_cables")
    with pytest.raises(ValueError, match="column by column"):
        h.bind("cables", np.ascontiguousarray(cables))
    bound = np.asfortranarray(cables)
    h.bind("cables", bound)
    h()
    np.testing.assert_allclose(h["q"], q, rtol=1e-12)
    q2 = np.array([0.8, -1.0, 0.5, 2.5])
    bound[:] = model2.cable_lengths(q2)  # later writes into the bound array are read
    h()
    np.testing.assert_allclose(h["q"], q2, rtol=1e-12)
    assert h["cables"] is bound


def test_bind_rejects_indices_outside_the_pointer_array(compiled, model2):
    """``bind_input(-1, a)`` wrote 8 bytes before the pointer array and left
    the real input unbound; negative and out-of-range positions are refused, and the
    handle still computes with its own buffers afterwards."""
    h = compiled.handle("mass_matrix")
    params = compiled.param_vector
    for k in (-1, -2, 2, 99):
        with pytest.raises(IndexError, match="out of range"):
            h.bind_input(k, params.copy())
    h["q"][:] = Q
    h()
    np.testing.assert_allclose(h["M"], model2.mass_matrix(Q), rtol=1e-14)


def test_bind_rejects_arrays_c_would_misread(compiled):
    """The dtype, shape and memory layout are checked before C gets a pointer."""
    h = compiled.handle("forward_dynamics")
    with pytest.raises(ValueError, match="float64"):
        h.bind("q", np.zeros(4, dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(4,\), got \(5,\)"):
        h.bind("q", np.zeros(5))
    with pytest.raises(ValueError, match="contiguous"):
        h.bind("q", np.zeros(8)[::2])
    x = np.zeros(8)
    h.bind("q", x[:4])  # a contiguous slice is fine (the engine binds x[:nq])
    assert np.shares_memory(h["q"], x)


def test_bind_output_writes_into_the_callers_array(compiled, model2):
    """The fused engine has each chunk write its records straight into the result
    (no copy). bind_output makes C write the (non-symmetric) tip pose into a caller's
    column-major array, and refuses arrays C would write wrongly (C-ordered matrix,
    read-only, wrong shape or dtype) and positions outside the pointer array."""
    h = compiled.handle("tip_pose")
    h["q"][:] = Q
    with pytest.raises(ValueError, match="column by column"):
        h.bind_output("pose", np.zeros((4, 4)))
    with pytest.raises(ValueError, match="writeable"):
        frozen = np.asfortranarray(np.zeros((4, 4)))
        frozen.flags.writeable = False
        h.bind_output("pose", frozen)
    with pytest.raises(ValueError, match=r"shape \(4, 4\), got \(4, 3\)"):
        h.bind_output("pose", np.asfortranarray(np.zeros((4, 3))))
    with pytest.raises(ValueError, match="float64"):
        h.bind_output("pose", np.asfortranarray(np.zeros((4, 4), dtype=np.float32)))
    with pytest.raises(IndexError, match="out of range"):
        h.bind_output(1, np.asfortranarray(np.zeros((4, 4))))
    rows = np.zeros((3, 4, 4))  # C-ordered: rows[1].T is the column-major (4, 4) C writes
    h.bind_output("pose", rows[1].T)
    h()
    np.testing.assert_allclose(rows[1].T, model2.tip_pose(Q), rtol=1e-14)
    assert not rows[0].any() and not rows[2].any()
    assert h["pose"] is not None and np.shares_memory(h["pose"], rows)


# ------------------------------------------------------------------- item 13 (sizes)
def _edited(manifest: dict, edit) -> dict:
    changed = copy.deepcopy(manifest)
    edit(changed)
    return changed


def _set_batch_size(size):
    def edit(m):
        m["batch_size"] = size
    return edit


def _work(function, key, value, which="work"):
    def edit(m):
        m["functions"][function][which][key] = value
    return edit


def _shape(function, k, shape):
    def edit(m):
        m["functions"][function]["inputs"][k]["shape"] = shape
    return edit


def _drop_input(function):
    def edit(m):
        del m["functions"][function]["inputs"][0]
    return edit


@pytest.mark.parametrize("edit, message", [
    (_set_batch_size(128), r"input 0 \(q\) is 4x64 .* 4x128 \(128 items"),
    (_set_batch_size(32), r"4x64 .* 4x32"),
    (_work("mass_matrix", "sz_w", 10, "batch_work"), r"sz_w 10 < \d+"),
    (_work("forward_dynamics", "sz_arg", 1), r"sz_arg 1 < 4"),
    (_shape("mass_matrix", 0, [5]), r"input 0 \(q\) is 4x1 .* dense 5x1"),
    (_drop_input("potential_forces"), "2 inputs, the manifest lists 1"),
])
def test_an_edited_manifest_is_refused_before_c_is_called(compiled, edit, message):
    """A batch_size edited in generated/manifest.json gave wrong stacks
    (128) or a segfault (32); the manifest's sizes are now checked against the library's
    own <f>_n_in/_n_out/_sparsity_in/_work when the model is built."""
    manifest = _edited(compiled.manifest, edit)
    with pytest.raises(LibraryMismatchError, match=message):
        CompiledModel(compiled.params, compiled.library_path, manifest)


def test_a_manifest_naming_a_missing_symbol_is_refused(compiled):
    """A symbol the library does not export is an error, not a crash."""
    # the runtime links ``linker_symbol`` (the chart's, e.g. msrm_cv_*) where the manifest has it
    manifest = _edited(compiled.manifest, lambda m: m["functions"]["tip_pose"].update(
        symbol="msrm_kinematics_no_such_function",
        linker_symbol="msrm_kinematics_no_such_function"))
    with pytest.raises(LibraryMismatchError, match="does not export"):
        CompiledModel(compiled.params, compiled.library_path, manifest)


# ------------------------------------------------ the methods' short path keeps every check
def test_the_short_path_names_a_non_finite_argument_or_result(compiled):
    """Single float64 arrays skip the general checks; the one reduction
    over the private buffers must still name the offending argument, or the function."""
    with pytest.raises(ValueError, match=r"q has a non-finite value at index \(1,\): nan"):
        compiled.mass_matrix(np.array([0.1, np.nan, 0.2, 0.0]))
    with pytest.raises(ValueError, match=r"tau has a non-finite value at index \(3,\): inf"):
        compiled.forward_dynamics(Q, np.zeros(4), np.array([0.0, 0.0, 0.0, np.inf]))
    bad_params = compiled.param_vector
    bad_params[4] = -np.inf
    with pytest.raises(ValueError, match=r"params has a non-finite value at index \(4,\)"):
        compiled.mass_matrix(Q, params=bad_params)
    straight = compiled.cable_lengths(np.zeros(4))  # J_AC is singular at zero curvature
    with pytest.raises(ValueError, match=r"actuator_jacobian \(.*\): the result is not finite"):
        compiled.actuator_jacobian(straight)
    assert np.isnan(compiled.mass_matrix(np.array([np.nan, 0, 0, 0]), check=False)).any()
    np.testing.assert_array_equal(compiled.mass_matrix(Q), compiled.mass_matrix(list(Q)))


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_the_short_path_accepts_finite_values_whose_sum_overflows(compiled, model2):
    """The finiteness reduction is a sum: two bending-plane angles of 1e308 rad overflow it
    (M stays finite: phi enters through sin and cos), which must fall back to an exact scan
    instead of a false alarm. Oracle: the CasADi interpreter."""
    q = np.array([0.3, 1e308, -0.2, 1e308])
    assert not np.isfinite(q.sum())
    np.testing.assert_allclose(compiled.mass_matrix(q), model2.mass_matrix(q), rtol=1e-13)


def test_call_refuses_a_function_whose_params_is_not_the_last_input(compiled):
    """ModelBase.call fills the trailing input with the model's params; the controller
    step's trailing input is tau_meas, so call() points to a handle instead."""
    spec = compiled.specs["step"]
    args = [np.zeros(p.shape) for p in spec.inputs[:-1]]
    with pytest.raises(TypeError, match=r"no trailing params input: .*model.handle\('step'\)"):
        compiled.call("step", *args)
