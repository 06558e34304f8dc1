"""``msrm_layout.h``: the vector layouts as C index macros and default vectors, per precision.

Written from :mod:`msrm_sym.layout` only, so a firmware engineer can fill ``params``,
``gains``, ``options`` and ``profile`` without reading Python: ``v[MSRM_GAIN_K_P]``,
``params[MSRM_PARAM_MASS(i)]`` (module i, 0-based), ``state[MSRM_STATE_Q_R(j)]`` (coordinate j
of q, 0-based), ``log[MSRM_LOG_VDOT_EXACT]``, the controller values ``MSRM_CONTROLLER_PD``, and
``static const`` default vectors (Table 1 gains, Table 2 profile, Table 3 parameters).
Rendered with :class:`string.Template`; deterministic.
"""

from __future__ import annotations

import string

from .. import layout
from ..control.profiles import profile_period
from ..layout import Entry, Layout
from .catalog import chart_tag

#: The layouts of the generated functions' vector ports (record and forces belong to the
#: simulation library; the manifest lists them).
HEADER_LAYOUTS = ("params", "gains", "options", "actuators", "profile", "trajectory", "state",
                  "log")
#: Layouts whose defaults are a complete input vector, emitted as ``static const`` arrays.
DEFAULT_VECTORS = {"params": "Table 3", "gains": "Table 1",
                   "options": "ABSM, observer compensation, Eq. 39 observer",
                   "actuators": "actuator limits (msrm_sym.layout.actuators)",
                   "profile": "Table 2, variable, alpha = 1",
                   "trajectory": "the constant set point q0 (no move, no harmonic term)"}

#: C element type and the suffix of default-array names, per precision. The float names carry
#: ``_f`` so that both headers can be included in one translation unit.
PRECISIONS = {"host": ("double", ""), "float": ("float", "_f")}

_TEMPLATE = string.Template("""\
/* SPDX-License-Identifier: MIT */
/* ------------------------------------------------------------------------------
 * GENERATED FILE - DO NOT EDIT. msrm_sym vector layouts, $precision_text.
 * Regenerate with `make codegen` (msrm_sym/layout.py is the source); edits here are lost.
 * Source hash $source_hash, CasADi $casadi_version.
 *
 * Index macros give the flat (0-based) index of an element in a vector argument of the
 * generated functions: params[MSRM_PARAM_MASS(i)] is the mass of module i (0 .. N-1),
 * state[MSRM_STATE_Q_R(j)] is coordinate j (0 .. MSRM_NQ-1) of q_r, where $coordinates
 * ------------------------------------------------------------------------------ */
#ifndef MSRM_${tag}LAYOUT_${guard}_H
#define MSRM_${tag}LAYOUT_${guard}_H

/* The index macros are the same in both precisions: defined once per translation unit. */
#ifndef MSRM_LAYOUT_INDICES
#define MSRM_LAYOUT_INDICES

#define MSRM_N_MODULES $n_modules /* modules of this build (structure) */
#define MSRM_NQ $nq /* configuration coordinates, 2 n */
$indices
$time
#endif /* MSRM_LAYOUT_INDICES */
$defaults
#endif /* MSRM_${tag}LAYOUT_${guard}_H */
""")


#: What q is and how to read a unit "A | B", per chart.
_COORDINATES = {
    "kappa_phi": (
        "q = [kappa_1, phi_1,\n * ..., kappa_n, phi_n] and a unit \"A | B\" means A on kappa rows, "
        "B on phi rows. Each macro's\n * comment gives the unit, the valid range and the default. "
        "Generalized forces on kappa\n * (1/m) are in N m^2 (their work is in J), on phi (rad) "
        "in N m."),
    "curvature_vector": (
        "q = [kappa_x_1,\n * kappa_y_1, ..., kappa_x_n, kappa_y_n], the curvature vector "
        "(kappa_x, kappa_y) = kappa (cos phi,\n * sin phi) of each module [1/m]: both "
        "coordinates are curvatures, so every row has the unit\n * of the paper chart's kappa "
        "rows (a paper-chart unit \"A | B\" is written A here). Each macro's\n * comment gives "
        "the unit, the valid range and the default. Generalized forces are in\n * N m^2 on "
        "every row (their work is in J). k_phi, J_phi and damping_phi have no meaning in\n * "
        "this chart (the model has bending energy, inertia and damping only) and are unused."),
}


def _unit(unit: str, chart: str) -> str:
    """A layout unit in ``chart``: the paper chart's "A | B" (kappa rows | phi rows) is A on
    every row of the curvature vector."""
    return unit.split(" | ")[0] if chart == "curvature_vector" else unit


def _comment(entry: Entry, chart: str = "kappa_phi") -> str:
    parts = [f"[{_unit(entry.unit, chart)}]", entry.doc]
    if entry.choices:
        parts.append("values " + entry.range_text())
    elif entry.flag:
        parts.append("flag 0/1")
    elif entry.low != -layout.INF or entry.high != layout.INF:
        parts.append(f"range {entry.range_text()}")
    if entry.default is not None and not entry.choices:
        parts.append(f"default {entry.default!r}")
    return "; ".join(parts).replace("*/", "* /")


def _layout_macros(lay: Layout, chart: str = "kappa_phi") -> str:
    prefix = lay.c_prefix
    lines = [f"\n/* ---- {lay.name}: {lay.doc} ({lay.size} elements"]
    if lay.repeat > 1:
        lines[0] += f": {lay.stride} per {lay.repeat_what} x {lay.repeat}, then {len(lay.tail)}"
    lines[0] += ") */"
    lines.append(f"#define {prefix}_SIZE {lay.size}")
    if lay.repeat > 1:
        lines.append(f"#define {prefix}_STRIDE {lay.stride} /* elements per {lay.repeat_what} */")
    for e in lay.entries:
        name = f"{prefix}_{e.c_name}"
        start = lay.offset(e.name)
        if lay.is_repeated(e.name):
            lines.append(f"#define {name}(i) ({lay.stride} * (i) + {start}) /* i: "
                         f"{lay.repeat_what} 0..{lay.repeat - 1}. {_comment(e, chart)} */")
        elif e.size > 1:
            lines.append(f"#define {name}(j) ({start} + (j)) /* j: 0..{e.size - 1}. "
                         f"{_comment(e, chart)} */")
            lines.append(f"#define {name}_SIZE {e.size}")
        else:
            lines.append(f"#define {name} {start} /* {_comment(e, chart)} */")
        for value, choice in enumerate(e.choices):
            lines.append(f"#define MSRM_{e.c_name}_{choice.upper()} {value} /* {lay.name}"
                         f"[{name}] = {value}: {choice} */")
    return "\n".join(lines) + "\n"


def _element_macros(lay: Layout) -> list[str]:
    """The macro expression of every element in vector order (``MSRM_PARAM_MASS(1)``)."""
    refs = [""] * lay.size
    for e in lay.entries:
        name = f"{lay.c_prefix}_{e.c_name}"
        for k, index in enumerate(lay.indices(e.name)):
            refs[index] = f"{name}({k})" if lay.is_repeated(e.name) or e.size > 1 else name
    return refs


def _literal(value: float, precision: str) -> str:
    text = repr(float(value))
    return text + "f" if precision == "float" else text


def _default_vector(lay: Layout, precision: str, what: str) -> str:
    ctype, suffix = PRECISIONS[precision]
    values = lay.defaults()
    names = _element_macros(lay)
    body = "\n".join(f"    {_literal(v, precision)}, /* {n} */" for v, n in zip(values, names,
                                                                              strict=True))
    return (f"\n/* Default {lay.name} vector: {what}. Copy it, then change entries by macro. */\n"
            f"static const {ctype} msrm_{lay.name}_defaults{suffix}[{lay.c_prefix}_SIZE] = {{\n"
            f"{body}\n}};\n")


def _time_note() -> str:
    """The period of the default profile in controller ticks, and how firmware keeps time."""
    period = profile_period(layout.profile().defaults())
    dt = layout.gains().view(layout.gains().defaults())["dt"][0]
    text = (
        "\n/* ---- time. With the default (constant) trajectory the step depends on t only\n"
        " * through the impedance profile, which is periodic: it gives the same result at t and\n"
        " * at t mod T. A float clock (t += dt) drifts and, past 2^24 dt, stops advancing; keep\n"
        " * an unsigned tick count k instead and pass\n"
        " * t = (float)(k % MSRM_PROFILE_DEFAULT_PERIOD_TICKS) * gains[MSRM_GAIN_DT]\n"
        " * (tests/c/long_run.c runs this at t = 1e5 s). A trajectory's moves are not periodic:\n"
        " * with one, pass the time since its start (k * dt) while it runs. */\n"
    )
    ticks = None if not period else period / dt
    if ticks is None or abs(ticks - round(ticks)) > 1e-9 * ticks:
        return text + "/* the default profile has no period that is a whole number of ticks */\n"
    return text + (f"#define MSRM_PROFILE_DEFAULT_PERIOD_TICKS {round(ticks)}UL /* T = "
                   f"{float(period)!r} s of msrm_profile_defaults in periods dt of "
                   "msrm_gains_defaults */\n")


def render(n_modules: int, precision: str, source_hash: str, casadi_version: str,
           precision_text: str, chart: str = "kappa_phi") -> str:
    """The text of ``<precision>/msrm_layout.h`` of one chart.

    Parameters
    ----------
    n_modules : int
        Number of modules n.
    precision : {"host", "float"}
        The build (:data:`PRECISIONS`): element type and default-array suffix.
    source_hash : str
        The source hash (``manifest.source_hash``); its first 16 characters are quoted.
    casadi_version : str
        The CasADi version that generated the code.
    precision_text : str
        What the build is, for the banner.
    chart : str, optional
        The parametrisation name (``"kappa_phi"``, ``"curvature_vector"``).

    Returns
    -------
    str
        The header's text.
    """
    layouts = {name: layout.vector(name, n_modules) for name in HEADER_LAYOUTS}
    indices = "".join(_layout_macros(lay, chart) for lay in layouts.values())
    defaults = "".join(_default_vector(layouts[name], precision, what)
                       for name, what in DEFAULT_VECTORS.items())
    return _TEMPLATE.substitute(
        precision_text=precision_text, source_hash=source_hash[:16],
        casadi_version=casadi_version, guard=precision.upper(), n_modules=n_modules,
        nq=2 * n_modules, indices=indices, defaults=defaults, time=_time_note(),
        coordinates=_COORDINATES[chart], tag=chart_tag(chart).upper(),
    )
