"""Named sets of scenario keys: ``"paper"`` (the paper's laws, every key at its default) and
``"robust"`` (the adaptation and allocation that survive set-point steps beyond the paper's
0.02 1/m task).

A preset is applied like any override, ``ms.simulate("paper", **ms.preset("robust"))`` or the
CLI's ``--preset robust``; a key given beside it wins. The ``robust`` values and the study
they come from are in docs/design.md §4 (Beyond the paper's task).
"""

from __future__ import annotations

from types import MappingProxyType

#: Preset name -> scenario keys (dotted TOML keys, Scenario.replace takes them).
PRESETS = MappingProxyType({
    "paper": MappingProxyType({}),
    "robust": MappingProxyType({
        # sigma-modification: Dhat forgets at 10 1/s what the sliding variable stops feeding
        "controller.gains.sigma": 10.0,
        # projection: every Dhat entry within +-100 (acceleration units): above the 38-54
        # the paper runs need, far below the 825-922 the literal law winds up to in a step
        "controller.gains.dhat_max": 100.0,
        # a tendon-driven module whose cables saturated does not adapt that period
        "controller.anti_windup": "hold",
        # a saturated module keeps its curvature force first (control/allocation.py)
        "actuators.prioritised": 1,
    }),
})


def preset(name: str) -> dict:
    """The scenario keys of preset ``name`` (:data:`PRESETS`), as a new dict.

    Parameters
    ----------
    name : {"paper", "robust"}
        The preset.

    Returns
    -------
    dict
        Dotted scenario key -> value, for ``simulate(**...)`` or ``Scenario.replace``.
    """
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {list(PRESETS)}, got {name!r}")
    return dict(PRESETS[name])
