"""Plotting a researcher can use. Before, one run was plotted with
``figures.fig07_task_errors({"ABSM": r}, out)`` (a dict and a directory), figure functions
returned paths, PNG at 110 dpi only, and ``reproduce`` printed nothing while it worked."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

import msrm_sym as ms
from msrm_sym.analysis import figures
from msrm_sym.cli import main


@pytest.fixture(scope="module")
def runs():
    return [ms.simulate("paper", duration=0.2, controller=c) for c in ("absm", "sm", "pd")]


def test_result_plot_draws_the_runs_own_series(runs):
    run = runs[0]
    fig = ms.plot_result(run, "q")
    assert isinstance(fig, Figure) and len(fig.axes) == 4  # 2 modules x (kappa, phi)
    for k, ax in enumerate(fig.axes):
        q_line, q_r_line = ax.get_lines()
        np.testing.assert_array_equal(q_line.get_ydata(), run.q[:, k])
        np.testing.assert_array_equal(q_r_line.get_ydata(), run.q_r[:, k])
    loads = ms.plot_result(run, "loads")
    np.testing.assert_array_equal(loads.axes[3].get_lines()[1].get_ydata(), run.tau_e_hat[:, 3])
    for kind in ("tip_error", "torques", "cables"):
        assert isinstance(ms.plot_result(run, kind), Figure)
    with pytest.raises(ValueError, match="kind must be one of"):
        ms.plot_result(run, "bode")


def test_figure_functions_take_any_number_of_runs(runs):
    fig = figures.fig12_torques(runs)
    assert isinstance(fig, Figure)
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["ABSM", "SM", "PD"]
    np.testing.assert_array_equal(fig.axes[2].get_lines()[1].get_ydata(), runs[1].tau_c[:, 2])
    bars = figures.fig13_torque_stats({"a": runs[0], "b": runs[1], "c": runs[2]})
    assert sum(len(ax.patches) for ax in bars.axes) == 2 * 3 * 4  # std, mean; 3 runs; 4 q
    assert isinstance(figures.fig07_task_errors(runs[0]), Figure)


def test_cli_format_and_dpi(tmp_path):
    assert main(["simulate", "--duration", "0.1", "--format", "pdf", "--out",
                 str(tmp_path)]) == 0
    assert (tmp_path / "fig07_task_errors.pdf").read_bytes()[:4] == b"%PDF"
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--dpi", "5", "--out", str(tmp_path)])
    assert exc.value.code == 2


def test_reproduce_reports_progress(tmp_path, monkeypatch):
    import tqdm.auto

    from msrm_sym.analysis import reproduce as reproduce_module

    bars = []
    real = tqdm.auto.tqdm

    class Spy(real):
        def __init__(self, *args, **kwargs):
            kwargs["disable"] = False  # drawn even though stderr is not a terminal here
            super().__init__(*args, **kwargs)
            bars.append(self)

    monkeypatch.setattr(tqdm.auto, "tqdm", Spy)
    monkeypatch.setattr(reproduce_module, "_draw", lambda *args: [])
    reproduce_module.reproduce(tmp_path, "paper", duration=0.01)
    (bar,) = bars
    # the paper's scenario runs the continuous-limit studies instead of the 10 kHz runs
    expected = (reproduce_module.N_RUNS + 1 - reproduce_module.N_FINE_RUNS
                + reproduce_module.tracking.n_step_runs())
    assert bar.total == expected and bar.n == bar.total


def test_a_users_figures_carry_no_paper_figure_numbers():
    """plot_result and the simulate command titled a user's run "Fig. 7" (the paper's
    number), cable axes showed an offset ("+1.5e2" above the axis), and Fig. 5 of a run
    without forces was an empty flat line."""
    import matplotlib

    matplotlib.use("Agg")
    import msrm_sym as ms
    from msrm_sym.analysis import figures

    run = ms.simulate("paper", duration=0.3, forces=[], controller="sm")
    for kind in ("tip_error", "torques", "cables", "q"):
        fig = ms.plot_result(run, kind)
        titles = [fig._suptitle.get_text() if fig._suptitle else ""] + [
            ax.get_title() for ax in fig.axes]
        assert not any("Fig." in t for t in titles), (kind, titles)
        if kind != "q":
            assert any("SM" in t for t in titles), (kind, titles)
        if kind == "cables":
            fig.canvas.draw()
            assert all(ax.yaxis.get_offset_text().get_text() == "" for ax in fig.axes)
    fig = figures.fig05_forces(run, numbered=False)
    assert any("no external force" in t.get_text() for t in fig.axes[0].texts)
    assert "Fig. 5" in figures.fig05_forces(run, numbered=True).axes[0].get_title()  # reproduce
