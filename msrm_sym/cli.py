"""The ``msrm-sym`` command line: one subcommand per pipeline stage.

Exit status (msrm_sym/cli_contract.py decides it, in one place): 0 success; 1 a failed check
(impedance conditions) or a failure at run time (diverged run, no C compiler, out of memory),
with one line naming the cause; 2 bad input (arguments, scenario files, ``--set`` values, an
``--out`` that cannot be written), with a one-line reason, before any computing.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ._paths import is_installed
from ._version import __version__
from .analysis.impedance_check import add_arguments
from .analysis.impedance_check import main as check_main
from .cli_contract import (
    BadInput,
    load_checked_scenario,
    number,
    output_dir,
    parse_assignments,
    run_reporting,
)
from .codegen.__main__ import main as codegen_main
from .codegen.generator import GENERATED_DIR
from .firmware.pil import pil_main
from .layout import MAX_MODULES
from .params import RobotParams
from .runtime.loader import build_time_estimate
from .simulation import PRESETS, preset, simulate
from .simulation.scenario_io import canonical_key
from .summary import model_summary


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad arguments in one line and exits with status 2."""

    def error(self, message: str):  # noqa: D401
        self.exit(2, f"{self.prog}: error: {message}\n")


def _cmd_codegen(args) -> int:
    argv = ["--n-modules", str(args.n_modules), "--mass-location", args.mass_location]
    if args.out:  # checked before the derivation is announced: a bad --out is one line
        argv += ["--out", str(output_dir(args.out))]
    elif is_installed():
        raise BadInput(f"msrm_sym is installed ({GENERATED_DIR.parent}), not a development "
                       "checkout; refusing to write into the installed package: pass --out DIR")
    _announce_derivation(args.n_modules)
    return codegen_main(argv)


def _cmd_summary(args) -> int:
    _announce_derivation(args.n_modules)
    print(model_summary(RobotParams(n_modules=args.n_modules)))
    return 0


def _announce_derivation(n_modules: int) -> None:
    """Say before a derivation for more modules than the paper's that it takes a while
    (``--n-modules 8`` ran for minutes without a word)."""
    if n_modules > 2:
        print(f"msrm-sym: deriving the model for {n_modules} modules (one-time, "
              f"{build_time_estimate(n_modules)})", file=sys.stderr, flush=True)


def _scenario_overrides(args, keys: tuple[str, ...] = ("controller", "pu")) -> dict:
    """Scenario overrides from --duration, the given option names and --set KEY=VALUE."""
    over = {}
    if getattr(args, "duration", None) is not None:
        over["duration"] = args.duration
    if getattr(args, "parametrisation", None) is not None:  # mapped into the chart
        over["parametrisation"] = args.parametrisation
    for key in keys:
        if getattr(args, key, None) is not None:
            over[key] = getattr(args, key)

    name = getattr(args, "preset", None)
    chosen = {canonical_key(k): v for k, v in (preset(name) if name else {}).items()}
    given = {}
    for raw, value in parse_assignments(getattr(args, "set", None)).items():
        key = canonical_key(raw)  # one scheme: uncertainty.level is pu
        if key in over and key not in given:
            raise BadInput(f"--set {raw} repeats an option given on the command line")
        if key in given:
            raise BadInput(f"--set {raw} given twice (also as {given[key]})")
        given[key] = raw
        over[key] = value
    return {**{k: v for k, v in chosen.items() if k not in over}, **over}


def _cmd_simulate(args) -> int:
    # Imported lazily, as in every subcommand that draws: matplotlib costs the CLI's start-up
    # 0.5 s (msrm-sym --help, summary, codegen and pil never draw).
    from .analysis import figures
    from .analysis.animation import animate  # lazily, as figures

    scenario = load_checked_scenario(args.scenario, _scenario_overrides(args))
    out = output_dir(args.out)
    _check_animation_paths(args.animate or [])
    result = simulate(scenario, engine=args.engine)
    result.to_npz(out / "run.npz")
    result.to_csv(out / "run.csv")
    record = {**result.metrics, "provenance": result.provenance,
              "scenario_toml": result.scenario.to_toml()}
    (out / "metrics.json").write_text(json.dumps(record, indent=2) + "\n")
    label = result.scenario.controller.upper()
    kw = {"fmt": args.format, "dpi": args.dpi}
    figures.fig07_task_errors({label: result}, out, **kw)
    figures.fig08_rmse({label: result}, out, **kw)
    for path in args.animate or []:  # --animate out.gif / out.html / out.mp4
        print(f"wrote {animate(result, path, overwrite=True)}")  # as every output of --out
    iae = result.metrics["vs_reference"]["sum"]["IAE"]
    print(f"{label}: IAE {iae:.5g} (vs q_r), wrote run.npz, run.csv, metrics.json and plots "
          f"into {out}")
    return 0


def _check_animation_paths(paths: list[str]) -> None:
    """--animate paths, before the run: a known suffix and a directory that can be written."""
    from .analysis.animation import FORMATS  # lazily: matplotlib (see _cmd_simulate)

    for path in map(Path, paths):
        if path.suffix.lower() not in FORMATS:
            raise BadInput(f"--animate {path}: the name must end in one of {sorted(FORMATS)}")
        if path.is_dir():
            raise BadInput(f"--animate {path}: is a directory, not a file name")
        output_dir(path.parent, "--animate")


#: Scenario keys that montecarlo sets per run, to the option that sets them.
_MONTECARLO_SETS = {"controller": "--controller", "pu": "--pu", "seed": "per run, from --seed",
                    "uncertainty_mode": "random, per run"}


def _cmd_reproduce(args) -> int:
    from .analysis.reproduce import SETS_ITSELF, reproduce  # lazily: matplotlib (_cmd_simulate)

    overrides = _scenario_overrides(args, keys=())
    load_checked_scenario(args.scenario, overrides, refused=SETS_ITSELF)
    out = output_dir(args.out)
    tables = reproduce(out, args.scenario, fmt=args.format, dpi=args.dpi,
                       progress=not args.no_progress, **overrides)
    for level in ("pu=0.10", "pu=0.25"):
        row = ", ".join(f"{c} {v['IAE']:.4g}" if v["IAE"] is not None else f"{c} diverged"
                        for c, v in tables[level].items())
        print(f"{level}: IAE {row}")
    print(f"wrote tables.json, report.md and figures into {args.out}")
    return 0


def _study_kwargs(args) -> dict:
    """The execution options montecarlo and sweep share."""
    return dict(backend=args.backend, scheduler=args.scheduler, workers=args.workers,
                batch_size=args.batch_size, resume=not args.no_resume,
                progress=not args.no_progress)


def _cmd_montecarlo(args) -> int:
    from .analysis.studies import montecarlo  # lazily: matplotlib (see _cmd_simulate)

    controllers = tuple(args.controller) if args.controller else ("absm", "sm", "pd")
    overrides = _scenario_overrides(args, keys=())
    load_checked_scenario(args.scenario, overrides, refused=_MONTECARLO_SETS,
                          own={"pu": args.pu})
    out = output_dir(args.out)
    summary = montecarlo(runs=args.runs, pu=args.pu, controllers=controllers, seed=args.seed,
                         out=out, scenario=args.scenario, **_study_kwargs(args), **overrides)
    for c, entry in summary["controllers"].items():
        iae = entry["IAE"]
        med = "-" if iae is None else f"{iae['median']:.4g}"
        print(f"{c.upper():>5}: IAE median {med}, diverged {entry['diverged']}/{entry['count']}")
    print(f"{summary['runs_per_second']:.1f} runs/s on {summary['workers']} workers; wrote "
          f"{args.out}")
    return 0


def _cmd_sweep(args) -> int:
    from .analysis.studies import sweep  # lazily: matplotlib (see _cmd_simulate)

    grid = {}
    for item in args.grid:
        key, sep, value = item.partition("=")
        try:
            values = json.loads(value) if sep else None
        except json.JSONDecodeError:
            values = None
        if not isinstance(values, list) or not values:
            raise BadInput(f"--grid expects KEY=[v1, v2, ...] (a JSON list), got {item!r}")
        if canonical_key(key) in {canonical_key(k) for k in grid}:
            raise BadInput(f"--grid {key} given twice: give all its values in one list")
        grid[key] = values
    controllers = tuple(args.controller) if args.controller else None
    overrides = _scenario_overrides(args, keys=())
    load_checked_scenario(args.scenario, overrides)
    out = output_dir(args.out)
    table = sweep(args.scenario, grid, runs=args.runs, controllers=controllers, seed=args.seed,
                  out=out, **_study_kwargs(args), **overrides)
    rows = table.to_dict("records") if hasattr(table, "to_dict") else table
    print(f"{len(rows)} runs, {sum(bool(r['diverged']) for r in rows)} diverged; wrote "
          f"sweep.csv and sweep.json into {args.out}")
    return 0


def _cmd_check_impedance(args) -> int:
    return check_main(args)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="msrm-sym", description="Symbolic model, controllers and generated "
                     "C for a modular soft robot manipulator.")
    parser.add_argument("--version", action="version", version=f"msrm-sym {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    modules = number(int, low=1, high=MAX_MODULES, what="layout.MAX_MODULES")
    p = sub.add_parser("codegen", help="write generated/ (C for host and firmware)")
    p.add_argument("--n-modules", type=modules, default=2)
    p.add_argument("--mass-location", choices=("tip", "arc_com"), default="tip")
    p.add_argument("--out", help="output directory (default: the repository's generated/)")
    p.set_defaults(func=_cmd_codegen)

    p = sub.add_parser("summary", help="operation counts, M and N at the paper's state")
    p.add_argument("--n-modules", type=modules, default=2)
    p.set_defaults(func=_cmd_summary)

    def scenario_args(p, default_out):
        p.add_argument("--scenario", default="paper", help="'paper' or a TOML file")
        p.add_argument("--duration", type=number(float, low=0, low_open=True),
                       help="override the duration [s]")
        p.add_argument("--set", action="append", metavar="KEY=VALUE",
                       help="override a scenario key, the TOML's dotted key "
                       "(uncertainty.level=0.25, impedance.profile.m0=5, robot.mass=0.3; "
                       "flat names such as pu work too): a TOML value or one bare word "
                       "(controller.name=sm), not null; repeatable")
        p.add_argument("--preset", choices=tuple(PRESETS), default=None,
                       help="a named set of scenario keys: paper (the paper's laws) or "
                       "robust (leaky, bounded adaptation with anti-windup and prioritised "
                       "allocation, for tasks beyond the paper's); --set keys win")
        p.add_argument("--out", default=default_out, help="output directory")
        p.add_argument("--parametrisation", choices=("kappa_phi", "curvature_vector"),
                       help="the model's chart: the paper's (kappa, phi) or the curvature "
                       "vector (kappa_x, kappa_y); the scenario's start and set point are "
                       "mapped into it (default: the scenario's [model] parametrisation)")

    def study_args(p):  # where and how a study runs
        p.add_argument("--backend", choices=("processes", "dask"), default="processes")
        p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="dask: a running "
                       "cluster's scheduler (default: start a local cluster)")
        p.add_argument("--workers", type=number(int, low=1), default=None,
                       help="processes or local dask workers (default: the machine's cores)")
        p.add_argument("--batch-size", type=number(int, low=1), default=None,
                       help="runs per task (default: sized from a timed first run)")
        p.add_argument("--no-resume", action="store_true",
                       help="ignore the progress of an interrupted study in --out")
        p.add_argument("--no-progress", action="store_true")

    def figure_args(p):
        p.add_argument("--format", choices=("png", "pdf", "svg"), default="png",
                       help="figure file format (default png)")
        p.add_argument("--dpi", type=number(int, low=10, high=2400), default=110,
                       help="figure resolution (default 110)")

    p = sub.add_parser("simulate", help="one closed-loop run: npz, csv, metrics, plots")
    scenario_args(p, "out/simulate")
    figure_args(p)
    p.add_argument("--controller", choices=("absm", "sm", "pd"))
    p.add_argument("--pu", type=number(float), help="parametric uncertainty level in [0, 1)")
    p.add_argument("--engine", choices=("fused", "python"), default="fused")
    p.add_argument("--animate", action="append", metavar="PATH", help="also write an "
                   "animation of the shape: .gif, .html (self-contained) or .mp4; repeatable")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("reproduce", help="Tables 4-5, Figs. 5-13 and report.md")
    scenario_args(p, "out")
    figure_args(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("montecarlo", help="random plants, IAE distribution per controller")
    scenario_args(p, "out/montecarlo")
    p.add_argument("--runs", type=number(int, low=1), default=1000,
                   help="plants per controller")
    p.add_argument("--pu", type=number(float), default=0.25)
    p.add_argument("--controller", action="append", choices=("absm", "sm", "pd"),
                   help="repeatable; default all three")
    p.add_argument("--seed", type=number(int, low=0), default=0)
    study_args(p)
    p.set_defaults(func=_cmd_montecarlo)

    p = sub.add_parser("sweep", help="metrics over a grid of scenario keys")
    scenario_args(p, "out/sweep")
    p.add_argument("--grid", action="append", required=True, metavar="KEY=[V1,V2,...]",
                   help="a scenario key and its values (JSON list), repeatable: the grid is "
                   "their cartesian product")
    p.add_argument("--runs", type=number(int, low=1), default=None,
                   help="random plants per point (default: "
                   "one run with the scenario's own uncertainty)")
    p.add_argument("--controller", action="append", choices=("absm", "sm", "pd"),
                   help="repeatable; default the scenario's")
    p.add_argument("--seed", type=number(int, low=0), default=0)
    study_args(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("check-impedance", help="Theorem 2 conditions of an impedance profile")
    add_arguments(p)
    p.set_defaults(func=_cmd_check_impedance)

    # Dispatched in main() before parsing: listed here for --help only.
    sub.add_parser("pil", help="processor-in-the-loop run on QEMU (Cortex-M4F); "
                   "msrm-sym pil --help")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``msrm-sym``; returns the exit status (argparse raises SystemExit for bad
    arguments and --help). Every failure of a command becomes one line on stderr and the
    status that msrm_sym.cli_contract.exit_status gives it."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "pil":  # its own parser (msrm_sym.firmware.pil)
        return pil_main(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_reporting(args.command, lambda: args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
