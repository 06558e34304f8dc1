"""Figures of a study's table: IAE per controller, and a summary per controller.

Each function takes the table's rows (list of dict, as ``montecarlo`` builds them) and
returns a matplotlib Figure.
"""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator, NullFormatter, NullLocator

from ...simulation.run_inputs import UNCERTAIN_PARAMETERS
from ..drawing import PlainFormatter, finish_layout, subplots

#: A histogram spans at least this ratio hi/lo before its IAE axis is logarithmic: within
#: a decade a log axis labels its minor ticks ("2.24x10^-3", ...) and they overprint.
LOG_AXIS_RATIO = 10.0


def iae_boxplot(rows: list[dict], controllers, summary: dict):
    """Box plot of the IAE of every converged run, one box per controller (log scale).

    The title gives the uncertainty level, the plants per controller and each controller's
    diverged count.

    Parameters
    ----------
    rows : list of dict
        The study's table: ``controller``, ``diverged`` and ``IAE`` [s/m] per run.
    controllers : sequence of str
        The controllers, one box each, in this order.
    summary : dict
        The Monte Carlo summary: ``pu``, ``runs_per_controller`` and, per controller in
        ``controllers``, its ``diverged`` count.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    fig, ax = subplots(figsize=(6, 4))
    data = [[r["IAE"] for r in rows if r["controller"] == c and not r["diverged"]]
            for c in controllers]
    ax.boxplot(data)
    ax.set_xticks(range(1, len(controllers) + 1), [c.upper() for c in controllers])
    ax.set_yscale("log")
    div = ", ".join(f"{c.upper()}: {summary['controllers'][c]['diverged']}" for c in controllers)
    # two lines: on one, the divergence counts ran past the figure's edge ("PD: 62" clipped)
    ax.set(ylabel="IAE of summed curvature error [s/m]",
           title=f"Monte Carlo, PU = {summary['pu']:.0%}, {summary['runs_per_controller']} "
                 f"plants\n(diverged: {div})")
    finish_layout(fig)
    return fig


def _iae_x_axis(ax, log: bool) -> None:
    """``ax``'s IAE axis (x): logarithmic with unlabelled minor ticks, or linear with at
    most 6 complete labels (:class:`~msrm_sym.analysis.drawing.PlainFormatter`)."""
    if log:
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())
    else:
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.xaxis.set_major_formatter(PlainFormatter())
        ax.xaxis.set_minor_locator(NullLocator())


def _parameter_columns(rows: list[dict]) -> list[str]:
    return [k for k in rows[0] if k.rsplit("_", 1)[0] in UNCERTAIN_PARAMETERS] if rows else []


def controller_summaries(rows: list[dict], controllers):
    """One row of panels per controller: the IAE histogram and IAE against a parameter.

    The histogram has log bins where the IAE spans a decade or more (linear ones within a
    decade, :data:`LOG_AXIS_RATIO`) and the converged and diverged counts in its title; the
    second panel plots IAE against the sampled plant parameter it correlates with most
    (Spearman rank correlation over the converged runs; drawn with 3 or more of them).

    Parameters
    ----------
    rows : list of dict
        The study's table: ``controller``, ``diverged``, ``IAE`` [s/m] and the sampled
        plant parameters (``<parameter>_<module>``, SI) per run.
    controllers : sequence of str
        The controllers, one row of panels each, in this order.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    fig, axes = subplots(len(controllers), 2, figsize=(9, 2.8 * len(controllers)),
                         squeeze=False)
    names = _parameter_columns(rows)
    for (ax_hist, ax_par), c in zip(axes, controllers):
        mine = [r for r in rows if r["controller"] == c]
        ok = [r for r in mine if not r["diverged"]]
        iae = np.array([r["IAE"] for r in ok])
        gone = len(mine) - len(ok)
        ax_hist.set_title(f"{c.upper()}: {len(ok)} converged, {gone} diverged")
        ax_hist.set(xlabel="IAE [s/m]", ylabel="runs")
        if iae.size == 0:
            continue
        lo, hi = iae.min(), iae.max()
        log = hi > lo > 0 and hi / lo >= LOG_AXIS_RATIO
        ax_hist.hist(iae, bins=np.geomspace(lo, hi, 20) if log else 20 if hi > lo else 10)
        _iae_x_axis(ax_hist, log)
        ax_hist.yaxis.set_major_locator(MaxNLocator(5, integer=True))
        if not names or iae.size < 3:
            continue
        ranks = np.argsort(np.argsort(iae))
        best, best_rho = names[0], 0.0
        for name in names:
            v = np.array([r[name] for r in ok])
            if np.ptp(v) == 0:
                continue
            rho = np.corrcoef(ranks, np.argsort(np.argsort(v)))[0, 1]
            if abs(rho) > abs(best_rho):
                best, best_rho = name, rho
        ax_par.scatter([r[best] for r in ok], iae, s=6)
        ax_par.set(xlabel=f"{best} (sampled plant, SI)", ylabel="IAE [s/m]",
                   title=f"strongest rank correlation: {best_rho:+.2f}")
        for axis in (ax_par.xaxis, ax_par.yaxis):
            axis.set_major_locator(MaxNLocator(5))
    finish_layout(fig)
    return fig
