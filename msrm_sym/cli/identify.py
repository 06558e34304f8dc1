"""``msrm-sym identify DATA``: fit a robot's dynamic parameters to logged motion
(msrm_sym.analysis.identification) and write the fitted robot, the estimates and figures.

DATA is a run saved by ``msrm-sym simulate`` / ``SimulationResult.to_npz`` (``.npz``), or
a CSV whose header names ``t`` [s]; the configuration as ``q_1`` .. ``q_2n`` (the chart's
coordinates) or the cable lengths ``cable_1`` .. ``cable_3n`` [m] (module-major: module 1's
cables 1-3, then module 2's); the actuation as ``tau_1`` .. ``tau_2n`` (generalized forces) or
the cable tensions ``tension_1`` .. ``tension_3n`` [N] and optionally the chamber pressures
``pressure_1`` .. ``pressure_3n`` [Pa]; and optionally ``qd_1`` .. ``qd_2n``.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

from .. import layout
from ..analysis.identification import Identification, identify
from ..analysis.identification_figures import save_identification_figures
from ..params import DYNAMIC_PARAMETERS, RobotParams
from ..simulation.result import load_result
from .contract import BadInput, number, output_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the arguments of identify to ``p``.

    DATA, --robot, --fit, --parametrisation, --per-module, --window, --refine,
    --no-progress, --chamber-arm, --chamber-area, --out.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("data", help="a saved run (.npz) or a CSV log (t; q_* or cable_*; tau_* "
                   "or tension_* and pressure_*; optionally qd_*)")
    p.add_argument("--robot", help="robot TOML (RobotParams.save_toml) with the known "
                   "geometry and the values of what is not fitted (default: a run's own; "
                   "needed for a CSV)")
    p.add_argument("--fit", default=",".join(DYNAMIC_PARAMETERS),
                   help=f"comma-separated parameters to fit (default all: "
                   f"{','.join(DYNAMIC_PARAMETERS)})")
    p.add_argument("--parametrisation", choices=("kappa_phi", "curvature_vector"),
                   help="the chart of a CSV's q (default kappa_phi; a run's own otherwise)")
    p.add_argument("--per-module", action="store_true", help="one value per module")
    p.add_argument("--window", type=int, default=51,
                   help="Savitzky-Golay window [samples] for a log without qd (default 51)")
    p.add_argument("--refine", action="store_true",
                   help="refine the least squares by output error (multiple shooting over "
                   "the re-simulated plant, IPOPT; a line per iteration on stderr)")
    p.add_argument("--no-progress", action="store_true",
                   help="no IPOPT iteration lines with --refine")
    act = layout.actuators()
    for name in ("chamber_arm", "chamber_area"):
        entry = act.entry(name)
        p.add_argument(f"--{name.replace('_', '-')}", dest=name, default=entry.default,
                       type=number(float, low=entry.low, high=entry.high),
                       help=f"{entry.doc} [{entry.unit}], for a CSV's pressure_* columns "
                       f"(default {entry.default:g}; a run's own otherwise)")
    p.add_argument("--out", default="out/identify", help="output directory")


#: CSV column stems: what each is, and its columns per module.
COLUMNS: dict[str, tuple[str, int]] = {
    "q": ("configuration", 2), "cable": ("cable lengths [m]", 3),
    "tau": ("generalized forces", 2), "tension": ("cable tensions [N]", 3),
    "pressure": ("chamber pressures [Pa]", 3), "qd": ("configuration velocity", 2)}


def read_csv(path: Path) -> dict:
    """The arrays of a CSV log (module doc).

    Parameters
    ----------
    path : pathlib.Path
        The CSV file, its header naming the columns.

    Returns
    -------
    dict
        ``t`` (N,) [s]; ``q`` (N, 2n) or ``cables`` (N, 3n) [m]; ``tau`` (N, 2n) or
        ``tension`` (N, 3n) [N] with ``pressure`` (N, 3n) [Pa] where the log has it; ``qd``
        (N, 2n) when the log has it.

    Raises
    ------
    ValueError
        A file that is not a readable CSV, one that lacks a column (named), or whose columns
        disagree on the number of modules.
    """
    try:
        table = np.genfromtxt(path, delimiter=",", names=True, dtype=float, encoding="utf-8")
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a CSV log ({exc})") from None
    names = table.dtype.names or ()
    if "t" not in names:
        raise ValueError(f"{path}: no column t; the header must name t, q_1.. or cable_1.., "
                         "tau_1.. or tension_1.. (and optionally pressure_1.., qd_1..)")
    counts = {stem: sum(1 for name in names if name.startswith(f"{stem}_")) for stem in COLUMNS}
    position = "q" if counts["q"] or not counts["cable"] else "cable"
    modules = counts[position] // COLUMNS[position][1]
    if modules == 0:
        raise ValueError(f"{path}: columns q_1 .. q_2n or cable_1 .. cable_3n expected, found "
                         "neither")
    actuation = "tau" if counts["tau"] or not counts["tension"] else "tension"
    stems = [position, actuation] + [s for s in ("pressure", "qd") if counts[s]]
    if position == "q" and counts["cable"]:
        raise ValueError(f"{path}: both q_* and cable_* columns: give one")
    if actuation == "tau" and (counts["tension"] or counts["pressure"]):
        raise ValueError(f"{path}: tau_* with tension_* or pressure_* columns: give the "
                         "generalized force or the actuators, not both")
    data = {"t": np.atleast_1d(table["t"])}
    keys = {"cable": "cables"}
    for stem in stems:
        width = modules * COLUMNS[stem][1]
        cols = [f"{stem}_{j + 1}" for j in range(width)]
        present = [c for c in cols if c in names]
        if len(present) != width or counts[stem] != width:
            raise ValueError(f"{path}: {COLUMNS[stem][0]}: columns {stem}_1 .. {stem}_{width} "
                             f"expected for {modules} module(s) (from the {position}_* "
                             f"columns), found {counts[stem]}")
        data[keys.get(stem, stem)] = np.column_stack([np.atleast_1d(table[c]) for c in cols])
    return data


def _unit(name: str) -> str:
    """The unit of a fitted name (``mass`` or, per module, ``mass_2``)."""
    base = name.rsplit("_", 1)[0] if name[-1].isdigit() else name
    return layout.params().entry(base).unit


def estimates_table(result: Identification) -> list[list[str]]:
    """The estimates as table rows, a header first.

    Parameters
    ----------
    result : Identification
        The identification.

    Returns
    -------
    list of list of str
        parameter, unit, estimate, standard error, the 95 % interval's ends and a note (an
        estimate on a bound of its range, whose interval is one-sided; why a requested
        parameter was not identifiable).
    """
    rows = [["parameter", "unit", "estimate", "std_error", "ci95_low", "ci95_high", "note"]]
    for k, name in enumerate(result.names):
        unit = _unit(name)
        low, high = result.interval(name)
        note = ""
        if name in result.at_bound:
            end = "lower" if result.estimate[k] == result.ranges[k, 0] else "upper"
            note = f"at its {end} bound: one-sided interval"
        rows.append([name, unit, *(repr(float(v)) for v in (
            result.estimate[k], result.std_error[k], low, high)), note])
    for name, why in result.not_identifiable.items():
        rows.append([name, _unit(name), "", "", "", "", f"not identifiable: {why}"])
    return rows


def run(args: argparse.Namespace) -> int:
    """Identify, then write identification.json and, where it can, identified.toml.

    identification.json holds the estimates, standard errors, 95 % intervals (one-sided for
    an estimate on a bound of its range, named in ``at_bound``), correlation, residual, the
    plant vector, the method and (with --refine) the IPOPT iterations and the
    estimated noise on q; estimates.csv the table of estimates with units and intervals;
    motion.png and residuals.png the measured against the re-simulated motion and the
    residuals (analysis/identification_figures.py); identified.toml the fitted robot
    (RobotParams), written only for a shared fit whose values RobotParams accepts (not with
    --per-module).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_arguments`.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    BadInput
        DATA missing or of another suffix than ``.npz`` or ``.csv``, or an --out that cannot
        be written.
    """
    path = Path(args.data)
    if not path.is_file():
        raise BadInput(f"{path}: no such file")
    fit = [name.strip() for name in args.fit.split(",") if name.strip()]
    robot = RobotParams.load_toml(args.robot) if args.robot else None
    out = output_dir(args.out)
    if path.suffix == ".npz":
        data = load_result(path)
    elif path.suffix == ".csv":
        data = read_csv(path)
    else:
        raise BadInput(f"{path}: DATA must be a saved run (.npz) or a CSV log (.csv)")
    actuators = None if path.suffix == ".npz" else {"chamber_arm": args.chamber_arm,
                                                    "chamber_area": args.chamber_area}
    result = identify(data, robot=robot, fit=fit, chart=args.parametrisation,
                      per_module=args.per_module, window=args.window,
                      method="output_error" if args.refine else "least_squares",
                      progress=args.refine and not args.no_progress, actuators=actuators)
    record = {"names": list(result.names), "estimate": result.estimate.tolist(),
              "std_error": result.std_error.tolist(),
              "interval_95": [list(result.interval(n)) for n in result.names],
              "correlation": result.correlation.tolist(),
              "not_identifiable": result.not_identifiable,
              "at_bound": list(result.at_bound),
              "residual_rms": result.residual_rms, "samples": result.samples,
              "plant_vector": result.plant_vector.tolist(), "method": result.method,
              "iterations": result.iterations, "chart": result.chart,
              "noise": None if result.noise is None else result.noise.tolist()}
    (out / "identification.json").write_text(json.dumps(record, indent=2) + "\n")
    with open(out / "estimates.csv", "w", newline="", encoding="utf-8") as table:
        csv.writer(table).writerows(estimates_table(result))
    figures = save_identification_figures(result, out, path.name)
    written = ["identification.json", "estimates.csv", *(f.name for f in figures)]
    if result.params is not None:
        result.params.save_toml(out / "identified.toml")
        written.insert(0, "identified.toml")
    print(result.summary())
    print(f"wrote {', '.join(written)} into {out}")
    return 0
