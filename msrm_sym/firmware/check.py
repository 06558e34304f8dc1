"""Footprint checker for generated float C (``make firmware-check``).

Cross-compiles every ``*.c`` of a directory for the Cortex-M4F::

    arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -O2 \
        -fstack-usage -ffunction-sections -fcallgraph-info=su -c FILE.c

and reports, per function, flash (its ``.text.<name>`` section) and stack (from the ``.su``
file; the worst call chain inside the file from the ``.ci`` call graph, library callees such
as ``sinf`` not included), per file text/data/bss, and the total.  It FAILS when an object

* references the heap (malloc, calloc, realloc, free and their newlib ``_r`` / aligned
  variants), or
* holds mutable static state: any symbol or non-empty section in .data / .bss / COMMON
  (``static const`` tables in .rodata are fine),

or when a file does not compile.  ``check_footprint()`` returns a dict; ``main()`` prints a
table and exits 1 on FAIL (2 when the toolchain is missing)::

    python -m msrm_sym.firmware.check DIR [--json FILE] [--pattern GLOB] [-I DIR]
        [--record-stack FILE]

``--record-stack`` writes the figures the generated headers quote (codegen.stack_record).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from ..codegen import stack_record
from .toolchain import ARCH_FLAGS, ArmToolchain, ToolchainMissing, find_arm_toolchain

CHECK_FLAGS = (*ARCH_FLAGS, "-O2", "-fstack-usage", "-ffunction-sections",
               "-fcallgraph-info=su")
HEAP_SYMBOLS = frozenset({
    "malloc", "calloc", "realloc", "free", "reallocf", "reallocarray",
    "aligned_alloc", "memalign", "posix_memalign", "valloc", "pvalloc",
    "_malloc_r", "_calloc_r", "_realloc_r", "_free_r", "_memalign_r",
    "sbrk", "_sbrk", "_sbrk_r",
})
_MUTABLE_SECTION = re.compile(
    r"^(\.data|\.bss|\.tdata|\.tbss|\.sdata|\.sbss)(\.|$)|^\*COM\*$|^COMMON$"
)


def _run(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, check=False)


def _sections(tc: ArmToolchain, obj: Path) -> dict[str, int]:
    r = _run([tc.size, "-A", str(obj)])
    out: dict[str, int] = {}
    for line in r.stdout.splitlines()[2:]:
        parts = line.split()
        if len(parts) == 3 and parts[1].isdigit() and parts[0] != "Total":
            out[parts[0]] = out.get(parts[0], 0) + int(parts[1])
    return out


def _symbols(tc: ArmToolchain, obj: Path) -> list[dict]:
    """Symbol table from objdump -t: name, section, size, kind (F function / O object)."""
    r = _run([tc.objdump, "-t", str(obj)])
    syms = []
    pat = re.compile(r"^([0-9a-fA-F]+)\s(.{7})\s(\S+)\s+([0-9a-fA-F]+)\s+(.*)$")
    for line in r.stdout.splitlines():
        m = pat.match(line)
        if not m:
            continue
        flags, section, size, name = m.group(2), m.group(3), int(m.group(4), 16), m.group(5)
        if "d" in flags[5:6] or "f" in flags[6:7] or not name or name.startswith("$"):
            continue  # debugging / file symbols, mapping symbols
        kind = "F" if "F" in flags else ("O" if "O" in flags else "")
        syms.append({"name": name.strip(), "section": section, "size": size, "kind": kind})
    return syms


def _stack_usage(su: Path) -> dict[str, dict]:
    out: dict[str, dict] = {}
    if not su.is_file():
        return out
    for line in su.read_text().splitlines():
        parts = line.split("\t")
        if len(parts) >= 3:
            name = parts[0].rsplit(":", 1)[-1]
            out[name] = {"stack": int(parts[1]), "stack_kind": parts[2].strip()}
    return out


def _local_name(title: str) -> str:
    """gcc's .ci names file-local functions ``path/file.c:name`` (e.g. the CasADi helpers
    ``msrm_control__f0.constprop.0``) and global ones ``name``; C names hold no colon."""
    return title.rsplit(":", 1)[-1]


def _call_graph(ci: Path) -> tuple[dict[str, int], dict[str, set[str]], dict[str, str]]:
    """Own frame sizes, their kinds (static / dynamic ...) and the callees of the file's
    functions, from gcc's .ci (VCG), keyed by the symbol name (as objdump prints it)."""
    own: dict[str, int] = {}
    kinds: dict[str, str] = {}
    edges: dict[str, set[str]] = {}
    if not ci.is_file():
        return own, edges, kinds
    text = ci.read_text()
    for m in re.finditer(r'node: \{ title: "([^"]+)" label: "([^"]*)"', text):
        sm = re.search(r"\\n(\d+) bytes \(([^)]*)\)", m.group(2))
        if sm:
            name = _local_name(m.group(1))
            own[name] = int(sm.group(1))
            kinds[name] = sm.group(2)
    for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
        edges.setdefault(_local_name(m.group(1)), set()).add(_local_name(m.group(2)))
    return own, edges, kinds


def _worst_stack(own: dict[str, int], edges: dict[str, set[str]]) -> dict[str, dict]:
    """Per function: the deepest in-file call chain (own frame + worst callee chain; None
    when recursive), the library functions it reaches, and the in-file functions it reaches
    (itself included)."""
    memo: dict[str, tuple[int | None, set[str], frozenset[str]]] = {}

    def visit(fn: str, path: tuple[str, ...]) -> tuple[int | None, set[str], frozenset[str]]:
        if fn in memo:
            return memo[fn]
        if fn in path:
            return None, set(), frozenset()  # recursion: unbounded
        ext: set[str] = set()
        reach: set[str] = {fn}
        worst_callee: int | None = 0
        for callee in sorted(edges.get(fn, ())):
            if callee not in own:
                ext.add(callee)
                continue
            w, e, r = visit(callee, (*path, fn))
            ext |= e
            reach |= r
            worst_callee = None if (w is None or worst_callee is None) else max(worst_callee, w)
        total = None if worst_callee is None else own[fn] + worst_callee
        memo[fn] = (total, ext, frozenset(reach))
        return memo[fn]

    out = {}
    for fn in own:
        w, e, r = visit(fn, ())
        out[fn] = {"worst_stack": w, "external_calls": sorted(e), "reaches": sorted(r)}
    return out


def check_file(src: Path, work: Path, tc: ArmToolchain, flags: tuple[str, ...]) -> dict:
    """Cross-compile one C file and check its footprint.

    Fails the file when it does not compile, references the heap (:data:`HEAP_SYMBOLS`) or
    holds mutable static state (.data / .bss / COMMON); warns on a non-static stack frame.

    Parameters
    ----------
    src : pathlib.Path
        The C source.
    work : pathlib.Path
        Directory for the object and its ``.su`` / ``.ci`` files.
    tc : ArmToolchain
        The cross tools.
    flags : tuple of str
        The compiler flags (:data:`CHECK_FLAGS` and include directories).

    Returns
    -------
    dict
        ``file``, ``ok``, ``failures``, ``warnings``; when it compiled also ``text``,
        ``rodata``, ``data``, ``bss``, ``flash`` (text + rodata + data) [B], ``functions``
        (per function ``flash``, ``code``, ``stack``, ``stack_kind``, ``worst_stack``,
        ``external_calls``), ``const_objects``, ``heap_refs``, ``mutable_static``,
        ``max_stack``, ``max_worst_stack`` [B] and ``undefined``.
    """
    obj = work / (src.stem + ".o")
    res: dict = {"file": src.name, "ok": True, "failures": [], "warnings": []}
    r = _run([tc.gcc, *flags, "-c", str(src), "-o", str(obj)])
    if r.returncode != 0:
        res["ok"] = False
        res["failures"].append(f"does not compile: {(r.stderr or r.stdout).strip()[:2000]}")
        return res
    sections = _sections(tc, obj)
    syms = _symbols(tc, obj)
    su = _stack_usage(obj.with_suffix(".su"))
    own, edges, kinds = _call_graph(obj.with_suffix(".ci"))
    worst = _worst_stack(own, edges)

    text = sum(v for k, v in sections.items() if k.startswith(".text"))
    rodata = sum(v for k, v in sections.items() if k.startswith(".rodata"))
    data = sum(v for k, v in sections.items() if re.match(r"^\.(t|s)?data(\.|$)", k))
    bss = sum(v for k, v in sections.items() if re.match(r"^\.(t|s)?bss(\.|$)", k))
    functions = {}
    for s in syms:
        if s["kind"] == "F" and s["section"].startswith(".text"):
            name = s["name"]
            sec = s["section"]
            flash = sections.get(sec, s["size"]) if sec != ".text" else s["size"]
            # .su names a clone "f.constprop" where the symbol is "f.constprop.0"
            usage = su.get(name) or su.get(re.sub(r"\.\d+$", "", name))
            if usage is None and name in own:
                usage = {"stack": own[name], "stack_kind": kinds.get(name, "unknown")}
            entry = {"flash": flash, **(usage or {"stack": None, "stack_kind": "unknown"})}
            entry.update(worst.get(name, {"worst_stack": entry["stack"], "external_calls": [],
                                          "reaches": [name]}))
            functions[name] = entry
            if entry["stack_kind"] not in ("static", "unknown"):
                res["warnings"].append(f"{name}: stack usage is {entry['stack_kind']}")
    for entry in functions.values():
        entry["code"] = sum(functions[f]["flash"] for f in entry.pop("reaches")
                            if f in functions)
    const_objects = {s["name"]: s["size"] for s in syms
                     if s["kind"] == "O" and s["section"].startswith(".rodata")}
    heap = sorted({s["name"] for s in syms if s["section"] == "*UND*"} & HEAP_SYMBOLS)
    mutable = sorted(
        {f"{s['name']} ({s['section']}, {s['size']} B)" for s in syms
         if _MUTABLE_SECTION.match(s["section"]) and s["kind"] != "F"}
    )
    for sec, size in sections.items():
        if size > 0 and _MUTABLE_SECTION.match(sec) and not any(sec in m for m in mutable):
            mutable.append(f"section {sec} ({size} B)")
    if heap:
        res["failures"].append("references the heap: " + ", ".join(heap))
    if mutable:
        res["failures"].append("holds mutable static state: " + ", ".join(mutable))
    res.update({
        "ok": not res["failures"],
        "text": text, "rodata": rodata, "data": data, "bss": bss,
        "flash": text + rodata + data,
        "functions": functions, "const_objects": const_objects,
        "heap_refs": heap, "mutable_static": mutable,
        "max_stack": max((f["stack"] or 0 for f in functions.values()), default=0),
        "max_worst_stack": max((f["worst_stack"] or 0 for f in functions.values()), default=0),
        "undefined": sorted({s["name"] for s in syms if s["section"] == "*UND*"}),
    })
    return res


def check_footprint(
    directory: str | Path,
    *,
    pattern: str = "*.c",
    include_dirs: tuple[str, ...] | list[str] = (),
    extra_flags: tuple[str, ...] | list[str] = (),
    work_dir: str | Path | None = None,
    toolchain: ArmToolchain | None = None,
) -> dict:
    """Check the footprint of every *pattern* file of *directory* (:func:`check_file`).

    Returns a dict with ``ok``, ``failures``, ``files`` (per file: functions with
    flash/stack, text/rodata/data/bss, ...) and ``total``.  Raises ToolchainMissing when
    arm-none-eabi-gcc is not installed.

    Parameters
    ----------
    directory : str or pathlib.Path
        Directory of the C files; also on the include path.
    pattern : str, optional
        Glob of the files to check.
    include_dirs : sequence of str, optional
        Further include directories (``-I``).
    extra_flags : sequence of str, optional
        Further compiler flags, after :data:`CHECK_FLAGS`.
    work_dir : str or pathlib.Path, optional
        Directory to keep the objects in; a temporary directory when None.
    toolchain : ArmToolchain, optional
        The cross tools; found with :func:`~msrm_sym.firmware.toolchain.find_arm_toolchain`
        when None.

    Returns
    -------
    dict
        ``directory``, ``compiler``, ``flags``, ``files`` (file name to the
        :func:`check_file` result), ``failures``, ``warnings``, ``ok`` and ``total``
        (``flash``, ``text``, ``rodata``, ``data``, ``bss``, ``max_stack``,
        ``max_worst_stack`` [B]).

    Raises
    ------
    ToolchainMissing
        When the arm-none-eabi tools or newlib are not installed.
    """
    tc = toolchain or find_arm_toolchain()
    d = Path(directory)
    flags = (*CHECK_FLAGS, f"-I{d}", *(f"-I{i}" for i in include_dirs), *extra_flags)
    sources = sorted(p for p in d.glob(pattern) if p.is_file())
    result: dict = {"directory": str(d), "compiler": tc.gcc, "flags": list(flags),
                    "files": {}, "failures": [], "warnings": []}
    if not sources:
        result["failures"].append(f"no {pattern} files in {d}")
    with tempfile.TemporaryDirectory(prefix="msrm_fwcheck_") as tmp:
        work = Path(work_dir) if work_dir is not None else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        for src in sources:
            fres = check_file(src, work, tc, flags)
            result["files"][src.name] = fres
            result["failures"] += [f"{src.name}: {m}" for m in fres["failures"]]
            result["warnings"] += [f"{src.name}: {m}" for m in fres["warnings"]]
    files = [f for f in result["files"].values() if "flash" in f]
    result["total"] = {
        key: sum(f[key] for f in files) for key in ("flash", "text", "rodata", "data", "bss")
    }
    result["total"]["max_stack"] = max((f["max_stack"] for f in files), default=0)
    result["total"]["max_worst_stack"] = max((f["max_worst_stack"] for f in files), default=0)
    result["ok"] = not result["failures"]
    return result


#: CasADi's per-function interface boilerplate; format_report folds these into one line.
_HELPER = re.compile(
    r"_(checkout|release|incref|decref|n_in|n_out|name_in|name_out|sparsity_in|"
    r"sparsity_out|default_in|work|work_bytes|_casadi_version|_casadi_int_size|"
    r"_casadi_real_size)$"
)


def format_report(result: dict, *, all_functions: bool = False) -> str:
    """The table behind ``make firmware-check``, from a :func:`check_footprint` result.

    Per file and function: flash (own section), code (own + the in-file functions it
    calls), own stack frame, worst in-file call chain, library calls.  CasADi interface
    helpers are folded into one line unless *all_functions*.

    Parameters
    ----------
    result : dict
        The :func:`check_footprint` result.
    all_functions : bool, optional
        List the CasADi interface helpers one by one too.

    Returns
    -------
    str
        The report, lines joined by newlines, ending with OK or the FAIL lines.
    """
    names = [fn for f in result["files"].values() for fn in f.get("functions", {})]
    w = max([40, *(len(n) + 4 for n in names)]) if all_functions else max(
        [40, *(len(n) + 4 for n in names if not _HELPER.search(n))])
    lines = [f"firmware-check {result['directory']}: "
             f"{Path(result['compiler']).name} {' '.join(result['flags'][:8])}",
             f"{'file / function':<{w}}{'flash B':>9}{'code B':>9}{'stack B':>9}"
             f"{'chain B':>10}  library calls"]
    for name, f in result["files"].items():
        if "flash" not in f:
            lines.append(f"{name:<{w}}{'-':>9}  (not compiled)")
            continue
        lines.append(f"{name:<{w}}{f['flash']:>9}"
                     f"   (text {f['text']}, rodata {f['rodata']}, data {f['data']}, "
                     f"bss {f['bss']})")
        helpers = []
        for fn, e in sorted(f["functions"].items(), key=lambda kv: (-kv[1]["code"], kv[0])):
            if not all_functions and _HELPER.search(fn):
                helpers.append(e)
                continue
            st = "?" if e["stack"] is None else e["stack"]
            ws = "unbounded" if e["worst_stack"] is None else e["worst_stack"]
            ext = ", ".join(e["external_calls"])
            lines.append(f"  {fn:<{w - 2}}{e['flash']:>9}{e['code']:>9}{st:>9}{ws:>10}  {ext}")
        if helpers:
            label = f"({len(helpers)} CasADi interface helpers)"
            lines.append(f"  {label:<{w - 2}}{sum(e['flash'] for e in helpers):>9}"
                         f"{'':>9}{max(e['stack'] or 0 for e in helpers):>9}")
        if f["const_objects"]:
            label = f"(const data: {len(f['const_objects'])} objects)"
            lines.append(f"  {label:<{w - 2}}{sum(f['const_objects'].values()):>9}")
    t = result["total"]
    lines.append(f"TOTAL flash {t['flash']} B (text {t['text']} + rodata {t['rodata']} + data "
                 f"{t['data']}), bss {t['bss']} B, largest frame {t['max_stack']} B, "
                 f"worst in-file call chain {t['max_worst_stack']} B (library calls excluded)")
    lines += [f"warning: {w}" for w in result["warnings"]]
    if result["ok"]:
        lines.append("firmware-check: OK (no heap, no mutable static state)")
    else:
        lines += [f"FAIL: {m}" for m in result["failures"]]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command line: check a directory's footprint and print the report.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``DIR [--json FILE] [--pattern GLOB] [-I DIR] [--all]
        [--record-stack FILE]``); ``sys.argv[1:]`` when None.

    Returns
    -------
    int
        The exit status: 0 when OK, 1 on FAIL, 2 when the toolchain is missing.
    """
    ap = argparse.ArgumentParser(prog="python -m msrm_sym.firmware.check",
                                 description="Cortex-M4F footprint check of generated float C")
    ap.add_argument("directory")
    ap.add_argument("--json", metavar="FILE", help="also write the result as JSON")
    ap.add_argument("--pattern", default="*.c", help="which files (glob, default *.c)")
    ap.add_argument("-I", dest="include", action="append", default=[], help="include dir")
    ap.add_argument("--all", action="store_true",
                    help="list the CasADi interface helpers one by one too")
    ap.add_argument("--record-stack", metavar="FILE",
                    help="record the stack figures for the headers (msrm_sym/codegen/"
                         "stack_usage.json; make codegen then quotes them)")
    args = ap.parse_args(argv)
    try:
        result = check_footprint(args.directory, pattern=args.pattern,
                                 include_dirs=args.include)
    except ToolchainMissing as exc:
        print(f"firmware-check: {exc}", file=sys.stderr)
        return 2
    print(format_report(result, all_functions=args.all))
    if args.json:
        out = Path(args.json)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result, indent=2, sort_keys=True) + "\n")
    if args.record_stack and result["ok"]:
        version = _run([result["compiler"], "-dumpversion"]).stdout.strip()
        record = stack_record.record_from_check(
            result, Path(args.directory), f"{Path(result['compiler']).name} {version}",
            previous=stack_record.load_record(Path(args.record_stack)))
        stack_record.dump_record(record, Path(args.record_stack))
        print(f"stack figures recorded in {args.record_stack}; run make codegen to quote them")
    return 0 if result["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
