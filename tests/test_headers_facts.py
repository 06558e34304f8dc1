"""Every function block of the generated headers states the truth: work sizes the
library reports, arithmetic operation counts, NULL pointers and in-place use (tested in C)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from codegen_helpers import HEADER_STRICT, generated_objects

from msrm_sym.codegen import c_facts
from msrm_sym.codegen.generator import GENERATED_DIR
from msrm_sym.symbolic.model_functions import Structure, model_functions

HERE = Path(__file__).parent
STRICT = HEADER_STRICT  # the flags of the headers' Must-show
_BLOCK = re.compile(r" \* (msrm_\w+)\n.*? \* Work: arg needs (\d+) pointers, res (\d+); "
                    r"(iw unused: pass NULL|iw: casadi_int\[(\d+)\]); "
                    r"(w unused: pass NULL|w: casadi_real\[(\d+)\]);", re.S)


def _documented(header: str) -> dict[str, tuple[int, int, int, int]]:
    out = {}
    for m in _BLOCK.finditer(header):
        out[m[1]] = (int(m[2]), int(m[3]), int(m[5] or 0), int(m[7] or 0))
    return out


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
@pytest.mark.parametrize("precision", ["host", "float"])
def test_documented_work_sizes_are_what_the_library_reports(precision, tmp_path):
    """For every function of every header, the sizes in the doc block equal what the
    compiled function's own <symbol>_work() returns (the old comment said SZ_W 367 where the
    code needs 0)."""
    directory = GENERATED_DIR / precision
    int_type = "long long int" if precision == "host" else "int"
    for header_path in sorted(directory.glob("msrm_*.h")):
        if header_path.name == "msrm_layout.h":
            continue
        documented = _documented(header_path.read_text())
        assert documented, header_path
        calls = "\n".join(
            f'  {sym}_work(&a, &r, &i, &w); printf("{sym} %lld %lld %lld %lld\\n", '
            "(long long)a, (long long)r, (long long)i, (long long)w);"
            for sym in documented)
        program = tmp_path / f"{header_path.stem}_work.c"
        program.write_text(f'#include <stdio.h>\n#include "{header_path.name}"\n'
                           f"int main(void) {{\n  {int_type} a, r, i, w;\n{calls}\n"
                           "  return 0;\n}\n")
        exe = tmp_path / header_path.stem
        subprocess.run(["gcc", "-std=c99", f"-I{directory}", str(program),
                        str(header_path.with_suffix(".c")), "-lm", "-o", str(exe)], check=True)
        lines = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
        for line in lines.splitlines():
            sym, *sizes = line.split()
            assert tuple(map(int, sizes)) == documented[sym], (sym, sizes, documented[sym])


def test_operation_count_is_arithmetic_only():
    """mass_matrix: CasADi counts 631 instructions, of which the inputs, outputs and
    constants are not arithmetic (a review saw ~583); the header quotes the arithmetic count,
    equal to a count of the instruction op codes done here."""
    fn = model_functions(Structure(2))["mass_matrix"].function
    data = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST}
    expected = sum(fn.instruction_id(k) not in data for k in range(fn.n_instructions()))
    assert c_facts.arithmetic_operations(fn) == expected < fn.n_instructions()
    header = (GENERATED_DIR / "float" / "msrm_dynamics.h").read_text()
    block = header[header.index(" * msrm_dynamics_mass_matrix\n"):]
    assert f"Operations: {expected} arithmetic" in block.split("*/")[0]


def test_in_place_analysis_refuses_a_write_before_a_read():
    """A hand-written straight-line body: res[0] written before the last read of arg[1], so
    (1, 0) must not be promised; (0, 0) may."""
    source = """
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw,
                     casadi_real* w, int mem) {
  a0=arg[0]? arg[0][0] : 0;
  if (res[0]!=0) res[0][0]=a0;
  a1=arg[1]? arg[1][0] : 0;
  if (res[0]!=0) res[0][1]=a1;
  return 0;
}
int f(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}
"""
    assert c_facts.in_place_pairs(source, "f", 2, 1) == {(0, 0)}
    assert c_facts.null_pointers_allowed(source, "f") == (True, True)


def test_step_promises_in_place_state_and_null_log():
    header = (GENERATED_DIR / "float" / "msrm_control.h").read_text()
    block = header[header.index(" * msrm_control_step\n"):].split("*/")[0]
    assert "state_next may be the memory of state" in block
    assert "any output may be NULL" in block and "w unused: pass NULL" in block


@pytest.mark.parametrize("compiler", ["gcc", "clang"])
def test_step_contract_holds_in_c(compiler, tmp_path, object_store):
    """tests/c/step_contract.c: in place, NULL log and NULL input give bit-identical results."""
    if not shutil.which(compiler):
        pytest.skip(f"{compiler} not installed")
    float_dir = GENERATED_DIR / "float"
    exe = tmp_path / "contract"
    (control,) = generated_objects(object_store, compiler, [float_dir / "msrm_control.c"])
    subprocess.run([compiler, *STRICT, "-O2", f"-I{float_dir}", str(HERE / "c" / "step_contract.c"),
                    str(control), "-lm", "-o", str(exe)], check=True)
    done = subprocess.run([str(exe)], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stdout


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
@pytest.mark.parametrize("first,second", [("host", "float"), ("float", "host")])
def test_mixing_host_and_float_headers_fails_with_a_clear_message(first, second, tmp_path):
    """A host header included before a float one silently turned the float
    prototypes into double* (sizeof(casadi_real) = 8); now the build stops and says why."""
    program = tmp_path / "mix.c"
    program.write_text(f'#include "{GENERATED_DIR / first / "msrm_control.h"}"\n'
                       f'#include "{GENERATED_DIR / second / "msrm_control.h"}"\n'
                       "int main(void) { return 0; }\n")
    done = subprocess.run(["gcc", "-std=c99", "-c", str(program), "-o", str(tmp_path / "m.o")],
                          capture_output=True, text=True)
    assert done.returncode != 0
    assert f"msrm {second} header after an msrm" in done.stderr


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_float_header_refuses_a_double_casadi_real(tmp_path):
    """A casadi_real defined as double by anything else than an msrm header: size check."""
    program = tmp_path / "pre.c"
    program.write_text("#define casadi_real double\n"
                       f'#include "{GENERATED_DIR / "float" / "msrm_dynamics.h"}"\n'
                       "int main(void) { return 0; }\n")
    done = subprocess.run(["gcc", "-std=c99", "-c", str(program), "-o", str(tmp_path / "p.o")],
                          capture_output=True, text=True)
    assert done.returncode != 0 and "needs_casadi_real_float" in done.stderr


def test_every_generated_file_opens_with_an_spdx_line():
    for path in sorted(GENERATED_DIR.glob("*/*.[ch]")):
        assert path.read_text().startswith("/* SPDX-License-Identifier: MIT */\n"), path


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_host_and_float_objects_link_into_one_program(tmp_path):
    """Both builds exported the same symbol names, so they could not be linked
    together; float linker symbols now end in _f (tests/c/link_both), and M(q) from both
    agrees to float precision."""
    src = HERE / "c" / "link_both"
    flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wmissing-prototypes"]
    objects = []
    for precision, files in (("host", [src / "use_host.c"]), ("float", [src / "use_float.c"])):
        directory = GENERATED_DIR / precision
        for path in [*files, directory / "msrm_dynamics.c"]:
            obj = tmp_path / f"{precision}_{path.stem}.o"
            subprocess.run(["gcc", *flags, f"-I{directory}", "-c", str(path), "-o", str(obj)],
                           check=True)
            objects.append(str(obj))
    exe = tmp_path / "both"
    subprocess.run(["gcc", *flags, f"-I{src}", str(src / "main.c"), *objects, "-lm", "-o",
                    str(exe)], check=True)
    rows = [tuple(map(float, line.split())) for line in
            subprocess.run([str(exe)], capture_output=True, text=True, check=True)
            .stdout.splitlines()]
    host = [h for h, _ in rows]
    scale = max(abs(h) for h in host)
    assert len(rows) == 16 and scale > 0
    assert max(abs(h - f) for h, f in rows) < 1e-5 * scale


_STACK = re.compile(r" \* (msrm_\w+)\n.*? \* Stack \((\S+ \S+) [^)]*\): own frame (\d+) B, "
                    r"worst in-file call chain (\d+) B", re.S)


def test_stack_figures_are_recorded_for_this_code_or_said_to_be_missing():
    """Every float function block has a Stack line; the record (make firmware-check) either
    matches the committed code, and is quoted, or the header says the code is not measured."""
    from msrm_sym.codegen import stack_record

    record = stack_record.load_record()
    for path in sorted((GENERATED_DIR / "float").glob("msrm_*.c")):
        text = path.with_suffix(".h").read_text()
        blocks = text.count(" * Inputs:\n")
        measured = stack_record.figures_for(record, path.name, stack_record.code_digest(
            path.read_text()))
        quoted = len(_STACK.findall(text))
        if measured:
            assert quoted == blocks, path.name
        else:
            assert text.count(" * Stack: not measured for this code") == blocks, path.name


@pytest.mark.skipif(not shutil.which("arm-none-eabi-gcc"), reason="arm-none-eabi-gcc not "
                    "installed (Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi)")
def test_header_stack_figures_are_what_firmware_check_measures():
    """The stack bytes quoted in the float headers equal a fresh make firmware-check
    measurement of the same code (1.4 kB for the step, 2.1 kB for step_task)."""
    from msrm_sym.firmware import check

    result = check.check_footprint(GENERATED_DIR / "float")
    version = subprocess.run([result["compiler"], "-dumpversion"], capture_output=True,
                             text=True).stdout.strip()
    compared = 0
    for path in sorted((GENERATED_DIR / "float").glob("msrm_*.h")):
        for symbol, compiler, frame, chain in _STACK.findall(path.read_text()):
            if compiler != f"{Path(result['compiler']).name} {version}":
                pytest.skip(f"figures recorded with {compiler}, installed {version}")
            measured = result["files"][path.with_suffix(".c").name]["functions"][symbol + "_f"]
            assert (int(frame), int(chain)) == (measured["stack"], measured["worst_stack"])
            compared += 1
    if compared == 0:
        pytest.skip("no stack figures recorded for this code (run make firmware-check)")


def test_stack_record_is_quoted_only_for_the_code_it_measured():
    from msrm_sym.codegen import header, stack_record

    code = "/* banner\n" + stack_record._BANNER_END + "int f(void) { return 0; }\n"
    digest = stack_record.code_digest(code)
    record = {"compiler": "gcc-x 1.0", "flags": ["-mcpu=cortex-m4", "-O2"],
              "files": {"a.c": {"digest": digest,
                                "functions": {"f_f": {"stack": 16, "worst_stack": 24}}}}}
    assert stack_record.code_digest("/* other banner\n" + code.split("\n", 1)[1]) == digest
    figures = stack_record.figures_for(record, "a.c", digest)
    assert "own frame 16 B, worst in-file call chain 24 B" in header.stack_text(figures, "f_f")
    assert stack_record.figures_for(record, "a.c", "0" * 64) is None
    assert "not measured" in header.stack_text({}, "f_f")


_IN_PLACE = re.compile(r" \* (msrm_\w+)\n.*? \* In place: ([^\n]*)", re.S)


def _aliasing_program(manifest: dict, promises: dict[str, list[tuple[str, str]]]) -> str:
    """C that runs each function with separate buffers, then once per promised pair with the
    output in the input's memory, and reports any bit that differs."""
    size = lambda port: int(np.prod(port["shape"])) if port["shape"] else 1  # noqa: E731
    fill = {"params": "msrm_params_defaults_f", "gains": "msrm_gains_defaults_f",
            "options": "msrm_options_defaults_f", "profile": "msrm_profile_defaults_f"}
    lines = ['#include <stdio.h>', '#include <string.h>', '#include "msrm_layout.h"',
             *(f'#include "msrm_{r}.h"' for r in ("kinematics", "dynamics", "control")),
             "static float value(int k, int i, int cable) {",
             "  return cable ? 0.15f + 0.001f * (float)(i % 3) - 0.0005f * (float)k",
             "               : 0.02f * (float)((i * 7 + k * 3) % 11) - 0.1f;", "}",
             "int main(void) {", "  int bad = 0, i;"]
    for entry in manifest["functions"].values():
        sym, ins, outs = entry["symbol"], entry["inputs"], entry["outputs"]
        up = sym.upper()
        lines.append("  {")
        for k, p in enumerate(ins):
            src = fill.get(p["name"])
            lines.append(f"    static float in{k}[{size(p)}];")
            if src:
                lines.append(f"    memcpy(in{k}, {src}, sizeof in{k});")
            else:
                cable = int(p["name"] == "cables")
                lines.append(f"    for (i = 0; i < {size(p)}; ++i) in{k}[i] = "
                             f"value({k}, i, {cable});")
        for k, p in enumerate(outs):
            lines.append(f"    static float out{k}[{size(p)}], again{k}[{size(p)}];")
        lines.append(f"    const float* arg[{up}_SZ_ARG]; float* res[{up}_SZ_RES];")
        lines += [f"    arg[{k}] = in{k};" for k in range(len(ins))]
        lines += [f"    res[{k}] = out{k};" for k in range(len(outs))]
        lines.append(f"    if ({sym}(arg, res, NULL, NULL, 0) != 0) return 3;")
        for out_name, in_name in promises.get(sym, []):
            i = next(k for k, p in enumerate(ins) if p["name"] == in_name)
            j = next(k for k, p in enumerate(outs) if p["name"] == out_name)
            lines.append(f"    {{ static float shared[{size(ins[i])}];")
            lines.append(f"      memcpy(shared, in{i}, sizeof shared);")
            lines += [f"      res[{k}] = again{k};" for k in range(len(outs))]
            lines.append(f"      arg[{i}] = shared; res[{j}] = shared;")
            lines.append(f"      if ({sym}(arg, res, NULL, NULL, 0) != 0) return 3;")
            lines.append(f"      memcpy(again{j}, shared, sizeof shared);")
            for k in range(len(outs)):
                lines.append(f"      if (memcmp(again{k}, out{k}, sizeof out{k}) != 0) {{ "
                             f'printf("{sym}: {out_name} in {in_name} changes output {k}\\n");'
                             " bad = 1; }")
            lines.append(f"      arg[{i}] = in{i}; }}")
        lines.append("  }")
    lines += ["  if (!bad) printf(\"ok\\n\");", "  return bad;", "}"]
    return "\n".join(lines) + "\n"


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_every_in_place_promise_holds_in_c(tmp_path):
    """Each 'X may be the memory of Y' of the float headers, run in C: the output computed
    in the input's memory is bit-identical to the one computed in separate buffers."""
    import json

    float_dir = GENERATED_DIR / "float"
    promises: dict[str, list[tuple[str, str]]] = {}
    for path in sorted(float_dir.glob("msrm_*.h")):
        for symbol, text in _IN_PLACE.findall(path.read_text()):
            promises[symbol] = re.findall(r"(\w+) may be the memory of (\w+)", text)
    assert promises["msrm_control_step"] and promises["msrm_dynamics_forward_dynamics"]
    manifest = json.loads((GENERATED_DIR / "manifest.json").read_text())
    program = tmp_path / "alias.c"
    program.write_text(_aliasing_program(manifest, promises))
    exe = tmp_path / "alias"
    subprocess.run(["gcc", "-std=c99", "-O2", f"-I{float_dir}", str(program),
                    *map(str, sorted(float_dir.glob("msrm_*.c"))), "-lm", "-o", str(exe)],
                   check=True)
    done = subprocess.run([str(exe)], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stdout
