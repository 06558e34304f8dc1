"""The API reference (docs/, ``make docs``) builds with warnings as errors and is complete.

One Sphinx build (HTML, ``-W --keep-going``, as ``make docs`` runs it, with every proxy set
to a closed local port so that nothing can be fetched) into a temporary directory, then:
every name of ``msrm_sym.__all__`` is documented on the public-API page, every public module
of the package (the rule of tests/test_docstrings.py) has its section, the three markdown
documents and the example are pages, and docstrings written as plain text (``|v|^2``,
``factory(**kw)``) show their own text.
"""

from __future__ import annotations

import html
import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

for _module in ("sphinx", "numpydoc", "myst_parser"):
    pytest.importorskip(_module, reason=f"{_module} missing (the docs extra: "
                                        "pip install msrm_sym[docs])")

import msrm_sym as ms  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.xdist_group("docs")  # one build for every test here


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("docs")
    closed = "http://127.0.0.1:9"  # the discard port: any fetch fails, and so the build
    env = dict(os.environ, http_proxy=closed, https_proxy=closed, HTTP_PROXY=closed,
               HTTPS_PROXY=closed, no_proxy="", NO_PROXY="")
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         str(ROOT / "docs"), str(out / "html"), "-d", str(out / "doctrees")],
        capture_output=True, text=True, env=env, timeout=600)
    pages = {p.relative_to(out / "html").as_posix(): p.read_text()
             for p in (out / "html").rglob("*.html")}
    return {"proc": proc, "pages": pages}


def _text(page: str) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", page))


def test_the_build_passes_with_warnings_as_errors(built):
    proc = built["proc"]
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "WARNING" not in proc.stderr and "ERROR" not in proc.stderr, proc.stderr[-3000:]


def test_every_public_name_is_in_the_reference(built):
    page = built["pages"]["api/msrm_sym.html"]
    documented = set(re.findall(r'<dt class="sig sig-object py" id="msrm_sym\.(\w+)"', page))
    assert sorted(set(ms.__all__) - documented) == []


def test_every_public_module_has_its_section(built):
    modules = ["msrm_sym"] + [
        info.name for info in pkgutil.walk_packages(ms.__path__, "msrm_sym.")
        if not any(part.startswith("_") for part in info.name.split(".")[1:])]
    text = "".join(page for name, page in built["pages"].items() if name.startswith("api/"))
    assert [m for m in modules if f'id="module-{m}"' not in text] == []


def test_the_documents_and_the_example_are_pages(built):
    pages = built["pages"]
    for doc in ("model", "design", "actuation"):
        title = (ROOT / "docs" / f"{doc}.md").read_text().splitlines()[0].lstrip("# ")
        assert title in _text(pages[f"{doc}.html"]), doc
    assert "def lqr_step" in _text(pages["examples.html"])
    assert "python -m msrm_sym.examples lqr" in _text(pages["examples.html"])
    assert "api/msrm_sym.html" in pages["index.html"]


def test_plain_text_docstrings_show_their_own_text(built):
    """``|kappa|^2`` was read as a substitution (an error), ``**kw`` as strong emphasis
    that never ends; both show as written, without the escapes that made them valid."""
    symbolic = _text(built["pages"]["api/symbolic.html"])
    assert "U1 = 0.5 k_psi l^2 |kappa|^2" in symbolic
    control = _text(built["pages"]["api/control.html"])
    assert "name -> factory(**kw)" in control
    assert "\\|" not in symbolic and "\\*" not in control
