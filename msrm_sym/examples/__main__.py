"""``python -m msrm_sym.examples``: list the example scripts or run one."""

from . import main

if __name__ == "__main__":
    raise SystemExit(main())
