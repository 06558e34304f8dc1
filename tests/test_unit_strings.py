"""The unit strings the review found wrong stay gone from the docs and docstrings.

A generalized force on a curvature (1/m) is N m^2 by virtual work, one on an angle N m; the
stiffness k_psi is N m/rad. The docs said the curvature torques peak near "0.12 N m", the
robot's curvature stiffness was "~0.02 N m per 1/m", "k_psi = 0.5 N m", and the CSV header of
a curvature torque read ``tau_c_kappa_1 [N m]``.
"""

from __future__ import annotations

import re
from pathlib import Path

from msrm_sym.simulation.result import series_columns

ROOT = Path(__file__).resolve().parents[1]
#: (pattern, what it should say)
WRONG = (
    (re.compile(r"0\.12 N m(?![\^/\w])"), "0.12 N m^2"),
    (re.compile(r"N m per 1/m"), "N m^2 per 1/m"),
    (re.compile(r"k_(?:psi|phi) = \d+(?:\.\d+)? N m(?![\^/\w])"), "N m/rad"),
    (re.compile(r"kappa_\d \[N m\]"), "[N m^2]"),
)


def _texts():
    for pattern in ("README.md", "docs/*.md", "msrm_sym/**/*.py", "msrm_sym/data/*.toml"):
        yield from ROOT.glob(pattern)


def test_no_wrong_unit_strings_in_docs_and_docstrings():
    found = []
    for path in _texts():
        for k, line in enumerate(path.read_text().splitlines(), 1):
            for pattern, right in WRONG:
                if pattern.search(line):
                    found.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()} (say {right})")
    assert not found, "\n".join(found)


def test_csv_headers_give_the_generalized_force_units():
    assert series_columns("tau_c", 1) == ["tau_c_kappa_1 [N m^2]", "tau_c_phi_1 [N m]"]
    assert series_columns("tau_e", 1, "curvature_vector") == [
        "tau_e_kappa_x_1 [N m^2]", "tau_e_kappa_y_1 [N m^2]"]
