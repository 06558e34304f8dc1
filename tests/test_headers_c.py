"""A C program written only from the generated float headers
(tests/c/closed_loop.c) runs the paper's closed loop and matches Python; it compiles with the
strictest flags on gcc, clang and for a Cortex-M4F."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from codegen_helpers import HEADER_STRICT, generated_objects

from msrm_sym import layout
from msrm_sym._paths import generated_dir
from msrm_sym.codegen.generator import GENERATED_DIR
from msrm_sym.control.gains import gains_vector, options_vector
from msrm_sym.control.profiles import table2_vector
from msrm_sym.control.step import control_functions
from msrm_sym.params import RobotParams
from msrm_sym.simulation.scenario import Scenario
from msrm_sym.simulation.scenario_parts import ModelSetup
from msrm_sym.symbolic.model_functions import Structure, model_functions

PROGRAM = Path(__file__).parent / "c" / "closed_loop.c"
FLOAT_DIR = GENERATED_DIR / "float"
SOURCES = [FLOAT_DIR / "msrm_control.c", FLOAT_DIR / "msrm_dynamics.c"]
#: The curvature-vector chart's float build: the same program compiles against it unchanged.
FLOAT_DIR_CV = generated_dir("curvature_vector") / "float"
STRICT = HEADER_STRICT  # the flags of the headers' Must-show
CORTEX_M4F = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-O2"]
TICKS = 1000


@pytest.fixture(scope="module")
def built(tmp_path_factory, object_store) -> dict[str, Path]:
    """The program built once per compiler for the whole module."""
    out = tmp_path_factory.mktemp("closed_loop")
    return {cc: _build(cc, out, object_store) for cc in ("gcc", "clang") if shutil.which(cc)}


def _build(compiler: str, out: Path, object_store: Path, float_dir: Path = FLOAT_DIR) -> Path:
    """The program, with the generated sources' objects compiled with the same flags
    (codegen_helpers.OBJECT_FLAGS) once per suite."""
    exe = out / f"closed_loop_{compiler}_{float_dir.parent.name}"
    objects = generated_objects(object_store, compiler, [float_dir / "msrm_control.c",
                                                         float_dir / "msrm_dynamics.c"])
    cmd = [compiler, *STRICT, "-O2", f"-I{float_dir}", str(PROGRAM), *map(str, objects), "-lm",
           "-o", str(exe)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return exe


def _python_closed_loop(q_init: np.ndarray, ticks: int, chart: str = "kappa_phi") -> np.ndarray:
    """The same loop in double with the interpreted CasADi Functions: step at t = k dt, then
    one classic RK4 step of the nominal plant over dt with tau held, no load. Rows as the C
    program prints them: k, t, q, qd, tau, q_r."""
    structure = Structure(2, "tip", chart)
    step = control_functions(structure)["step"].function
    init = control_functions(structure)["initial_state"].function
    forward = model_functions(structure)["forward_dynamics"].function
    params, gains, profile = RobotParams().to_vector(), gains_vector(), table2_vector()
    options = options_vector()
    dt = layout.gains().view(gains)["dt"][0]
    nq = q_init.size
    x = np.concatenate([q_init, np.zeros(nq)])
    q0, tau_meas = np.zeros(nq), np.zeros(nq)
    state = np.asarray(init(x[:nq], x[nq:], q0, params)).ravel()

    def deriv(y, tau):
        return np.concatenate([y[nq:], np.asarray(forward(y[:nq], y[nq:], tau, params)).ravel()])

    rows = []
    for k in range(ticks):
        t = k * dt
        tau, state_next, log = (np.asarray(v).ravel() for v in
                                step(t, x[:nq], x[nq:], state, q0, params, gains, options,
                                     profile, tau_meas, layout.actuators().defaults(),
                                     layout.trajectory(2).defaults())[:3])
        rows.append(np.concatenate([[k, t], x, tau, layout.log(2).view(log)["q_r"]]))
        k1 = deriv(x, tau)
        k2 = deriv(x + dt / 2 * k1, tau)
        k3 = deriv(x + dt / 2 * k2, tau)
        k4 = deriv(x + dt * k3, tau)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        state = state_next
    return np.array(rows)


def test_program_uses_no_number_of_the_model():
    """The program is written from the headers: apart from small integers (exit codes, the
    strtol base) and the RK4 weights (0.5, 2, 6) it holds no numeric literal, so every model
    number comes from msrm_layout.h."""
    code = re.sub(r"/\*.*?\*/", "", PROGRAM.read_text(), flags=re.S)
    code = re.sub(r'"[^"]*"', "", code)
    literals = set(re.findall(r"(?<![\w.])\d+\.?\d*(?:e[+-]?\d+)?f?", code))
    allowed = {str(k) for k in range(11)} | {"0.0f", "0.5f", "2.0f", "6.0f"}
    assert literals <= allowed, literals


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
def test_closed_loop_program_matches_python(built, chart, tmp_path, object_store):
    """1,000 ticks of the float build (C) against the same loop in double (Python): every
    signal agrees to 1e-4 of its own scale. The curvature-vector chart's float build runs the
    same program (the source names are the same, the linker symbols msrm_cv_*)."""
    start = Scenario(model=ModelSetup(parametrisation=chart)).run.initial_q
    q_init = np.asarray(start, dtype=float)
    exe = built["gcc"] if chart == "kappa_phi" else _build("gcc", tmp_path, object_store,
                                                                  FLOAT_DIR_CV)
    args = [str(exe), str(TICKS), *(f"{v:.17g}" for v in q_init)]
    done = subprocess.run(args, capture_output=True, text=True, check=True)
    c_rows = np.loadtxt(done.stdout.splitlines())
    py_rows = _python_closed_loop(q_init, TICKS, chart)
    assert c_rows.shape == py_rows.shape == (TICKS, 2 + 4 * 4)
    np.testing.assert_array_equal(c_rows[:, 0], py_rows[:, 0])
    nq = 4
    groups = {"t": slice(1, 2), "q": slice(2, 2 + nq), "qd": slice(2 + nq, 2 + 2 * nq),
              "tau": slice(2 + 2 * nq, 2 + 3 * nq), "q_r": slice(2 + 3 * nq, 2 + 4 * nq)}
    q_scale = np.abs(py_rows[:, groups["q"]]).max()
    for name, cols in groups.items():
        scale = max(np.abs(py_rows[:, cols]).max(), 1e-12)
        if name == "q_r":  # without a load q_r stays near q_0 (6e-9 in the curvature vector):
            scale = max(scale, 1e-3 * q_scale)  # its float noise is judged on q's scale
        err = np.abs(c_rows[:, cols] - py_rows[:, cols]).max() / scale
        assert err < 1e-4, f"{name}: max error {err:.2e} of its scale {scale:.3g}"
    # the loop did something: the configuration converged towards the set point 0
    assert np.abs(py_rows[-1, groups["q"]]).max() < 0.5 * np.abs(q_init).max()


@pytest.mark.parametrize("compiler", ["gcc", "clang"])
def test_closed_loop_program_builds_with_strict_flags(compiler, built):
    if compiler not in built:
        pytest.skip(f"{compiler} not installed")
    exe = built[compiler]
    done = subprocess.run([str(exe), "3", "0.02", "-0.01", "0.01", "-0.03"],
                          capture_output=True, text=True, check=True)
    assert len(done.stdout.splitlines()) == 3


@pytest.mark.skipif(not shutil.which("arm-none-eabi-gcc"), reason="arm-none-eabi-gcc not "
                    "installed (Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi)")
@pytest.mark.parametrize("float_dir", [FLOAT_DIR, FLOAT_DIR_CV], ids=["kappa_phi",
                                                                    "curvature_vector"])
def test_closed_loop_program_compiles_for_cortex_m4f(tmp_path, float_dir):
    # the float sources of both charts are cross-compiled with these flags by
    # tests/test_codegen.py (codegen_helpers.OBJECT_FLAGS); here the program against the
    # headers
    done = subprocess.run(
        ["arm-none-eabi-gcc", *CORTEX_M4F, *STRICT, f"-I{float_dir}", "-c", str(PROGRAM),
         "-o", str(tmp_path / (PROGRAM.stem + ".o"))], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_layout_header_matches_the_layouts():
    """Each generated msrm_layout.h has every entry's macro at the layout's index and the
    default vectors with the layout's defaults (parsed back from the C text)."""
    for precision, suffix in (("host", ""), ("float", "_f")):
        text = (GENERATED_DIR / precision / "msrm_layout.h").read_text()
        assert text.startswith("/* SPDX-License-Identifier: MIT */")
        for lay in (layout.params(2), layout.gains(), layout.profile(), layout.state(2),
                    layout.log(2)):
            for e in lay.entries:
                name = f"{lay.c_prefix}_{e.c_name}"
                if lay.is_repeated(e.name):
                    m = re.search(rf"#define {name}\(i\) \((\d+) \* \(i\) \+ (\d+)\)", text)
                    assert m and (int(m[1]), int(m[2])) == (lay.stride, lay.offset(e.name))
                elif e.size > 1:
                    m = re.search(rf"#define {name}\(j\) \((\d+) \+ \(j\)\)", text)
                    assert m and int(m[1]) == lay.offset(e.name), name
                else:
                    m = re.search(rf"#define {name} (\d+) ", text)
                    assert m and int(m[1]) == lay.offset(e.name), name
        for name, lay in (("params", layout.params(2)), ("gains", layout.gains()),
                          ("profile", layout.profile())):
            m = re.search(rf"msrm_{name}_defaults{suffix}\[\w+\] = \{{(.*?)\}};", text, re.S)
            body = re.sub(r"/\*.*?\*/", "", m[1])
            values = [float(v.strip().rstrip("f")) for v in body.split(",") if v.strip()]
            np.testing.assert_array_equal(values, lay.defaults())
        assert "#define MSRM_CONTROLLER_PD 2" in text


# ----------------------------------------------------------------------------- time
def test_step_is_periodic_in_t_with_the_profile_period():
    """The promise behind the wrap: t enters the step only through the profile, so the step
    at t and at t + T (T = 20 s for Table 2, the least common multiple of 10 s and 4 s) gives
    the same outputs (double, interpreted)."""
    from msrm_sym.control.profiles import profile_period, table2_vector

    period = profile_period(table2_vector())
    assert period == pytest.approx(20.0, rel=1e-15)
    step = control_functions(Structure(2))["step"].function
    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-0.05, 0.05, 4), rng.uniform(-0.1, 0.1, 4)
    state = rng.uniform(-0.01, 0.01, layout.state(2).size)
    args = (q, qd, state, np.zeros(4), RobotParams().to_vector(), gains_vector(),
            options_vector(), table2_vector(), np.zeros(4), layout.actuators().defaults(),
            layout.trajectory(2).defaults())
    for t in (0.3, 7.77):
        a = [np.asarray(v).ravel() for v in step(t, *args)]
        b = [np.asarray(v).ravel() for v in step(t + 5 * period, *args)]
        for x, y in zip(a, b, strict=True):
            np.testing.assert_allclose(y, x, rtol=1e-9, atol=1e-12)


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_float_step_keeps_time_near_1e5_seconds(tmp_path, object_store):
    """A float clock stops advancing (t = 1e5 s: float spacing 8 ms > dt), so the
    Table 2 profile froze; with the tick count wrapped modulo MSRM_PROFILE_DEFAULT_PERIOD_TICKS
    (tests/c/long_run.c) the float step's M_d, K_d follow the exact profile at t = k dt."""
    float_dir = GENERATED_DIR / "float"
    exe = tmp_path / "long_run"
    (control,) = generated_objects(object_store, "gcc", [float_dir / "msrm_control.c"])
    subprocess.run(["gcc", *STRICT, "-O2", f"-I{float_dir}", str(Path(__file__).parent / "c" /
                    "long_run.c"), str(control), "-lm", "-o", str(exe)], check=True)
    k0, n = 100_001_234, 50  # t = 100001.234 s
    rows = {}
    for mode in ("wrapped", "naive"):
        out = subprocess.run([str(exe), str(k0), str(n), mode], capture_output=True,
                             text=True, check=True).stdout
        rows[mode] = np.loadtxt(out.splitlines())
    t = (k0 + np.arange(n)) * 1e-3  # exact time in double
    m_exact = 15.0 + 10.0 * np.sin(np.pi * t / 5.0)  # Table 2 (paper), by hand
    k_exact = 30.0 + 20.0 * np.sin(np.pi * t / 2.0)
    np.testing.assert_allclose(rows["wrapped"][:, 2], m_exact, rtol=1e-5)
    np.testing.assert_allclose(rows["wrapped"][:, 3], k_exact, rtol=1e-5)
    assert np.all(np.diff(rows["wrapped"][:, 3]) != 0)  # advances every tick
    naive_k = rows["naive"][:, 3]
    assert len(np.unique(naive_k)) < n // 4  # the float clock is stuck for several ticks
    assert np.abs(naive_k - k_exact).max() > 1e-3 * 30
