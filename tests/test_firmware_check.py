"""The Cortex-M4F footprint checker (msrm_sym.firmware.check): passes on the control-only
file set of the generated float controller, FAILS on C that uses the heap or holds mutable
static state."""

from __future__ import annotations

import json
import shutil

import pytest

from msrm_sym.firmware import check
from msrm_sym.firmware.toolchain import missing_reason


@pytest.fixture(scope="module")
def arm():
    reason = missing_reason()
    if reason:
        print(f"skipping: {reason}")
        pytest.skip(reason)


@pytest.fixture(scope="module")
def control_dir(arm, tmp_path_factory):
    """The firmware file set (msrm_control.c/.h, msrm_layout.h) alone in a directory."""
    from msrm_sym.codegen.generator import GENERATED_DIR
    from msrm_sym.firmware.build import CONTROL_FILES

    out = tmp_path_factory.mktemp("control")
    for name in CONTROL_FILES:
        shutil.copy(GENERATED_DIR / "float" / name, out / name)
    return out


def _one_file(tmp_path, name: str, text: str):
    d = tmp_path / name
    d.mkdir()
    (d / f"{name}.c").write_text(text)
    return d


def test_passes_on_the_control_only_file_set(control_dir, tmp_path, capsys):
    res = check.check_footprint(control_dir)
    assert res["ok"], res["failures"]
    assert set(res["files"]) == {"msrm_control.c"}  # compiles without the model's files
    f = res["files"]["msrm_control.c"]
    step = f["functions"]["msrm_control_step_f"]
    assert step["flash"] > 0 and step["stack"] is not None
    assert step["worst_stack"] >= step["stack"]
    assert f["data"] == 0 and f["bss"] == 0 and not f["heap_refs"]
    assert res["total"]["flash"] == f["text"] + f["rodata"] + f["data"] > 0
    # CLI: exit 0, table and JSON
    out_json = tmp_path / "fp.json"
    assert check.main([str(control_dir), "--json", str(out_json)]) == 0
    assert "msrm_control_step" in capsys.readouterr().out
    assert json.loads(out_json.read_text())["ok"] is True


def test_fails_on_malloc(arm, tmp_path, capsys):
    d = _one_file(tmp_path, "heap", """
#include <stdlib.h>
float *make_buffer(int n) { return (float *)malloc((unsigned)n * sizeof(float)); }
void drop_buffer(float *p) { free(p); }
""")
    res = check.check_footprint(d)
    assert not res["ok"]
    assert res["files"]["heap.c"]["heap_refs"] == ["free", "malloc"]
    assert any("heap" in m for m in res["failures"])
    assert check.main([str(d)]) == 1
    assert "FAIL" in capsys.readouterr().out


@pytest.mark.parametrize("decl", [
    "static float acc;",            # .bss
    "static float acc = 1.0f;",     # .data
])
def test_fails_on_mutable_static(arm, tmp_path, decl):
    d = _one_file(tmp_path, "stateful", f"""
{decl}
static const float table[3] = {{1.0f, 2.0f, 3.0f}};  /* const: allowed */
float integrate(float x, int i) {{ acc += x * table[i]; return acc; }}
""")
    res = check.check_footprint(d)
    assert not res["ok"]
    f = res["files"]["stateful.c"]
    assert f["mutable_static"] and "acc" in f["mutable_static"][0]
    assert "table" in f["const_objects"]
    assert check.main([str(d)]) == 1


def test_const_tables_alone_pass(arm, tmp_path):
    d = _one_file(tmp_path, "pure", """
static const float gain[2] = {0.5f, 0.25f};
float filt(const float *x) { return gain[0] * x[0] + gain[1] * x[1]; }
""")
    assert check.check_footprint(d)["ok"]


def test_compile_error_and_empty_dir_fail(arm, tmp_path):
    assert not check.check_footprint(_one_file(tmp_path, "broken", "int f( {"))["ok"]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert not check.check_footprint(empty)["ok"]


def test_static_clones_get_stack_and_chain(arm, tmp_path):
    """gcc names file-local clones (``f.constprop.0``) ``file.c:f.constprop.0`` in the call
    graph and ``f.constprop`` in .su, as in the CasADi output; both must be matched."""
    d = _one_file(tmp_path, "clone", """
__attribute__((noinline)) static int work(const float *x, float *y, int mode)
{
    volatile float buf[64];
    int i;
    for (i = 0; i < 64; ++i) buf[i] = x[i % 4] * (float)i;
    if (mode) y[0] = buf[3] + buf[63];
    return 0;
}
int step(const float *x, float *y) { return work(x, y, 1); }
""")
    res = check.check_footprint(d)
    assert res["ok"], res["failures"]
    fns = res["files"]["clone.c"]["functions"]
    step = fns["step"]
    inner = [e for n, e in fns.items() if n.startswith("work")]
    assert len(inner) == 1, sorted(fns)  # work.constprop.0 (or work)
    clone = inner[0]
    assert clone["stack"] is not None and clone["worst_stack"] == clone["stack"] >= 256
    assert step["worst_stack"] == step["stack"] + clone["stack"]
    assert step["code"] == step["flash"] + clone["flash"]


def test_generated_float_code_passes():
    """``make firmware-check`` on the committed float code (all roles)."""
    from msrm_sym.codegen.generator import GENERATED_DIR

    reason = missing_reason()
    if reason:
        print(f"skipping: {reason}")
        pytest.skip(reason)
    res = check.check_footprint(GENERATED_DIR / "float")
    assert res["ok"], res["failures"]
    assert set(res["files"]) == {"msrm_control.c", "msrm_dynamics.c", "msrm_kinematics.c"}
    for name, f in res["files"].items():
        assert f["data"] == 0 and f["bss"] == 0 and not f["heap_refs"], name
        for fn, e in f["functions"].items():
            assert e["stack"] is not None and e["worst_stack"] is not None, (name, fn)
    step = res["files"]["msrm_control.c"]["functions"]["msrm_control_step_f"]  # float symbol
    assert step["code"] > 1000 and step["worst_stack"] > 0
    assert "msrm_control_step" in check.format_report(res)
