"""No file in the repository names a file that is not in it.

The code, the report and ``docs/model.md`` cited "DESIGN §n" 47 times while no DESIGN.md was
in the repository. Every committed text file is scanned for paths (``docs/xyz.md``,
``msrm_sym/.../*.py``, ``examples/firmware/main.c``, ...) and bare ``*.md`` names; each
must exist (relative to the repository, to the citing file, to the package, or to a
generated directory), and every ``docs/design.md §n`` must name a section of it.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "docs" / "design.md"
TEXT_SUFFIXES = {".py", ".md", ".toml", ".c", ".h", ".ld", ".in", ".cfg", ".txt", ".json"}

PATH_RE = re.compile(
    r"(?<![\w/.\-~$*{<:@])((?:[A-Za-z_][\w.\-]*/)+[\w.\-*]+\.(?:md|py|toml|c|h|json|ld|txt))\b")
BARE_MD_RE = re.compile(r"(?<![\w/.\-])([A-Za-z][\w\-]*\.md)\b")
#: Places a citation is resolved against, besides the citing file's own directory.
BASES = (ROOT, ROOT / "msrm_sym", ROOT / "generated")
#: Paths that are not files of this repository by design, with the reason.
EXTERNAL = {
    "control/tests/docstrings_test.py": "python-control's repository (tests/test_docs_api.py)",
    "linux/prctl.h": "the Linux kernel's header for PR_SET_PDEATHSIG (simulation/processes.py)",
}
#: Bare names of files the package writes (not sources), with the writer.
OUTPUTS = {
    "report.md": "msrm-sym reproduce",
    "latex.md": "a temporary file of tests/test_reference_model.py",
}


def _placeholder(ref: str) -> bool:
    """``DIR/pil.json``, ``out_dir/manifest.json``, ``path/file.c``: a stand-in, not a file."""
    first = ref.split("/")[0]
    return first.isupper() or first.endswith("_dir") or first in ("path", "some", "your")


def _ignored(ref: str) -> bool:
    """Build outputs (``out/report.md``, ``build/firmware-check.json``): git-ignored paths."""
    proc = subprocess.run(["git", "check-ignore", "-q", ref], cwd=ROOT)
    return proc.returncode == 0


def _repository_files() -> list[Path]:
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                         cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / rel for rel in sorted(set(out))
            if (ROOT / rel).suffix in TEXT_SUFFIXES or Path(rel).name == "Makefile"]


#: Every text file but this one (whose docstring names examples of what it rejects).
FILES = [p for p in _repository_files() if p != Path(__file__).resolve()]
NAMES = {p.name for p in FILES}


def _exists(ref: str, citing: Path) -> bool:
    for base in (citing.parent, *BASES):
        if "*" in ref:
            if list(base.glob(ref)):
                return True
        elif (base / ref).exists():
            return True
    return False


def test_no_citation_of_the_old_design_notes():
    """"DESIGN §n", "DESIGN.md", "DESIGN's ...": the notes are docs/design.md now."""
    pattern = re.compile(r"\bDESIGN(?:\s*§|\.md|'s|: | \d)")
    hits = [f"{p.relative_to(ROOT)}:{k}: {line.strip()}"
            for p in FILES
            for k, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
            if pattern.search(line)]
    assert not hits, "\n".join(hits)


@pytest.mark.parametrize("citing", FILES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_cited_path_exists(citing):
    text = citing.read_text(errors="replace")
    missing = []
    for match in PATH_RE.finditer(text):
        ref = match.group(1)
        if ref in EXTERNAL or _placeholder(ref) or _exists(ref, citing) or _ignored(ref):
            continue
        missing.append(ref)
    for match in BARE_MD_RE.finditer(text):
        if match.group(1) not in NAMES and match.group(1) not in OUTPUTS:
            missing.append(match.group(1))
    assert not missing, f"{citing.relative_to(ROOT)} names files that are not here: {missing}"


def test_every_design_section_cited_exists():
    headings = set(re.findall(r"^## (\w+)\. ", DESIGN.read_text(), flags=re.M))
    assert {"1", "2", "3", "4", "5", "5b", "6", "7"} <= headings
    cited = set()
    for path in FILES:
        text = path.read_text(errors="replace")
        for match in re.finditer(r"docs/design\.md\s+§(\w+)(?:-(\w+))?", text):
            first, last = match.group(1), match.group(2)
            cited.add(first)
            if last:
                cited |= {str(n) for n in range(int(first) + 1, int(last) + 1)}
    assert cited, "nothing cites docs/design.md by section"
    assert cited <= headings, sorted(cited - headings)
