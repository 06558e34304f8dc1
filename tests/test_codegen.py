"""The generated C: up to date, deterministic, documented, strict-clean, really float."""

from __future__ import annotations

import filecmp
import json
import re
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest
from codegen_helpers import (
    ARM_FLAGS,
    FLOAT_STRICT,
    HARNESS,
    OBJECT_FLAGS,
    STRICT,
    compilers,
    generated_objects,
    run_float_harness,
)
from conftest import random_states

import msrm_sym as ms
from msrm_sym._paths import generated_dir
from msrm_sym.codegen import GENERATED_DIR, generate, load_manifest

#: The committed directory of each chart (the strict and cross-compile checks cover
#: both).
CHART_DIRS = {"kappa_phi": GENERATED_DIR, "curvature_vector": generated_dir("curvature_vector")}


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    out = tmp_path_factory.mktemp("generated")
    generate(out_dir=out)
    return out


def test_committed_generated_code_is_up_to_date(fresh):
    committed = load_manifest(GENERATED_DIR)
    if committed["casadi_version"] != ca.__version__:
        pytest.fail(
            f"generated/ was made with CasADi {committed['casadi_version']} but "
            f"{ca.__version__} is installed: install the pinned version (pyproject.toml) or "
            "run make codegen"
        )
    names = sorted(p.relative_to(fresh).as_posix() for p in fresh.rglob("*") if p.is_file())
    committed_names = sorted(
        p.relative_to(GENERATED_DIR).as_posix() for p in GENERATED_DIR.rglob("*") if p.is_file()
    )
    assert names == committed_names, "the set of generated files differs: run make codegen"
    stale = [n for n in names if not filecmp.cmp(fresh / n, GENERATED_DIR / n, shallow=False)]
    assert not stale, f"generated/ differs from the generator output in {stale}: run make codegen"


def test_generation_is_deterministic(fresh, tmp_path):
    generate(out_dir=tmp_path)
    for path in fresh.rglob("*"):
        if path.is_file():
            rel = path.relative_to(fresh)
            assert path.read_bytes() == (tmp_path / rel).read_bytes(), rel


def test_manifest_describes_every_function(fresh):
    manifest = json.loads((fresh / "manifest.json").read_text())
    model = ms.SymbolicModel()
    assert manifest["n_modules"] == 2 and manifest["casadi_version"] == ca.__version__
    assert len(manifest["source_hash"]) == 64
    for name, spec in model.specs.items():
        entry = manifest["functions"][name]
        assert [p["name"] for p in entry["inputs"]] == [p.name for p in spec.inputs]
        assert [tuple(p["shape"]) for p in entry["outputs"]] == [p.shape for p in spec.outputs]
        assert entry["work"]["n_instructions"] == spec.function.n_instructions()
        for key in ("sz_arg", "sz_res", "sz_iw", "sz_w"):
            assert entry["work"][key] >= 0


@pytest.mark.parametrize("chart", list(CHART_DIRS))
def test_every_function_has_a_documented_declaration(fresh, chart):
    sub = "." if chart == "kappa_phi" else chart
    manifest = load_manifest(fresh / sub)
    assert manifest["chart"]["parametrisation"] == chart
    for precision in ("host", "float"):
        for entry in manifest["functions"].values():
            header = (fresh / sub / precision / f"msrm_{entry['role']}.h").read_text()
            assert "GENERATED FILE - DO NOT EDIT" in header
            sym = entry["symbol"]
            block = re.search(
                r"/\* -+\n \* " + sym + r"\n(.*?)\*/\nint " + sym + r"\(", header, re.S
            )
            assert block, f"no doc block before {sym} in the {precision} header"
            text = block.group(1)
            assert entry["equation"] in text and "Operations:" in text
            for port in entry["inputs"] + entry["outputs"]:
                assert f" {port['name']} " in text and port["unit"] in text
            assert f"#define {sym.upper()}_SZ_W" in header


@pytest.mark.parametrize("chart", list(CHART_DIRS))
@pytest.mark.parametrize("cc", compilers())
def test_host_and_float_builds_compile_strictly(cc, chart, tmp_path, object_store):
    # The second chart's host C comes from the same generator and passes: its front-end
    # warnings at -O0 (a third of the time); its float C, the firmware's, at -O2 like the first
    # (codegen_helpers.OBJECT_FLAGS: the objects the C programs of other tests link).
    level = "-O2" if chart == "kappa_phi" else "-O0"
    for path in sorted((CHART_DIRS[chart] / "host").glob("*.c")):
        subprocess.run([cc, *STRICT, level, "-c", str(path), "-o", str(tmp_path / "h.o")],
                       check=True)
    float_sources = sorted((CHART_DIRS[chart] / "float").glob("*.c"))
    assert len(generated_objects(object_store, cc, float_sources)) == len(float_sources) == 3


@pytest.mark.parametrize("chart", list(CHART_DIRS))
def test_float_build_has_no_double_left(chart):
    for path in sorted((CHART_DIRS[chart] / "float").glob("*.c")):
        code = "\n".join(
            line for line in path.read_text().splitlines()
            if not line.lstrip().startswith(("/*", "*", "#"))
        )
        assert not re.search(r"(?<![\w.])(sin|cos|sqrt|atan2|tanh|exp|fabs)\(", code), path
        assert not re.search(r"(?<![\w.])\d+\.\d*(e[+-]?\d+)?(?![\w.f])", code), path


@pytest.mark.skipif(not shutil.which("arm-none-eabi-gcc"), reason="arm-none-eabi-gcc not "
                    "installed (Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi)")
@pytest.mark.parametrize("chart", list(CHART_DIRS))
def test_float_build_cross_compiles_for_cortex_m4f(tmp_path, chart):
    for path in sorted((CHART_DIRS[chart] / "float").glob("*.c")):
        proc = subprocess.run(
            ["arm-none-eabi-gcc", *ARM_FLAGS, *OBJECT_FLAGS, "-c", str(path),
             "-o", str(tmp_path / "a.o")], capture_output=True, text=True,
        )
        assert proc.returncode == 0, proc.stderr[-3000:]


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_both_charts_and_precisions_link_into_one_program(tmp_path):
    """The two charts' linker symbols differ (msrm_*, msrm_cv_*; float ones end in
    _f), so the control C of all four builds links into one program without a clash."""
    objects = []
    for chart, top in CHART_DIRS.items():
        for precision in ("host", "float"):
            obj = tmp_path / f"{chart}_{precision}.o"
            subprocess.run(["gcc", "-std=c99", "-O0", "-c", str(top / precision / "msrm_control.c"),
                            "-o", str(obj)], check=True)
            objects.append(str(obj))
    main = tmp_path / "main.c"
    main.write_text("int main(void) { return 0; }\n")
    done = subprocess.run(["gcc", str(main), *objects, "-lm", "-o", str(tmp_path / "all")],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    nm = subprocess.run(["nm", *objects], capture_output=True, text=True).stdout
    for symbol in ("msrm_control_step", "msrm_control_step_f", "msrm_cv_control_step",
                   "msrm_cv_control_step_f"):
        assert f" T {symbol}\n" in nm, symbol


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_float_build_matches_double_to_1e_4(tmp_path, object_store):
    """Every float function at fixed states, against the double interpreter."""
    model = ms.SymbolicModel()
    manifest = load_manifest(GENERATED_DIR)
    qs, qds, taus = random_states(4, 8, seed=42, kappa_max=6.0)
    qs[:, 0::2] = np.sign(qs[:, 0::2]) * np.clip(np.abs(qs[:, 0::2]), 0.5, None)
    p = model.param_vector
    cases, expected = [], []
    for q, qd, tau in zip(qs, qds, taus):
        cables = model.cable_lengths(np.abs(q))
        for name, spec in model.specs.items():
            values = {"q": q, "qd": qd, "tau": tau, "params": p, "cables": cables, "s": 0.7}
            if name.startswith(("configuration_from", "actuator")):
                values["q"] = np.abs(q)
            inputs = [values[port.name] for port in spec.inputs]
            cases.append((name, inputs))
            out = spec.function.call([ca.DM(np.asarray(a).reshape(port.casadi_shape))
                                      for a, port in zip(inputs, spec.inputs)])
            expected.append(np.concatenate([np.asarray(o.full()).ravel(order="F") for o in out]))
    got = run_float_harness(manifest, cases, tmp_path, object_store)
    worst, where = 0.0, ""
    for (name, _), g, e in zip(cases, got, expected):
        rel = np.linalg.norm(g - e) / max(np.linalg.norm(e), 1e-30)
        if rel > worst:
            worst, where = rel, name
    print(f"largest relative error float vs double: {worst:.2e} ({where})")
    assert worst <= 1e-4, (worst, where)


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_float_controller_step_runs_1000_steps_like_python(tmp_path, object_store):
    """The float step, with its state fed back in C, over 1000 ticks of a double closed-loop
    run (first force pulse included): torques within 1e-4 of the double controller."""
    from msrm_sym.simulation import simulate
    from msrm_sym.simulation.run_inputs import controller_vectors

    run = simulate(duration=1.0, initial_q=(0.3, -0.5, 0.2, 0.8), forces=[
        {"start": 0.4, "end": 0.7, "force": [2.0, 1.0, 0.0]}])
    sc = run.scenario
    gains, options, profile = controller_vectors(sc)
    model = ms.SymbolicModel()
    compiled = ms.load()
    state0 = compiled.call("initial_state", run.q[0], run.qd[0], np.zeros(4))
    lines = [" ".join(repr(float(v)) for v in np.concatenate(
        [state0, np.zeros(4), model.param_vector, gains, options, profile]))]
    for k in range(run.t.size):
        row = np.concatenate([[run.t[k]], run.q[k], run.qd[k], run.tau_e[k]])
        lines.append(" ".join(repr(float(v)) for v in row))
    (tmp_path / "ticks.txt").write_text("\n".join(lines) + "\n")
    float_dir = GENERATED_DIR / "float"
    exe = tmp_path / "step"
    (control,) = generated_objects(object_store, "gcc", [float_dir / "msrm_control.c"])
    subprocess.run(["gcc", *FLOAT_STRICT, "-O2", f"-I{float_dir}",
                    str(HARNESS.parent / "step_harness.c"), str(control), "-lm", "-o",
                    str(exe)], check=True)
    out = subprocess.run([str(exe), str(tmp_path / "ticks.txt")], check=True,
                         capture_output=True, text=True).stdout
    tau_float = np.array([line.split() for line in out.splitlines()], dtype=float)
    assert tau_float.shape == run.tau_c.shape == (1000, 4)
    rel = np.linalg.norm(tau_float - run.tau_c) / np.linalg.norm(run.tau_c)
    print(f"float vs double controller torque over 1000 steps: {rel:.2e} (norm-wise)")
    assert rel <= 1e-4
