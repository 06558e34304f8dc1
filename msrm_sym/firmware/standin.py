"""A stand-in for the generated float controller ``msrm_control.c`` / ``msrm_control.h``.

The real file pair comes from the code generator (``msrm_sym.codegen``).  This module builds a
CasADi SX Function with *the same interface* (input/output names, order, shapes for n = 2
modules) and something float-sensitive inside (sin, cos, tanh, a 4x4 linear solve), so that
the firmware, the frame transport and the PIL test can be developed and tested without the
real controller.  Nothing in the firmware depends on what is inside.

Interface (all dense column vectors)::

    msrm_control_step(T[1], Q[2n], QD[2n], STATE[ns], Q0[2n], PARAMS[np], GAINS[ng],
                      OPTIONS[nopt], PROFILE[nprof]) -> (TAU[2n], STATE_NEXT[ns], LOG[nlog])

The header gets, for every input/output, ``MSRM_CONTROL_STEP_IN_<NAME>`` (index) and
``MSRM_CONTROL_STEP_IN_<NAME>_SIZE`` (number of elements), likewise ``..._OUT_...``, and the
work sizes ``MSRM_CONTROL_STEP_SZ_ARG/_SZ_RES/_SZ_IW/_SZ_W`` (those of the generated C, which
can be smaller than the Function's ``sz_w()`` because CasADi keeps scalars in locals), and
the typed entry point ``msrm_control_step_call`` of the real header (``codegen.templates``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from ..codegen.templates import typed_wrapper

FUNCTION_NAME = "msrm_control_step"
FILE_STEM = "msrm_control"
MACRO_PREFIX = "MSRM_CONTROL_STEP"

INPUT_NAMES = ("T", "Q", "QD", "STATE", "Q0", "PARAMS", "GAINS", "OPTIONS", "PROFILE")
OUTPUT_NAMES = ("TAU", "STATE_NEXT", "LOG")


@dataclass(frozen=True)
class StandinSizes:
    n_modules: int = 2
    state: int = 12
    params: int = 19
    gains: int = 8
    options: int = 1
    profile: int = 8
    log: int = 10

    @property
    def nq(self) -> int:
        return 2 * self.n_modules

    def inputs(self) -> dict[str, int]:
        nq = self.nq
        return {
            "T": 1, "Q": nq, "QD": nq, "STATE": self.state, "Q0": nq,
            "PARAMS": self.params, "GAINS": self.gains, "OPTIONS": self.options,
            "PROFILE": self.profile,
        }

    def outputs(self) -> dict[str, int]:
        return {"TAU": self.nq, "STATE_NEXT": self.state, "LOG": self.log}


def make_standin_function(sizes: StandinSizes | None = None) -> ca.Function:
    """The stand-in controller step as a CasADi SX Function (n = 2 layout)."""
    sz = sizes or StandinSizes()
    if (sz.nq, sz.state, sz.params, sz.gains, sz.options, sz.profile, sz.log) != (
            4, 12, 19, 8, 1, 8, 10):
        raise ValueError("the stand-in body is written for the default sizes only")
    sym = {name: ca.SX.sym(name, n) for name, n in sz.inputs().items()}
    t, q, qd, x = sym["T"], sym["Q"], sym["QD"], sym["STATE"]
    q0, p, g, prof = sym["Q0"], sym["PARAMS"], sym["GAINS"], sym["PROFILE"]

    e = q - q0
    kp, kd = g[0:4], g[4:8]
    # variable impedance: stiffness modulated by a smooth time profile
    mod = ca.tanh(prof[4] * ca.sin(2 * ca.pi * prof[5] * t + prof[6]))
    stiff = kp * (1 + prof[0:4] * mod)
    damp = kd * (1 + prof[7] * ca.tanh(ca.sumsqr(qd))) * (1 + sym["OPTIONS"][0])
    # a configuration-dependent SPD "inertia" matrix, solved against (not multiplied)
    c = ca.cos(q)
    s = ca.sin(q)
    a = ca.vertcat(
        ca.horzcat(p[0] + p[4] * c[0] ** 2, p[8] * s[0] * s[2], p[9] * c[1], 0.0),
        ca.horzcat(0.0, p[1] + p[5] * c[1] ** 2, p[8] * s[1] * c[3], p[9] * s[3]),
        ca.horzcat(p[9] * c[2] * s[0], 0.0, p[2] + p[6] * c[2] ** 2, p[8] * s[2]),
        ca.horzcat(p[8] * c[0], p[9] * s[1] * c[2], 0.0, p[3] + p[7] * c[3] ** 2),
    )
    m = a @ a.T + p[17] * ca.SX.eye(4)
    integ = x[0:4]
    acc = -stiff * e - damp * qd - p[14] * integ
    grav = p[10:14] * ca.sin(q + 0.1 * x[8:12])
    tau = m @ ca.solve(m + p[15] * ca.SX.eye(4), acc) + grav
    dt = p[16]
    x_next = ca.vertcat(
        integ + dt * e,
        x[4:8] + p[18] * (qd - x[4:8]),
        ca.tanh(x[8:12] + dt * tau),
    )
    energy = 0.5 * ca.sum1(stiff * e**2)
    log = ca.vertcat(e, stiff, t, energy)
    return ca.Function(
        FUNCTION_NAME,
        [sym[name] for name in INPUT_NAMES],
        [tau, x_next, log],
        list(INPUT_NAMES),
        list(OUTPUT_NAMES),
    )


def default_values(sizes: StandinSizes | None = None) -> dict[str, list[float]]:
    """A well-conditioned set of CONFIG values for the stand-in (test fixture)."""
    sz = sizes or StandinSizes()
    params = [1.2, 1.1, 0.9, 0.8, 0.3, 0.25, 0.2, 0.15, 0.05, 0.04, 0.6, 0.5, 0.4, 0.3,
              0.7, 0.2, 0.01, 0.5, 0.3]
    assert len(params) == sz.params
    return {
        "STATE": [0.01 * (i + 1) for i in range(sz.state)],
        "Q0": [2.0, 0.5, 1.5, -0.3][: sz.nq],
        "PARAMS": params,
        "GAINS": [4.0, 3.0, 2.5, 2.0, 0.8, 0.7, 0.6, 0.5],
        "OPTIONS": [0.0],
        "PROFILE": [0.3, 0.2, 0.25, 0.1, 1.5, 0.5, 0.2, 0.1],
    }


def _work_sizes_from_header(header: str) -> dict[str, int]:
    out = {}
    for key in ("SZ_ARG", "SZ_RES", "SZ_IW", "SZ_W"):
        m = re.search(rf"#define\s+{FUNCTION_NAME}_{key}\s+(\d+)", header)
        if m is None:
            raise RuntimeError(f"{FUNCTION_NAME}_{key} not found in the CasADi header")
        out[key] = int(m.group(1))
    return out


def write_standin(directory: str | Path, sizes: StandinSizes | None = None) -> Path:
    """Generate ``msrm_control.c`` / ``.h`` (float) into *directory*; return the directory.

    Never point this at ``generated/``: that directory belongs to the code generator.
    """
    sz = sizes or StandinSizes()
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    f = make_standin_function(sz)
    cg = ca.CodeGenerator(
        f"{FILE_STEM}.c", {"casadi_real": "float", "casadi_int": "int", "with_header": True}
    )
    cg.add(f)
    cg.generate(str(out) + "/")
    c_path, h_path = out / f"{FILE_STEM}.c", out / f"{FILE_STEM}.h"
    # Raw CasADi output has unused parameters; the real generator emits warning-clean C.
    # Only the stand-in silences that warning, in its own file, so the firmware build keeps
    # -Wall -Wextra -Werror for everything.
    c_text = c_path.read_text()
    c_path.write_text(
        "/* msrm_sym firmware stand-in (not the real controller) */\n"
        '#pragma GCC diagnostic ignored "-Wunused-parameter"\n' + c_text
    )
    header = h_path.read_text()
    work = _work_sizes_from_header(header)
    lines = [
        "",
        f"/* ---- {MACRO_PREFIX} interface macros (msrm_sym firmware stand-in) ---- */",
        f"#ifndef {MACRO_PREFIX}_SZ_ARG",
    ]
    for key, val in work.items():
        lines.append(f"#define {MACRO_PREFIX}_{key} {val}")
    for i, (name, n) in enumerate(sz.inputs().items()):
        lines.append(f"#define {MACRO_PREFIX}_IN_{name} {i}")
        lines.append(f"#define {MACRO_PREFIX}_IN_{name}_SIZE {n}")
    for i, (name, n) in enumerate(sz.outputs().items()):
        lines.append(f"#define {MACRO_PREFIX}_OUT_{name} {i}")
        lines.append(f"#define {MACRO_PREFIX}_OUT_{name}_SIZE {n}")
    lines += ["#endif", ""]
    # The same typed entry point as the generated controller (codegen.templates), so the
    # firmware calls both the same way.
    wrapper = typed_wrapper(FUNCTION_NAME,
                            [(name, n, "stand-in") for name, n in sz.inputs().items()],
                            [(name, n, "stand-in") for name, n in sz.outputs().items()])
    h_path.write_text(header + "\n".join(lines) + wrapper)
    return out
