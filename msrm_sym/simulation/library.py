"""Generate and compile the simulation Functions (plant, tick, fused chunk) into the cache.

These are host-only build products, not committed: they depend on run options (RK4 substeps,
impedance form, chunk length) and are generated on first use into the artifact cache
(``sim-<hash>``, keyed by a hash of the sources and options), then compiled like the model
library (runtime/build.py). A wheel ships the ones the paper scenario needs
(:data:`SHIPPED_OPTIONS`), built when the wheel is built.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import json
import sys
from pathlib import Path

import casadi as ca

from ..codegen.generator import renamed, work_sizes
from ..codegen.manifest import dump_manifest, source_hash
from ..runtime.build import build_library
from ..runtime.cache import cache_dir, cached_entry
from ..runtime.compiled import CompiledSpec, FunctionHandle
from ..symbolic.model_functions import Structure
from ..symbolic.spec import Port
from .plant import plant_functions

#: Ticks per fused call: one compiled call runs this many controller periods.
CHUNK_TICKS = 1000
#: (RK4 substeps, impedance form) of the simulation libraries a wheel ships for the committed
#: structure: what ``simulate("paper")`` and ``msrm-sym reproduce`` use.
SHIPPED_OPTIONS = ((1, "configuration"), (1, "task"))
_SIM_SOURCES = ("plant.py", "library.py", "scenario.py")


def _ports(fn: ca.Function, inputs: bool) -> tuple[Port, ...]:
    out = []
    for k in range(fn.n_in() if inputs else fn.n_out()):
        r, c = fn.size_in(k) if inputs else fn.size_out(k)
        name = fn.name_in(k) if inputs else fn.name_out(k)
        out.append(Port(name, (r,) if c == 1 else (r, c), "", ""))
    return tuple(out)


def _port_entries(ports: tuple[Port, ...]) -> list[dict]:
    return [{"name": p.name, "shape": list(p.shape)} for p in ports]


def _spec(name: str, entry: dict) -> CompiledSpec:
    """The runtime's view of one function, from the entry's manifest."""
    ports = [tuple(Port(e["name"], tuple(e["shape"]), "", "") for e in entry[key])
             for key in ("inputs", "outputs")]
    return CompiledSpec(name, ports[0], ports[1], entry["symbol"], entry["work"],
                        entry["symbol"], entry["work"])


class SimulationLibrary:
    """Compiled ``load_torque``, ``plant_period``, ``tick`` and ``chunk`` (tick mapaccum).

    The CasADi Functions are derived only to generate the entry: an entry that exists (the
    wheel ships the paper scenario's) is loaded from its manifest's ports and work sizes,
    which the entry's recorded hashes vouch for.
    """

    def __init__(self, structure: Structure, substeps: int, impedance_form: str):
        self.structure, self.substeps, self.impedance_form = structure, substeps, impedance_form
        self._functions: dict[str, ca.Function] | None = None
        key = self._key()
        directory = cached_entry(f"sim-{key}", lambda out: self._generate(out, key),
                                 what=f"the simulation C ({substeps} RK4 substeps, "
                                 f"{impedance_form} impedance)")
        manifest = json.loads((directory / "manifest.json").read_text())
        if "functions" in manifest:
            self.specs = {name: _spec(name, entry)
                          for name, entry in manifest["functions"].items()}
        else:  # an entry written before the manifest listed its functions
            self.specs = {name: CompiledSpec(name, _ports(fn, True), _ports(fn, False),
                                             fn.name(), work_sizes(fn), fn.name(),
                                             work_sizes(fn))
                          for name, fn in self.functions.items()}
        self._lib = ctypes.CDLL(str(build_library(directory)))

    @property
    def functions(self) -> dict[str, ca.Function]:
        """The generated Functions (renamed wrappers), derived on first access."""
        if self._functions is None:
            fns = dict(plant_functions(self.structure, self.substeps, self.impedance_form))
            tick = fns["tick"]
            mapped = tick.mapaccum("chunk_mapped", CHUNK_TICKS, 1)
            args = tick.mx_in()  # constants enter once and are broadcast over the chunk
            fns["chunk"] = ca.Function("chunk", args, mapped.call(args), tick.name_in(),
                                       tick.name_out())
            # The generated symbols are renamed wrappers; their work sizes are what C needs.
            self._functions = {
                name: renamed(fn, f"msrm_sim_{name}") for name, fn in fns.items()
            }
        return self._functions

    def _key(self) -> str:
        digest = hashlib.sha256(source_hash(self.structure).encode())
        here = Path(__file__).parent
        for name in _SIM_SOURCES:
            digest.update((here / name).read_bytes())
        digest.update(f"{self.substeps} {self.impedance_form} {CHUNK_TICKS}".encode())
        return digest.hexdigest()[:20]

    def _generate(self, out: Path, key: str) -> None:
        print(f"msrm_sym: generating the simulation C ({self.substeps} RK4 substeps, "
              f"{self.impedance_form} impedance; one-time, some seconds) into {cache_dir()}",
              file=sys.stderr, flush=True)
        (out / "host").mkdir()
        cg = ca.CodeGenerator("msrm_simulation.c", {"with_header": False,
                                                     "prefix": "msrm_sim_"})
        for fn in self.functions.values():
            cg.add(fn)
        cg.generate(str(out / "host") + "/")
        manifest = {"source_hash": key, "options": {
            "substeps": self.substeps, "impedance_form": self.impedance_form,
            "chunk_ticks": CHUNK_TICKS, "structure": dict(self.structure.__dict__)},
            "functions": {name: {"symbol": fn.name(),
                                 "inputs": _port_entries(_ports(fn, True)),
                                 "outputs": _port_entries(_ports(fn, False)),
                                 "work": work_sizes(fn)}
                          for name, fn in self.functions.items()}}
        (out / "manifest.json").write_text(dump_manifest(manifest))

    def handle(self, name: str) -> FunctionHandle:
        """A new handle (own buffers) of function ``name``."""
        return FunctionHandle(self._lib, self.specs[name], None)


@functools.lru_cache(maxsize=8)
def simulation_library(structure: Structure, substeps: int, impedance_form: str):
    """The (cached) compiled simulation library for these options."""
    return SimulationLibrary(structure, substeps, impedance_form)

