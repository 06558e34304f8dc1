"""A property of every scenario file: bad input is exit status 2 within 2 s, and accepted
input runs to finite results whose every bounded signal lies within its declared limit (or
is reported as diverged, status 1, naming the signal); never an internal error.

The files are drawn by hypothesis from valid and invalid values of the keys a user sets most
(durations, periods, gains, uncertainty, limits, charts, actuation, force pulses, robot
parameters and module counts), written as TOML and run through ``msrm-sym simulate``.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import tomli_w
from emitter_cases import LIBM_RTOL, worst_relative
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from msrm_sym.cli import main
from msrm_sym.simulation.divergence import SIGNALS, limit_value
from msrm_sym.simulation.result import load_result

#: (section, key, bad value): each a file the CLI must refuse with status 2.
FAULTS = [
    (section, key, value)
    for section, key in (("run", "duration"), ("run", "period"), ("run", "kappa_limit"),
                         ("run", "force_limit"), ("controller", "K_I"), ("robot", "mass"),
                         ("uncertainty", "level"))
    for value in (True, "1.0", -1.0, float("nan"), [1.0])
] + [("run", "duration", 1e308), ("run", "period", 1e-300), ("run", "period", 0.0),
     ("run", "actuation", "pneumatic"), ("controller", "name", "lqr"),
     # K_I * period >= 2 at every drawn period (2500 was no fault at 5e-4: 1.25)
     ("controller", "K_I", 5000.0), ("robot", "n_modules", 0), ("robot", "n_modules", 9),
     ("robot", "n_modules", 10**11), ("robot", "n_modules", 1e30),
     ("uncertainty", "level", 1.5), ("uncertainty", "seed", -3), ("run", "initial_q", [0.1]),
     ("forces", "end", -1.0), ("forces", "force", [1.0, 2.0]), ("run", "bogus", 1.0)]


@st.composite
def scenario_files(draw) -> dict:
    """A scenario file: valid values of the keys a user sets most, and in half of the
    draws one fault from FAULTS."""
    run = {"duration": draw(st.sampled_from([0.01, 0.02, 0.05])),
           "period": draw(st.sampled_from([1e-3, 2e-3, 5e-4])),
           "actuation": draw(st.sampled_from(["torque", "tendons"])),
           "kappa_limit": draw(st.sampled_from([40.0, 0.5, 0.02]))}
    if draw(st.booleans()):
        run["force_limit"] = draw(st.sampled_from([1e4, 0.05]))
    controller = {"name": draw(st.sampled_from(["absm", "sm", "pd"])),
                  "K_I": draw(st.sampled_from([50.0, 200.0]))}
    if draw(st.booleans()):
        controller["gains"] = {"eta": draw(st.sampled_from([1000.0, 10.0])),
                               "sigma": draw(st.sampled_from([0.0, 10.0]))}
    data = {"robot": {"n_modules": 2, "mass": draw(st.sampled_from([0.25, 0.4]))},
            "model": {"parametrisation": draw(st.sampled_from(["kappa_phi",
                                                                "curvature_vector"]))},
            "run": run, "controller": controller,
            "uncertainty": {"level": draw(st.sampled_from([0.0, 0.1, 0.25])),
                            "mode": draw(st.sampled_from(["uniform", "random"])),
                            "seed": draw(st.sampled_from([0, 7]))}}
    if draw(st.booleans()):
        data["forces"] = [{"start": 0.0, "end": draw(st.sampled_from([0.01, 1.0])),
                           "force": draw(st.sampled_from([[1.0, 0.0, 0.0], [0.0, 50.0, 0.0],
                                                          [-3.0, 1.5, 0.0]]))}]
    if draw(st.booleans()):
        section, key, value = draw(st.sampled_from(FAULTS))
        if section == "forces":
            data["forces"] = [{"start": 0.0, "end": 1.0, "force": [1.0, 0.0, 0.0],
                               key: value}]
        else:
            data[section][key] = value
        data["_fault"] = f"{section}.{key} = {value!r}"
    return data


def _toml(data: dict) -> str | None:
    """The TOML text, or None for a value TOML cannot hold (NaN is fine, so is 1e308)."""
    try:
        return tomli_w.dumps(data)
    except (TypeError, ValueError):
        return None


def _within_declared_bounds(run) -> None:
    """Every bounded signal of a successful run is finite and within its limit."""
    sc = run.scenario
    series = {"q": run.q, "qd": run.qd, "q_r": run.q_r, "qd_r": run.qd_r, "tau_c": run.tau_c,
              "r": run.tau_e_hat, "Dhat": run.d_hat}
    for name, values in series.items():
        assert np.isfinite(values).all(), name
    kind = {name: k for name, _, k in SIGNALS}
    rate = max(limit_value(sc, "kappa_rate_limit"), limit_value(sc, "phi_rate_limit"))
    for name, values in series.items():
        if kind[name] == "force":
            assert np.abs(values).max() <= limit_value(sc, "force_limit"), name
        elif kind[name] == "adaptation":
            assert np.abs(values).max() <= limit_value(sc, "adaptation_limit"), name
        elif sc.model.parametrisation == "curvature_vector":
            bound = limit_value(sc, "kappa_rate_limit" if kind[name] == "rate"
                                else "kappa_limit")
            assert np.hypot(values[:, 0::2], values[:, 1::2]).max() <= bound, name
        elif kind[name] == "configuration":
            assert np.abs(values[:, 0::2]).max() <= limit_value(sc, "kappa_limit"), name
            assert np.abs(values[:, 1::2]).max() <= limit_value(sc, "phi_limit"), name
        else:
            assert np.abs(values).max() <= rate, name
    assert all(math.isfinite(v) for v in run.metrics["vs_reference"]["sum"].values())


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=scenario_files())
def test_every_scenario_file_is_refused_fast_or_runs_within_its_bounds(tmp_path, capsys,
                                                                        data):
    fault = data.pop("_fault", None)
    text = _toml(data)
    if text is None:
        return
    path = tmp_path / "scenario.toml"
    path.write_text(text)
    out = tmp_path / "out"
    start = time.perf_counter()
    code = main(["simulate", "--scenario", str(path), "--out", str(out)])
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err
    assert "internal error" not in err, err
    if fault is not None:
        assert code == 2, (fault, code, err)
    if code == 2:
        assert elapsed < 2.0, (elapsed, err)
        assert err.strip().count("\n") == 0, err  # one line
        return
    if code == 1:
        assert "diverged" in err, err
        return
    assert code == 0, err
    _within_declared_bounds(load_result(out / "run.npz"))


@pytest.mark.parametrize("seed", range(20))
def test_random_valid_scenarios_run_the_same_in_both_engines(seed):
    """20 random valid scenarios (plants, controllers, charts, forms, actuation) give the
    same records in the fused and the Python engine, to the engines' stated tolerance
    (LIBM_RTOL: the Python engine's compiled step is the committed C, with libm's sin, cos
    and tanh; docs/design.md §8), and round-trip through TOML exactly. (It compared bits,
    which held over these 50 ticks while only sin and cos differed, and failed for every
    sliding-mode run once the simulation libraries took their own tanh.)"""
    import msrm_sym as ms
    from msrm_sym.simulation.scenario import scenario_from_toml

    rng = np.random.default_rng(seed)
    keys = {"duration": 0.05, "controller": ["absm", "sm", "pd"][seed % 3],
            "pu": float(rng.choice([0.0, 0.1, 0.25])), "uncertainty_mode": "random",
            "seed": int(rng.integers(0, 1000)),
            "model.parametrisation": ["kappa_phi", "curvature_vector"][seed % 2],
            "run.actuation": ["torque", "tendons"][(seed // 2) % 2],
            "forces": [{"start": 0.0, "end": 0.03,
                        "force": [float(v) for v in rng.uniform(-2, 2, 3)]}]}
    sc = ms.load_scenario("paper", **keys)
    assert scenario_from_toml(sc.to_toml()) == sc
    fused, loop = (ms.simulate(sc, engine=e) for e in ("fused", "python"))
    for name in ("q", "qd", "tau_c", "q_r", "tau_e_hat", "d_hat"):
        assert worst_relative(getattr(fused, name), getattr(loop, name)) < LIBM_RTOL, name
    _within_declared_bounds(fused)
