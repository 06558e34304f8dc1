"""Helpers for the tests of the generated C: compiler discovery, the generated float objects
compiled once per suite, and the float harness."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import uuid
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from msrm_sym.codegen.generator import GENERATED_DIR

STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
FLOAT_STRICT = [*STRICT, "-Wdouble-promotion"]
ARM_FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-O2"]
HARNESS = Path(__file__).parent / "c" / "float_harness.c"
#: The strictest flags the tests hold the float C and the C programs to (the headers'
#: Must-show flags: tests/test_headers_c.py, tests/test_headers_facts.py).
HEADER_STRICT = [*FLOAT_STRICT, "-Wmissing-prototypes", "-Wconversion"]
#: :data:`HEADER_STRICT` at the firmware's -O2: every test that links a generated float
#: source links the one object compiled with them.
OBJECT_FLAGS = [*HEADER_STRICT, "-O2"]


def generated_objects(store: Path, compiler: str, sources: Iterable[Path]) -> list[Path]:
    """Objects of generated float C sources, each compiled once per suite and compiler.

    Each source is compiled with :data:`OBJECT_FLAGS` (warnings are errors) and its own
    directory on the include path; the object is kept in ``store`` (the session's
    ``object_store``, shared by the xdist workers) under the hash of the compiler, the flags,
    the source and the headers beside it, so a changed header compiles it again.
    """
    objects = []
    for source in map(Path, sources):
        digest = hashlib.sha256("\0".join([compiler, *OBJECT_FLAGS]).encode())
        for path in [source, *sorted(source.parent.glob("*.h"))]:
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
        obj = store / f"{source.stem}-{compiler}-{digest.hexdigest()[:16]}.o"
        if not obj.is_file():
            partial = store / f".{obj.name}.{uuid.uuid4().hex}"
            proc = subprocess.run([compiler, *OBJECT_FLAGS, f"-I{source.parent}", "-c",
                                   str(source), "-o", str(partial)], capture_output=True,
                                  text=True)
            assert proc.returncode == 0, f"{compiler} {source}:\n{proc.stderr[-3000:]}"
            os.replace(partial, obj)
        objects.append(obj)
    return objects


def compilers() -> list[str]:
    return [c for c in ("gcc", "clang") if shutil.which(c)]


def harness_table(manifest: dict, names: list[str]) -> str:
    """C table of the float functions ``names`` for tests/c/float_harness.c."""
    roles = sorted({manifest["functions"][n]["role"] for n in names})
    lines = [f'#include "msrm_{r}.h"' for r in roles]
    lines += [
        "struct entry { const char* name;",
        "  int (*fn)(const float**, float**, int*, float*, int);",
        "  int n_in, n_out, sz_arg, sz_res, sz_iw, sz_w; int in_size[16]; int out_size[16]; };",
        "static const struct entry TABLE[] = {",
    ]
    for n in names:
        e = manifest["functions"][n]
        size = lambda p: int(np.prod(p["shape"])) if p["shape"] else 1  # noqa: E731
        ins = ", ".join(str(size(p)) for p in e["inputs"])
        outs = ", ".join(str(size(p)) for p in e["outputs"])
        w = e["work"]
        lines.append(
            f'  {{"{n}", {e["symbol"]}, {len(e["inputs"])}, {len(e["outputs"])}, '
            f'{w["sz_arg"]}, {w["sz_res"]}, {w["sz_iw"]}, {w["sz_w"]}, {{{ins}}}, {{{outs}}}}},'
        )
    lines.append("};")
    return "\n".join(lines) + "\n"


def run_float_harness(
    manifest: dict, cases: list[tuple[str, list[np.ndarray]]], workdir: Path,
    object_store: Path, generated: Path = GENERATED_DIR,
) -> list[np.ndarray]:
    """Compile the float build with the harness and evaluate ``cases`` (name, inputs)."""
    names = sorted({name for name, _ in cases})
    index = {n: i for i, n in enumerate(names)}
    (workdir / "table.h").write_text(harness_table(manifest, names))
    float_dir = generated / "float"
    exe = workdir / "harness"
    objects = generated_objects(object_store, "gcc", sorted(float_dir.glob("*.c")))
    cmd = ["gcc", "-O2", "-std=c99", f"-I{float_dir}", f"-I{workdir}", str(HARNESS),
           *map(str, objects), "-lm", "-o", str(exe)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    with open(workdir / "inputs.txt", "w") as f:
        for name, inputs in cases:
            flat = np.concatenate([np.asarray(a, float).reshape(-1, order="F") for a in inputs])
            f.write(f"{index[name]} " + " ".join(repr(float(v)) for v in flat) + "\n")
    proc = subprocess.run([str(exe), str(workdir / "inputs.txt")], check=True,
                          capture_output=True, text=True)
    return [np.array(line.split()[1:], dtype=float) for line in proc.stdout.splitlines()]
