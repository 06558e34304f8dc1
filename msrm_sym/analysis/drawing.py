"""Figures without pyplot's state, safe to draw from several threads; readable tick labels.

A drawing makes its own :class:`matplotlib.figure.Figure` (no current figure, nothing to close)
and holds :data:`DRAWING` while it lays out and writes text: matplotlib's text layout shares
module-level state (the mathtext parser of log-scale tick labels) between threads, and two
studies writing figures at once failed with a ParseException. Written here because pyplot
is the only figure factory matplotlib ships and it is not thread-safe.

Every figure of the package ends with :func:`finish_layout`: tick labels that carry their
own power of ten (:class:`PlainFormatter`, no offset text above an axis), the tight layout,
and fewer ticks where long labels would overprint (:func:`thin_crowded_ticks`).
"""

from __future__ import annotations

import threading

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import Formatter, MaxNLocator, ScalarFormatter

__all__ = ["DRAWING", "PlainFormatter", "finish_layout", "plain_tick_labels", "subplots",
           "thin_crowded_ticks"]

#: Held while a figure is drawn and written (re-entrant: a drawing may call another).
DRAWING = threading.RLock()


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float] | None = None,
             **kwargs):
    """A new Figure and its axes, as ``pyplot.subplots`` returns them, without pyplot.

    Parameters
    ----------
    nrows : int
        Rows of the axes grid.
    ncols : int
        Columns of the axes grid.
    figsize : tuple of float, optional
        Width and height [inch] (default: matplotlib's).
    **kwargs : dict
        Passed to :meth:`matplotlib.figure.Figure.subplots` (sharex, sharey, squeeze,
        gridspec_kw, ...).

    Returns
    -------
    tuple
        ``(fig, axes)``: the :class:`matplotlib.figure.Figure` and its Axes (one, or an
        array of them).
    """
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)


class PlainFormatter(Formatter):
    """Linear tick labels that carry their own power of ten, with no offset text.

    matplotlib's default writes a common "1e-5" (or "+1.2e2") above the axis, which a
    reader misses; here each label is complete (``"2e−5"``, ``"120.05"``), with the fewest
    decimals that write every tick exactly.
    """

    def __init__(self) -> None:
        super().__init__()
        self._power, self._decimals = 0, 0

    def set_locs(self, locs) -> None:
        """Choose the power of ten and the decimals for the ticks at ``locs``.

        Parameters
        ----------
        locs : array_like
            The tick values, in the axis's data unit.
        """
        super().set_locs(locs)
        values = np.asarray(locs, float)
        values = values[np.isfinite(values)]
        if values.size == 0:
            return
        lo_power, hi_power = matplotlib.rcParams["axes.formatter.limits"]
        largest = float(np.abs(values).max())
        power = int(np.floor(np.log10(largest))) if largest > 0 else 0
        self._power = power if power <= lo_power or power >= hi_power else 0
        scaled = values / 10.0**self._power
        step = float(np.diff(np.unique(scaled)).min()) if np.unique(scaled).size > 1 else 1.0
        for decimals in range(16):
            if np.abs(np.round(scaled, decimals) - scaled).max() <= 1e-3 * step:
                break
        self._decimals = decimals

    def __call__(self, x: float, pos: int | None = None) -> str:
        """The label of the tick at ``x``, with its power of ten where there is one.

        Parameters
        ----------
        x : float
            Tick value, in the axis's data unit.
        pos : int, optional
            Tick position (unused).

        Returns
        -------
        str
            The label, e.g. ``"−4e−5"``, ``"0"`` or ``"0.0015"``.
        """
        mantissa = x / 10.0**self._power
        if abs(mantissa) < 1e-12 * max(1.0, abs(mantissa)):
            mantissa = 0.0
        text = f"{mantissa:.{self._decimals}f}"
        if self._power and mantissa != 0.0:
            text += f"e{self._power}"
        return self.fix_minus(text)


def plain_tick_labels(fig: Figure) -> None:
    """Complete tick labels (:class:`PlainFormatter`) on every linear axis of ``fig``.

    Log axes and axes with labels of their own (bar charts) keep their formatter.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, 2D and 3D axes alike.
    """
    for ax in fig.axes:
        for name in ("xaxis", "yaxis", "zaxis"):
            axis = getattr(ax, name, None)
            if axis is not None and type(axis.get_major_formatter()) is ScalarFormatter:
                axis.set_major_formatter(PlainFormatter())


def _labels_in_view(axis) -> list:
    """The visible, non-empty major tick labels that ``axis`` draws (ticks in its view),
    placed where they are drawn."""
    axis.get_majorticklabels()  # places the ticks and writes their labels
    lo, hi = sorted(axis.get_view_interval())
    slack = 1e-9 * ((hi - lo) or 1.0)
    locs = axis.get_majorticklocs()
    return [tick.label1 for tick, loc in zip(axis.get_major_ticks(len(locs)), locs)
            if lo - slack <= loc <= hi + slack and tick.label1.get_visible()
            and tick.label1.get_text().strip()]


def _touching(boxes, along: str, gap: float) -> bool:
    """Whether two of ``boxes`` (display boxes) come closer than ``gap`` pixels along x or
    y."""
    spans = sorted((b.x0, b.x1) if along == "x" else (b.y0, b.y1) for b in boxes)
    return any(nxt[0] - cur[1] < gap for cur, nxt in zip(spans, spans[1:]))


def thin_crowded_ticks(fig: Figure, gap: float = 3.0, passes: int = 4) -> bool:
    """Fewer ticks on every linear 2D axis of ``fig`` whose tick labels touch.

    Long labels (``"0.01875"``) on a narrow axis overprint with matplotlib's tick count,
    which assumes labels of about three characters; the count is halved until they clear
    each other by ``gap`` pixels, and two x labels that still touch are turned upright.
    Lays out the tick labels only, not the whole figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, laid out.
    gap : float
        Least space between two neighbouring labels [pixel].
    passes : int
        Most times the tick count is halved.

    Returns
    -------
    bool
        Whether any axis changed (its labels then need room anew: lay the figure out again).
    """
    changed = False
    for _ in range(passes):
        crowded = False
        for ax in fig.axes:
            if ax.name != "rectilinear":
                continue
            for along, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
                if (axis.get_scale() != "linear" or not isinstance(
                        axis.get_major_formatter(), (ScalarFormatter, PlainFormatter))):
                    continue
                labels = _labels_in_view(axis)
                if len(labels) < 2 or not _touching(
                        [label.get_window_extent() for label in labels], along, gap):
                    continue
                if len(labels) > 2:
                    axis.set_major_locator(MaxNLocator(max(1, (len(labels) - 1) // 2)))
                elif along == "x" and labels[0].get_rotation() != 90.0:
                    axis.set_tick_params(labelrotation=90.0)
                else:
                    continue
                crowded = changed = True
        if not crowded:
            break
    return changed


def finish_layout(fig: Figure, layout: bool = True) -> None:
    """Complete tick labels, the tight layout and no crowded ticks, in that order.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The drawn figure.
    layout : bool
        Apply ``tight_layout`` (False: keep the figure's own layout); a figure with a
        layout engine (``layout="constrained"``) keeps its engine either way.
    """
    plain_tick_labels(fig)
    tight = layout and fig.get_layout_engine() is None
    if tight:
        fig.tight_layout()
    if thin_crowded_ticks(fig) and tight:
        fig.tight_layout()
