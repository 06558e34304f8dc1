"""Every public object of every subpackage documents itself in numpydoc form.

After python-control's ``control/tests/docstrings_test.py``: for each module of the package
(``module_list``) its public functions and classes and their public methods and properties
are checked by numpydoc's own validator (``numpydoc.validate``) for the rules the project
keeps: a docstring (GL08), a summary (SS01) on one line (SS06) of at most 80 characters,
every parameter documented (PR01) and none documented that the signature does not take
(PR02). Public means: listed in the module's ``__all__`` where it has one, otherwise every
name without a leading underscore that the module defines itself; a module whose own name
starts with an underscore is internal. Cached functions (``functools.lru_cache``) are checked
through their wrapper. A class whose constructor it inherits from outside the package (an
Enum, an exception, argparse's parser) documents no constructor parameters: they are the
standard library's, and differ between Python versions.
"""

from __future__ import annotations

import enum
import importlib
import inspect
import pkgutil

import pytest
from numpydoc.validate import validate

import msrm_sym

#: numpydoc's codes for the rules above (numpydoc.validate.ERROR_MSGS).
RULES = ("GL08", "SS01", "SS06", "PR01", "PR02")
SUMMARY_WIDTH = 80


def module_list() -> list[str]:
    """Every importable public module of the package, dotted, sorted."""
    names = ["msrm_sym"]
    for info in pkgutil.walk_packages(msrm_sym.__path__, "msrm_sym."):
        parts = info.name.split(".")[1:]
        if not any(p.startswith("_") for p in parts):
            names.append(info.name)
    return sorted(names)


def _is_function(obj) -> bool:
    return inspect.isfunction(inspect.unwrap(obj)) if callable(obj) else False


def own_constructor(cls) -> bool:
    """Whether the class's ``__init__`` or ``__new__`` is defined in this package (an Enum's
    or a typing.Protocol's is the standard library's, though Python stores it in the class
    itself)."""
    if issubclass(cls, enum.Enum) or getattr(cls, "_is_protocol", False):
        return False
    for klass in cls.__mro__:
        if klass is object:
            return False
        if "__init__" in vars(klass) or "__new__" in vars(klass):
            return klass.__module__.startswith("msrm_sym")
    return False


def public_objects(module) -> list[tuple[str, object]]:
    """(dotted name, object) of the module's public functions and classes (its own, or
    those its ``__all__`` names) and their public methods and properties."""
    if hasattr(module, "__all__"):
        names = list(module.__all__)
    else:
        names = [n for n, obj in vars(module).items()
                 if not n.startswith("_") and getattr(obj, "__module__", None) == module.__name__]
    out = []
    for name in names:
        obj = getattr(module, name)
        if not (_is_function(obj) or inspect.isclass(obj)):
            continue
        if getattr(obj, "__module__", None) != module.__name__:
            continue  # re-exported: checked where it is defined
        out.append((f"{module.__name__}.{name}", obj))
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                function = value.fget if isinstance(value, property) else value
                function = getattr(function, "__func__", function)
                if not member.startswith("_") and _is_function(function):
                    out.append((f"{module.__name__}.{name}.{member}", function))
    return out


def problems(dotted: str, obj) -> list[str]:
    """The rule violations of one object, as 'name: CODE message' lines."""
    rules = RULES
    if inspect.isclass(obj) and not own_constructor(obj):
        rules = tuple(r for r in RULES if r not in ("PR01", "PR02"))
    found = [f"{dotted}: {code} {message}" for code, message in validate(dotted)["errors"]
             if code in rules]
    doc = inspect.getdoc(obj) or ""
    if doc and len(doc.splitlines()[0]) > SUMMARY_WIDTH:
        found.append(f"{dotted}: summary line longer than {SUMMARY_WIDTH} characters")
    return found


@pytest.mark.parametrize("module_name", module_list())
def test_every_public_object_has_a_numpydoc_docstring(module_name):
    module = importlib.import_module(module_name)
    found = [line for dotted, obj in public_objects(module) for line in problems(dotted, obj)]
    assert not found, "\n".join(found)


def test_the_module_list_covers_every_subpackage():
    """The walk finds the subpackages (a package whose __path__ broke would drop its
    modules from the test silently)."""
    packages = {name.split(".")[1] for name in module_list() if name.count(".") >= 1}
    assert {"analysis", "cli", "codegen", "control", "firmware", "reference", "runtime",
            "simulation", "symbolic"} <= packages
