"""``python -m msrm_sym.cli``: the ``msrm-sym`` command."""

from . import main

raise SystemExit(main())
