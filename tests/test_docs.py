"""docs/model.md lists every known deviation and carries the generated one-module LaTeX."""

from __future__ import annotations

from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "model.md"


def test_deviation_table_names_the_known_deviations():
    text = DOC.read_text()
    assert "| paper says | this project does | why |" in text
    rows = [line for line in text.splitlines() if line.startswith("| ")]
    for needle in ("Eq. 2: entry (1,3)", "Eq. 2: x entry", "Eq. 3: `phi = atan(",
                   "sign of the lumped uncertainty D", "torque units", "K_I not given"):
        assert any(needle in row for row in rows), needle


def test_latex_section_is_generated():
    from msrm_sym.reference.latex import BEGIN_MARK, END_MARK

    text = DOC.read_text()
    section = text.split(BEGIN_MARK, 1)[1].split(END_MARK, 1)[0]
    assert "M = \\left[" in section and "N = \\left[" in section and "J_{\\psi}" in section
