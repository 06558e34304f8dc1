"""Figures: each series is drawn from the run it belongs to, and what the labels claim holds."""

from __future__ import annotations

import types

import matplotlib.pyplot as plt
import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis import figures
from msrm_sym.simulation.scenario import ForcePulse, Scenario


def _fake_run(true_load: np.ndarray, estimate: np.ndarray, t: np.ndarray):
    """A stand-in for a SimulationResult with the fields Fig. 6 reads."""
    scenario = Scenario().replace(duration=float(t[-1] + (t[1] - t[0])),
                                  period=float(t[1] - t[0]), K_I=50.0,
                                  forces=(ForcePulse(0.5, 0.8, (1.0, 0.0, 0.0)),))
    return types.SimpleNamespace(t=t, tau_e=true_load, tau_e_hat=estimate, scenario=scenario)


def _lines_by_gid(fig) -> dict:
    return {line.get_gid(): line for ax in fig.axes for line in ax.get_lines()
            if line.get_gid()}


def test_fig06_pairs_every_estimate_with_its_own_runs_load(tmp_path, monkeypatch):
    """Fig. 6 drew every observer-gain estimate against the first (K_I = 50)
    run's true load, so larger K_I looked worse. Three runs with distinct true loads (offsets
    1, 2, 3 and different shapes): each run's true-load line must be its own load, and the
    plotted error must be its estimate minus its own load."""
    t = np.arange(100) * 0.01
    rng = np.random.default_rng(3)
    runs = {}
    for j, label in enumerate(("K_I = 50", "K_I = 200", "K_I = 1000")):
        load = (j + 1.0) + np.outer(np.sin((j + 1) * t), np.arange(1, 5))
        runs[label] = _fake_run(load, load + 1e-2 * rng.standard_normal(load.shape), t)
    drawn = []
    save = figures._save

    def keep(fig, *args, **kwargs):  # the figure as written to the file
        drawn.append(_lines_by_gid(fig) | {"_all": [ln for ax in fig.axes for ln in
                                                    ax.get_lines()]})
        drawn[-1]["_texts"] = " ".join(t.get_text() for t in fig.texts) + " ".join(
            a.get_text() for ax in fig.axes for a in ax.texts)
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(figures, "_save", keep)
    path = figures.fig06_estimated_loads(runs, tmp_path)
    assert path.is_file() and path.stat().st_size > 0
    (lines,) = drawn
    for label, run in runs.items():
        for k in range(4):
            assert any(np.array_equal(np.asarray(ln.get_ydata(), float), run.tau_e[:, k])
                       for ln in lines["_all"]), f"no line draws {label}'s true load, q[{k}]"
    for label, run in runs.items():
        for k in range(4):
            true, estimate = lines[f"true|{label}|{k}"], lines[f"estimate|{label}|{k}"]
            np.testing.assert_array_equal(true.get_xdata(), t)
            np.testing.assert_array_equal(true.get_ydata(), run.tau_e[:, k])
            np.testing.assert_array_equal(estimate.get_ydata(), run.tau_e_hat[:, k])
            assert true.get_color() == estimate.get_color()  # paired in the legend too
            error = lines[f"error|{label}|{k}"].get_ydata()
            np.testing.assert_allclose(error, run.tau_e_hat[:, k] - run.tau_e[:, k],
                                       atol=1e-15)
            # the fake estimates are within 0.05 of their own load, >= 0.9 off the others'
            assert np.abs(error).max() < 0.05
    assert "model mismatch" in lines["_texts"] and "not a load" in lines["_texts"]


def test_fig06_drawing_returns_the_figure():
    """The drawing half of Fig. 6 returns its Figure (for notebooks), one column per
    coordinate of any robot (here 3 modules, 6 coordinates)."""
    t = np.arange(50) * 0.01
    load = np.outer(t, np.arange(6))
    fig = figures.draw_fig06_estimated_loads({"a": _fake_run(load, load, t)})
    try:
        assert len(fig.axes) == 12
        assert [ax.get_title() for ax in fig.axes[:6]][5] == r"$\phi_3$"
    finally:
        plt.close(fig)


def test_fig06_t0_excursion_is_the_model_mismatch_not_an_observer_transient():
    """Fig. 6 now labels the estimates' excursion right after t = 0 (no load
    yet) as the model mismatch D seen while the robot moves from its bent initial pose to the
    set point. Check the claim: it scales with the uncertainty (pu = 0.25 vs 0.10, D is
    proportional to pu under uniform scaling), nearly vanishes with an exact model (pu = 0:
    only the zero-order-hold residue), and is exactly zero when the run starts at rest at the
    set point (so it is not the observer's own start-up from p(0))."""
    def peak(**kw):
        run = ms.simulate("paper", controller="absm", K_I=1000.0, duration=0.5, **kw)
        return np.abs(run.tau_e_hat - run.tau_e).max(axis=0)

    at_10, at_25 = peak(pu=0.10), peak(pu=0.25)
    assert at_25[3] / at_10[3] == pytest.approx(2.5, rel=0.1)
    assert peak(pu=0.0)[3] < 0.1 * at_10[3]
    np.testing.assert_array_equal(peak(pu=0.10, initial_q=(0.0, 0.0, 0.0, 0.0)), 0.0)


def test_fig06_text_names_the_coordinate_the_runs_show():
    """Reproduces: the Fig. 6 report text said "largest on phi_2" whatever the runs showed (a
    user scenario, another n). The coordinate now comes from the runs' pre-load peaks."""
    from msrm_sym.analysis.report import _fig06_section

    errors = {"K_I = 10": {"rms_error": [1.0] * 6,
                           "peak_before_load": [0.1, 0.2, 0.3, 0.05, 0.0, 0.0]},
              "K_I = 100": {"rms_error": None}}
    text = "\n".join(_fig06_section(errors))
    assert "largest on kappa_2" in text and "phi_2" not in text.split("## Fig. 6")[1].split(
        "The excursion")[1]
