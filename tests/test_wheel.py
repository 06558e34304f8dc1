"""The wheel is a real package.

One session builds the wheel (``pip wheel``, with build isolation, as a user's pip does, from
a copy of the repository's files),
installs it into a fresh virtual environment outside the checkout (no system site-packages:
every dependency is installed there, from pip's cache), and runs it from another directory:
the first ``ms.load()`` and ``ms.simulate("paper")`` with no C compiler on PATH, ``msrm-sym
reproduce``, ``msrm-sym --version``, ``msrm-sym montecarlo`` and the examples without a
compiler, and a structure that must compile on demand. The wheel is also judged as an index
would judge it: its platform tag (manylinux; ``auditwheel show`` where installed), ``twine
check``, ``check-wheel-contents`` and no two identical files. The tests below assert on what
those runs left behind.

Slow (minutes: the wheel build compiles the shipped libraries): skip it locally with
``-m "not wheel"`` or ``MSRM_SKIP_WHEEL=1``; it is never skipped when ``CI=true``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import platform
import re
import shutil
import struct
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.artifacts.cache import TRUST_DIR
from msrm_sym.codegen.manifest import load_manifest

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
Q = [0.02, -0.01, 0.01, -0.03]
#: Build products a checkout may hold in the trees the sdist grafts (MANIFEST.in): planted in
#: the copy the sdist is built from, they must stay out of it, without a warning.
STRAYS = ("tests/__pycache__/stray.cpython-311.pyc", "examples/firmware/stray.o",
          "benchmarks/out/stray.json")
#: The wheel checkers run when installed (the dev extra), with their arguments.
CHECKERS = {"auditwheel": ["show"], "twine": ["check", "--strict"],
            "check_wheel_contents": ["--config", str(ROOT / "pyproject.toml")]}

_skip_locally = os.environ.get("MSRM_SKIP_WHEEL") == "1" and os.environ.get("CI") != "true"
pytestmark = [
    pytest.mark.wheel,
    # one worker builds the wheel once for every test here (make test: --dist loadgroup)
    pytest.mark.xdist_group("wheel"),
    pytest.mark.skipif(_skip_locally, reason="MSRM_SKIP_WHEEL=1 (never skipped with CI=true)"),
]


def _run(cmd, *, env=None, cwd=None, check=True) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{cmd} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n"
                             f"{proc.stderr[-3000:]}")
    return proc


def _site_files(site: Path) -> set[str]:
    """Every file under site-packages, except the bytecode Python writes next to the
    dependencies (installed with --no-compile to save time; not the project's doing)."""
    out = set()
    for path in site.rglob("*"):
        rel = path.relative_to(site)
        if path.is_file() and not ("__pycache__" in rel.parts and rel.parts[0] != "msrm_sym"):
            out.add(rel.as_posix())
    return out


@pytest.fixture(scope="session")
def wheel_env(tmp_path_factory):
    """Build the wheel, install it into a fresh venv, run it; everything the tests check."""
    tmp = tmp_path_factory.mktemp("wheel")
    dist, venv = tmp / "dist", tmp / "venv"
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    pip = [sys.executable, "-m", "pip"]
    _run([sys.executable, "-m", "venv", "--without-pip", venv])
    python = venv / "bin" / "python"
    # The dependencies install while the wheel builds (they do not depend on it).
    deps_proc = subprocess.Popen(
        [*pip, "--python", python, "install", "--quiet", "--no-compile", *deps],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # Built from a copy of the repository's files, as from an sdist: setuptools' build/ then
    # never lands in (or leaks stale files from) the checkout.
    source = tmp / "source"
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                            cwd=ROOT, capture_output=True, text=True, check=True).stdout
    copied = {rel for rel in listed.split() if (ROOT / rel).is_file()}
    for rel in sorted(copied):
        (source / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / rel, source / rel)
    for rel in STRAYS:
        (source / rel).parent.mkdir(parents=True, exist_ok=True)
        (source / rel).write_text("a build product\n")
    # The sdist first (pypa build, isolated), then the wheel from it, as pip installs an
    # sdist: a file the sdist lacks fails the wheel's tests below.
    sdist_build = _run([sys.executable, "-m", "build", "--sdist", "--outdir", dist, source],
                       cwd=tmp)
    (sdist,) = dist.glob("msrm_sym-*.tar.gz")
    with tarfile.open(sdist) as tf:
        sdist_files = {m.name.split("/", 1)[1] for m in tf.getmembers()
                       if m.isfile() and "/" in m.name}
    build = _run([*pip, "wheel", "--verbose", "--no-deps", "-w", dist, sdist], cwd=tmp)
    deps_log = deps_proc.communicate(timeout=600)[0]
    assert deps_proc.returncode == 0, deps_log[-3000:]
    (wheel,) = dist.glob("msrm_sym-*.whl")
    checks = {tool: _run([sys.executable, "-m", tool, *args, wheel], cwd=tmp, check=False)
              for tool, args in CHECKERS.items() if importlib.util.find_spec(tool)}
    _run([*pip, "--python", python, "install", "--quiet", wheel])  # resolves its metadata
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"])
                .stdout.strip())
    before = _site_files(site)

    work = tmp / "elsewhere"  # not the checkout, not site-packages
    work.mkdir()
    base_env = {k: v for k, v in os.environ.items()
                if k not in ("CC", "MSRM_SYM_CACHE", "XDG_CACHE_HOME", "PYTHONPATH")}
    base_env.update(HOME=str(tmp / "home"), MPLCONFIGDIR=str(tmp / "mpl"), MPLBACKEND="Agg")
    cache = tmp / "cache"
    # No C compiler reachable: only the venv's own scripts on PATH, CC unset.
    no_cc = dict(base_env, PATH=str(venv / "bin"), MSRM_SYM_CACHE=str(cache))
    script = (
        "import json, time, msrm_sym as ms\n"
        "t = time.perf_counter(); m = ms.load(); dt = time.perf_counter() - t\n"
        f"M = m.mass_matrix({Q!r})\n"
        "run = ms.simulate('paper')\n"
        "print(json.dumps({'M': M.tolist(), 'lib': str(m.library_path), 'load_s': dt,\n"
        "    'iae': run.metrics['vs_reference']['sum']['IAE'],\n"
        "    'final': run.final_state.tolist(), 'file': ms.__file__}))\n"
    )
    first = _run([python, "-c", script], env=no_cc, cwd=work)
    cache_after_first = sorted(p.name for p in cache.iterdir()) if cache.exists() else []
    # A study without a compiler: the batched library is not shipped, one rollout per run.
    montecarlo = _run([venv / "bin" / "msrm-sym", "montecarlo", "--runs", "16", "--out",
                       work / "mc"], env=no_cc, cwd=work, check=False)
    examples = _run([python, "-m", "msrm_sym.examples"], env=no_cc, cwd=work)
    lqr_help = _run([python, "-m", "msrm_sym.examples", "lqr", "--help"], env=no_cc, cwd=work)
    lqr = _run([python, "-m", "msrm_sym.examples", "lqr"], env=no_cc, cwd=work, check=False)
    with_cc = dict(base_env, MSRM_SYM_CACHE=str(cache))
    msrm = venv / "bin" / "msrm-sym"
    # shortened (2.5 s runs, the first force pulse included) and at a low resolution: the
    # same libraries and figures as the full reproduction, in a third of its time
    reproduce = _run([msrm, "reproduce", "--out", work / "out", "--duration", "2.5", "--dpi",
                      "40"], env=with_cc, cwd=work)
    cache_after_reproduce = sorted(p.name for p in cache.iterdir()) if cache.exists() else []
    version = _run([msrm, "--version"], env=with_cc, cwd=work)
    module_version = _run([python, "-m", "msrm_sym", "--version"], env=with_cc, cwd=work)
    codegen = _run([msrm, "codegen"], env=with_cc, cwd=work, check=False)
    regenerated = work / "regenerated"
    _run([msrm, "codegen", "--out", regenerated], env=with_cc, cwd=work)
    # Another structure compiles on demand, into the user's cache dir ($XDG_CACHE_HOME).
    xdg = dict(base_env, XDG_CACHE_HOME=str(tmp / "xdg"))
    other = _run([python, "-c", "import msrm_sym as ms\n"
                  f"print(ms.load(n_modules=1).mass_matrix({Q[:2]!r}).tolist())"],
                 env=xdg, cwd=work)
    firmware = _run([python, "-c", "from msrm_sym.firmware.build import FIRMWARE_DIR\n"
                     "print(FIRMWARE_DIR)"], env=with_cc, cwd=work)
    # What `msrm-sym pil` builds first (where the wheel used to die: no examples/firmware).
    from msrm_sym.firmware.toolchain import missing_reason

    image = None if missing_reason() else _run([python, "-c", (
        "from msrm_sym.firmware.build import cached_firmware\n"
        "from msrm_sym.firmware.pil import default_control_dir\n"
        "print(cached_firmware(default_control_dir()).elf)")], env=with_cc, cwd=work)
    return {
        "wheel": wheel, "build_log": build.stdout + build.stderr, "site": site,
        "before": before, "after": _site_files(site), "first": first, "work": work,
        "cache": cache, "reproduce": reproduce, "version": version,
        "module_version": module_version, "codegen": codegen, "other": other,
        "sdist_files": sdist_files, "source_files": copied,
        "regenerated": regenerated,
        "xdg": tmp / "xdg", "firmware": firmware, "venv": venv, "image": image,
        "cache_after_first": cache_after_first, "cache_after_reproduce": cache_after_reproduce,
        "sdist_log": sdist_build.stdout + sdist_build.stderr, "checks": checks,
        "montecarlo": montecarlo, "examples": examples, "lqr_help": lqr_help, "lqr": lqr,
    }


def test_wheel_lists_generated_c_manifest_firmware_and_license(wheel_env):
    names = set(zipfile.ZipFile(wheel_env["wheel"]).namelist())
    committed = load_manifest(ROOT / "generated")
    for rel in [*committed["files"], "manifest.json"]:
        assert f"msrm_sym/_generated/{rel}" in names, rel
    assert any(n.endswith(".h") and n.startswith("msrm_sym/_generated/host/") for n in names)
    for rel in ("main.c", "link.ld", "protocol.h", "startup.c"):
        assert f"msrm_sym/_firmware/{rel}" in names, rel
    assert any(n.endswith("dist-info/licenses/LICENSE") for n in names)
    assert "msrm_sym/py.typed" in names and "msrm_sym/control/__init__.py" in names
    assert "msrm_sym/runtime/_fastcall.c" in names  # compiled at first use (runtime/fastext.py)
    assert any(n.startswith("msrm_sym/_prebuilt/lib-") and n.endswith("libmsrm.so")
               for n in names)


def test_wheel_metadata_is_complete(wheel_env):
    with zipfile.ZipFile(wheel_env["wheel"]) as zf:
        (meta,) = [n for n in zf.namelist() if n.endswith(".dist-info/METADATA")]
        text = zf.read(meta).decode()
    assert "License-Expression: MIT" in text
    assert "Author: " in text or "Author-email: " in text
    assert "Classifier: " in text
    assert f"Version: {ms.__version__}" in text


def test_project_urls_are_absolute_or_absent(wheel_env):
    """The Project-URL values were repository-relative paths ("README.md"), broken links on
    an index page: every one left is an absolute https URL."""
    with zipfile.ZipFile(wheel_env["wheel"]) as zf:
        (meta,) = [n for n in zf.namelist() if n.endswith(".dist-info/METADATA")]
        text = zf.read(meta).decode()
    urls = [line.split(",", 1)[1].strip() for line in text.splitlines()
            if line.startswith("Project-URL: ")]
    assert [u for u in urls if urlparse(u).scheme != "https" or not urlparse(u).netloc] == []


def test_pip_wheel_prints_no_deprecation_warning(wheel_env):
    """The build output (pip -v shows the backend's) has no warning from our metadata
    (``license = {text = ...}`` printed one three times)."""
    log = wheel_env["build_log"].lower()
    assert "license" in log or "msrm_sym" in log  # the verbose output was captured
    for needle in ("deprecat", "buildbackendwarning", "setuptoolswarning"):
        assert needle not in log, [line for line in log.splitlines() if needle in line]


def test_first_load_and_paper_run_need_no_compiler(wheel_env, model2):
    """No C compiler on PATH and CC unset: ms.load() uses the library compiled when the
    wheel was built, ms.simulate("paper") the shipped simulation library."""
    first = wheel_env["first"]
    out = json.loads(first.stdout)
    assert out["file"].startswith(str(wheel_env["venv"]))  # the installed copy ran
    assert out["lib"].startswith(str(wheel_env["site"] / "msrm_sym" / "_prebuilt"))
    assert "compiling" not in first.stderr and "generating" not in first.stderr
    assert wheel_env["cache_after_first"] == []  # nothing was built
    # Against the CasADi interpreter of the checkout (an independent evaluation path).
    np.testing.assert_allclose(out["M"], model2.mass_matrix(Q), rtol=1e-12, atol=1e-15)
    checkout = ms.simulate("paper")
    np.testing.assert_allclose(out["final"], checkout.final_state, rtol=1e-9, atol=1e-12)
    assert np.isfinite(out["iae"]) and out["iae"] > 0


def test_reproduce_and_version_from_another_directory(wheel_env):
    out = wheel_env["work"] / "out"
    assert (out / "tables.json").is_file() and (out / "report.md").is_file()
    assert list(out.glob("fig*.png"))
    # the shipped libraries cover reproduce; only the fast methods' extension is compiled at
    # first use (runtime/fastext.py: a CPython extension, so not in a py3-none wheel)
    # (and the user's cache key, artifacts/cache.py)
    assert [n for n in wheel_env["cache_after_reproduce"]
            if not n.startswith("fastcall-") and n != TRUST_DIR] == []
    assert wheel_env["version"].stdout.strip() == f"msrm-sym {ms.__version__}"
    assert wheel_env["module_version"].stdout.strip() == f"msrm-sym {ms.__version__}"


def test_sdist_holds_the_source_tree_and_no_build_products(wheel_env):
    """The sdist carried the package, generated/ and examples/firmware/ but only the test
    modules setuptools finds by name (no conftest.py, no helpers: its tests could not run),
    neither docs/ (the project URLs point there) nor the benchmarks some tests import. It
    now holds every file of the checkout but .gitignore, and no compiled or cached file."""
    files, source = wheel_env["sdist_files"], wheel_env["source_files"]
    missing = sorted(source - files - {".gitignore"})
    assert missing == [], missing
    for needed in ("tests/conftest.py", "docs/design.md", "benchmarks/closed_loop.py",
                   "Makefile", ".ci/run", "msrm_sym/codegen/stack_usage.json"):
        assert needed in files, needed
    assert not [f for f in files if f.endswith((".so", ".o", ".pyc")) or "__pycache__" in f]


def test_codegen_from_the_installed_wheel_reproduces_the_committed_c(wheel_env):
    """Reproduces a silent difference: the wheel lacked codegen/stack_usage.json, so
    `msrm-sym codegen --out DIR` from an installed package wrote float headers that say the
    code's stack is not measured where the committed headers quote the figures. Every file
    it writes now equals the committed generated/ byte for byte."""
    out = wheel_env["regenerated"]
    written = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert "float/msrm_control.h" in written and "manifest.json" in written
    differ = [rel for rel in written
              if (out / rel).read_bytes() != (ROOT / "generated" / rel).read_bytes()]
    assert differ == [], differ


def test_codegen_refuses_to_write_into_the_installed_package(wheel_env):
    proc = wheel_env["codegen"]
    assert proc.returncode == 2
    assert "--out" in proc.stderr and "installed" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_other_structure_compiles_into_the_user_cache_with_a_message(wheel_env, model1):
    proc = wheel_env["other"]
    assert "msrm_sym: generating" in proc.stderr and "msrm_sym: compiling" in proc.stderr
    assert any((wheel_env["xdg"] / "msrm_sym").glob("lib-*/libmsrm.so"))
    # the fast methods' C extension builds from the wheel's _fastcall.c (runtime/fastext.py)
    assert any((wheel_env["xdg"] / "msrm_sym").glob("fastcall-*/_msrm_fastcall*"))
    np.testing.assert_allclose(json.loads(proc.stdout), model1.mass_matrix(Q[:2]),
                               rtol=1e-12, atol=1e-15)


def test_pil_sources_are_found_in_the_installed_package(wheel_env):
    path = Path(wheel_env["firmware"].stdout.strip())
    assert path.is_relative_to(wheel_env["site"]) and (path / "main.c").is_file()


def test_pil_firmware_builds_from_the_installed_package(wheel_env):
    """`msrm-sym pil` died with FileNotFoundError: site-packages/examples/firmware."""
    if wheel_env["image"] is None:
        from msrm_sym.firmware.toolchain import missing_reason

        pytest.skip(missing_reason())
    elf = Path(wheel_env["image"].stdout.strip().splitlines()[-1])
    assert elf.is_file() and elf.is_relative_to(wheel_env["cache"])


def test_nothing_new_appears_under_site_packages(wheel_env):
    """At run time nothing is written into site-packages (no build/, generated/, caches)."""
    assert wheel_env["after"] == wheel_env["before"], sorted(
        wheel_env["after"] ^ wheel_env["before"])[:20]



def _platform_tags(wheel: Path) -> set[str]:
    """The platform tags of a wheel's file name (a compressed tag set splits on dots)."""
    return set(wheel.name[:-len(".whl")].split("-")[-1].split("."))


@pytest.mark.skipif(sys.platform != "linux" or platform.libc_ver()[0] != "glibc",
                    reason="manylinux tags are for glibc Linux")
def test_the_wheel_is_tagged_manylinux_as_auditwheel_judges_it(wheel_env):
    """The wheel was tagged linux_x86_64, which an index refuses; its tag is now the
    manylinux one, and `auditwheel show` (when installed) finds it consistent with it."""
    tags = _platform_tags(wheel_env["wheel"])
    manylinux = [t for t in tags if re.fullmatch(r"manylinux_\d+_\d+_" + platform.machine(), t)]
    assert len(manylinux) == 1 and not [t for t in tags if t.startswith("linux_")], tags
    show = wheel_env["checks"].get("auditwheel")
    if show is None:
        pytest.skip("auditwheel is not installed (the dev extra); the file name was checked")
    assert show.returncode == 0, show.stdout + show.stderr
    verdict = re.search(r'consistent with the following platform tag:\s*"([^"]+)"', show.stdout)
    assert verdict and verdict.group(1) == manylinux[0], show.stdout
    assert "requires no external shared libraries" in show.stdout


def test_twine_check_passes(wheel_env):
    proc = wheel_env["checks"].get("twine")
    if proc is None:
        pytest.skip("twine is not installed (the dev extra)")
    assert proc.returncode == 0 and "PASSED" in proc.stdout, proc.stdout + proc.stderr


def test_no_two_files_of_the_wheel_are_identical(wheel_env):
    """check-wheel-contents' W002: the simulation C of the two impedance forms of one chart
    shared an identical first part (msrm_simulation_part0.c in two sim-* entries); it is now
    one simpart-* entry both use. Checked by hash here, and by check-wheel-contents when
    installed."""
    copies: dict[str, list[str]] = {}
    with zipfile.ZipFile(wheel_env["wheel"]) as zf:
        for name in zf.namelist():
            data = zf.read(name)
            if data.strip():  # empty files (py.typed, an empty __init__.py) may repeat
                copies.setdefault(hashlib.sha256(data).hexdigest(), []).append(name)
    assert [names for names in copies.values() if len(names) > 1] == []
    shipped = [n for names in copies.values() for n in names]
    assert any(n.startswith("msrm_sym/_prebuilt/simpart-") for n in shipped)  # the parts
    proc = wheel_env["checks"].get("check_wheel_contents")
    if proc is None:
        pytest.skip("check-wheel-contents is not installed (the dev extra)")
    assert proc.returncode == 0 and "W002" not in proc.stdout, proc.stdout + proc.stderr


def _elf_section_names(data: bytes) -> set[str]:
    """Section names of a 64-bit little-endian ELF file, from its section header table."""
    assert data[:4] == b"\x7fELF" and data[4:6] == b"\x02\x01", "not a 64-bit LE ELF file"
    (table,) = struct.unpack_from("<Q", data, 0x28)
    entry_size, count, names_index = struct.unpack_from("<HHH", data, 0x3A)

    def header(i: int) -> tuple:
        return struct.unpack_from("<IIQQQQIIQQ", data, table + i * entry_size)

    names_at = header(names_index)[4]
    out = set()
    for i in range(count):
        start = names_at + header(i)[0]
        out.add(data[start:data.index(b"\0", start)].decode())
    return out


@pytest.mark.skipif(sys.platform != "linux" or struct.calcsize("P") != 8
                    or sys.byteorder != "little", reason="reads 64-bit little-endian ELF")
def test_the_shipped_libraries_are_stripped(wheel_env):
    """The .so files kept their symbol tables (.symtab); the dynamic symbols ctypes looks up
    stay (the runs above loaded them)."""
    with zipfile.ZipFile(wheel_env["wheel"]) as zf:
        libraries = {n: _elf_section_names(zf.read(n)) for n in zf.namelist()
                     if n.endswith(".so")}
    assert len(libraries) > 10
    assert [n for n, sections in libraries.items() if ".symtab" in sections] == []
    assert all(".dynsym" in sections for sections in libraries.values())


def test_the_sdist_build_warns_of_nothing_and_leaves_build_products_out(wheel_env):
    """MANIFEST.in's global-exclude and prune printed a warning for every pattern that
    matched nothing (every clean tree); the build products are now left out without one."""
    lines = [line for line in wheel_env["sdist_log"].splitlines() if "warning" in line.lower()]
    assert lines == []
    assert [rel for rel in STRAYS if rel in wheel_env["sdist_files"]] == []


def test_the_examples_run_from_the_installed_package(wheel_env):
    """examples/lqr.py was in neither the wheel nor an installed sdist; `python -m
    msrm_sym.examples` lists and runs the copy the wheel ships. Without python-control (not
    a dependency) it stops with one line naming the extra."""
    assert "lqr" in wheel_env["examples"].stdout
    assert "LQR at a bent equilibrium" in wheel_env["examples"].stdout
    assert "--duration" in wheel_env["lqr_help"].stdout
    shipped = wheel_env["site"] / "msrm_sym" / "_examples" / "lqr.py"
    assert shipped.read_bytes() == (ROOT / "examples" / "lqr.py").read_bytes()
    lqr = wheel_env["lqr"]
    assert lqr.returncode == 1, lqr.stdout + lqr.stderr
    assert lqr.stderr.strip().splitlines() == [
        "lqr.py needs python-control: pip install msrm_sym[control]"]


def test_montecarlo_runs_without_a_compiler(wheel_env):
    """`msrm-sym montecarlo --runs 16` exited 1 ("no C compiler found") from the wheel: the
    batched library is not shipped. It now runs one plant at a time and says so once."""
    proc = wheel_env["montecarlo"]
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert (wheel_env["work"] / "mc" / "runs.csv").is_file()
