"""The package's own entry points and metadata, in the checkout.

(The installed wheel is checked end to end by tests/test_wheel.py.)
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import msrm_sym as ms
from msrm_sym import _paths
from msrm_sym.codegen import __main__ as codegen_main
from msrm_sym.codegen import generator

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def test_python_m_msrm_sym_is_the_command_line():
    """`python -m msrm_sym` did not exist; it is `msrm-sym`, --version included."""
    out = subprocess.run([sys.executable, "-m", "msrm_sym", "--version"], capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == f"msrm-sym {ms.__version__}"
    proc = subprocess.run([sys.executable, "-m", "msrm_sym"], capture_output=True, text=True)
    assert proc.returncode == 2 and "command" in proc.stderr


def test_version_matches_the_metadata():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert data["project"]["version"] == ms.__version__


def test_license_and_typing_marker_are_in_the_package_sources():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert data["project"]["license"] == "MIT" and data["project"]["license-files"] == ["LICENSE"]
    assert "MIT License" in (ROOT / "LICENSE").read_text()
    assert (ROOT / "msrm_sym" / "py.typed").is_file()
    assert (ROOT / "msrm_sym" / "control" / "__init__.py").is_file()


def test_build_and_runtime_pin_the_same_casadi():
    """One pin: the wheel build generates C with the CasADi the runtime will load."""
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    pins = [[r for r in reqs if r.startswith("casadi")]
            for reqs in (data["build-system"]["requires"], data["project"]["dependencies"])]
    assert pins[0] == pins[1] and pins[0][0].startswith("casadi==")


def test_checkout_paths():
    assert not _paths.is_installed()
    assert _paths.generated_dir() == ROOT / "generated"
    assert _paths.firmware_dir() == ROOT / "examples" / "firmware"
    assert generator.GENERATED_DIR == ROOT / "generated"


def test_codegen_refuses_an_installed_package_without_out(monkeypatch, capsys, tmp_path):
    """`msrm-sym codegen` wrote site-packages/generated/ when installed."""
    monkeypatch.setattr(codegen_main, "is_installed", lambda: True)
    monkeypatch.setattr(generator, "is_installed", lambda: True)
    assert codegen_main.main([]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "installed" in err and len(err.strip().splitlines()) == 1
    with pytest.raises(ValueError, match="out_dir"):
        generator.generate()
