"""Figures without pyplot's state, safe to draw from several threads.

A drawing makes its own :class:`matplotlib.figure.Figure` (no current figure, nothing to close)
and holds :data:`DRAWING` while it lays out and writes text: matplotlib's text layout shares
module-level state (the mathtext parser of log-scale tick labels) between threads, and two
studies writing figures at once failed with a ParseException. Written here because pyplot
is the only figure factory matplotlib ships and it is not thread-safe.
"""

from __future__ import annotations

import threading

from matplotlib.figure import Figure

__all__ = ["DRAWING", "subplots"]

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
