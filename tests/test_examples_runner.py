"""``python -m msrm_sym.examples``: the example scripts, listed and run by name.

(From an installed wheel: tests/test_wheel.py.)
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from msrm_sym import examples

ROOT = Path(__file__).resolve().parents[1]


def test_the_examples_are_the_scripts_of_examples_dir():
    assert examples.available() == {p.stem: p for p in sorted((ROOT / "examples").glob("*.py"))}
    assert "lqr" in examples.available()
    assert examples.describe(ROOT / "examples" / "lqr.py").startswith("LQR at a bent")


def test_listing_and_an_unknown_name(capsys):
    assert examples.main([]) == 0
    listed = capsys.readouterr().out
    assert "lqr" in listed and "LQR at a bent equilibrium" in listed
    assert examples.main(["nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown example 'nope'" in err and "lqr" in err and len(err.splitlines()) == 1
    with pytest.raises(ValueError, match="name must be one of the examples"):
        examples.run("nope")


def test_python_m_runs_the_lqr_example(tmp_path):
    pytest.importorskip("control", reason="python-control (extra 'control') missing")
    proc = subprocess.run([sys.executable, "-m", "msrm_sym.examples", "lqr", "--duration",
                           "0.3", "--out", str(tmp_path)], capture_output=True, text=True,
                          cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "closed-loop eigenvalues" in proc.stdout and (tmp_path / "lqr_shape.png").is_file()


def test_a_script_that_exits_with_a_message_returns_1(tmp_path, monkeypatch, capsys):
    (tmp_path / "stops.py").write_text('"""Stops."""\nraise SystemExit("needs an extra")\n')
    monkeypatch.setattr(examples, "examples_dir", lambda: tmp_path)
    argv = list(sys.argv)
    assert examples.run("stops", ["--x"]) == 1
    assert capsys.readouterr().err.strip() == "needs an extra"
    assert sys.argv == argv
