"""Split the largest functions of a CasADi-generated C file into files of their own, so that
the compiler runs on them in parallel (artifacts/build.py compiles the files of a directory
side by side, one per core).

The compiler's time grows faster than the size of one function (register allocation over
one basic block of thousands of operations), and the simulation library of n modules is one
file whose controller step and plant right-hand side are each a single such function: for 4
modules they took 28 s to compile one after the other. Moving each into its
own translation unit changes no operation (the build has no fused multiply-add and no
fast-math, so the code computes the same numbers wherever a function is compiled).

The split is textual and checks what it relies on: CasADi's internal functions are
``static int casadi_f<k>(const casadi_real** arg, ...)`` definitions that end at the first
``}`` in column 0, and everything they use is defined before the first of them (the
preamble: types, helper functions, sparsity patterns). A file that does not look like that
is left as it is.
"""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["split_large_functions"]

_SIGNATURE = ("(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, "
              "int mem)")
_DEFINITION = re.compile(r"^static int (casadi_f\d+)" + re.escape(_SIGNATURE) + r" \{\n",
                         re.MULTILINE)
_END = re.compile(r"^\}\n", re.MULTILINE)
_CALL = re.compile(r"\bcasadi_f\d+\(")
#: A helper's definition in the preamble (casadi_sq, casadi_copy, ...): made static in a part.
_HELPER = re.compile(r"^((?:const )?(?:casadi_real|casadi_int|void|int)\*? casadi_\w+\()",
                     re.MULTILINE)


def _without_exported(preamble: str) -> str:
    """The preamble without its exported definitions (``CASADI_SYMBOL_EXPORT ...``, one line
    or up to the ``}`` in column 0) and with its helpers static: the main file defines each
    once for the library."""
    kept, skipping = [], False
    for line in preamble.splitlines(keepends=True):
        if skipping:
            skipping = line != "}\n"
        elif line.startswith("CASADI_SYMBOL_EXPORT"):
            skipping = not line.rstrip().endswith("}")
        else:
            kept.append(line)
    return _HELPER.sub(r"static \1", "".join(kept))


def split_large_functions(path: str | Path, min_lines: int = 1500) -> list[Path]:
    """Move the large internal functions of a C file into files of their own.

    Every internal function of more than ``min_lines`` lines that calls no other (an SX
    function: one block of operations) moves out of ``path`` into ``<stem>_part<k>.c`` beside
    it (made non-static; ``path`` keeps a prototype where it was).

    Parameters
    ----------
    path : str or pathlib.Path
        A C file written by ``casadi.CodeGenerator`` (without a header).
    min_lines : int, optional
        Functions longer than this are moved (default 1500 lines, about 1500 operations).

    Returns
    -------
    list of pathlib.Path
        The files written (empty when nothing was moved or the file is not as expected).
    """
    path = Path(path)
    text = path.read_text()
    spans = []
    for match in _DEFINITION.finditer(text):
        end = _END.search(text, match.end())
        if end is None:
            return []
        spans.append((match.start(), end.end(), match.group(1)))
    if not spans:
        return []
    preamble = _without_exported(text[: spans[0][0]])
    pieces, written, last = [], [], 0
    for start, stop, name in spans:
        body = text[start:stop]
        if body.count("\n") <= min_lines or _CALL.search(body, len("static int ") + len(name)):
            continue  # small, or calls another internal function (an MX function does)
        part = path.with_name(f"{path.stem}_part{len(written)}.c")
        part.write_text(preamble + "\n" + body[len("static "):])
        written.append(part)
        pieces += [text[last:start], f"int {name}{_SIGNATURE};\n"]
        last = stop
    if written:
        path.write_text("".join(pieces) + text[last:])
    return written
