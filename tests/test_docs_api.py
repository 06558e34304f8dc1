"""The public API documents itself and refuses what it does not take.

After python-control's ``control/tests/docstrings_test.py`` and ``kwargs_test.py``: every
function and class exported in ``msrm_sym.__all__`` documents each of its parameters in a
numpydoc ``Parameters`` section as ``name : type`` (parsed with numpydoc's own parser), and
every one that takes ``**kwargs`` rejects a keyword it does not know. The docstring examples
themselves run under ``make test`` (``--doctest-modules`` in pyproject.toml).
"""

from __future__ import annotations

import inspect
import subprocess
import sys

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

import msrm_sym as ms

PUBLIC = sorted(ms.__all__)


def _documented_parameters(obj) -> dict[str, str]:
    """name -> type of every entry in the Parameters (and, for dataclasses, Attributes)
    sections; stars of ``*args`` / ``**kwargs`` stripped."""
    if inspect.isclass(obj):
        doc = ClassDoc(obj, config={"show_class_members": False})
        sections = ("Parameters", "Attributes")
    else:
        doc = FunctionDoc(obj)
        sections = ("Parameters",)
    out = {}
    for section in sections:
        for param in doc[section]:
            for name in param.name.split(","):
                out[name.strip().lstrip("*")] = param.type
    return out


def _signature_parameters(obj) -> list[str]:
    sig = inspect.signature(obj)
    return [name for name, p in sig.parameters.items() if name not in ("self", "cls")]


@pytest.mark.parametrize("name", PUBLIC)
def test_every_parameter_is_documented_as_name_colon_type(name):
    obj = getattr(ms, name)
    documented = _documented_parameters(obj)
    missing = [p for p in _signature_parameters(obj) if p not in documented]
    assert not missing, f"msrm_sym.{name}: parameters without a `name : type` entry: {missing}"
    untyped = [p for p in _signature_parameters(obj) if not documented[p].strip()]
    assert not untyped, f"msrm_sym.{name}: parameters documented without a type: {untyped}"
    stale = [p for p in documented if p not in _signature_parameters(obj)
             and not inspect.isclass(obj)]
    assert not stale, f"msrm_sym.{name}: documented parameters it does not take: {stale}"


@pytest.mark.parametrize("name", PUBLIC)
def test_every_public_object_has_a_summary_line(name):
    doc = inspect.getdoc(getattr(ms, name)) or ""
    assert doc.strip() and len(doc.splitlines()[0]) <= 100, name


#: How to call each public function that takes **kwargs, apart from the unknown keyword.
KWARGS_CALLS = {
    "closed_loop_initial_state": (("paper",), {}),
    "closed_loop_iosystem": (("paper",), {}),
    "get_profile": (("table2-variable",), {}),
    "load_scenario": (("paper",), {}),
    "montecarlo": ((), {"runs": 1, "controllers": ("pd",), "duration": 0.01, "progress": False}),
    "simulate": (("paper",), {"duration": 0.01}),
    "sweep": (("paper", {"K_I": [100.0]}), {"duration": 0.01, "progress": False}),
}


def test_the_kwargs_table_covers_every_function_taking_kwargs():
    takes_kwargs = sorted(
        name for name in PUBLIC
        if callable(getattr(ms, name)) and not inspect.isclass(getattr(ms, name))
        and any(p.kind is p.VAR_KEYWORD
                for p in inspect.signature(getattr(ms, name)).parameters.values()))
    assert takes_kwargs == sorted(KWARGS_CALLS)


@pytest.mark.parametrize("name", sorted(KWARGS_CALLS))
def test_an_unknown_keyword_is_rejected_by_name(name):
    args, kwargs = KWARGS_CALLS[name]
    with pytest.raises((TypeError, ValueError), match="not_a_keyword"):
        getattr(ms, name)(*args, not_a_keyword=1, **kwargs)


@pytest.mark.parametrize("name", ["check_impedance", "repair_profile"])
def test_lazy_functions_show_their_real_signature(name):
    """``ms.check_impedance`` and ``ms.repair_profile`` were
    ``(*args, **kwargs)`` wrappers; they are the real functions, still imported lazily."""
    from msrm_sym.analysis import impedance

    obj = getattr(ms, name)
    assert obj is getattr(impedance, name)
    params = inspect.signature(obj).parameters.values()
    assert not any(p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in params)
    assert "profile" in inspect.signature(obj).parameters


def test_import_msrm_sym_does_not_import_the_checker():
    code = ("import sys, msrm_sym; print('msrm_sym.analysis.impedance' in sys.modules); "
            "print('check_impedance' in dir(msrm_sym))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "True"]
