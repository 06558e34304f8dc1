"""``python -m msrm_sym``: the same command line as ``msrm-sym``."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
