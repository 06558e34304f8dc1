"""``msrm-sym identify DATA``: fit a robot's dynamic parameters to logged motion
(msrm_sym.analysis.identification) and write the fitted robot and the estimates.

DATA is a run saved by ``msrm-sym simulate`` / ``SimulationResult.to_npz`` (``.npz``), or
a CSV whose header names ``t``, ``q_1`` .. ``q_2n``, ``tau_1`` .. ``tau_2n`` and optionally
``qd_1`` .. ``qd_2n`` (seconds, the chart's coordinates, generalized forces).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..analysis.identification import identify
from ..params import DYNAMIC_PARAMETERS, RobotParams
from ..simulation.result import load_result
from .contract import BadInput, output_dir

HELP = "fit masses, stiffnesses, inertias and damping to logged motion"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the arguments of identify to ``p``.

    DATA, --robot, --fit, --parametrisation, --per-module, --window, --refine, --out.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("data", help="a saved run (.npz) or a CSV log (t, q_*, tau_*, qd_*)")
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
    p.add_argument("--out", default="out/identify", help="output directory")


def read_csv(path: Path) -> dict:
    """The arrays of a CSV log (module doc).

    Parameters
    ----------
    path : pathlib.Path
        The CSV file, its header naming the columns.

    Returns
    -------
    dict
        ``t`` (N,) [s]; ``q`` and ``tau`` (N, 2n) (the chart's coordinates, generalized
        forces); ``qd`` (N, 2n) when the log has it.

    Raises
    ------
    ValueError
        A file that is not a readable CSV, or one that lacks a column (named).
    """
    try:
        table = np.genfromtxt(path, delimiter=",", names=True, dtype=float, encoding="utf-8")
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a CSV log ({exc})") from None
    names = table.dtype.names or ()
    if "t" not in names:
        raise ValueError(f"{path}: no column t; the header must name t, q_1.., tau_1.. "
                         "(and optionally qd_1..)")
    width = sum(1 for name in names if name.startswith("q_"))
    data = {"t": np.atleast_1d(table["t"])}
    for key in ("q", "tau", "qd"):
        cols = [f"{key}_{j + 1}" for j in range(width)]
        present = [c for c in cols if c in names]
        if key == "qd" and not present:
            continue
        if len(present) != width or width == 0:
            raise ValueError(f"{path}: columns {key}_1 .. {key}_{max(width, 1)} expected, "
                             f"found {present}")
        data[key] = np.column_stack([np.atleast_1d(table[c]) for c in cols])
    return data


def run(args: argparse.Namespace) -> int:
    """Identify, then write identification.json and, where it can, identified.toml.

    identification.json holds the estimates, standard errors, 95 % intervals, correlation,
    residual, the plant vector, the method and (with --refine) the IPOPT iterations and the
    estimated noise on q; identified.toml the fitted robot (RobotParams), written
    only for a shared fit whose values RobotParams accepts (not with --per-module).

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
    result = identify(data, robot=robot, fit=fit, chart=args.parametrisation,
                      per_module=args.per_module, window=args.window,
                      method="output_error" if args.refine else "least_squares",
                      progress=args.refine)
    record = {"names": list(result.names), "estimate": result.estimate.tolist(),
              "std_error": result.std_error.tolist(),
              "interval_95": [list(result.interval(n)) for n in result.names],
              "correlation": result.correlation.tolist(),
              "not_identifiable": result.not_identifiable,
              "residual_rms": result.residual_rms, "samples": result.samples,
              "plant_vector": result.plant_vector.tolist(), "method": result.method,
              "iterations": result.iterations,
              "noise": None if result.noise is None else result.noise.tolist()}
    (out / "identification.json").write_text(json.dumps(record, indent=2) + "\n")
    written = ["identification.json"]
    if result.params is not None:
        result.params.save_toml(out / "identified.toml")
        written.insert(0, "identified.toml")
    print(result.summary())
    print(f"wrote {', '.join(written)} into {out}")
    return 0
