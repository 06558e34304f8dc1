"""Section 1: per-call cost of mass_matrix / forward_dynamics through every path.

``method`` is the fast single-state method (runtime/fastcall.py: float64 arrays of the
ports' shapes, the model's parameters), the C extension of runtime/fastext.py where it
builds; ``method (ctypes path)`` is the same method without it (its fallback, and what
``method`` was before the extension); ``call() general path`` is what every other argument
form goes through (the method's cost before issue 17 item 4).

The machine is shared and noisy: every variant is sampled in each round (order rotating),
and the table shows the CPU-time minimum over the rounds (the least disturbed sample) with
the median and the spread. Run alone: ``.venv/bin/python benchmarks/bench_micro.py
[--quick]``.
"""

from __future__ import annotations

import sys
import time

import casadi as ca
import numpy as np
from closed_loop import X0
from timing import Config, Timing, compare, say, table, us

import msrm_sym as ms
from msrm_sym.facade import ModelBase
from msrm_sym.runtime import fastext
from msrm_sym.runtime.compiled import CompiledModel

TARGET_CHECKED_US, TARGET_UNCHECKED_US = 3.0, 1.5  # issue 17 item 4


def compare_cpu(variants: dict, repeats: int, target_s: float = 0.03) -> dict[str, Timing]:
    """``timing.compare`` with calibrated samples of process CPU time (its ``clock``)."""
    return compare(variants, repeats, target_s, clock=time.process_time)


def _method_calls(model, ctypes_model, name: str) -> dict:
    """The method rows as a user writes them: ``model.mass_matrix(q)`` (attribute look-up
    and a plain call; ``f(*args)`` would cost a tuple and, with ``check=``, a dict)."""
    q, qd, tau = _state()
    q_list, qd_list, tau_list = q.tolist(), qd.tolist(), tau.tolist()
    if name == "mass_matrix":
        return {
            "method": lambda: model.mass_matrix(q),
            "method check=False": lambda: model.mass_matrix(q, check=False),
            "method, list argument": lambda: model.mass_matrix(q_list),
            "method (ctypes path)": lambda: ctypes_model.mass_matrix(q),
            "method check=False (ctypes path)": lambda: ctypes_model.mass_matrix(
                q, check=False),
        }
    return {
        "method": lambda: model.forward_dynamics(q, qd, tau),
        "method check=False": lambda: model.forward_dynamics(q, qd, tau, check=False),
        "method, list arguments": lambda: model.forward_dynamics(q_list, qd_list, tau_list),
        "method (ctypes path)": lambda: ctypes_model.forward_dynamics(q, qd, tau),
        "method check=False (ctypes path)": lambda: ctypes_model.forward_dynamics(
            q, qd, tau, check=False),
    }


def _state() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (X0[:4].copy(), np.array([0.3, -0.2, 0.5, 0.1]),
            np.array([0.1, -0.05, 0.2, 0.02]))


def section_micro(cfg: Config) -> dict:
    sm = ms.SymbolicModel(ms.RobotParams())
    model = ms.load()
    p = model.param_vector
    q, qd, tau = _state()
    # The same methods without the extension, on a model of their own (the ctypes path).
    ctypes_model = CompiledModel(model.params, model.library_path, model.manifest)
    results = {"extension": fastext.unavailable_reason() or "built"}
    if fastext.extension() is None:
        say(f"   note: the fast-method extension is not available "
            f"({fastext.unavailable_reason()}): `method` is the ctypes path")
    rows = []
    for name, args in (("mass_matrix", (q,)), ("forward_dynamics", (q, qd, tau))):
        fn = sm.functions[name]
        dms = [ca.DM(a) for a in (*args, p)]
        ext = ca.external(model.specs[name].symbol, str(model.library_path))
        method = getattr(model, name)
        # in the instance, where the model's own methods are found too
        ctypes_model.__dict__[name] = ctypes_model.function(name).method(
            getattr(ModelBase, name), extension=False)
        h = model.handle(name)  # a new handle, params prefilled with the model's vector
        hb = model.handle(name, batch=True)
        names = [port.name for port in model.specs[name].inputs[:-1]]
        for n, a in zip(names, args):
            hb.set(n, a)  # one item broadcast over the batch
        ins = [h[n] for n in names]  # the views, resolved once by name
        lists = tuple(a.tolist() for a in args)

        if len(args) == 1:
            def handle_call(ins=ins, h=h):
                ins[0][:] = q
                h()

            def handle_by_name(h=h):
                h["q"][:] = q
                h()
        else:
            def handle_call(ins=ins, h=h):
                ins[0][:] = q
                ins[1][:] = qd
                ins[2][:] = tau
                h()

            def handle_by_name(h=h):
                h["q"][:] = q
                h["qd"][:] = qd
                h["tau"][:] = tau
                h()

        variants = {
            "interpreter fn(DM)": lambda fn=fn, dms=dms: fn(*dms),
            "casadi.external": lambda ext=ext, dms=dms: ext(*dms),
            **_method_calls(model, ctypes_model, name),
            # The general path every other argument form takes (runtime/fastcall.py).
            "call() general path": lambda n=name, a=args: model.call(n, *a),
            # what a list argument took before it was converted onto the fast path
            "ModelBase.call, lists (general checks)": lambda n=name, a=lists: ModelBase.call(
                model, n, *a),
            "handle": handle_call,
            "handle, h[name] each call": handle_by_name,
            "C alone (batch/64)": hb,
        }
        # Same numbers from every path.
        ref = np.asarray(fn(*dms)).reshape(-1)
        handle_call()
        got = {"external": np.asarray(ext(*dms)).reshape(-1),
               "method": np.asarray(method(*args)).reshape(-1),
               "handle": np.asarray(h.outputs[0]).reshape(-1)}
        for k, v in got.items():
            if not np.allclose(v, ref, rtol=1e-12, atol=1e-13):
                raise AssertionError(f"{name}: {k} differs from the interpreter")
        list_row = next(k for k in variants if k.startswith("method, list"))
        for k in ("method", "method check=False", "method (ctypes path)", list_row):
            if not np.array_equal(np.asarray(variants[k]()).reshape(-1), got["handle"]):
                raise AssertionError(f"{name}: {k} is not bit-identical to the handle")
        # twice the usual rounds: sub-microsecond rows need more samples for a stable minimum
        t = compare_cpu(variants, 2 * cfg.repeats, target_s=0.03)
        entry = {}
        for vname, timing in t.items():
            scale = model.batch_size if vname.startswith("C alone") else 1
            entry[vname] = {"us": us(timing.min / scale), "median_us": us(timing.median / scale),
                            "spread": timing.spread, "samples_s": timing.samples,
                            "number": timing.number}
        handle_us = entry["handle"]["us"]
        interp_us = entry["interpreter fn(DM)"]["us"]
        for vname, e in entry.items():
            rows.append([name, vname, e["us"], e["median_us"], e["us"] / handle_us,
                         interp_us / e["us"], f"{e['spread']:.0%}"])
        entry["python_overhead_us"] = handle_us - entry["C alone (batch/64)"]["us"]
        entry["n_instructions"] = int(fn.n_instructions())
        results[name] = entry
    say(table(rows, ["function", "path", "us/call (CPU min)", "median", "x handle",
                     "speed-up vs interp", "spread"],
              "1. Per-call cost (2 modules; CPU-time minimum of interleaved rounds)"))
    for name, e in results.items():
        if name == "extension":
            continue
        say(f"   {name}: {e['n_instructions']} CasADi instructions; C alone "
            f"{e['C alone (batch/64)']['us']:.3f} us, Python overhead of the handle "
            f"{e['python_overhead_us']:.3f} us (handle - C)")
        checked, unchecked = e["method"]["us"], e["method check=False"]["us"]
        ok_checked, ok_unchecked = checked < TARGET_CHECKED_US, unchecked < TARGET_UNCHECKED_US
        e["method_targets"] = {"checked_us": TARGET_CHECKED_US,
                               "unchecked_us": TARGET_UNCHECKED_US,
                               "met": ok_checked and ok_unchecked}
        say(f"   {name} method: {checked:.2f} us checked (target < {TARGET_CHECKED_US:g}: "
            f"{'met' if ok_checked else 'missed'}), {unchecked:.2f} us with check=False "
            f"(target < {TARGET_UNCHECKED_US:g}: {'met' if ok_unchecked else 'missed'}; "
            f"issue 17 item 4); ctypes path {e['method (ctypes path)']['us']:.2f} / "
            f"{e['method check=False (ctypes path)']['us']:.2f} us")
        listed = next(v for k, v in e.items() if k.startswith("method, list"))["us"]
        e["unchecked_over_checked"] = unchecked / checked
        e["list_over_array"] = listed / checked
        say(f"   {name}: check=False / checked {unchecked / checked:.3f}x on CPU minima "
            f"({'no slower' if unchecked <= checked else 'SLOWER'}), medians "
            f"{e['method check=False']['median_us'] / e['method']['median_us']:.3f}x; "
            f"list arguments {listed:.2f} us ({listed / checked:.2f}x the arrays; the "
            f"general checks {e['ModelBase.call, lists (general checks)']['us']:.2f} us, "
            "the path lists took before)")
    return results


if __name__ == "__main__":
    section_micro(Config(quick="--quick" in sys.argv[1:]))
