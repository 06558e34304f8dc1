"""Write ``generated/``: one C file pair per role, a host (double) and a firmware (float)
build, and the manifest. Deterministic: the same sources give byte-identical files.

Layout::

    generated/manifest.json
    generated/host/msrm_<role>.c, .h     double, plus <symbol>_batch (CasADi map) per function
    generated/float/msrm_<role>.c, .h    float, no batch maps, linker symbols end in _f
    generated/<precision>/msrm_layout.h  index macros and default vectors of every vector
    generated/curvature_vector/...       the same for the curvature-vector chart (kappa_x,
                                         kappa_y): its own manifest, linker symbols msrm_cv_*

Both charts use the same C source names (``msrm_control_step``): each header maps them to
its chart's and precision's linker symbols, so one C program serves either chart and both
link into one program (in separate translation units).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import casadi as ca

from .. import layout
from .._paths import CHART_DIRS, generated_dir, is_installed
from .._version import __version__
from ..params import RobotParams
from ..symbolic.model_functions import Structure
from ..symbolic.parametrisation import get_parametrisation
from ..symbolic.spec import FunctionSpec
from . import c_facts, header, layout_header, stack_record, templates
from .backends import casadi_c
from .backends.casadi_c import renamed, work_sizes
from .catalog import catalog, chart_tag, exported_symbol
from .manifest import MANIFEST_NAME, dump_manifest, port_entry, source_hash

#: The committed generated code: ``generated/`` at the top level of a checkout, inside the
#: package once installed (see :mod:`msrm_sym._paths`).
GENERATED_DIR = generated_dir()

#: The layout header written beside the function headers of each precision.
LAYOUT_HEADER = "msrm_layout.h"

#: Items per call of the host batch functions (re-exported from the backends).
BATCH_SIZE = templates.BATCH_SIZE


def _casadi_code(
    role: str, specs: list[FunctionSpec], backend: templates.Backend, tag: str
) -> tuple[str, str, dict, dict]:
    """CasADi's C for one role after the text passes, CasADi's header (read for its work-size
    macros only), the renamed Functions and the manifest entries (symbol, linker symbol,
    work sizes); ``tag``: the chart's linker-symbol tag (catalog.CHART_TAGS)."""
    stem = f"msrm_{role}"
    prefix = backend.prefix(role, tag)
    entries, functions, added = {}, {}, []
    for spec in specs:
        symbol = exported_symbol(spec)
        fn = renamed(spec.function, symbol)
        added.append(fn)
        functions[spec.name] = fn
        entries[spec.name] = {"symbol": symbol,
                              "linker_symbol": backend.linker_symbol(symbol, tag),
                              "work": work_sizes(fn)}
        if backend.batch_size:
            mapped = fn.map(f"{symbol}_batch", "serial", backend.batch_size, [], [])
            added.append(mapped)
            entries[spec.name].update(
                batch_symbol=f"{symbol}_batch",
                batch_linker_symbol=backend.linker_symbol(f"{symbol}_batch", tag),
                batch_work=work_sizes(mapped))
    source, casadi_header = casadi_c.render(stem, added, dict(backend.casadi_options,
                                                              prefix=prefix),
                                            single_precision=backend.single_precision)
    return source, casadi_header, functions, entries


def _code_facts(source: str, casadi_header: str, fn: ca.Function, symbol: str,
                stack: dict | None, backend: templates.Backend, tag: str) -> dict:
    """What the header promises about one function, read from its generated code."""
    null_inputs, null_outputs = c_facts.null_pointers_allowed(source, symbol)
    return {
        "c_work": c_facts.c_work_sizes(casadi_header, symbol),
        "arithmetic_operations": c_facts.arithmetic_operations(fn),
        "n_instructions": int(fn.n_instructions()),
        "in_place": c_facts.in_place_pairs(source, symbol, fn.n_in(), fn.n_out()),
        "null_inputs": null_inputs, "null_outputs": null_outputs,
        "stack": None if stack is None else header.stack_text(
            stack, backend.linker_symbol(symbol, tag)),
    }  # fmt: skip


def _generate_role(
    role: str, specs: list[FunctionSpec], backend: templates.Backend, src_hash: str,
    chart: str = "kappa_phi",
) -> tuple[str, str, dict]:
    """C source, header and per-function manifest entries for one role in one backend and
    chart (a parametrisation name)."""
    tag = chart_tag(chart)
    source, casadi_header, functions, entries = _casadi_code(role, specs, backend, tag)
    stack = None
    if backend.quotes_stack:  # figures of make firmware-check, for exactly this code
        digest = stack_record.code_digest(source)
        name = stack_record.record_name(f"msrm_{role}.c", chart)
        stack = stack_record.figures_for(stack_record.load_record(), name, digest) or {}
    declarations = []
    for spec in specs:
        entry, symbol = entries[spec.name], entries[spec.name]["symbol"]
        code = _code_facts(source, casadi_header, functions[spec.name], symbol, stack, backend,
                           tag)
        macros = header.port_macros(spec, symbol)
        if role == "control":  # the controller's typed entry points (examples/firmware)
            macros += templates.typed_wrapper(
                symbol, [(p.name, p.size, p.unit) for p in spec.inputs],
                [(p.name, p.size, p.unit) for p in spec.outputs])
        declarations.append(templates.function_declarations(
            symbol, header.function_doc(spec, symbol, code, backend.batch_size),
            code["c_work"], macros, entry["linker_symbol"]))
        if backend.batch_size:
            batch_work = c_facts.c_work_sizes(casadi_header, entry["batch_symbol"])
            declarations.append(templates.function_declarations(
                entry["batch_symbol"], header.batch_doc(symbol, backend.batch_size, batch_work),
                batch_work, link=entry["batch_linker_symbol"]))
            entry["batch_c_work"] = batch_work
        entry.update(
            c_work=code["c_work"], arithmetic_operations=code["arithmetic_operations"],
            in_place=sorted([spec.inputs[i].name, spec.outputs[j].name]
                            for i, j in code["in_place"]
                            if spec.inputs[i].size == spec.outputs[j].size > 1),
            null_pointers={"inputs": code["null_inputs"], "outputs": code["null_outputs"]},
        )
    top = header.banner(role, backend.banner_text, src_hash, ca.__version__, chart_line(chart))
    return top + source, templates.header(backend, role, top, "".join(declarations), tag), \
        entries


def chart_line(chart: str) -> str:
    """The banner's line naming the chart of a file and its linker symbols.

    Parameters
    ----------
    chart : str
        The parametrisation name (``"kappa_phi"``, ``"curvature_vector"``).

    Returns
    -------
    str
        E.g. ``chart kappa_phi, q = [kappa, phi]; linker symbols msrm_*``.
    """
    coords = ", ".join(get_parametrisation(chart).coordinate_names)
    return f"chart {chart}, q = [{coords}]; linker symbols msrm_{chart_tag(chart)}*"


def _layouts_json(structure: Structure) -> dict:
    """Every vector layout (names, offsets, units, defaults, ranges) for the manifest."""
    layouts = layout.all_layouts(structure.n_modules, layout.MAX_PULSES)
    return {name: lay.manifest() for name, lay in layouts.items()}


#: The structures whose C is committed: the paper's robot in every chart, the paper's chart
#: first (its directory is the top of ``generated/``; the others are below it, CHART_DIRS).
COMMITTED_STRUCTURES: tuple[Structure, ...] = tuple(
    Structure(parametrisation=chart) for chart in CHART_DIRS)


def chart_directory(top: str | Path, parametrisation: str) -> Path:
    """Where one chart's files go below a generated directory ``top`` (CHART_DIRS).

    Parameters
    ----------
    top : str or pathlib.Path
        The top of a generated directory.
    parametrisation : str
        The chart (a key of ``CHART_DIRS``).

    Returns
    -------
    pathlib.Path
        ``top`` itself for the paper's chart, else its chart subdirectory.
    """
    sub = CHART_DIRS[parametrisation]
    return Path(top) if sub == "." else Path(top) / sub


def generate(structure: Structure | None = None, out_dir: str | Path | None = None) -> dict:
    """Generate all roles in both precisions into ``out_dir``.

    Parameters
    ----------
    structure : Structure, optional
        Number of modules, mass location and parametrisation. Default: the committed set,
        the paper's robot in both charts (``COMMITTED_STRUCTURES``): the paper's chart
        (kappa, phi) into ``out_dir`` and the curvature vector into
        ``out_dir/curvature_vector``, each a complete directory with its own manifest.
    out_dir : str or pathlib.Path, optional
        Output directory; default the checkout's ``generated/`` (for a structure in the
        curvature-vector chart its ``curvature_vector/``). Required for an installed
        package, which is never written to.

    Returns
    -------
    dict
        The manifest (also written to ``out_dir/manifest.json``); for the committed set the
        paper chart's, whose ``charts`` entry names every chart's directory.

    Raises
    ------
    ValueError
        If ``out_dir`` is not given for an installed package.
    """
    if out_dir is None and is_installed():
        raise ValueError(
            "out_dir is required: msrm_sym is installed, and its generated C is not "
            "rewritten in place; give a directory to generate into"
        )
    if structure is None:
        top = GENERATED_DIR if out_dir is None else Path(out_dir)
        manifests = [_generate_chart(s, chart_directory(top, s.parametrisation), CHART_DIRS)
                     for s in COMMITTED_STRUCTURES]
        return manifests[0]
    out = (chart_directory(GENERATED_DIR, structure.parametrisation) if out_dir is None
           else Path(out_dir))
    return _generate_chart(structure, out)


def _generate_chart(structure: Structure, out: Path, charts: dict | None = None) -> dict:
    """One structure (in one chart) into ``out``; ``charts``: the chart directories of the
    committed set, recorded in its manifest."""
    src_hash = source_hash(structure)
    chart = structure.parametrisation
    param = get_parametrisation(chart)
    manifest: dict = {
        "generator": f"msrm_sym {__version__}",
        "casadi_version": ca.__version__,
        "source_hash": src_hash,
        "structure": dict(structure.__dict__),
        "chart": {"parametrisation": chart, "coordinates": list(param.coordinate_names),
                  "units": list(param.coordinate_units),
                  "linker_prefix": f"msrm_{chart_tag(chart)}"},
        "n_modules": structure.n_modules,
        "batch_size": BATCH_SIZE,
        "param_names": RobotParams.vector_names(structure.n_modules),
        "layouts": _layouts_json(structure),
        "files": {},
        "functions": {},
    }
    if charts is not None:
        manifest["charts"] = {name: sub for name, sub in charts.items()}
    by_role = catalog(structure)
    for precision, backend in templates.BACKENDS.items():
        (out / precision).mkdir(parents=True, exist_ok=True)
        manifest.setdefault("backends", {})[precision] = {
            "roles": list(backend.roles), "firmware_files": list(backend.firmware_files())}
        for role, specs in by_role.items():
            if role not in backend.roles:
                continue
            source, header_text, facts = _generate_role(role, specs, backend, src_hash, chart)
            for suffix, text in ((".c", source), (".h", header_text)):
                rel = f"{precision}/msrm_{role}{suffix}"
                (out / rel).write_text(text)
                manifest["files"][rel] = hashlib.sha256(text.encode()).hexdigest()
            for spec in specs:
                entry = manifest["functions"].setdefault(
                    spec.name,
                    {
                        "role": role,
                        "description": spec.description,
                        "equation": spec.equation,
                        "inputs": [port_entry(p) for p in spec.inputs],
                        "outputs": [port_entry(p) for p in spec.outputs],
                    },
                )
                if precision == "host":
                    entry.update(facts[spec.name])
                else:  # the float build's linker symbol (its header maps the name to it)
                    entry["float_symbol"] = facts[spec.name]["linker_symbol"]
        rel = f"{precision}/{LAYOUT_HEADER}"
        text = layout_header.render(structure.n_modules, precision, src_hash, ca.__version__,
                                    backend.banner_text, chart)
        (out / rel).write_text(text)
        manifest["files"][rel] = hashlib.sha256(text.encode()).hexdigest()
    (out / MANIFEST_NAME).write_text(dump_manifest(manifest))
    return manifest
