"""``python -m msrm_sym.codegen [--n-modules N] [--out DIR]`` (also ``msrm-sym codegen``)."""

from __future__ import annotations

import argparse
import time

from ..symbolic.model_functions import Structure
from .generator import GENERATED_DIR, generate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="msrm-sym codegen", description=__doc__)
    parser.add_argument("--n-modules", type=int, default=2, help="number of modules (>= 1)")
    parser.add_argument("--mass-location", choices=("tip", "arc_com"), default="tip")
    parser.add_argument("--out", default=str(GENERATED_DIR), help="output directory")
    args = parser.parse_args(argv)
    if args.n_modules < 1:
        parser.error(f"--n-modules must be >= 1, got {args.n_modules}")
    start = time.perf_counter()
    manifest = generate(Structure(args.n_modules, args.mass_location), args.out)
    print(
        f"wrote {len(manifest['files'])} files for {len(manifest['functions'])} functions "
        f"into {args.out} in {time.perf_counter() - start:.1f} s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
