"""``python -m msrm_sym.codegen [--n-modules N] [--out DIR]`` (also ``msrm-sym codegen``)."""

from __future__ import annotations

import argparse
import sys
import time

from .._paths import is_installed
from ..symbolic.model_functions import Structure
from .generator import GENERATED_DIR, generate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="msrm-sym codegen", description=__doc__)
    parser.add_argument("--n-modules", type=int, default=2, help="number of modules (>= 1)")
    parser.add_argument("--mass-location", choices=("tip", "arc_com"), default="tip")
    parser.add_argument("--parametrisation", choices=("kappa_phi", "curvature_vector"),
                        help="one chart only (default: with the default structure, both "
                        "committed charts; else kappa_phi)")
    parser.add_argument("--out", help="output directory (default: the checkout's generated/; "
                        "required when msrm_sym is installed)")
    args = parser.parse_args(argv)
    if args.n_modules < 1:
        parser.error(f"--n-modules must be >= 1, got {args.n_modules}")
    if args.out is None:
        if is_installed():
            print(f"{parser.prog}: error: msrm_sym is installed ({GENERATED_DIR.parent}), not a "
                  "development checkout; refusing to write into the installed package: pass "
                  "--out DIR", file=sys.stderr)
            return 2
        args.out = str(GENERATED_DIR)
    start = time.perf_counter()
    try:
        structure = Structure(args.n_modules, args.mass_location,
                              args.parametrisation or "kappa_phi")
    except ValueError as exc:
        parser.error(str(exc))
    committed = args.parametrisation is None and structure == Structure()
    manifest = generate(None if committed else structure, args.out)
    charts = f" (charts: {', '.join(manifest['charts'])})" if committed else ""
    print(
        f"wrote {len(manifest['files'])} files per chart for {len(manifest['functions'])} "
        f"functions into {args.out}{charts} in {time.perf_counter() - start:.1f} s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
