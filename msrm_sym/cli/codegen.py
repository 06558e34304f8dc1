"""``msrm-sym codegen``: write the generated C (host and firmware) of a structure."""

from __future__ import annotations

import argparse
import sys

from .._paths import is_installed
from ..artifacts.generated import build_time_estimate
from ..codegen.__main__ import main as codegen_main
from ..codegen.generator import GENERATED_DIR
from ..layout import MAX_MODULES
from .contract import BadInput, number, output_dir

#: --n-modules: 1 .. MAX_MODULES.
MODULES = number(int, low=1, high=MAX_MODULES, what="layout.MAX_MODULES")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add --n-modules, --mass-location and --out to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--n-modules", type=MODULES, default=2,
                   help="number of modules of the structure (default 2, the paper's)")
    p.add_argument("--mass-location", choices=("tip", "arc_com"), default="tip",
                   help="where each module's mass sits (default tip, the paper's)")
    p.add_argument("--out", help="output directory (default: the repository's generated/)")


def announce_derivation(n_modules: int) -> None:
    """Announce on stderr a (slow) derivation for more modules than the paper's.

    The line gives artifacts.generated.build_time_estimate; without it, ``--n-modules 8`` runs
    for minutes without a word. Nothing is printed for 2 modules or fewer.

    Parameters
    ----------
    n_modules : int
        Number of modules n of the structure to be derived.
    """
    if n_modules > 2:
        print(f"msrm-sym: deriving the model for {n_modules} modules (one-time, "
              f"{build_time_estimate(n_modules)})", file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    """Generate into --out, or into the checkout's generated/ (refused when installed).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments: ``n_modules``, ``mass_location``, ``out``.

    Returns
    -------
    int
        The exit status of msrm_sym.codegen's main.

    Raises
    ------
    BadInput
        An --out that cannot be written, or no --out when msrm_sym is installed.
    """
    argv = ["--n-modules", str(args.n_modules), "--mass-location", args.mass_location]
    if args.out:  # checked before the derivation is announced: a bad --out is one line
        argv += ["--out", str(output_dir(args.out))]
    elif is_installed():
        raise BadInput(f"msrm_sym is installed ({GENERATED_DIR.parent}), not a development "
                       "checkout; refusing to write into the installed package: pass --out DIR")
    announce_derivation(args.n_modules)
    return codegen_main(argv)
