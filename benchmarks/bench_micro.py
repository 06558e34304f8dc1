"""Section 1: per-call cost of mass_matrix / forward_dynamics through every path.

``method`` is the fast single-state method (runtime/fastcall.py: float64 arrays of the
ports' shapes, the model's parameters); ``call() general path`` is what every other argument
form goes through (the method's cost before issue 17 item 4)."""

from __future__ import annotations

import casadi as ca
import numpy as np
from closed_loop import X0
from timing import Config, compare, say, table, us

import msrm_sym as ms


def section_micro(cfg: Config) -> dict:
    sm = ms.SymbolicModel(ms.RobotParams())
    model = ms.load()
    p = model.param_vector
    q = X0[:4].copy()
    qd = np.array([0.3, -0.2, 0.5, 0.1])
    tau = np.array([0.1, -0.05, 0.2, 0.02])
    results = {}
    rows = []
    for name, args in (("mass_matrix", (q,)), ("forward_dynamics", (q, qd, tau))):
        fn = sm.functions[name]
        dms = [ca.DM(a) for a in (*args, p)]
        ext = ca.external(model.specs[name].symbol, str(model.library_path))
        method = getattr(model, name)
        h = model.handle(name)  # a new handle, params prefilled with the model's vector
        hb = model.handle(name, batch=True)
        names = [port.name for port in model.specs[name].inputs[:-1]]
        for n, a in zip(names, args):
            hb.set(n, a)  # one item broadcast over the batch
        ins = [h[n] for n in names]  # the views, resolved once by name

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
            "method": lambda m=method, a=args: m(*a),
            "method check=False": lambda m=method, a=args: m(*a, check=False),
            # The general path every other argument form takes (runtime/fastcall.py).
            "call() general path": lambda n=name, a=args: model.call(n, *a),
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
        t = compare(variants, cfg.repeats, target_s=0.03)
        c_time = t["C alone (batch/64)"].median / model.batch_size
        entry = {}
        for vname, timing in t.items():
            per_call = c_time if vname.startswith("C alone") else timing.median
            entry[vname] = {"us": us(per_call), "spread": timing.spread}
        handle_us = entry["handle"]["us"]
        interp_us = entry["interpreter fn(DM)"]["us"]
        for vname, e in entry.items():
            rows.append([name, vname, e["us"], e["us"] / handle_us, interp_us / e["us"],
                         f"{e['spread']:.0%}"])
        entry["python_overhead_us"] = handle_us - us(c_time)
        entry["n_instructions"] = int(fn.n_instructions())
        results[name] = entry
    say(table(rows, ["function", "path", "us/call", "x handle", "speed-up vs interp",
                     "spread"], "1. Per-call cost (2 modules)"))
    for name, e in results.items():
        say(f"   {name}: {e['n_instructions']} CasADi instructions; C alone "
            f"{e['C alone (batch/64)']['us']:.3f} us, Python overhead of the handle "
            f"{e['python_overhead_us']:.3f} us (handle - C)")
        checked, unchecked = e["method"]["us"], e["method check=False"]["us"]
        e["method_targets"] = {"checked_us": 3.0, "unchecked_us": 1.5,
                               "met": checked < 3.0 and unchecked < 1.5}
        say(f"   {name} method: {checked:.2f} us checked (target < 3: "
            f"{'met' if checked < 3.0 else 'missed'}), {unchecked:.2f} us with check=False "
            f"(target < 1.5: {'met' if unchecked < 1.5 else 'missed'}; issue 17 item 4)")
    return results
