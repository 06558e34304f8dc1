"""Write the stand-in float controller (msrm_control.c/.h) into a build directory.

Usage: python examples/firmware/make_standin.py [OUTDIR]   (default build/firmware/standin)

The stand-in has the interface of the real generated controller (see
msrm_sym/firmware/standin.py); it exists so the firmware can be built and tested before /
without the code generator.  Never write it into generated/.
"""

from __future__ import annotations

import sys
from pathlib import Path

from msrm_sym.firmware.standin import write_standin


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else Path("build/firmware/standin")
    if out.resolve().name == "generated" or "generated" in out.resolve().parts:
        print("refusing to write the stand-in into generated/", file=sys.stderr)
        return 2
    write_standin(out)
    print(f"stand-in written to {out}/msrm_control.c, msrm_control.h")
    return 0


if __name__ == "__main__":
    sys.exit(main())
