"""Pictures of the robot's shape: backbone, module frames, tip, tip force, set-point ghost.

``plot_shape(q or result, t=...)`` returns a matplotlib Figure with a 3D view; the drawing
primitives (``ShapeArtist``) are shared with the animation (analysis/animation.py). The
shape comes from the generated ``backbone`` function (points along every arc, exact at zero
curvature). Gravity acts along world +z (docs/design.md §2), so the z axis is drawn downwards: the
robot hangs from its base as it does in the lab.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.legend_handler import HandlerTuple  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from ..runtime.loader import load
from ..simulation.result import SimulationResult
from .drawing import plain_tick_labels

#: Samples of s per module along the arc: 1/20 of a module is visually smooth.
N_POINTS = 21
#: Length of the drawn module frame axes, as a fraction of the module length.
FRAME_FRACTION = 0.35
#: Tip force arrow length per newton [m/N].
FORCE_SCALE = 0.02
_AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")
_FORCE_COLOR = "tab:orange"
#: Ticks per 3D axis: more overprint each other on the receding axes.
_TICKS_3D = 4


class ShapeArtist:
    """The 3D artists of one robot shape on ``ax``; ``update(q)`` moves them in place.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The axes drawn into.
    model : SymbolicModel or CompiledModel
        Evaluates the backbone (``model.backbone``, ``model.backbone_frames``).
    params : array_like, optional
        Parameter vector (e.g. a result's plant parameters).
    color : str
        Colour of the backbone and joints.
    alpha : float
        Opacity.
    frames, tip, tendons : bool
        Draw the module tip frames, the tip marker, the tendon routing.
    label : str, optional
        Legend label of the backbone.
    linestyle : str
        Line style of the backbone (``"-"`` drawn thicker than the others).
    n_points : int
        Samples of s per module along the arc (default :data:`N_POINTS`).
    """

    def __init__(self, ax, model, params=None, *, color="tab:blue", alpha=1.0, frames=True,
                 tip=True, tendons=False, label=None, linestyle="-", n_points=N_POINTS):
        self.ax, self.model, self.params = ax, model, params
        self.s = np.linspace(0.0, 1.0, n_points)
        self.n = model.n_modules
        self.frame_length = FRAME_FRACTION * float(model.params.length)
        lw = 3.0 if linestyle == "-" else 2.0
        self.backbone = [ax.plot([], [], [], color=color, alpha=alpha, lw=lw, ls=linestyle,
                                 label=label if i == 0 else None)[0] for i in range(self.n)]
        self.joints = ax.plot([], [], [], "o", color=color, alpha=alpha, ms=4)[0]
        self.tip = ax.plot([], [], [], "*", color="k", alpha=alpha, ms=10)[0] if tip else None
        self.frames = ([[ax.plot([], [], [], color=c, alpha=alpha, lw=1.2)[0]
                         for c in _AXIS_COLORS] for _ in range(self.n)] if frames else None)
        self.tendons = ([ax.plot([], [], [], color=color, alpha=0.5 * alpha, lw=0.8)[0]
                         for _ in range(3 * self.n)] if tendons else None)

    def points(self, q) -> np.ndarray:
        """Backbone points (K, n, 3) [m] of configuration q.

        Parameters
        ----------
        q : array_like
            Configuration, (2n,).

        Returns
        -------
        numpy.ndarray
            K = ``n_points`` samples along each of the n modules, (K, n, 3) [m].
        """
        return self.model.backbone(q, self.s, params=self.params)

    def update(self, q) -> np.ndarray:
        """Move every artist to configuration q.

        Parameters
        ----------
        q : array_like
            Configuration, (2n,).

        Returns
        -------
        numpy.ndarray
            The points drawn (backbone and frame axes), (M, 3) [m].
        """
        pts = self.points(q)
        drawn = [pts.reshape(-1, 3)]
        for i, line in enumerate(self.backbone):
            line.set_data_3d(pts[:, i, 0], pts[:, i, 1], pts[:, i, 2])
        ends = np.vstack([np.zeros((1, 3)), pts[-1]])
        self.joints.set_data_3d(ends[:, 0], ends[:, 1], ends[:, 2])
        if self.tip is not None:
            self.tip.set_data_3d(*[[v] for v in pts[-1, -1]])
        if self.frames is not None:
            rots = self.model.backbone_frames(q, 1.0, params=self.params)
            for i, axes in enumerate(self.frames):
                for k, line in enumerate(axes):
                    seg = np.vstack([pts[-1, i], pts[-1, i] + self.frame_length * rots[i, :, k]])
                    line.set_data_3d(seg[:, 0], seg[:, 1], seg[:, 2])
                    drawn.append(seg)
        if self.tendons is not None:
            routes = self.model.tendon_routing(q, self.s, params=self.params)
            for i in range(self.n):
                for j in range(3):
                    r = routes[:, i, j]
                    self.tendons[3 * i + j].set_data_3d(r[:, 0], r[:, 1], r[:, 2])
        return np.vstack(drawn)


def set_equal_box(ax, points: np.ndarray, margin: float = 0.08) -> None:
    """Equal scales on x, y, z around ``points`` (M, 3), z pointing down (gravity).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The axes to scale and label.
    points : numpy.ndarray
        Points to enclose, (M, 3) [m].
    margin : float
        Extra half-width as a fraction of the largest |coordinate| of ``points``.
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float((hi - lo).max()) + margin * float(
        np.abs(points).max() + 1e-3)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] + half, centre[2] - half)  # +z (gravity) drawn downwards
    ax.set_box_aspect((1, 1, 1))
    for axis, label in ((ax.xaxis, "x [m]"), (ax.yaxis, "y [m]"), (ax.zaxis, "z [m] (gravity)")):
        axis.set_major_locator(MaxNLocator(_TICKS_3D))
        axis.set_tick_params(labelsize=8)
        axis.set_label_text(label)
        axis.labelpad = 10  # clear of the tick labels
    plain_tick_labels(ax.figure)


def legend_extras(frames: bool, force_scale: float | None) -> tuple[list, list[str]]:
    """Legend entries for the module frame triads and the tip force arrow.

    Parameters
    ----------
    frames : bool
        Explain the frame triads (x red, y green, z blue) in one entry.
    force_scale : float or None
        Explain the force arrow at this scale [m/N]; None: no arrow drawn.

    Returns
    -------
    tuple of (list, list of str)
        The legend handles and their labels.
    """
    handles, labels = [], []
    if frames:
        handles.append(tuple(Line2D([], [], color=c, lw=1.2) for c in _AXIS_COLORS))
        labels.append("module tip frames x, y, z")
    if force_scale is not None:
        handles.append(Line2D([], [], color=_FORCE_COLOR, lw=2, marker=">", markevery=[-1]))
        labels.append(f"tip force ({force_scale:g} m/N)")
    return handles, labels


def draw_legend(ax, extras: tuple[list, list[str]]) -> None:
    """The axes' legend: its labelled artists, then :func:`legend_extras`.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The axes.
    extras : tuple of (list, list of str)
        Handles and labels from :func:`legend_extras`.
    """
    handles, labels = ax.get_legend_handles_labels()
    keep = [(h, lab) for h, lab in zip(handles, labels) if not lab.startswith("tip force")]
    ax.legend([h for h, _ in keep] + extras[0], [lab for _, lab in keep] + extras[1],
              loc="upper left", fontsize=8, handler_map={tuple: HandlerTuple(ndivide=None)})


def draw_force(ax, tip: np.ndarray, force: np.ndarray, scale: float = FORCE_SCALE,
               label: bool = True):
    """Arrow of the tip force [N] at ``tip`` [m], ``scale`` m per N.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The axes drawn into.
    tip : numpy.ndarray
        Position of the tip, (3,) [m].
    force : numpy.ndarray
        The force, (3,) [N].
    scale : float
        Arrow length per newton [m/N].
    label : bool
        Give the arrow a legend label.

    Returns
    -------
    matplotlib.quiver.Quiver or None
        The arrow's artist, or None for a zero force.
    """
    if not np.any(force):
        return None
    vec = scale * np.asarray(force, float)
    text = f"tip force ({scale:g} m/N)" if label else None
    return ax.quiver(*tip, *vec, color=_FORCE_COLOR, lw=2, arrow_length_ratio=0.25,
                     label=text)


def _instants(result, t) -> list[int]:
    times = [result.t[-1]] if t is None else np.atleast_1d(np.asarray(t, float))
    # The records hold the ticks 0 .. N-1: t = duration (one period after the last) is
    # accepted and shown as the last tick.
    slack = result.scenario.run.period + 1e-12
    out = []
    for tk in times:
        if not result.t[0] - 1e-12 <= tk <= result.t[-1] + slack:
            raise ValueError(f"t = {tk} s is outside the run [{result.t[0]}, {result.t[-1]}] s")
        out.append(int(np.argmin(np.abs(result.t - tk))))
    return out


def plot_shape(source, t: float | Sequence[float] | None = None, *, model=None, ax=None,
               tip_force=None, setpoint=True, reference: bool = False, frames: bool = True,
               tendons: bool = False, force_scale: float = FORCE_SCALE,
               title: str | None = None) -> Figure:
    """Draw the robot in 3D and return the Figure.

    Parameters
    ----------
    source : array_like or SimulationResult
        A configuration q (2n,), a stack (T, 2n) (several shapes), or a run.
    t : float or sequence of float, optional
        Instants [s] of a run to draw (nearest tick; default: the last one). Ignored for q.
    model : SymbolicModel or CompiledModel, optional
        For a q: default ``msrm_sym.load()``; a run brings its own (and its plant params).
    ax : Axes3D, optional
        Draw into these axes instead of a new figure.
    tip_force : array_like, shape (3,) or (T, 3), optional
        Force on the tip [N] drawn as an arrow (``force_scale`` m per N); for a run the
        logged force at t is drawn unless ``tip_force=False``.
    setpoint : bool or array_like, shape (2n,)
        Ghost shape: True draws a run's set point q_0; an array draws that configuration.
    reference : bool
        For a run: also draw the impedance reference q_r(t) (dashed), the compliant target
        the inner controller tracks.
    frames, tendons : bool
        Module tip frames (x red, y green, z blue); tendon routing.
    force_scale : float
        Length of the force arrow per newton [m/N].
    title : str, optional
        Axes title (default: none).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the 3D axes.
    """
    params, forces, refs = None, None, None
    ghost = None
    if isinstance(source, SimulationResult):
        idx = _instants(source, t)
        model, params = source.model, source.plant_params
        qs = source.q[idx]
        labels = [f"t = {source.t[k]:.2f} s" for k in idx]
        if tip_force is None:
            forces = source.force[idx]
        if setpoint is True:
            ghost = np.asarray(source.scenario.run.set_point, float)
        if reference:
            refs = source.q_r[idx]
    else:
        if model is None:
            model = load()
        qs = np.atleast_2d(np.asarray(source, dtype=float))
        labels = ["q"] if len(qs) == 1 else [f"q[{k}]" for k in range(len(qs))]
    if tip_force is not None and tip_force is not False:
        forces = np.broadcast_to(np.asarray(tip_force, float), (len(qs), 3))
    if setpoint is not True and setpoint is not False and setpoint is not None:
        ghost = np.asarray(setpoint, float)
    if ax is None:
        fig = plt.figure(figsize=(6, 6))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    colors = (plt.cm.viridis(np.linspace(0.0, 0.85, len(qs))) if len(qs) > 1
              else ["tab:purple"])  # not a frame-axis colour
    arrows = 0
    drawn = [np.zeros((1, 3))]
    if ghost is not None:
        art = ShapeArtist(ax, model, params, color="0.6", alpha=0.6, frames=False, tip=False,
                          label="set point", linestyle="--")
        drawn.append(art.update(ghost))
    for k, q in enumerate(qs):
        art = ShapeArtist(ax, model, params, color=colors[k], frames=frames, tendons=tendons,
                          label=labels[k])
        pts = art.update(q)
        drawn.append(pts)
        if refs is not None:
            ref = ShapeArtist(ax, model, params, color=colors[k], alpha=0.7, frames=False,
                              tip=False, linestyle=":", label=f"q_r, {labels[k]}")
            drawn.append(ref.update(refs[k]))
        if forces is not None:
            tip = art.points(q)[-1, -1]
            if draw_force(ax, tip, forces[k], force_scale, label=arrows == 0) is not None:
                arrows += 1
                drawn.append(np.vstack([tip, tip + force_scale * forces[k]]))
    ax.plot([0], [0], [0], "ks", ms=6, label="base")
    set_equal_box(ax, np.vstack(drawn))
    draw_legend(ax, legend_extras(frames, force_scale if arrows else None))
    if title:
        ax.set_title(title)
    return fig


def draw_shape_snapshots(runs: dict, times: Sequence[float] | None = None) -> Figure:
    """One 3D panel per run: the shape at a few instants, as a Figure.

    Each panel shows the tip force and the set-point ghost.

    Parameters
    ----------
    runs : dict of str to SimulationResult
        Label (panel title) -> run.
    times : sequence of float, optional
        The instants [s] (those outside a run are left out; default 5 evenly spaced).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (the caller saves or closes it).
    """
    labels = list(runs)
    fig = plt.figure(figsize=(5.2 * len(labels), 5.4))
    for k, label in enumerate(labels):
        run = runs[label]
        instants = (np.linspace(run.t[0], run.t[-1], 5) if times is None else
                    [tk for tk in times if run.t[0] <= tk <= run.t[-1] + run.scenario.run.period])
        ax = fig.add_subplot(1, len(labels), k + 1, projection="3d")
        plot_shape(run, t=instants, ax=ax, frames=False, title=label)
    fig.suptitle("Shape of the robot at a few instants (tip force as arrows)")
    # tight_layout misjudges 3D axes (their labels ended past the figure's edge)
    fig.subplots_adjust(left=0.0, right=0.94, bottom=0.06, top=0.9, wspace=0.15)
    return fig


def shape_snapshots(runs: dict, out: str | Path, times: Sequence[float] | None = None,
                    name: str = "shape_snapshots.png") -> Path:
    """One 3D panel per run (:func:`draw_shape_snapshots`), written to ``out/name``.

    For ``reproduce``.

    Parameters
    ----------
    runs : dict of str to SimulationResult
        Label (panel title) -> run.
    out : str or Path
        Output directory.
    times : sequence of float, optional
        The instants [s] (those outside a run are left out; default 5 evenly spaced).
    name : str
        File name.

    Returns
    -------
    Path
        The written file.
    """
    fig = draw_shape_snapshots(runs, times)
    path = Path(out) / name
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
