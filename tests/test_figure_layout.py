"""Every figure kind, drawn for a 3-module user scenario, is readable.

A user met tick labels that overprinted each other (the Monte Carlo histograms on a narrow
IAE range, the 3D shape axes), offset notation ("1e-5", "+1.2e2" above an axis), a title
clipped at the figure's edge, paper figure numbers on plots of their own run, Fig. 5 as a flat
line and Fig. 6's caption speaking of pulses for a scenario without forces, Fig. 13's bars
invisible beside a coordinate 100x larger, shape legends that did not explain the force
arrow or the frame triads, ``ms.animate`` silent for half a minute, and a report on their
scenario quoting the paper's 3.5 N pulses and Table 2. Each figure here is drawn on a canvas
and the window extents of its text (tick labels, titles, axis labels, legends, captions) are
compared.
"""

from __future__ import annotations

import importlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402

import msrm_sym as ms  # noqa: E402
from msrm_sym.analysis import animation, figures, figures_claims, shape  # noqa: E402
from msrm_sym.analysis import reproduce as reproduce_module  # noqa: E402

#: The module (``msrm_sym.analysis.studies.montecarlo`` is also the name of its function).
montecarlo_module = importlib.import_module("msrm_sym.analysis.studies.montecarlo")

#: The module's fixtures (runs, a Monte Carlo, a reproduction) are built once, on one worker.
pytestmark = pytest.mark.xdist_group("figure_layout")

#: A user's robot: 3 modules, its own impedance profile, no external force.
SCENARIO = """
[robot]
n_modules = 3
mass = 0.2
length = 0.12

[run]
duration = 0.3
initial_q = [0.02, -0.02, 0.02, -0.02, 0.02, -0.02]

[controller]
name = "sm"

[impedance.profile]
m0 = 12.0
m1 = 3.0
wm = 2.0
beta = 1.0
alpha = 1.5
k0 = 35.0
"""
CONTROLLERS = ("absm", "sm", "pd")
PULSE = {"start": 0.1, "end": 0.2, "force": [2.0, 1.0, 0.0]}


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("user") / "my_robot.toml"
    path.write_text(SCENARIO)
    return path


@pytest.fixture(scope="module")
def runs(scenario_file):
    """Label -> run of every controller on the user scenario (0.3 s)."""
    return {c.upper(): ms.simulate(scenario_file, controller=c) for c in CONTROLLERS}


@pytest.fixture(scope="module")
def loaded(scenario_file):
    """SM on the user scenario with one tip force pulse (for arrows and Fig. 5's lines)."""
    return ms.simulate(scenario_file, controller="sm", forces=[PULSE])


@pytest.fixture(scope="module")
def montecarlo_figures(scenario_file, tmp_path_factory):
    """The two figures ``montecarlo`` writes for 8 plants of the user scenario (its IAE
    spans less than a decade per controller), as it wrote them."""
    drawn = {}

    def keep(name, real):
        def draw(*args, **kwargs):
            drawn[name] = real(*args, **kwargs)
            return drawn[name]
        return draw

    with pytest.MonkeyPatch.context() as patch:
        for name in ("iae_boxplot", "controller_summaries"):
            patch.setattr(montecarlo_module, name, keep(name, getattr(montecarlo_module, name)))
        ms.montecarlo(runs=8, pu=0.1, scenario=str(scenario_file), workers=1, progress=False,
                      out=tmp_path_factory.mktemp("montecarlo"))
    return drawn


def _claims_figure(runs):
    """The configuration-error figure as ``_save`` lays it out, before it is written."""
    drawn = []
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(figures_claims, "_save", lambda fig, *a, **k: drawn.append(fig))
        figures_claims.fig_configuration_errors(runs, "unused")
    fig = drawn[0]
    fig.tight_layout()
    return fig


def _animation_frame(run):
    """The animation's figure after its first frame is drawn (the clock, the arrow)."""
    fig, anim = animation._build(run, animation.frame_indices(run.t, max_frames=4), fps=15,
                                 dpi=80, size=5.0, frames=True, tendons=False, setpoint=True,
                                 force_scale=shape.FORCE_SCALE)
    fig.canvas.draw()  # FuncAnimation draws its first frame on the first draw
    fig._keep_animation = anim
    return fig


def _plot_result(kind: str):
    return lambda runs, loaded, mc: ms.plot_result(runs["SM"], kind)


#: Every figure kind a user's run can be drawn into: name -> builder(runs, loaded run, the
#: Monte Carlo figures).
FIGURE_KINDS = {
    **{f"plot_result:{kind}": _plot_result(kind) for kind in figures.PLOT_KINDS},
    "fig05_forces (no force)": lambda runs, loaded, mc: figures.fig05_forces(runs),
    "fig05_forces (a pulse)": lambda runs, loaded, mc: figures.fig05_forces(loaded),
    "fig06_estimated_loads": lambda runs, loaded, mc: figures.fig06_estimated_loads(runs),
    "fig07_task_errors": lambda runs, loaded, mc: figures.fig07_task_errors(runs),
    "fig08_rmse": lambda runs, loaded, mc: figures.fig08_rmse(runs),
    "fig09_cables": lambda runs, loaded, mc: figures.fig09_cables(runs),
    "fig10_vdot": lambda runs, loaded, mc: figures.fig10_vdot(runs),
    "fig11_phase": lambda runs, loaded, mc: figures.fig11_phase(runs),
    "fig12_torques": lambda runs, loaded, mc: figures.fig12_torques(runs),
    "fig13_torque_stats": lambda runs, loaded, mc: figures.fig13_torque_stats(runs),
    "configuration_errors": lambda runs, loaded, mc: _claims_figure(runs),
    "plot_shape": lambda runs, loaded, mc: ms.plot_shape(loaded, t=[0.0, 0.15, 0.29],
                                                         reference=True),
    "shape_snapshots": lambda runs, loaded, mc: shape.draw_shape_snapshots(
        {"SM": loaded, "PD": runs["PD"]}),
    "animation frame": lambda runs, loaded, mc: _animation_frame(loaded),
    "montecarlo_iae": lambda runs, loaded, mc: mc["iae_boxplot"],
    "montecarlo_controllers": lambda runs, loaded, mc: mc["controller_summaries"],
}


def _drawn_tick_labels(axis) -> list:
    """The tick labels ``axis`` draws: those of its ticks inside the view interval."""
    lo, hi = sorted(axis.get_view_interval())
    slack = 1e-9 * ((hi - lo) or 1.0)
    labels = []
    for locs, get in ((axis.get_majorticklocs(), axis.get_major_ticks),
                      (axis.get_minorticklocs(), axis.get_minor_ticks)):
        for tick, loc in zip(get(len(locs)), locs):
            if lo - slack <= loc <= hi + slack:
                labels += [tick.label1, tick.label2]
    return labels


def texts_of(fig) -> list[tuple[str, object]]:
    """(where, Text) of every text the figure can draw, each once."""
    found = []
    for i, ax in enumerate(fig.axes):
        items = [("title", ax.title), ("left title", ax._left_title),
                 ("right title", ax._right_title)]
        for name in ("xaxis", "yaxis", "zaxis"):
            axis = getattr(ax, name, None)
            if axis is not None:
                items += [(f"{name} label", axis.label), (f"{name} offset",
                                                          axis.get_offset_text())]
                items += [(f"{name} tick", label) for label in _drawn_tick_labels(axis)]
        items += [("text", t) for t in ax.texts]
        if ax.get_legend() is not None:
            items += [("legend", t) for t in ax.get_legend().get_texts()]
        found += [(f"axes {i} {where}", text) for where, text in items]
    if fig._suptitle is not None:
        found.append(("suptitle", fig._suptitle))
    found += [("figure text", t) for t in fig.texts]
    for legend in fig.legends:
        found += [("figure legend", t) for t in legend.get_texts()]
    unique, seen = [], set()
    for where, text in found:
        if id(text) not in seen:
            seen.add(id(text))
            unique.append((where, text))
    return unique


def layout_problems(fig) -> list[str]:
    """Overlapping texts, texts outside the canvas and offset texts of ``fig``, drawn."""
    if not hasattr(fig.canvas, "get_renderer"):
        FigureCanvasAgg(fig)  # a Figure made without pyplot (analysis/drawing.py)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    width, height = fig.canvas.get_width_height()
    boxes, problems = [], []
    for where, text in texts_of(fig):
        if not text.get_visible() or not text.get_text().strip():
            continue
        box = text.get_window_extent(renderer)
        if "offset" in where:
            problems.append(f"offset text {text.get_text()!r} on {where}")
        if box.x0 < -1 or box.y0 < -1 or box.x1 > width + 1 or box.y1 > height + 1:
            problems.append(f"{where} {text.get_text()!r} leaves the {width}x{height} canvas")
        boxes.append((where, text.get_text(), box))
    for i, (where_a, text_a, a) in enumerate(boxes):
        for where_b, text_b, b in boxes[:i]:
            if (min(a.x1, b.x1) - max(a.x0, b.x0) > 1
                    and min(a.y1, b.y1) - max(a.y0, b.y0) > 1):
                problems.append(f"{where_a} {text_a!r} overlaps {where_b} {text_b!r}")
    return problems


def all_text(fig) -> str:
    return "\n".join(text.get_text() for _, text in texts_of(fig))


@pytest.fixture(scope="module")
def drawn(runs, loaded, montecarlo_figures):
    """kind -> its Figure, drawn once for the whole module (closed at its end)."""
    cache = {}

    def get(kind: str):
        if kind not in cache:
            cache[kind] = FIGURE_KINDS[kind](runs, loaded, montecarlo_figures)
        return cache[kind]

    yield get
    for fig in cache.values():
        plt.close(fig)


@pytest.mark.parametrize("kind", list(FIGURE_KINDS))
def test_no_text_overlaps_in_a_users_figure(kind, drawn):
    """No two texts of the figure overlap, none leaves the canvas, no axis has an offset
    text, and no paper figure number titles a user's run."""
    fig = drawn(kind)
    problems = layout_problems(fig)
    assert not problems, "\n".join(problems)
    assert "Fig." not in all_text(fig)


def test_the_checker_sees_overlaps_and_offsets():
    """The layout check itself: two texts on one spot, a text past the edge and an offset
    multiplier are each reported."""
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0.0, 1.0], [0.0, 2e-6])
    ax.text(0.5, 0.5, "here", transform=ax.transAxes)
    ax.text(0.5, 0.5, "again", transform=ax.transAxes)
    fig.text(0.95, 0.5, "past the right edge")
    problems = "\n".join(layout_problems(fig))
    plt.close(fig)
    assert "'again' overlaps" in problems and "leaves the" in problems
    assert "offset text '1e" in problems


@pytest.mark.parametrize("values", [(-4e-5, 2.2e-5), (120.0, 120.004), (0.0185, 0.0201),
                                    (0.0, 2e7)])
def test_tick_labels_are_complete_and_clear_of_each_other(values):
    """Each tick label, read back as a number, is its tick's value (no offset or common
    factor left out), and on a narrow axis long labels get fewer ticks instead of
    overprinting (matplotlib chose 9 ticks for "0.0185" ... "0.0201" on 1.6 inches)."""
    from msrm_sym.analysis.drawing import finish_layout

    fig, ax = plt.subplots(figsize=(2.2, 1.8))
    ax.plot(values, values[::-1])
    finish_layout(fig)
    problems = layout_problems(fig)
    for axis in (ax.xaxis, ax.yaxis):
        locs = axis.get_majorticklocs()
        texts = [lab.get_text() for lab in axis.get_majorticklabels()]
        assert len(locs) >= 2
        read = [float(t.replace("\N{MINUS SIGN}", "-")) for t in texts]
        np.testing.assert_allclose(read, locs, rtol=1e-9, atol=1e-12 * np.abs(locs).max())
    plt.close(fig)
    assert not problems, problems


def test_user_figures_are_titled_by_their_runs_and_scenario(drawn):
    """A user's figure names its controllers and scenario (here: 3 modules, no force)."""
    for kind in ("plot_result:q", "plot_result:tip_error", "fig13_torque_stats",
                 "fig10_vdot"):
        text = all_text(drawn(kind))
        assert "SM" in text and "3-module robot" in text and "no external force" in text


def test_fig05_without_forces_draws_a_note_not_flat_lines(drawn, loaded):
    fig = drawn("fig05_forces (no force)")
    assert not fig.axes[0].get_lines()
    assert "no external force in this scenario" in all_text(fig)
    lines = drawn("fig05_forces (a pulse)").axes[0].get_lines()
    np.testing.assert_array_equal(lines[0].get_ydata(), loaded.force[:, 0])


def test_fig06_caption_of_a_scenario_without_forces_speaks_of_no_pulse(drawn):
    fig = drawn("fig06_estimated_loads")
    caption = " ".join(t.get_text() for t in fig.texts).replace("\n", " ")
    assert "pulse" not in caption and "no external force" in caption.lower()
    assert "K_I" not in caption  # the runs share one K_I: nothing to say about it


def test_fig10_unit_is_a_power(drawn):
    """V of Eq. 29 is a sum of works (K_d [N m^2 per 1/m] x kappa^2 [1/m^2] = N m, and N m
    per rad x rad^2 on phi), so dV/dt is in W."""
    assert drawn("fig10_vdot").axes[0].get_ylabel() == "dV/dt [W]"


def test_fig13_every_coordinates_bars_fill_their_scale(drawn, runs):
    """Each coordinate's largest bar (standard deviation and mean of tau_c, computed here
    from the runs) takes at least a third of the height of the axes it is drawn in; on one
    shared axis the kappa bars were under a fifth of the phi bars."""
    fig = drawn("fig13_torque_stats")
    fig.canvas.draw()
    for stat in (np.std, np.mean):
        values = np.array([stat(run.tau_c, axis=0) for run in runs.values()])  # (runs, 6)
        for k in range(values.shape[1]):
            shares = []
            for ax in fig.axes:
                lo, hi = ax.get_ylim()
                shares += [abs(p.get_height()) / (hi - lo) for p in ax.patches
                           if np.any(np.isclose(p.get_height(), values[:, k], rtol=1e-12,
                                                atol=0.0))]
            assert shares and max(shares) > 1 / 3, (stat.__name__, k, shares)


def test_shape_legends_explain_the_frames_and_the_force_arrow(drawn):
    for fig in (drawn("plot_shape"), drawn("animation frame")):
        labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert "module tip frames x, y, z" in labels
        assert f"tip force ({shape.FORCE_SCALE:g} m/N)" in labels


def test_animate_shows_a_progress_bar_of_its_frames(loaded, tmp_path, monkeypatch, capsys):
    """One bar step per frame written; ``progress=False``: nothing on stderr."""
    bars = []
    real = animation.tqdm

    class Spy(real):
        def __init__(self, *args, **kwargs):
            kwargs["disable"] = kwargs.get("disable") or False  # stderr is no terminal here
            super().__init__(*args, **kwargs)
            bars.append(self)

    monkeypatch.setattr(animation, "tqdm", Spy)
    frames = animation.frame_indices(loaded.t, max_frames=4).size
    for suffix in (".gif", ".html"):
        ms.animate(loaded, tmp_path / f"run{suffix}", max_frames=4)
        assert bars[-1].total == frames and bars[-1].n == frames
    assert "frame" in capsys.readouterr().err
    ms.animate(loaded, tmp_path / "quiet.gif", max_frames=4, progress=False)
    assert bars[-1].disable and capsys.readouterr().err == ""


#: The paper's figures ``reproduce`` writes, with their paper numbers.
NUMBERED = ("fig05_forces", "fig06_estimated_loads", "fig07_task_errors", "fig08_rmse",
            "fig09_cables", "fig10_vdot", "fig11_phase", "fig12_torques", "fig13_torque_stats")


@pytest.fixture(scope="module")
def reproduced(scenario_file, tmp_path_factory):
    """``reproduce`` of the user scenario shortened to 0.04 s: its report, and the keyword
    arguments it drew each paper figure with (the figures themselves are not drawn: the
    layout test above draws every kind)."""
    out = tmp_path_factory.mktemp("reproduce")
    calls = {}

    def spy(name):
        def draw(runs, directory, **kwargs):
            calls[name] = kwargs
            return directory / f"{name}.png"
        return draw

    with pytest.MonkeyPatch.context() as patch:
        for name in NUMBERED:
            patch.setattr(figures, name, spy(name))
        patch.setattr(reproduce_module, "shape_snapshots", lambda runs, directory, name:
                      directory / name)
        reproduce_module.reproduce(out, str(scenario_file), duration=0.04, progress=False)
    return (out / "report.md").read_text(), calls


def test_a_users_report_keeps_no_paper_text(reproduced):
    """The report of a forces-free user scenario with its own profile quoted the paper's
    "Table 2 profiles" and "3.5 N moves the tip by ~0.1 m", and Fig. 6's "before the first
    pulse"."""
    report, _ = reproduced
    for paper in ("Table 2", "3.5 N", "30 N/m", "first pulse", "load steps"):
        assert paper not in report, paper
    assert "the scenario's profile (M = 12 + 3 sin(2 t)" in report
    assert "applies no external force" in report


def test_reproduce_keeps_the_paper_figure_numbers(reproduced, loaded):
    """The reproduction draws every paper figure with its number (here of a user
    scenario), which a figure then carries in its title (checked on two that had no choice
    before)."""
    _, calls = reproduced
    assert set(calls) == set(NUMBERED)
    assert all(kwargs.get("numbered") is True for kwargs in calls.values()), calls
    for name in ("fig10_vdot", "fig11_phase"):
        fig = getattr(figures, name)(loaded, numbered=True)
        assert f"Fig. {int(name[3:5])}:" in all_text(fig), name
        plt.close(fig)
