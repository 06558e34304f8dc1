"""Sphinx configuration of the API reference (``make docs``: build/docs/html).

Offline by construction: no intersphinx, no remote images or themes. The pages are the three
markdown documents (myst-parser), the examples (their source, not run) and one API page per
subpackage; ``.. msrm-modules:: PACKAGE`` writes the ``automodule`` of each public module of
that package, so a module added later is on its page without editing the page. A module's
members are those its ``__all__`` lists (or, without one, its public names), defined in the
module itself: what tests/test_docstrings.py checks, each documented once.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
import sys
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import directives
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checkout's package, installed or not

import msrm_sym  # noqa: E402

project = "msrm_sym"
author = "The msrm_sym contributors"
project_copyright = "the msrm_sym contributors, MIT licence"
version = release = msrm_sym.__version__

extensions = ["sphinx.ext.autodoc", "numpydoc", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
root_doc = "index"

# markdown: $...$ and $$...$$ maths (docs/model.md), anchors for links to sections
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpydoc sections carry the types, with shapes and units
numpydoc_show_class_members = False  # autodoc lists them (no autosummary stub pages)
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True

html_theme = "alabaster"
html_title = f"msrm_sym {release}"
html_static_path: list[str] = []


def public_modules(package: str, *, flat: bool = False) -> list[str]:
    """The package and its public modules (no name part starting with an underscore),
    sorted; with ``flat`` only the package's own non-package modules."""
    root = importlib.import_module(package)
    if flat:
        return sorted(f"{package}.{info.name}" for info in pkgutil.iter_modules(root.__path__)
                      if not info.ispkg and not info.name.startswith("_"))
    names = [package]
    for info in pkgutil.walk_packages(root.__path__, f"{package}."):
        if not any(part.startswith("_") for part in info.name.split(".")[1:]):
            names.append(info.name)
    return sorted(names)


class ModulesDirective(SphinxDirective):
    """``.. msrm-modules:: msrm_sym.analysis``: a section and an ``automodule`` per public
    module (``:flat:``: only the package's own non-package modules)."""

    required_arguments = 1
    option_spec = {"flat": directives.flag}

    def run(self) -> list[nodes.Node]:
        lines = []
        for name in public_modules(self.arguments[0], flat="flat" in self.options):
            lines += [f"``{name}``", "-" * (len(name) + 4), "", f".. automodule:: {name}",
                      "   :members:", "   :ignore-module-all:", ""]
        node = nodes.section()
        node.document = self.state.document
        nested_parse_with_titles(self.state, StringList(lines, self.get_source_info()[0]),
                                 node)
        return node.children


#: A backtick span (inline literal, role, interpreted text or link): never rewritten.
_SPAN = re.compile(r"``.+?``|(?::[\w:+-]+:)?`[^`]+`_{0,2}")
#: Well-formed emphasis or strong emphasis on one line: kept as markup.
_MARKUP = re.compile(r"(?<![\w\\*])(\*\*?)(?=\S)(.+?)(?<=[^\s\\])\1(?![\w*])")
#: A bullet or enumerated list item's marker.
_BULLET = re.compile(r"^\s*(?:[*+-]|\d+[.)]|#[.)]|\(\d+\))\s+")


def _escape_text(text: str) -> str:
    """``|`` and the ``*`` of no well-formed emphasis escaped (outside backtick spans)."""
    out, last = [], 0
    for span in _SPAN.finditer(text):
        out += [_escape_plain(text[last:span.start()]), span.group(0)]
        last = span.end()
    return "".join([*out, _escape_plain(text[last:])])


def _escape_plain(text: str) -> str:
    text = re.sub(r"(?<!\\)\|", r"\\|", text)
    kept, out, last = list(_MARKUP.finditer(text)), [], 0
    for match in kept:
        out += [re.sub(r"(?<!\\)\*", r"\\*", text[last:match.start()]), match.group(0)]
        last = match.end()
    return "".join([*out, re.sub(r"(?<!\\)\*", r"\\*", text[last:])])


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def plain_text_to_rest(lines: list[str]) -> list[str]:
    """The package's docstrings, as numpydoc turned them into reStructuredText, made valid.

    The docstrings are written as plain text: ``|v|`` is a norm, ``*`` a product or a
    wildcard, formulas are indented under a line without a blank line between, and indented
    continuations follow a line of a paragraph. reStructuredText reads those as
    substitutions, emphasis that never ends and unexpected indentation. Outside backtick
    spans, literal blocks and doctest lines: ``|`` and stray ``*`` are escaped, and a blank
    line goes before a line that starts an indented block after two lines of a paragraph or
    that ends an indented block. The text shown is the docstring's own.
    """
    out: list[str] = []
    literal = None  # the indentation of the line that opened a literal block or doctest
    for line in lines:
        blank = not line.strip()
        if literal is not None and (blank or _indent(line) > literal):
            out.append(line)
            continue
        literal = None
        if blank:
            out.append(line)
            continue
        stripped = line.strip()
        if stripped.startswith((">>>", "...")):
            out.append(line)
            continue
        prev = out[-1] if out else ""
        before = out[-2] if len(out) > 1 else ""
        if prev.strip():
            bullet = _BULLET.match(prev)
            continuation = bullet is not None and _indent(line) == bullet.end()
            if _indent(line) < _indent(prev) or (
                    _indent(line) > _indent(prev) and before.strip() and not continuation
                    and _indent(before) == _indent(prev)
                    and not _BULLET.match(before) and not stripped.startswith(":")):
                out.append("")
        marker = _BULLET.match(line)
        start = marker.end() if marker else 0
        out.append(line[:start] + _escape_text(line[start:]))
        if stripped.endswith("::"):
            literal = _indent(line)
    return out


def rest_docstring(app, what, name, obj, options, lines) -> None:
    """autodoc-process-docstring, after numpydoc: :func:`plain_text_to_rest`, in place."""
    lines[:] = plain_text_to_rest(lines)


def skip_unlisted(app, what, name, obj, skip, options):
    """Members a module's ``__all__`` leaves out are not documented (autodoc-skip-member)."""
    module = sys.modules.get(getattr(obj, "__module__", None) or "")
    listed = getattr(module, "__all__", None)
    if what == "module" and listed is not None and name not in listed:
        return True
    return None


_TEMPLATES: dict = {}


def numpydoc_object(obj, what=None, doc=None, config=None, builder=None):
    """numpydoc's ``get_doc_object`` with its Jinja template compiled once per builder.

    numpydoc 1.x makes a new template environment, and so compiles the template again,
    for every docstring (about 3,900 here: a quarter of the build's time). Its ``setup``
    takes a replacement ``get_doc_object`` for this purpose; the rendering is unchanged.
    """
    from jinja2 import FileSystemLoader
    from jinja2.sandbox import SandboxedEnvironment
    from numpydoc import docscrape, docscrape_sphinx
    from sphinx.jinja2glue import BuiltinTemplateLoader

    if builder not in _TEMPLATES:  # the loaders numpydoc's own get_doc_object makes
        dirs = [str(Path(docscrape_sphinx.__file__).parent / "templates")]
        if builder is None:
            loader = FileSystemLoader(dirs)
        else:
            loader = BuiltinTemplateLoader()
            loader.init(builder, dirs=dirs)
        _TEMPLATES[builder] = SandboxedEnvironment(loader=loader).get_template(
            "numpydoc_docstring.rst")
    config = {} if config is None else config
    config["template"] = _TEMPLATES[builder]
    return docscrape.get_doc_object(obj, what=what, doc=doc, config=config,
                                    class_doc=docscrape_sphinx.SphinxClassDoc,
                                    func_doc=docscrape_sphinx.SphinxFunctionDoc,
                                    obj_doc=docscrape_sphinx.SphinxObjDoc)


def setup(app) -> dict:
    from numpydoc import numpydoc as numpydoc_extension

    numpydoc_extension.get_doc_object = numpydoc_object  # what its setup's argument sets
    app.add_directive("msrm-modules", ModulesDirective)
    app.connect("autodoc-skip-member", skip_unlisted)
    app.connect("autodoc-process-docstring", rest_docstring, priority=900)  # after numpydoc
    return {"parallel_read_safe": True}
