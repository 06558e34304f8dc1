"""The README's Python tour runs as written and prints finite numbers."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
TOUR = "## A short tour of the API"


def tour_blocks() -> list[str]:
    """The ```python blocks of the tour section of README.md."""
    text = README.read_text()
    section = text.split(TOUR, 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_readme_tour_runs_and_prints_finite_numbers(tmp_path, monkeypatch, capsys):
    """The tour's handle lines printed [nan nan nan nan] (a fresh handle had
    params = 0). Every block of the tour is executed in a scratch directory."""
    blocks = tour_blocks()
    assert blocks, f"no ```python block under {TOUR!r} in README.md"
    monkeypatch.chdir(tmp_path)  # the tour writes run.npz
    for k, code in enumerate(blocks):
        exec(compile(code, f"README.md tour block {k}", "exec"), {"__name__": "readme_tour"})
    printed = capsys.readouterr().out
    assert not re.search(r"\b(nan|inf)\b", printed, flags=re.I), printed
    numbers = re.findall(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?", printed)
    assert len(numbers) >= 30, printed  # pose, qdd, stack shape, IAE, the checker's table
    assert (tmp_path / "run.npz").is_file()
