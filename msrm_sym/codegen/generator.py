"""Write ``generated/``: one C file pair per role, a host (double) and a firmware (float)
build, and the manifest. Deterministic: the same sources give byte-identical files.

Layout::

    generated/manifest.json
    generated/host/msrm_<role>.c, .h     double, plus <symbol>_batch (CasADi map) per function
    generated/float/msrm_<role>.c, .h    float, no batch maps, linker symbols end in _f
    generated/<precision>/msrm_layout.h  index macros and default vectors of every vector
"""

from __future__ import annotations

import hashlib
import tempfile
from pathlib import Path

import casadi as ca

from .. import __version__, layout
from .._paths import generated_dir, is_installed
from ..params import RobotParams
from ..symbolic.model_functions import Structure
from ..symbolic.spec import FunctionSpec
from . import c_facts, c_passes, header, layout_header, stack_record, templates
from .catalog import catalog, exported_symbol
from .manifest import MANIFEST_NAME, dump_manifest, source_hash

#: The committed generated code: ``generated/`` at the top level of a checkout, inside the
#: package once installed (see :mod:`msrm_sym._paths`).
GENERATED_DIR = generated_dir()

#: The layout header written beside the function headers of each precision.
LAYOUT_HEADER = "msrm_layout.h"

#: Items per call of the host batch functions (re-exported from the backends).
BATCH_SIZE = templates.BATCH_SIZE


def renamed(fn: ca.Function, symbol: str) -> ca.Function:
    """``fn`` under the exported C name ``symbol`` (same graph; SX stays SX, MX stays MX)."""
    args = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()
    opts = {"cse": True} if fn.is_a("SXFunction") else {}
    return ca.Function(symbol, args, fn.call(args), fn.name_in(), fn.name_out(), opts)


def work_sizes(fn: ca.Function) -> dict:
    """Operation count and the work-array sizes a caller must allocate (manifest entry)."""
    return {
        "n_instructions": int(fn.n_instructions()),
        "sz_arg": int(fn.sz_arg()),
        "sz_res": int(fn.sz_res()),
        "sz_iw": int(fn.sz_iw()),
        "sz_w": int(fn.sz_w()),
    }


def _casadi_code(
    role: str, specs: list[FunctionSpec], backend: templates.Backend
) -> tuple[str, str, dict, dict]:
    """CasADi's C for one role after the text passes, CasADi's header (read for its work-size
    macros only), the renamed Functions and the manifest entries (symbol, work sizes)."""
    stem = f"msrm_{role}"
    cg = ca.CodeGenerator(f"{stem}.c", dict(backend.casadi_options, prefix=backend.prefix(role)))
    entries, functions = {}, {}
    for spec in specs:
        symbol = exported_symbol(spec)
        fn = renamed(spec.function, symbol)
        cg.add(fn)
        functions[spec.name] = fn
        entries[spec.name] = {"symbol": symbol, "work": work_sizes(fn)}
        if backend.batch_size:
            mapped = fn.map(f"{symbol}_batch", "serial", backend.batch_size, [], [])
            cg.add(mapped)
            entries[spec.name].update(batch_symbol=f"{symbol}_batch",
                                      batch_work=work_sizes(mapped))
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(str(Path(tmp)) + "/")
        source = (Path(tmp) / f"{stem}.c").read_text()
        casadi_header = (Path(tmp) / f"{stem}.h").read_text()
    if backend.single_precision:
        source = c_passes.to_single_precision(source)
    source = c_passes.mark_parameters_used(source)
    source = c_passes.strict_prototypes(source, f"{stem}.h", backend.prefix(role))
    source = c_passes.explicit_float_conditions(source)
    return source, casadi_header, functions, entries


def _code_facts(source: str, casadi_header: str, fn: ca.Function, symbol: str,
                stack: dict | None, backend: templates.Backend) -> dict:
    """What the header promises about one function, read from its generated code."""
    null_inputs, null_outputs = c_facts.null_pointers_allowed(source, symbol)
    return {
        "c_work": c_facts.c_work_sizes(casadi_header, symbol),
        "arithmetic_operations": c_facts.arithmetic_operations(fn),
        "n_instructions": int(fn.n_instructions()),
        "in_place": c_facts.in_place_pairs(source, symbol, fn.n_in(), fn.n_out()),
        "null_inputs": null_inputs, "null_outputs": null_outputs,
        "stack": None if stack is None else header.stack_text(
            stack, symbol + backend.symbol_suffix),
    }  # fmt: skip


def _generate_role(
    role: str, specs: list[FunctionSpec], backend: templates.Backend, src_hash: str
) -> tuple[str, str, dict]:
    """C source, header and per-function manifest entries for one role in one backend."""
    source, casadi_header, functions, entries = _casadi_code(role, specs, backend)
    stack = None
    if backend.quotes_stack:  # figures of make firmware-check, for exactly this code
        digest = stack_record.code_digest(source)
        stack = stack_record.figures_for(stack_record.load_record(), f"msrm_{role}.c",
                                         digest) or {}
    declarations = []
    for spec in specs:
        entry, symbol = entries[spec.name], entries[spec.name]["symbol"]
        code = _code_facts(source, casadi_header, functions[spec.name], symbol, stack, backend)
        macros = header.port_macros(spec, symbol)
        if role == "control":  # the controller's typed entry points (examples/firmware)
            macros += templates.typed_wrapper(
                symbol, [(p.name, p.size, p.unit) for p in spec.inputs],
                [(p.name, p.size, p.unit) for p in spec.outputs])
        declarations.append(templates.function_declarations(
            symbol, header.function_doc(spec, symbol, code, backend.batch_size),
            code["c_work"], macros, backend.symbol_suffix))
        if backend.batch_size:
            batch_work = c_facts.c_work_sizes(casadi_header, entry["batch_symbol"])
            declarations.append(templates.function_declarations(
                entry["batch_symbol"], header.batch_doc(symbol, backend.batch_size, batch_work),
                batch_work, suffix=backend.symbol_suffix))
            entry["batch_c_work"] = batch_work
        entry.update(
            c_work=code["c_work"], arithmetic_operations=code["arithmetic_operations"],
            in_place=sorted([spec.inputs[i].name, spec.outputs[j].name]
                            for i, j in code["in_place"]
                            if spec.inputs[i].size == spec.outputs[j].size > 1),
            null_pointers={"inputs": code["null_inputs"], "outputs": code["null_outputs"]},
        )
    top = header.banner(role, backend.banner_text, src_hash, ca.__version__)
    return top + source, templates.header(backend, role, top, "".join(declarations)), entries


def _port_json(port) -> dict:
    return {"name": port.name, "shape": list(port.shape), "unit": port.unit}


def _layouts_json(structure: Structure) -> dict:
    """Every vector layout (names, offsets, units, defaults, ranges) for the manifest."""
    from ..simulation.scenario import MAX_PULSES  # lazily: simulation imports the runtime

    layouts = layout.all_layouts(structure.n_modules, MAX_PULSES)
    return {name: lay.manifest() for name, lay in layouts.items()}


def generate(structure: Structure | None = None, out_dir: str | Path | None = None) -> dict:
    """Generate all roles in both precisions into ``out_dir``.

    Parameters
    ----------
    structure : Structure, optional
        Number of modules, mass location and parametrisation (default: the paper's robot).
    out_dir : str or pathlib.Path, optional
        Output directory; default the checkout's ``generated/``. Required for an installed
        package, which is never written to.

    Returns
    -------
    dict
        The manifest (also written to ``out_dir/manifest.json``).
    """
    structure = Structure() if structure is None else structure
    if out_dir is None and is_installed():
        raise ValueError(
            "out_dir is required: msrm_sym is installed, and its generated C is not "
            "rewritten in place; give a directory to generate into"
        )
    out = GENERATED_DIR if out_dir is None else Path(out_dir)
    src_hash = source_hash(structure)
    manifest: dict = {
        "generator": f"msrm_sym {__version__}",
        "casadi_version": ca.__version__,
        "source_hash": src_hash,
        "structure": dict(structure.__dict__),
        "n_modules": structure.n_modules,
        "batch_size": BATCH_SIZE,
        "param_names": RobotParams.vector_names(structure.n_modules),
        "layouts": _layouts_json(structure),
        "files": {},
        "functions": {},
    }
    by_role = catalog(structure)
    for precision, backend in templates.BACKENDS.items():
        (out / precision).mkdir(parents=True, exist_ok=True)
        manifest.setdefault("backends", {})[precision] = {
            "roles": list(backend.roles), "firmware_files": list(backend.firmware_files())}
        for role, specs in by_role.items():
            if role not in backend.roles:
                continue
            source, header_text, facts = _generate_role(role, specs, backend, src_hash)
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
                        "inputs": [_port_json(p) for p in spec.inputs],
                        "outputs": [_port_json(p) for p in spec.outputs],
                    },
                )
                if precision == "host":
                    entry.update(facts[spec.name])
                else:  # the float build's linker symbol (its header maps the name to it)
                    entry["float_symbol"] = facts[spec.name]["symbol"] + backend.symbol_suffix
        rel = f"{precision}/{LAYOUT_HEADER}"
        text = layout_header.render(structure.n_modules, precision, src_hash, ca.__version__,
                                    backend.banner_text)
        (out / rel).write_text(text)
        manifest["files"][rel] = hashlib.sha256(text.encode()).hexdigest()
    (out / MANIFEST_NAME).write_text(dump_manifest(manifest))
    return manifest
