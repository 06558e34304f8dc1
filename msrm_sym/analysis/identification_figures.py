"""Figures of an identification: the measured motion against the plant re-simulated with the
fitted parameters, and the residuals (``msrm-sym identify --out DIR``).

The re-simulation is :attr:`msrm_sym.analysis.identification.Identification.motion`: the
output error's own trajectory, or for least squares the logged drive replayed from the
measured state at the start of every shooting interval (the residuals' growth within an
interval shows how far the fitted model's prediction drifts).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .figures import DEFAULT_DPI, q_label, q_unit  # noqa: E402
from .identification import Identification  # noqa: E402

__all__ = ["FIGURE_FILES", "identification_figures", "save_identification_figures"]

#: The figures, by name, and their file names.
FIGURE_FILES: dict[str, str] = {"motion": "motion.png", "residuals": "residuals.png"}

def identification_figures(result: Identification, title: str) -> dict[str, Figure]:
    """The motion and residual figures of ``result``.

    Parameters
    ----------
    result : Identification
        The identification (its :attr:`~Identification.motion` is evaluated).
    title : str
        What the figures are titled by (the data file's name).

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        ``"motion"``: each coordinate measured (dots) and re-simulated (line) against time;
        ``"residuals"``: measured minus re-simulated, with each coordinate's RMS. The caller
        saves or closes them.
    """
    t, measured, simulated, how = result.motion
    chart = result.chart
    coordinates = measured.shape[1]
    residual = measured - simulated
    figures = {}
    for name in FIGURE_FILES:
        fig, axes = plt.subplots(coordinates, 1, sharex=True, squeeze=False,
                                 figsize=(7.5, 1.6 + 1.3 * coordinates))
        for k, ax in enumerate(axes[:, 0]):
            label, unit = q_label(k, chart), q_unit(k, chart)
            if name == "motion":
                stride = max(1, t.size // 400)  # dots readable at any log length
                ax.plot(t[::stride], measured[::stride, k], ".", ms=2.5, color="0.45",
                        label="measured")
                ax.plot(t, simulated[:, k], "-", lw=1.2, color="tab:blue",
                        label="re-simulated")
                ax.set_ylabel(f"{label} [{unit}]")
            else:
                rms = float(np.sqrt(np.mean(residual[:, k] ** 2)))
                ax.plot(t, residual[:, k], "-", lw=0.8, color="tab:red")
                ax.axhline(0.0, color="0.6", lw=0.6)
                ax.set_ylabel(f"{label} [{unit}]")
                ax.set_title(f"RMS {rms:.3g} {unit}", loc="right", fontsize=8, pad=2)
            ax.grid(alpha=0.3)
        if name == "motion":
            axes[0, 0].legend(loc="upper right", fontsize=8)
        axes[-1, 0].set_xlabel("t [s]")
        what = ("measured and re-simulated motion" if name == "motion"
                else "residuals, measured minus re-simulated")
        fig.suptitle(f"{title}: {what}\n({how})", fontsize=10)
        fig.tight_layout()
        figures[name] = fig
    return figures


def save_identification_figures(result: Identification, out: str | Path,
                                title: str) -> list[Path]:
    """Write the figures of :func:`identification_figures` into ``out`` as PNG.

    Parameters
    ----------
    result : Identification
        The identification.
    out : str or pathlib.Path
        An existing directory.
    title : str
        What the figures are titled by (the data file's name).

    Returns
    -------
    list of pathlib.Path
        The files written (:data:`FIGURE_FILES`).
    """
    out = Path(out)
    written = []
    for name, fig in identification_figures(result, title).items():
        path = out / FIGURE_FILES[name]
        fig.savefig(path, dpi=DEFAULT_DPI)
        plt.close(fig)
        written.append(path)
    return written
