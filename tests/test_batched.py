"""Several plants per compiled call (struct-of-arrays): each plant's result
bit-identical to the fused engine's chunks (the general one, CasADi's C, but one diagnostic;
the predicated chunk of the same tick), which take the same sin and cos (sincos.py), and
within LIBM_RTOL of CasADi's interpreter (libm's sin and cos)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from emitter_cases import (
    AWKWARD_X,
    AWKWARD_Y,
    LIBM_REPLACED_ULPS,
    LIBM_RTOL,
    near_libm,
    operations,
    same_bits,
    worst_relative,
)

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.codegen.backends.lanes import batched_source
from msrm_sym.control.closed_loop import plant_functions, record_layout
from msrm_sym.control.step import log_layout
from msrm_sym.simulation import run_inputs
from msrm_sym.simulation.library import batched_rollout, shared_library, simulation_library
from msrm_sym.simulation.scenario import load_scenario
from msrm_sym.symbolic.model_functions import Structure


def _plants(n_plants):
    """(z0 rows, input rows) of n_plants paper runs with different random plant errors."""
    nominal = ms.RobotParams()
    model = ms.load(nominal)
    z0s, rows = [], []
    for seed in range(n_plants):
        sc = load_scenario("paper", controller=("absm", "sm", "pd")[seed % 3], pu=0.25,
                           uncertainty_mode="random", seed=seed)
        x0, st0, inputs = run_inputs.run_inputs(sc, nominal, model,
                                            run_inputs.plant_parameters(sc, nominal))
        z0s.append(np.concatenate([[0.0], x0, st0]))
        rows.append(inputs)
    return np.array(z0s), {k: np.array([r[k] for r in rows]) for k in rows[0]}


def test_batched_ticks_agree_with_the_interpreter():
    """Every lane of the vector C (5 plants in 4 lanes: a full group and a padded one) agrees
    with the CasADi interpreter's tick over 300 ticks, records and final state, to
    LIBM_RTOL per record entry (relative to its largest magnitude over the run)."""
    n_plants, n_ticks = 5, 300
    z0, inputs = _plants(n_plants)
    batch = batched_rollout(Structure(), 1, "configuration", lanes=4)
    z_end, records = batch.run(z0, inputs, n_ticks)
    tick = plant_functions(Structure(), 1, "configuration")["tick"].mapaccum(n_ticks)
    for p in range(n_plants):
        args = [ca.DM(inputs[name][p]) for name in batch.input_names]
        z, rec = (np.asarray(v) for v in tick(ca.DM(z0[p]), *args))
        assert worst_relative(records[:, p], rec.T) < LIBM_RTOL, p
        np.testing.assert_allclose(z_end[p], z[:, -1], rtol=0,
                                   atol=LIBM_RTOL * np.abs(z[:, -1]).max())


def test_batched_run_equals_the_fused_chunk():
    """A whole 1000-tick chunk of 4 plants (default lanes: one padded group) matches the fused
    engine's compiled chunk exactly (CasADi's C, with the lanes' sin and cos)."""
    z0, inputs = _plants(4)
    batch = batched_rollout(Structure(), 1, "configuration")
    z_end, records = batch.run(z0, inputs, 1000)
    h = simulation_library(Structure(), 1, "configuration").handle("chunk")
    for p in range(4):
        for name in batch.input_names:
            h.set(name, inputs[name][p])
        h["z"][:] = z0[p]
        h()
        assert np.array_equal(h["z_next"][:, -1], z_end[p])
        # The log's tau_unrealised (demand minus the force of the allocated
        # tensions, a difference of near-equal terms) differs from the compiled chunk by an
        # ulp; everything else is bit-exact.
        fused, lanes = h["record"].T.copy(), records[:, p].copy()
        cols = np.arange(fused.shape[1])[record_layout(2)["log"]][log_layout(2)[
            "tau_unrealised"]]
        np.testing.assert_allclose(lanes[:, cols], fused[:, cols], rtol=1e-14, atol=1e-18)
        fused[:, cols] = lanes[:, cols] = 0.0
        assert np.array_equal(fused, lanes)


def test_geometry_batch_equals_the_fused_geometry_chunk_bit_for_bit():
    """The lanes and the fused engine's predicated chunk of one tick (the geometry tick a
    study's plants and the paper's uncertain plant run) evaluate the same operations, sin and
    cos included (sincos.py, 4 lanes and one): 1000 ticks of 5 plants in 4 lanes give the
    chunk's records and final states bit for bit."""
    z0, inputs = _plants(5)
    batch = batched_rollout(Structure(), 1, "configuration", lanes=4, share="geometry")
    z_end, records = batch.run(z0, {k: inputs[k] for k in batch.input_names}, 1000)
    h = shared_library(Structure(), 1, "configuration", "geometry").handle()
    for p in range(5):
        for name in batch.input_names:
            h.set(name, inputs[name][p])
        h["z"][:] = z0[p]
        h()
        assert np.array_equal(records[:, p], h["record"].T), p
        assert np.array_equal(z_end[p], h["z_next"][:, -1]), p


def test_batched_run_rejects_bad_shapes():
    """Bad input -> ValueError naming the argument and the expected shape."""
    z0, inputs = _plants(2)
    batch = batched_rollout(Structure(), 1, "configuration")
    with pytest.raises(ValueError, match="z0 must have shape"):
        batch.run(z0[:, :-1], inputs, 1)
    with pytest.raises(ValueError, match="missing"):
        batch.run(z0, {k: v for k, v in inputs.items() if k != "gains"}, 1)
    with pytest.raises(ValueError, match=r"inputs\['gains'\]"):
        batch.run(z0, {**inputs, "gains": inputs["gains"][:, :-1]}, 1)
    with pytest.raises(ValueError, match="n_ticks"):
        batch.run(z0, inputs, -1)


def test_unsupported_operation_is_named():
    """An operation without a vector translation raises NotImplementedError naming it."""
    x = ca.SX.sym("x")
    with pytest.raises(NotImplementedError, match="OP_ERFINV"):
        batched_source(ca.Function("f", [x], [ca.erfinv(x)]), "f", 4)


def test_every_translated_operation_equals_the_interpreter(tmp_path):
    """The operations a changed tick may bring (libm functions, pow, sign, comparisons,
    logic, fmax and fmin inline or called) on one lane per awkward pair (0, -0 and their
    ties, negative, NaN, inf): each lane equals CasADi's interpreter bit for bit (NaN where
    it gives NaN), sin, cos and tanh (sincos.py's, tanh.py's against libm's) within their
    bounds (emitter_cases.LIBM_REPLACED_ULPS). Reproduces: the
    per-lane calls of glibc's fmax and fmin returned y on a tie of +0 and -0, where the
    interpreter returns x."""
    import ctypes

    from msrm_sym.artifacts.build import build_library

    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    outs = operations(x, y)
    fn = ca.Function("ops", [x, y], [ca.vertcat(*outs)])
    (tmp_path / "host").mkdir()
    xs, ys = AWKWARD_X, AWKWARD_Y
    n = xs.size  # lanes: one per pair
    (tmp_path / "host" / "ops.c").write_text(batched_source(fn, "ops", n))
    lib = ctypes.CDLL(str(build_library(tmp_path)))
    out = np.empty(len(outs) * n)
    args = (ctypes.c_void_p * 2)(xs.ctypes.data, ys.ctypes.data)
    lib.ops(args, (ctypes.c_void_p * 1)(out.ctypes.data))
    lanes = out.reshape(len(outs), n)
    with np.errstate(all="ignore"):
        for j in range(n):
            expected = np.asarray(fn(xs[j], ys[j])).ravel()
            same = same_bits(lanes[:, j], expected)
            for k, ulps in LIBM_REPLACED_ULPS.items():
                same[k] = near_libm(lanes[k, j], expected[k], ulps)
            assert same.all(), (j, np.flatnonzero(~same), lanes[~same, j], expected[~same])


def test_run_columns_keeps_the_chosen_record_entries_bit_for_bit():
    """run_columns (what a study runs) gives exactly run()'s record entries it keeps, plant
    by plant, for 5 plants in 4 lanes, also written in two chunks into one ``out`` array;
    the non-finite flag covers entries it does not keep: a plant whose true mass is NaN is
    flagged (run()'s whole records are non-finite there), the others not."""
    z0, inputs = _plants(5)
    from msrm_sym.params import MODULE_PARAM_NAMES

    inputs["params_true"][3, MODULE_PARAM_NAMES.index("mass")] = np.nan
    batch = batched_rollout(Structure(), 1, "configuration", lanes=4)
    z_end, records = batch.run(z0, inputs, 40)
    columns = np.array([0, 3, 1, 70, 83])
    z_cols, series, finite = batch.run_columns(z0, inputs, 40, columns)
    assert series.shape == (5, 40, 5)
    assert np.array_equal(series, records[:, :, columns].transpose(1, 0, 2), equal_nan=True)
    assert np.array_equal(z_cols, z_end, equal_nan=True)
    assert finite.tolist() == np.isfinite(records).all(axis=(0, 2)).tolist()
    assert finite.tolist() == [True, True, True, False, True]
    out = np.full((4, 40, 5), -1.0)
    z_mid, first, _ = batch.run_columns(z0[:4], {k: v[:4] for k, v in inputs.items()}, 25,
                                        columns, out, 0)
    _, second, _ = batch.run_columns(z_mid, {k: v[:4] for k, v in inputs.items()}, 15,
                                     columns, out, 25)
    assert np.shares_memory(first, out) and np.shares_memory(second, out)
    assert np.array_equal(out, series[:4], equal_nan=True)
    # each plant's largest magnitude per kept entry, from the C (two groups of 4 lanes):
    # what the series give, NaN entries not counted (the NaN plant is flagged instead)
    largest = np.full((5, 5), -1.0)
    batch.run_columns(z0, inputs, 40, columns, largest=largest)
    assert np.array_equal(largest, np.nanmax(np.abs(series), axis=1, initial=0.0))
    with pytest.raises(ValueError, match=r"largest must be .* shape \(5, 5\)"):
        batch.run_columns(z0, inputs, 40, columns, largest=np.empty((4, 5)))


def test_run_columns_rejects_bad_columns_and_out():
    """A column outside the record, or an ``out`` of the wrong shape or for more plants than
    lanes -> ValueError naming the argument."""
    z0, inputs = _plants(2)
    batch = batched_rollout(Structure(), 1, "configuration", lanes=4)
    with pytest.raises(ValueError, match="columns"):
        batch.run_columns(z0, inputs, 1, np.array([batch.record_size]))
    with pytest.raises(ValueError, match="out must be"):
        batch.run_columns(z0, inputs, 3, np.array([0, 1]), np.empty((4, 2, 2)))
    with pytest.raises(ValueError, match="out must be"):
        batch.run_columns(z0, inputs, 1, np.array([0, 1]), np.empty((2, 1, 2)))


def _run_ops(fn, tmp_path, lanes, *columns):
    import ctypes

    from msrm_sym.artifacts.build import build_library

    (tmp_path / "host").mkdir(parents=True, exist_ok=True)
    (tmp_path / "host" / "ops.c").write_text(batched_source(fn, "ops", lanes))
    lib = ctypes.CDLL(str(build_library(tmp_path)))
    cols = [np.ascontiguousarray(c, dtype=float) for c in columns]
    out = np.empty(fn.nnz_out(0) * lanes)
    lib.ops((ctypes.c_void_p * len(cols))(*[c.ctypes.data for c in cols]),
            (ctypes.c_void_p * 1)(out.ctypes.data))
    return out.reshape(fn.nnz_out(0), lanes)


def test_guarded_branches_are_skipped_only_where_every_lane_drops_them(tmp_path):
    """A value only an if_else keeps (here the closed branch of sin(x)/x, with a division
    and sin/cos of its own) runs in a block that all lanes skip when none keeps it: lanes all
    on the series side, all on the closed side and mixed give the interpreter's bits on the
    series side, NaN and inf in the dropped branch included (x = 0 divides by zero there),
    and its values to 4 ulp on the closed side (sincos.py's sin and cos)."""
    from msrm_sym.codegen.backends.straight_line import guards

    x = ca.SX.sym("x")
    big = ca.fabs(x) >= 1
    closed = ca.sin(x) / x + ca.cos(x) * ca.sqrt(ca.fabs(x)) / (x * x)
    series = 1 - x * x / 6 + x**4 / 120
    fn = ca.Function("ops", [x], [ca.vertcat(ca.if_else(big, closed, series), x * 2)])
    sx = ca.Function("f", fn.sx_in(), fn.call(fn.sx_in()), {"cse": True})
    guarded = {sx.instruction_id(k) for k in guards(sx)}
    assert {ca.OP_SIN, ca.OP_COS, ca.OP_DIV, ca.OP_SQRT} <= guarded
    for xs in ([0.0, 0.1, -0.5, 0.9], [1.5, -2.0, 3.0, 1.0], [0.0, 2.0, -0.3, -4.0]):
        xs = np.array(xs)
        lanes = _run_ops(fn, tmp_path / f"case{int(xs[1])}", 4, xs)
        for j in range(4):
            expected = np.asarray(fn(xs[j])).ravel()
            if abs(xs[j]) < 1:
                assert np.array_equal(lanes[:, j], expected), (xs, j)
            else:
                assert near_libm(lanes[:, j], expected, 4.0).all(), (xs, j)


def test_the_paper_ticks_closed_forms_are_guarded():
    """On the paper tick the arc functions' closed forms at the safe argument (10 of the 21
    sin/cos pairs) and most of their divisions are guarded: a batch of plants that all stay
    below |theta| = 1 skips them."""
    from msrm_sym.codegen.backends.straight_line import guards

    tick = plant_functions(Structure(), 1, "configuration")["tick"]
    sx = ca.Function("t", tick.sx_in(), tick.call(tick.sx_in()), {"cse": True})
    ops = [sx.instruction_id(k) for k in guards(sx)]
    assert ops.count(ca.OP_SIN) == ops.count(ca.OP_COS) == 10
    assert ops.count(ca.OP_DIV) > 100


def test_geometry_batch_equals_the_general_batch_for_the_models_geometry():
    """Study plants (pu: dynamic parameters only) run the batched tick whose plant reads its
    geometry from params_nominal: bit-identical to the general batched tick for them; a plant
    of another module length would not be (so the runner only selects it when every plant of
    a group has the model's geometry)."""
    from msrm_sym.simulation.engines.plan import geometry_is_shared

    z0, inputs = _plants(3)
    assert all(geometry_is_shared({k: v[i] for k, v in inputs.items()}, 2) for i in range(3))
    general = batched_rollout(Structure(), 1, "configuration", lanes=4)
    geometry = batched_rollout(Structure(), 1, "configuration", lanes=4, share="geometry")
    ins = {k: inputs[k] for k in general.input_names}
    za, ra = general.run(z0, ins, 200)
    zb, rb = geometry.run(z0, ins, 200)
    assert np.array_equal(za, zb)
    lay = record_layout(2)
    diag = slice(lay["log"].start + log_layout(2)["tau_unrealised"].start,
                 lay["log"].start + log_layout(2)["tau_unrealised"].stop)
    keep = np.ones(ra.shape[2], bool)
    keep[diag] = False
    assert np.array_equal(ra[:, :, keep], rb[:, :, keep])
    longer = dict(ins, params_true=ins["params_true"].copy())
    longer["params_true"][:, layout.params(2).index("length", repetition=0)] *= 1.05
    assert not np.array_equal(general.run(z0, longer, 200)[0], geometry.run(z0, longer, 200)[0])
