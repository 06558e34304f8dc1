"""The claims figures shade a run's load pulses only as far as the run reaches.

A pulse that started after a shortened run's last sample was shaded from its start back to
the run's end, and pulled the time axis out to the pulse (``msrm-sym reproduce --duration
2.5`` drew the paper's pulses at 4.5 s and 7 s on a 2.5 s run).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import msrm_sym as ms  # noqa: E402
from msrm_sym.analysis import figures_claims  # noqa: E402


def test_pulses_after_the_run_are_not_shaded():
    run = ms.simulate("paper", duration=2.5)
    starts = [pulse.start for pulse in run.scenario.forces]
    assert starts == [2.0, 4.5, 7.0]  # the paper's three pulses; only the first in the run
    fig, ax = plt.subplots()
    ax.plot(run.t, run.q[:, 0])
    figures_claims._shade_pulses(ax, run)
    spans = [patch.get_path().get_extents().transformed(patch.get_transform()
                                                        - ax.transData)
             for patch in ax.patches]
    plt.close(fig)
    assert len(spans) == 1
    assert abs(spans[0].x0 - 2.0) < 1e-9 and abs(spans[0].x1 - run.t[-1]) < 1e-9
    assert ax.get_xlim()[1] < 2.7  # the axis ends with the run (matplotlib's 5 % margin)
