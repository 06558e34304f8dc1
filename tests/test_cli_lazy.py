"""``msrm-sym`` imports only the module of the subcommand it runs.

Every subcommand module used to be imported by ``msrm_sym.cli`` itself, so ``msrm-sym
--version`` took 1.4 s (``identify`` alone pulls in matplotlib's pyplot, 0.7 s). Each case
runs in a fresh interpreter and lists the modules it loaded.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from msrm_sym.cli import SUBCOMMANDS, build_parser, subcommand_module

PROBE = """
import json, sys
from msrm_sym.cli import main
try:
    main({argv!r})
except SystemExit:
    pass
print(json.dumps(sorted(m for m in sys.modules
                        if m.startswith("msrm_sym.cli.") or m == "matplotlib.pyplot")))
"""
#: What every run of the command line loads: the shared arguments and the exit statuses.
SHARED = ["msrm_sym.cli.arguments", "msrm_sym.cli.contract"]


def _loaded(argv: list[str]) -> list[str]:
    proc = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv)], capture_output=True,
                          text=True, check=True, timeout=120)
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("argv, own", [
    (["--version"], []),
    (["--help"], []),
    (["simulate", "--help"], ["msrm_sym.cli.simulate"]),
    (["cache", "info"], ["msrm_sym.cli.cache"]),
    (["no-such-command"], []),
])
def test_a_run_loads_only_its_own_subcommand(argv, own):
    """--version, --help and an unknown word load no subcommand module (and no pyplot); a
    subcommand loads its own module only."""
    assert _loaded(argv) == sorted(SHARED + own)


def test_every_subcommand_has_its_module_and_help(capsys):
    """The one table of subcommands (SUBCOMMANDS: name -> help line) names a module with
    add_arguments and run for each, and --help lists each with its line."""
    for name in SUBCOMMANDS:
        module = subcommand_module(name)
        assert callable(module.add_arguments) and callable(module.run), name
    with pytest.raises(SystemExit):
        build_parser([]).parse_args(["--help"])
    shown = " ".join(capsys.readouterr().out.split())
    for name, help_line in SUBCOMMANDS.items():
        assert f"{name} {help_line}" in shown, name
    with pytest.raises(KeyError, match="no msrm-sym subcommand 'simulat'"):
        subcommand_module("simulat")
    with pytest.raises(KeyError, match="no msrm-sym subcommand 'simulat'"):
        build_parser(["simulat"])
