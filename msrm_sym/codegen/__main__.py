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
    manifest = generate(Structure(args.n_modules, args.mass_location), args.out)
    print(
        f"wrote {len(manifest['files'])} files for {len(manifest['functions'])} functions "
        f"into {args.out} in {time.perf_counter() - start:.1f} s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
