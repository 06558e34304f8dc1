"""The simulation C (plant, tick, fused chunk, shared ticks, batched lanes) as cache entries.

These are host-only build products, not committed: they depend on run options (RK4
substeps, impedance form, chunk length, lanes) and are generated on first use into the
artifact cache, then compiled like the model library (build.py). Three kinds of entry
(and the parts of the first):

* ``sim-<key>``: CasADi's C of ``load_torque``, ``plant_period``, ``tick`` and ``chunk``
  (the tick's mapaccum over :data:`CHUNK_TICKS` ticks), its sin and cos the polynomial of
  codegen/backends/sincos.py, as in the other two; less its split parts: each large
  function split into a file of its own (codegen/backends/split.py) is a
  ``simpart-<hash>`` entry named by its file name and text, which the manifest lists
  (:func:`simulation_parts`), so entries whose parts are the same text (the plant's, in
  both impedance forms) hold it once;
* ``simshared-<key>``: the predicated C of a shared tick (``chunk_shared``: plant = model;
  ``chunk_geometry``: the plant has the model's geometry), codegen/backends/predicated.py;
* ``simb-<key>``: the SIMD-lane C of the tick for several plants per call,
  codegen/backends/lanes.py.

The key (:func:`entry_key`) hashes the structure's source hash (codegen/manifest.py: the
parameters, layouts, symbolic model, controllers and closed-loop tick, every printer, as
whole folders), this module and the run options; the compiled library is keyed on the
entry's C text (with its parts') and the compiler flags (build.library_key).
simulation/library.py loads them.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import re
import sys
from pathlib import Path

import casadi as ca

from .. import layout
from ..codegen.backends import casadi_c, split
from ..codegen.backends.casadi_c import renamed, work_sizes
from ..codegen.backends.lanes import batched_chunk_source
from ..codegen.backends.polynomial import with_polynomial_functions
from ..codegen.backends.predicated import chunk_manifest, chunk_source
from ..codegen.backends.straight_line import EMITTER_OPTIONS, Speculation
from ..codegen.manifest import dump_manifest, port_entry, source_hash
from ..control.allocation import allocation_ports
from ..control.closed_loop import geometry_tick, plant_functions, shared_tick
from ..control.step import step_ports
from ..symbolic.model_functions import Structure
from ..symbolic.smooth import SERIES, SERIES_REGIME
from ..symbolic.spec import FunctionSpec, Port
from .build import PORTABLE_ENV, find_compiler
from .cache import cache_dir, cached_entry

__all__ = ["BATCH_LANES", "CHUNK_TICKS", "LANES_ENV", "SHARES", "batched_entry", "cpu_flags",
           "default_lanes", "entry_key", "part_entry_name", "shared_entry", "shared_entry_name",
           "simulation_entry",
           "simulation_functions", "simulation_parts", "simulation_ports", "simulation_specs",
           "target_lanes"]

#: Ticks per fused call: one compiled call runs this many controller periods.
CHUNK_TICKS = 1000
#: What a shared chunk shares -> its name: the whole model (plant = model), or the geometry.
SHARES = {"model": "chunk_shared", "geometry": "chunk_geometry"}
#: Set to a power of two (1 ... 64) to choose :data:`BATCH_LANES` instead of the target's.
LANES_ENV = "MSRM_BATCH_LANES"
#: The largest lane count :envvar:`MSRM_BATCH_LANES` accepts.
_MAX_LANES = 64


def cpu_flags() -> frozenset[str]:
    """The instruction-set flags of this machine's CPU, from Linux's /proc/cpuinfo.

    Returns
    -------
    frozenset of str
        The ``flags`` of the first processor (``avx2``, ``avx512f``, ``fma``, ...); empty
        where /proc/cpuinfo is not readable (another system).
    """
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return frozenset()
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == "flags":
            return frozenset(value.split())
    return frozenset()


def target_lanes(flags: frozenset[str] | set[str], native: bool = True) -> int:
    """Plants per vector of the batched C for a compile target.

    Parameters
    ----------
    flags : frozenset of str or set of str
        The target CPU's instruction-set flags (:func:`cpu_flags`).
    native : bool, optional
        Whether the build uses the CPU's own instruction sets (``-march=native``: the cache's
        builds unless ``$MSRM_PORTABLE_BUILD`` is set); False: the portable baseline.

    Returns
    -------
    int
        8 where one vector of 8 doubles is one AVX-512 register (``avx512f``, native builds),
        else 4 (one AVX2 register; on AVX2 without AVX-512 an 8-lane value is two registers
        and the tick spills).
    """
    return 8 if native and "avx512f" in flags else 4


def default_lanes() -> int:
    """The default lane count: ``$MSRM_BATCH_LANES``, else this machine's target's.

    What :data:`BATCH_LANES` is set to: :func:`target_lanes` of :func:`cpu_flags`, for a
    native build unless ``$MSRM_PORTABLE_BUILD`` is set.

    Returns
    -------
    int
        Plants per vector of the batched rollout (a power of two).

    Raises
    ------
    ValueError
        When ``$MSRM_BATCH_LANES`` is not a power of two from 1 to 64.
    """
    chosen = os.environ.get(LANES_ENV, "").strip()
    if chosen:
        try:
            lanes = int(chosen)
        except ValueError:
            lanes = 0
        if not 1 <= lanes <= _MAX_LANES or lanes & (lanes - 1):
            raise ValueError(f"${LANES_ENV} must be a power of two from 1 to {_MAX_LANES} "
                             f"(plants per batched call), got {chosen!r}")
        return lanes
    return target_lanes(cpu_flags(), native=not os.environ.get(PORTABLE_ENV))


#: Plants per vector in the batched rollout: the target's (:func:`default_lanes`;
#: benchmarks/README.md, "Lanes by instruction set").
BATCH_LANES = default_lanes()


def _flag_defaults(vector: layout.Layout) -> tuple[tuple[int, float], ...]:
    """Each 0/1 flag of ``vector`` at its default: ((position, value), ...)."""
    return tuple((vector.index(e.name), float(e.default)) for e in vector.entries if e.flag)


#: The step's 0/1 flags (options, actuators) at their defaults, which the paper's runs and
#: most others keep: what every speculative form assumes of them.
_DEFAULT_FLAGS = (("options", _flag_defaults(layout.options())),
                  ("actuators", _flag_defaults(layout.actuators())))
#: What the predicated and batched ticks' speculative forms assume
#: (codegen/backends/straight_line.py), tried in this order: the arc functions' series
#: without its tail (symbolic/smooth.py, |theta| < 0.011: the paper's ABSM and SM runs),
#: then the series alone (|theta| < 1: a robot bent further), each with the flags at their
#: defaults. The controller choice is not assumed: every law takes the speculative forms.
#: A run outside both takes the full form (the same bits either way).
SPECULATION = (Speculation(SERIES_REGIME, inputs=_DEFAULT_FLAGS),
               Speculation(SERIES, inputs=_DEFAULT_FLAGS))


def entry_key(structure: Structure, options: str) -> str:
    """20 hex digits naming a generated simulation entry of the cache.

    Parameters
    ----------
    structure : Structure
        The model structure.
    options : str
        The run options, as text (RK4 substeps, impedance form, chunk length or lanes, ...).

    Returns
    -------
    str
        20 lowercase hex digits (of a SHA-256 of the source hash, this module and options).
    """
    digest = hashlib.sha256(source_hash(structure).encode())
    digest.update(Path(__file__).read_bytes())
    digest.update(options.encode())
    return digest.hexdigest()[:20]


#: What each simulation function does, and the paper's equation.
_DESCRIPTIONS = {
    "load_torque": ("generalized force of the tip force pulses on the plant, J^T F", "Eq. 8"),
    "plant_period": ("one controller period of the true plant: RK4 with the command held",
                     "Eq. 8"),
    "tick": ("one closed-loop controller period: step, then the plant period", "Sec. 5"),
    "chunk": (f"{CHUNK_TICKS} ticks (CasADi mapaccum of tick)", "Sec. 5"),
}


def simulation_ports(structure: Structure) -> dict[str, Port]:
    """The ports of the simulation functions by name, with units and descriptions.

    The controller's vectors are the step's ports (control/step.py), the cable commands the
    allocation's (control/allocation.py); the rest are the plant's and the tick's.

    Parameters
    ----------
    structure : Structure
        Number of modules, mass location and chart.

    Returns
    -------
    dict of str to Port
        Every input and output name of :func:`simulation_functions` (shapes as a single
        tick's; ``chunk``'s outputs have a column per tick).
    """
    n, step = structure.n_modules, step_ports(structure)
    nq = 2 * n
    q, qd = step["q"], step["qd"]
    params = step["params"]
    record = layout.record(n)
    tick_state = f"[k, q, qd, controller state]: {1 + 2 * nq} + {step['state'].shape[0]}"
    ports = {name: step[name] for name in ("q", "t", "gains", "options", "profile",
                                             "actuators", "trajectory", "q0")}
    alloc = allocation_ports(n)
    ports.update({
        "tension": alloc["tension"], "pressure": alloc["pressure"],
        "params": Port("params", params.shape, params.unit, "true plant parameters"),
        "params_true": Port("params_true", params.shape, params.unit,
                            "true plant parameters (MSRM_PARAM_* in msrm_layout.h)"),
        "params_nominal": Port("params_nominal", params.shape, params.unit,
                               "the controller's nominal model parameters"),
        "forces": Port("forces", (layout.forces(layout.MAX_PULSES).size,), "s, s, N",
                       "tip force pulses [start, end, Fx, Fy, Fz] x MAX_PULSES, world frame"),
        "dt": Port("dt", (), "s", "controller period"),
        "x": Port("x", (2 * nq,), f"{q.unit}; {qd.unit}", "plant state [q, qd]"),
        "x_next": Port("x_next", (2 * nq,), f"{q.unit}; {qd.unit}",
                       "plant state after one period"),
        "tau_c": Port("tau_c", (nq,), layout.FORCE_UNITS, "commanded generalized force, held"),
        "tau_e": Port("tau_e", (nq,), layout.FORCE_UNITS, "generalized force of the pulses"),
        "z": Port("z", (1 + 2 * nq + step["state"].shape[0],), "mixed",
                  f"tick state {tick_state}"),
        "z_next": Port("z_next", (1 + 2 * nq + step["state"].shape[0],), "mixed",
                       "tick state after the period"),
        "record": Port("record", (record.size,), "mixed",
                       ", ".join(e.name for e in record.entries) + " (layout.record)"),
    })
    return ports


def simulation_specs(structure: Structure, substeps: int, impedance_form: str,
                     actuation: str = "torque") -> dict[str, FunctionSpec]:
    """The simulation functions as FunctionSpecs (ports with units and descriptions).

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    actuation : str, optional
        ``"torque"`` (default) or ``"tendons"``.

    Returns
    -------
    dict of str to FunctionSpec
        :func:`simulation_functions`, each with its ports from :func:`simulation_ports`.

    Raises
    ------
    KeyError
        For a port :func:`simulation_ports` does not describe.
    """
    ports = simulation_ports(structure)
    specs = {}
    for name, fn in simulation_functions(structure, substeps, impedance_form,
                                         actuation).items():
        description, equation = _DESCRIPTIONS[name]
        specs[name] = FunctionSpec(fn.name(), description, equation,
                                   _ports_of(fn, ports, True), _ports_of(fn, ports, False),
                                   fn, "simulation")
    return specs


def _ports_of(fn: ca.Function, ports: dict[str, Port], inputs: bool) -> tuple[Port, ...]:
    """``fn``'s inputs (or outputs) as Ports: the shape from ``fn``, the rest from ``ports``."""
    out = []
    for k in range(fn.n_in() if inputs else fn.n_out()):
        label = fn.name_in(k) if inputs else fn.name_out(k)
        r, c = fn.size_in(k) if inputs else fn.size_out(k)
        base = ports[label]
        out.append(Port(label, (r,) if c == 1 else (r, c), base.unit, base.description))
    return tuple(out)


def _port_entries(ports: tuple[Port, ...]) -> list[dict]:
    return [port_entry(p, description=True) for p in ports]


def simulation_functions(structure: Structure, substeps: int, impedance_form: str,
                         actuation: str = "torque") -> dict[str, ca.Function]:
    """The CasADi Functions of a ``sim-`` entry, as the wrappers its C is made from.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    actuation : str, optional
        ``"torque"`` (default) or ``"tendons"`` (``msrm_sym.layout.ACTUATIONS``).

    Returns
    -------
    dict of str to casadi.Function
        ``load_torque``, ``plant_period``, ``tick`` and ``chunk`` (symbols ``msrm_sim_*``).
    """
    fns = dict(plant_functions(structure, substeps, impedance_form, actuation))
    tick = fns["tick"]
    mapped = tick.mapaccum("chunk_mapped", CHUNK_TICKS, 1)
    args = tick.mx_in()  # constants enter once and are broadcast over the chunk
    fns["chunk"] = ca.Function("chunk", args, mapped.call(args), tick.name_in(),
                               tick.name_out())
    # The generated symbols are renamed wrappers; their work sizes are what C needs.
    return {name: renamed(fn, f"msrm_sim_{name}") for name, fn in fns.items()}


def part_entry_name(file_name: str, text: bytes) -> str:
    """The name of the ``simpart-`` entry holding one split part of the simulation C.

    Parameters
    ----------
    file_name : str
        The part's file name (e.g. ``"msrm_simulation_part0.c"``).
    text : bytes
        The part's C text.

    Returns
    -------
    str
        ``"simpart-"`` and 20 lowercase hex digits of a SHA-256 of the name and text.
    """
    digest = hashlib.sha256(file_name.encode() + b"\0" + text)
    return f"simpart-{digest.hexdigest()[:20]}"


#: A part's entry name, as :func:`part_entry_name` writes it.
_PART_ENTRY = re.compile(r"simpart-[0-9a-f]{20}")
#: A part's file name, as codegen/backends/split.py writes it.
_PART_FILE = re.compile(r"msrm_simulation_part\d+\.c")


def _write_simulation_c(host: Path, structure: Structure, substeps: int,
                        impedance_form: str, actuation: str,
                        ) -> tuple[list[Path], dict[str, FunctionSpec]]:
    """Render the simulation C into ``host`` (created) and split it; (the parts, the specs)."""
    specs = simulation_specs(structure, substeps, impedance_form, actuation)
    host.mkdir()
    source, _ = casadi_c.render("msrm_simulation", [s.function for s in specs.values()],
                                {"with_header": False, "prefix": "msrm_sim_"},
                                text_passes=False)
    # sin, cos and tanh as in the shared chunks and the lanes (docs/design.md §8, "One
    # sin/cos"), so a run keeps its bits whichever compiled tick runs it
    (host / "msrm_simulation.c").write_text(with_polynomial_functions(source))
    # the controller step and the plant's right-hand side compile side by side
    return split.split_large_functions(host / "msrm_simulation.c"), specs


def _options(substeps: int, impedance_form: str, actuation: str) -> str:
    options = f"{substeps} {impedance_form} {CHUNK_TICKS}"
    return options if actuation == "torque" else f"{options} {actuation}"


def simulation_entry(structure: Structure, substeps: int, impedance_form: str,
                     actuation: str = "torque") -> Path:
    """The ``sim-`` entry of these options, generated when absent.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    actuation : str, optional
        ``"torque"`` (default) or ``"tendons"``.

    Returns
    -------
    pathlib.Path
        The entry directory: the main C file under ``host/`` and ``manifest.json`` (each
        function's symbol, ports and work sizes; ``parts``: each split part's file name and
        ``simpart-`` entry, :func:`simulation_parts`).

    Raises
    ------
    CompilerNotFoundError
        When it must be generated and no C compiler is found (looked for first).
    """
    key = entry_key(structure, _options(substeps, impedance_form, actuation))

    def generate(out: Path) -> None:
        find_compiler()  # before the seconds of generation, not after them
        print(f"msrm_sym: generating the simulation C ({substeps} RK4 substeps, "
              f"{impedance_form} impedance; one-time, some seconds) into {cache_dir()}",
              file=sys.stderr, flush=True)
        written, specs = _write_simulation_c(out / "host", structure, substeps,
                                             impedance_form, actuation)
        parts = {}
        for path in written:  # each part once in the cache, whichever entries share it
            text = path.read_bytes()
            parts[path.name] = part_entry_name(path.name, text)
            cached_entry(parts[path.name], functools.partial(_write_part, path.name, text),
                         what=f"a part of the simulation C ({path.name})")
            path.unlink()
        manifest = {"source_hash": key, "options": {
            "substeps": substeps, "impedance_form": impedance_form,
            "chunk_ticks": CHUNK_TICKS, "actuation": actuation,
            "structure": dict(structure.__dict__)},
            "functions": {name: {"symbol": spec.name, "description": spec.description,
                                 "equation": spec.equation,
                                 "inputs": _port_entries(spec.inputs),
                                 "outputs": _port_entries(spec.outputs),
                                 "work": work_sizes(spec.function)}
                          for name, spec in specs.items()},
            "parts": parts}
        (out / "manifest.json").write_text(dump_manifest(manifest))

    return cached_entry(f"sim-{key}", generate, what=f"the simulation C ({substeps} RK4 "
                        f"substeps, {impedance_form} impedance)")


def _write_part(file_name: str, text: bytes, out: Path) -> None:
    (out / "host").mkdir()
    (out / "host" / file_name).write_bytes(text)


def _regenerate_part(entry: Path, file_name: str, name: str, out: Path) -> None:
    """Write the part ``file_name`` of the ``sim-`` entry ``entry`` into ``out``, rendered
    again from the entry's options; RuntimeError when its text is not the one ``name``
    was made from."""
    options = json.loads((entry / "manifest.json").read_text())["options"]
    find_compiler()  # before the seconds of generation, not after them
    print(f"msrm_sym: generating a part of the simulation C ({file_name} of {entry.name}; "
          f"one-time, some seconds) into {cache_dir()}", file=sys.stderr, flush=True)
    written, _ = _write_simulation_c(out / "host", Structure(**options["structure"]),
                                     options["substeps"], options["impedance_form"],
                                     options["actuation"])
    for path in [out / "host" / "msrm_simulation.c", *written]:
        if path.name != file_name:
            path.unlink()
    part = out / "host" / file_name
    if not part.is_file() or part_entry_name(file_name, part.read_bytes()) != name:
        raise RuntimeError(f"the simulation C rendered again for {entry} has another "
                           f"{file_name} than its part {name}; remove the entry (`msrm-sym "
                           "cache clear --kind sim`) to generate it anew")


def simulation_parts(entry: str | Path) -> list[Path]:
    """The split parts of a ``sim-`` entry's C, each from its ``simpart-`` entry.

    A part missing or damaged in the cache is generated again from the entry's options.

    Parameters
    ----------
    entry : str or pathlib.Path
        A ``sim-`` entry directory (:func:`simulation_entry`).

    Returns
    -------
    list of pathlib.Path
        The parts' C files by file name, compiled with the entry's own (``parts`` of
        build.build_library); empty for an entry that holds all its C itself.

    Raises
    ------
    ValueError
        When the manifest names a part that is not a part's file and entry name.
    RuntimeError
        When a part generated again is not the text its entry name says.
    CompilerNotFoundError
        When a part must be generated and no C compiler is found.
    """
    entry = Path(entry)
    parts = json.loads((entry / "manifest.json").read_text()).get("parts", {})
    files = []
    for file_name, name in sorted(parts.items()):
        if not (_PART_FILE.fullmatch(file_name) and _PART_ENTRY.fullmatch(name)):
            raise ValueError(f"{entry / 'manifest.json'} must name each part as "
                             f"msrm_simulation_part<k>.c: simpart-<20 hex digits>, got "
                             f"{file_name!r}: {name!r}")
        directory = cached_entry(name, functools.partial(_regenerate_part, entry, file_name,
                                                         name),
                                 what=f"a part of the simulation C ({file_name})")
        files.append(directory / "host" / file_name)
    return files


def shared_entry(structure: Structure, substeps: int, impedance_form: str,
                 share: str = "model") -> Path:
    """The ``simshared-`` entry of a shared tick, generated when absent.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    share : {"model", "geometry"}, optional
        What the plant shares with the model (:data:`SHARES`).

    Returns
    -------
    pathlib.Path
        The entry directory (predicated C and ``manifest.json``).

    Raises
    ------
    ValueError
        For another ``share``.
    CompilerNotFoundError
        When it must be generated and no C compiler is found.
    """
    entry_name = shared_entry_name(structure, substeps, impedance_form, share)
    name, key = SHARES[share], entry_name.removeprefix("simshared-")

    def generate(out: Path) -> None:
        find_compiler()  # before the seconds of generation, not after them
        what = "plant = model" if share == "model" else "the plant's geometry = model's"
        print(f"msrm_sym: generating the shared-tick simulation C ({what}; {substeps} RK4 "
              f"substeps, {impedance_form} impedance; one-time, some seconds) into "
              f"{cache_dir()}", file=sys.stderr, flush=True)
        tick = plant_functions(structure, substeps, impedance_form)["tick"]
        shared = (shared_tick(tick) if share == "model"
                  else geometry_tick(tick, structure.n_modules))
        symbol = f"msrm_simshared_{name}"
        (out / "host").mkdir()
        # The tick's discarded branches skipped (predicated.py), with CasADi's calling
        # convention: the handle calls it as it would call CasADi's mapaccum chunk.
        (out / "host" / "msrm_simulation_shared.c").write_text(
            chunk_source(shared, symbol, CHUNK_TICKS, SPECULATION))
        manifest = {"source_hash": key, "options": {
            "substeps": substeps, "impedance_form": impedance_form,
            "chunk_ticks": CHUNK_TICKS, "structure": dict(structure.__dict__)},
            "share": share,
            "functions": {name: chunk_manifest(shared, symbol, CHUNK_TICKS)}}
        (out / "manifest.json").write_text(dump_manifest(manifest))

    return cached_entry(entry_name, generate, what=f"the shared-tick simulation C ({share})")


def shared_entry_name(structure: Structure, substeps: int, impedance_form: str,
                      share: str = "model") -> str:
    """The directory name of :func:`shared_entry`'s entry (nothing is generated).

    Parameters
    ----------
    structure, substeps, impedance_form, share
        As :func:`shared_entry`.

    Returns
    -------
    str
        ``"simshared-<key>"``.

    Raises
    ------
    ValueError
        For another ``share``.
    """
    if share not in SHARES:
        raise ValueError(f"share must be one of {list(SHARES)}, got {share!r}")
    options = f"{substeps} {impedance_form} {CHUNK_TICKS} {EMITTER_OPTIONS}"
    return "simshared-" + entry_key(structure, options if share == "model"
                                    else f"{options} {share}")


def batched_entry(structure: Structure, substeps: int, impedance_form: str,
                  lanes: int = BATCH_LANES, share: str | None = None) -> Path:
    """The ``simb-`` entry of the batched tick, generated when absent.

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    lanes : int, optional
        Plants per vector (a power of two; default :data:`BATCH_LANES`).
    share : {None, "geometry"}, optional
        None: the general tick; ``"geometry"``: the tick for plants with the model's
        geometry.

    Returns
    -------
    pathlib.Path
        The entry directory (SIMD-lane C and ``manifest.json``: inputs, state and record
        sizes).

    Raises
    ------
    ValueError
        For another ``share``.
    CompilerNotFoundError
        When it must be generated and no C compiler is found.
    """
    if share not in (None, "geometry"):
        raise ValueError(f"share must be None or 'geometry', got {share!r}")
    lanes = int(lanes)
    options = f"{substeps} {impedance_form} {lanes} {EMITTER_OPTIONS}"
    key = entry_key(structure, options if share is None else f"{options} {share}")

    def generate(out: Path) -> None:
        find_compiler()  # before the seconds of generation, not after them
        tick = plant_functions(structure, substeps, impedance_form)["tick"]
        if share == "geometry":  # the plants' geometry is the model's (closed_loop.py)
            tick = geometry_tick(tick, structure.n_modules)
        (out / "host").mkdir()
        (out / "host" / "msrm_batched.c").write_text(
            batched_chunk_source(tick, "msrm_simb_", lanes, SPECULATION))
        manifest = {"source_hash": key, "lanes": lanes,
                    "inputs": [{"name": tick.name_in(k), "size": tick.nnz_in(k)}
                               for k in range(1, tick.n_in())],
                    "state_size": tick.nnz_in(0), "record_size": tick.nnz_out(1)}
        (out / "manifest.json").write_text(dump_manifest(manifest))

    return cached_entry(f"simb-{key}", generate,
                        what=f"the batched simulation C ({lanes} lanes)")
