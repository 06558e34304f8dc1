"""msrm_sym.layout: one layout per vector (names, units, defaults, ranges) and the parameter
ranges."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.control.gains import ControlOptions, Gains, gains_vector, options_vector
from msrm_sym.control.profiles import table2_vector


def test_huge_mass_is_refused_with_name_value_and_range():
    """RobotParams(mass=1e160) was accepted and gave finite but wrong
    forward_dynamics (1e200 gave zeros); it must raise, naming the parameter, the value and
    the valid range."""
    with pytest.raises(ValueError, match=r"mass = 1e\+160 kg is outside its valid range "
                                         r"\[0\.0001, 1000\] kg"):
        ms.RobotParams(mass=1e160)
    with pytest.raises(ValueError, match=r"mass = 1e\+200 kg"):
        ms.RobotParams(mass=1e200)


@pytest.mark.parametrize("entry", layout.params().entries, ids=lambda e: e.name)
def test_every_physical_parameter_is_bounded_on_both_sides(entry):
    """Every physical parameter has a finite upper bound, and just outside either bound the
    dataclass refuses it with a message naming it."""
    assert math.isfinite(entry.high) and entry.low >= 0.0
    with pytest.raises(ValueError, match=rf"^{entry.name}\b"):
        ms.RobotParams(**{entry.name: entry.high * 1.01})
    if entry.low > 0.0:
        with pytest.raises(ValueError, match=rf"^{entry.name}\b"):
            ms.RobotParams(**{entry.name: entry.low * 0.99})
    ms.RobotParams(**{entry.name: entry.low})  # the bounds themselves are valid
    ms.RobotParams(**{entry.name: entry.high})


def test_dynamics_stay_accurate_at_every_corner_of_the_valid_box():
    """The ranges are where the float64 model is accurate: at every corner of the box of the
    dynamic parameters, forward_dynamics agrees with the 20-digit SymPy/mpmath reference
    model to 1e-7 relative (the reasoning of msrm_sym.layout's module docstring)."""
    from msrm_sym.reference.derivation import derive
    from msrm_sym.reference.numeric import evaluate, to_float
    from msrm_sym.symbolic.model_functions import Structure, model_functions

    forward = model_functions(Structure(2))["forward_dynamics"].function
    reference = derive(2, "tip")
    lay = layout.params(2)
    names = ("length", "mass", "J_psi", "J_phi", "k_psi", "k_phi")
    bounds = [(lay.entry(n).low, lay.entry(n).high) for n in names]
    qd, tau = np.array([0.5, -0.2, 0.3, 0.1]), np.array([0.01, 0.02, -0.01, 0.0])
    worst = 0.0
    for corner in itertools.product(*bounds):
        p = ms.RobotParams(**dict(zip(names, corner, strict=True)))
        q = np.array([0.7 / p.length, 0.3, -0.4 / p.length, 1.1])  # bending angles O(1)
        v = p.to_vector()
        got = np.asarray(forward(q, qd, tau, v)).ravel()
        want = np.asarray(to_float(evaluate(reference, q, qd, tau, v, dps=20))["qdd"],
                          dtype=float).ravel()
        worst = max(worst, np.linalg.norm(got - want) / np.linalg.norm(want))
    assert worst < 1e-7


def test_parameter_vector_order_is_the_documented_one():
    """params = [r, l, m, k_psi, k_phi, J_psi, J_phi, d_psi, d_phi] per module, then g
    (params.py docstring): mass of module i (0-based) at 9 i + 2, gravity last."""
    lay = layout.params(3)
    assert lay.size == 28 and lay.stride == 9
    assert [lay.index("mass", repetition=i) for i in range(3)] == [2, 11, 20]
    assert lay.index("gravity") == 27
    p = ms.RobotParams(n_modules=3, mass=0.4, J_phi=2e-3)
    view = lay.view(p.to_vector())
    np.testing.assert_array_equal(view["mass"], [0.4, 0.4, 0.4])
    np.testing.assert_array_equal(view["J_phi"], [2e-3, 2e-3, 2e-3])
    assert view["gravity"][0] == 9.81


def test_defaults_are_the_papers_tables():
    """Table 1 gains, Table 2 variable profile and Table 3 parameters as the defaults."""
    g = layout.gains().view(layout.gains().defaults())
    table1 = {"K_P": 125, "K_D": 5, "eps": 2.9, "nu": 1.9, "gamma": 1.1, "lambda": 10.5,
              "delta": 0.05, "eta": 1000}
    for name, value in table1.items():
        assert g[name][0] == value, name
    prof = layout.profile().defaults()
    np.testing.assert_array_equal(
        prof, [15, 10, math.pi / 5, 0, 0, 0, 1, 1, 30, 20, math.pi / 2])
    np.testing.assert_array_equal(prof, table2_vector())
    par = layout.params(2).view(layout.params(2).defaults())
    assert (par["length"][0], par["mass"][0], par["J_psi"][0]) == (0.15, 0.25, 4.5e-3)


def test_options_vector_puts_options_where_the_layout_says():
    """The controller choice is the index in CONTROLLERS, flags are 0/1, by name, in the
    options vector; the gains vector holds numbers only."""
    opts = ControlOptions(controller="pd", adaptation="torque", load_compensation="ideal",
                          observer="paper", period=2e-3)
    g = layout.gains().view(gains_vector(Gains(K_P=7.0), opts))
    v = layout.options().view(options_vector(opts))
    assert v["controller"][0] == layout.CONTROLLERS.index("pd") == 2
    assert (g["K_P"][0], g["dt"][0]) == (7.0, 2e-3)
    assert (v["adapt_torque_units"][0], v["comp_observer"][0], v["comp_ideal"][0],
            v["observer_coriolis"][0]) == (1.0, 0.0, 1.0, 0.0)
    assert layout.options().entry("controller").range_text() == "{absm=0, sm=1, pd=2}"
    assert not any(e.flag or e.choices for e in layout.gains().entries)
    assert all(e.flag or e.choices for e in layout.options().entries)


def test_views_split_blocks_of_2n():
    """State and log views: each block of 2n in the documented order."""
    st = layout.state(2)
    vec = np.arange(st.size, dtype=float)
    np.testing.assert_array_equal(st.view(vec)["q_r"], [12, 13, 14, 15])
    log = layout.log(2)
    rows = np.tile(np.arange(log.size, dtype=float), (3, 1))  # a stack of ticks
    assert log.view(rows)["vdot_exact"].shape == (3, 1)
    assert log.view(rows)["vdot_exact"][0, 0] == 9 * 4 + 1
    # 9 blocks of 2n, 6 scalars, then tension, pressure (3n), tau_unrealised (2n), three
    # per-module entries (n) and q_des (2n): 18 n + 6 + 13 n = 68 for n = 2.
    with pytest.raises(ValueError, match="68 entries"):
        log.view(np.zeros(41))
    with pytest.raises(KeyError, match="no entry 'nope'"):
        log.view(rows)["nope"]


def test_pack_and_check_vector_name_the_bad_entry():
    lay = layout.params(2)
    with pytest.raises(ValueError, match=r"unknown params entr\(ies\) \['mas'\]"):
        lay.pack({"mas": 1.0})
    bad = lay.defaults()
    bad[lay.index("length", repetition=1)] = 50.0
    with pytest.raises(ValueError, match=r"length\[2\].*outside its valid range"):
        lay.check_vector(bad)
    with pytest.raises(ValueError, match=r"shape \(19,\)"):
        lay.check_vector(np.zeros(18))


def test_manifest_lists_every_layout_with_units_and_ranges():
    manifest = ms.codegen.load_manifest(ms.codegen.GENERATED_DIR)
    layouts = manifest["layouts"]
    assert set(layouts) == {"params", "gains", "options", "actuators", "profile", "trajectory",
                            "state", "log", "record", "forces"}
    mass = next(e for e in layouts["params"]["entries"] if e["name"] == "mass")
    assert (mass["unit"], mass["range"], mass["offset"]) == ("kg", "[0.0001, 1000]", 2)
    controller = layouts["options"]["entries"][0]
    assert controller["choices"] == {"absm": 0, "sm": 1, "pd": 2}
    for lay in layouts.values():
        for e in lay["entries"]:
            assert e["unit"] and e["doc"] and "range" in e


def test_profile_period_is_the_common_period_or_none():
    """Table 2: lcm(10 s, 4 s) = 20 s; constant: 0; incommensurate frequencies: None."""
    from msrm_sym.control.profiles import ParametricProfile, table2_invariable, table2_variable

    assert table2_variable().period() == pytest.approx(20.0, rel=1e-15)
    assert table2_invariable().period() == 0.0
    odd = ParametricProfile(m0=2.0, m1=1.0, wm=1.0, k0=3.0, k1=1.0, wk=math.sqrt(2.0))
    assert odd.period() is None
    thirds = ParametricProfile(m0=2.0, m1=1.0, wm=3.0, k0=3.0, k1=1.0, wk=2.0)
    assert thirds.period() == pytest.approx(2.0 * math.pi, rel=1e-12)  # lcm(2pi/3, pi)


def test_cached_slices_and_indices_leave_no_shared_mutable_state():
    """A layout computes its slices and indices once (a run asked for them ~1,500 times):
    what one caller does with them cannot change another's, and a layout whose caches are
    filled still equals (and hashes as) a fresh copy of itself."""
    import dataclasses

    lay = layout.params(2)
    fresh = dataclasses.replace(lay)
    first = lay.slices()
    first["mass"] = slice(0, 0)
    first["extra"] = slice(1, 2)
    assert lay.slices() == fresh.slices() and "extra" not in lay.slices()
    idx = lay.indices("mass")
    with pytest.raises(ValueError, match="read-only"):
        idx[0] = 99
    assert lay.indices("mass").tolist() == [lay.index("mass", 0, r) for r in range(2)]
    assert lay == dataclasses.replace(lay) and hash(lay) == hash(dataclasses.replace(lay))


def test_every_default_vector_is_reachable_from_ms():
    """The default vectors lived only in msrm_sym.layout.<name>().defaults(), which no user
    document mentioned (the README's LQR example imported log_size from an internal
    module): ms.defaults(name, n) gives each, checked against the paper's tables."""
    gains = ms.defaults("gains")
    assert gains[layout.gains().index("K_P")] == 125.0  # Table 1
    assert gains[layout.gains().index("dt")] == 1e-3
    params = ms.defaults("params", 3)
    assert params.size == 9 * 3 + 1 and params[layout.params(3).index("length", repetition=2)] \
        == 0.15  # Table 3
    assert ms.defaults("profile")[layout.profile().index("k0")] == 30.0  # Table 2
    assert np.all(ms.defaults("log", 2) == 0) and ms.defaults("log", 2).size == layout.log(2).size
    assert ms.vector("state", 4).size == 40
    with pytest.raises(ValueError, match="vector must be one of"):
        ms.defaults("gain")


def test_gains_round_trip_through_the_step_vector():
    """Gains had no to_vector (RobotParams has): to_vector(period) is the step's input and
    from_vector reads one back, checked."""
    g = ms.Gains(K_P=7.0, sigma=3.0, K_I=50.0)
    v = g.to_vector(period=5e-4)
    assert v[layout.gains().index("dt")] == 5e-4 and v[layout.gains().index("K_P")] == 7.0
    assert ms.Gains.from_vector(v) == g
    bad = v.copy()
    bad[layout.gains().index("K_D")] = -1.0
    with pytest.raises(ValueError, match="K_D"):
        ms.Gains.from_vector(bad)
