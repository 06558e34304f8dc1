"""The command line's contract: bad input exits 2 with one line on stderr,
before any computing; a failure at run time exits 1 with one line naming the cause; never a
traceback.

A review reproduced 16 of 79 bad calls ending in a Python traceback with exit 1:
``run = 5`` in a TOML file, a pulse without ``start``, ``--set forces=5``, ``--out`` that is a
file or cannot be written, ``--duration 1e7``, ``check-impedance --n-points 1e11`` and a
missing C compiler; ``--set x=null`` and ``--workers 0`` were silently ignored.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import msrm_sym.analysis.impedance.cli as impedance_cli
import msrm_sym.analysis.reproduce as reproduce_module
import msrm_sym.analysis.studies as studies_package
import msrm_sym.cli.simulate as cli_simulate
import msrm_sym.cli.summary as cli_summary
import msrm_sym.codegen.__main__ as codegen_main
from msrm_sym.cli import main
from msrm_sym.cli.contract import (
    TRACEBACK_ENV,
    BadInput,
    RunFailed,
    exit_status,
    output_dir,
    parse_assignments,
)

#: Scenario files the table refers to as {name}.
FILES = {
    "run5.toml": "run = 5\n",
    "runkey.toml": "[run]\nrun = 5\n",
    "nostart.toml": "[[forces]]\nend = 1.0\nforce = [1.0, 0.0, 0.0]\n",
    "forcescalar.toml": "[[forces]]\nstart = 0.1\nend = 1.0\nforce = 5\n",
    "forces5.toml": "forces = 5\n",
    "malformed.toml": "[run\nduration =\n",
    "strduration.toml": '[run]\nduration = "long"\n',
    "seedtext.toml": '[uncertainty]\nseed = "a"\n',
    "section.toml": "[robots]\nmass = 1\n",
    "afile": "not a directory\n",
}


class Computed(BaseException):
    """Raised by the stand-ins of every computing entry point: bad input must be refused
    before any of them is reached (a BaseException, so no handler can turn it into a
    status)."""


@pytest.fixture
def no_computing(monkeypatch):
    """Every entry point that computes raises Computed instead."""
    def refuse(*args, **kwargs):
        raise Computed(args, kwargs)

    for module, name in ((cli_simulate, "simulate"), (reproduce_module, "reproduce"),
                         (studies_package, "montecarlo"), (impedance_cli, "check_impedance"),
                         (codegen_main, "generate"), (cli_summary, "model_summary")):
        monkeypatch.setattr(module, name, refuse)


@pytest.fixture
def files(tmp_path) -> Path:
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    return tmp_path


def run_cli(argv: list[str], capsys) -> tuple[int, str, str]:
    """Exit status, stdout and stderr of ``main(argv)``, whether it returns or exits."""
    try:
        status = main(argv)
    except SystemExit as exc:
        status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    out, err = capsys.readouterr()
    return status, out, err


def assert_one_line(err: str, notes: bool = False) -> str:
    """The one line of ``err``. notes: a run that started computing may first print progress
    notes of the library ("msrm_sym: generating ..."), which are not part of the error."""
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    if notes:
        lines = [line for line in lines if not line.startswith("msrm_sym: ")]
    assert len(lines) == 1, err
    return lines[0]


#: (argv, needle in the one stderr line). {d} is a directory holding FILES.
BAD_INPUT = [
    # the calls the review reproduced
    (["simulate", "--scenario", "{d}/run5.toml"], "[run] must be a table"),
    (["simulate", "--scenario", "{d}/nostart.toml"], "missing key(s) ['start']"),
    (["simulate", "--set", "forces=5"], "forces"),
    (["simulate", "--out", "{d}/afile", "--duration", "0.1"], "not a directory"),
    (["simulate", "--out", "{d}/afile/sub", "--duration", "0.1"], "cannot write"),
    (["simulate", "--out", "/proc/msrm-sym-test/out", "--duration", "0.1"], "cannot write"),
    (["simulate", "--duration", "1e7"], "duration"),
    (["reproduce", "--duration", "1e7", "--out", "{d}/o"], "duration"),
    (["simulate", "--set", "rk4_substeps=20000"], "rk4_substeps"),
    (["check-impedance", "--n-points", "1e11"], "--n-points"),
    (["check-impedance", "--n-points", "100000000000"], "--n-points"),
    (["simulate", "--set", "pu=null"], "null"),
    (["simulate", "--set", "controller=null"], "null"),
    (["montecarlo", "--workers", "0", "--out", "{d}/o"], "--workers"),
    # scenario files
    (["simulate", "--scenario", "{d}/runkey.toml"], "unknown key run.run"),
    (["simulate", "--scenario", "{d}/forcescalar.toml"], "force a list of 3 numbers"),
    (["simulate", "--scenario", "{d}/forces5.toml"], "forces"),
    (["simulate", "--scenario", "{d}/malformed.toml"], "line 1"),
    (["simulate", "--scenario", "{d}/strduration.toml"], "duration"),
    (["simulate", "--scenario", "{d}/seedtext.toml"], "seed"),
    (["simulate", "--scenario", "{d}/section.toml"], "unknown scenario section [robots]"),
    (["simulate", "--scenario", "{d}/missing.toml"], "does not exist"),
    (["simulate", "--scenario", "no-such-scenario"], "unknown scenario"),
    (["reproduce", "--scenario", "{d}/nostart.toml", "--out", "{d}/o"], "start"),
    (["montecarlo", "--scenario", "{d}/run5.toml", "--out", "{d}/o"], "[run]"),
    # --set values: malformed, wrong type, unknown key, out of range
    (["simulate", "--set", "duration={"], "not a TOML value"),
    (["simulate", "--set", "initial_q=[0.1,"], "not a TOML value"),
    (["simulate", "--set", "duration=abc"], "expected a number"),
    (["simulate", "--set", "initial_q=5"], "expected a list"),
    (["simulate", "--set", "initial_q=[1, 2, 3]"], "2n entries"),
    (["simulate", "--set", 'initial_q=[0.1, "a", 0, 0]'], "list of numbers"),
    (["simulate", "--set", "forces=[5]"], "list of tables"),
    (["simulate", "--set", 'forces=[{"end": 1}]'], "missing key(s)"),
    (["simulate", "--set", "seed=1.5"], "expected an integer"),
    (["simulate", "--set", "rk4_substeps=true"], "expected an integer"),
    (["simulate", "--set", "controller=5"], "expected a string"),
    (["simulate", "--set", "controller=lqr"], "controller must be one of"),
    (["simulate", "--set", "pu=2.0"], "pu (uncertainty level)"),
    (["simulate", "--set", "kappa_limit=NaN"], "kappa_limit"),
    (["simulate", "--set", "nonsense"], "KEY=VALUE"),
    (["simulate", "--set", "=5"], "KEY=VALUE"),
    (["simulate", "--set", "frobnicate=5"], "unknown scenario key"),
    (["simulate", "--set", "pu=0.1", "--set", "pu=0.2"], "given twice"),
    (["simulate", "--pu", "0.1", "--set", "pu=0.2"], "repeats an option"),
    (["reproduce", "--set", "pu=0.3", "--out", "{d}/o"], "sets pu itself"),
    (["reproduce", "--set", "controller=sm", "--out", "{d}/o"], "controller"),
    (["montecarlo", "--pu", "0.2", "--set", "pu=0.3", "--out", "{d}/o"], "repeats an option"),
    (["montecarlo", "--set", "pu=1.3", "--out", "{d}/o"], "pu"),
    (["montecarlo", "--set", "seed=3", "--out", "{d}/o"], "seed"),
    # options: unknown, bad types, out of range
    (["simulate", "--animate", "{d}/run.avi"], "must end in one of"),
    (["simulate", "--animate", "{d}"], "must end in one of"),
    (["simulate", "--animate", "{d}/afile/run.gif"], "not a directory"),
    (["simulate", "--bogus"], "unrecognized arguments"),
    (["simulate", "extra"], "unrecognized arguments"),
    (["simulate", "--controller", "lqr"], "invalid choice"),
    (["simulate", "--engine", "turbo"], "invalid choice"),
    (["simulate", "--duration", "-1"], "--duration"),
    (["simulate", "--duration", "0"], "--duration"),
    (["simulate", "--duration", "nan"], "--duration"),
    (["simulate", "--duration", "inf"], "--duration"),
    (["simulate", "--duration", "soon"], "--duration"),
    (["simulate", "--duration", "0.0025"], "whole number of periods"),
    (["simulate", "--pu", "1.5"], "pu"),
    (["simulate", "--pu", "nan"], "--pu"),
    (["reproduce", "--out", "{d}/afile"], "not a directory"),
    (["reproduce", "--duration", "-2", "--out", "{d}/o"], "--duration"),
    (["montecarlo", "--workers", "-1"], "--workers"),
    (["montecarlo", "--workers", "two"], "--workers"),
    (["montecarlo", "--runs", "0"], "--runs"),
    (["montecarlo", "--runs", "1e3"], "--runs"),
    (["montecarlo", "--seed", "-1"], "--seed"),
    (["montecarlo", "--pu", "1.5", "--out", "{d}/o"], "pu"),
    (["montecarlo", "--controller", "lqr"], "invalid choice"),
    (["montecarlo", "--out", "{d}/afile"], "not a directory"),
    (["check-impedance", "--n-points", "2"], "--n-points"),
    (["check-impedance", "--alpha", "1e308"], "--alpha"),
    (["check-impedance", "--alpha", "-1"], "--alpha"),
    (["check-impedance", "--t-end", "nan"], "--t-end"),
    (["check-impedance", "--profile", "table9"], "table9"),
    (["check-impedance", "--set", "k1=abc"], "k1"),
    (["summary", "--n-modules", "0"], "--n-modules"),
    (["summary", "--n-modules", "-3"], "--n-modules"),
    (["summary", "--n-modules", "two"], "--n-modules"),
    (["codegen", "--n-modules", "0", "--out", "{d}/cg"], "--n-modules"),
    (["codegen", "--mass-location", "middle", "--out", "{d}/cg"], "invalid choice"),
    (["codegen", "--out", "{d}/afile"], "not a directory"),
    (["pil", "--out", "{d}/afile"], "not a directory"),
    (["pil", "--out", "{d}/o", "--timeout", "nan"], "--timeout"),
    (["pil", "--out", "{d}/o", "--duration", "0"], "--duration"),
    (["pil", "--out", "{d}/o", "--scenario", "{d}/nostart.toml"], "start"),
    (["pil", "--out", "{d}/o", "--bogus"], "unrecognized arguments"),
    (["pil", "--out", "{d}/o", "--set", "pu=2"], "pu"),
    ([], "required"),
    (["frobnicate"], "invalid choice"),
    (["--bogus"], "required"),
]


@pytest.mark.parametrize("argv, needle", BAD_INPUT)
def test_bad_input_exits_2_with_one_line_before_computing(argv, needle, files, no_computing,
                                                          capsys):
    """Each bad call exits 2 with exactly one line on stderr (no traceback,
    nothing on stdout) and is refused before any simulation, check or generation starts."""
    argv = [a.replace("{d}", str(files)) for a in argv]
    status, out, err = run_cli(argv, capsys)
    line = assert_one_line(err)
    assert status == 2, line
    assert needle in line
    assert out == ""


def test_unwritable_out_is_refused_up_front(tmp_path, no_computing, capsys):
    """An --out the user cannot write into is refused before computing."""
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only directories")
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    status, _, err = run_cli(["simulate", "--out", str(locked / "run")], capsys)
    assert status == 2 and "cannot write" in assert_one_line(err)


def test_missing_compiler_exits_1_with_one_line(tmp_path, monkeypatch, capsys):
    """With no C compiler the model library cannot be built; that is a
    failure at run time (exit 1) reported in one line naming the cause, not a traceback.
    A fresh, empty cache and the per-process caches cleared make a compile necessary."""
    from msrm_sym.runtime.loader import load
    from msrm_sym.simulation.library import simulation_library

    empty = tmp_path / "bin"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path / "cache"))
    load.cache_clear()
    simulation_library.cache_clear()
    try:
        status, _, err = run_cli(["simulate", "--duration", "0.1", "--out",
                                  str(tmp_path / "out")], capsys)
    finally:
        load.cache_clear()
        simulation_library.cache_clear()
    line = assert_one_line(err, notes=True)
    assert status == 1 and "no C compiler" in line


def test_missing_firmware_tools_exit_1_with_one_line(tmp_path, monkeypatch, capsys):
    """Without QEMU or the cross compiler, ``msrm-sym pil`` fails at run time like a missing
    host compiler: exit 1 (it was 2, as if the arguments were bad), one line naming the tool."""
    import msrm_sym.firmware.pil as pil
    from msrm_sym.firmware.toolchain import ToolchainMissing

    def missing(*args, **kwargs):
        raise ToolchainMissing("qemu-system-arm not found; install the Debian package "
                               "qemu-system-arm")

    monkeypatch.setattr(pil, "find_qemu", missing)
    monkeypatch.setattr(pil, "find_arm_toolchain", missing)
    monkeypatch.setattr(pil, "cached_firmware", missing)
    status, _, err = run_cli(["pil", "--duration", "0.01", "--out", str(tmp_path)], capsys)
    line = assert_one_line(err, notes=True)
    assert status == 1 and "qemu-system-arm not found" in line


def test_diverged_run_exits_1_with_one_line(tmp_path, capsys):
    """A run that diverges (the paper's torque-unit adaptation law) is a run-time failure:
    exit 1, one line saying where it diverged."""
    status, _, err = run_cli(["simulate", "--duration", "1.0", "--set", 'adaptation="torque"',
                              "--out", str(tmp_path)], capsys)
    line = assert_one_line(err, notes=True)
    assert status == 1 and "diverged" in line


def test_unexpected_error_is_one_line_unless_traceback_is_asked(monkeypatch, tmp_path,
                                                                capsys):
    """An internal error (a bug) is still one line, exit 1, named as internal; with
    MSRM_SYM_TRACEBACK=1 it propagates with its traceback."""
    def broken(*args, **kwargs):
        raise TypeError("unsupported operand")

    monkeypatch.setattr(cli_simulate, "simulate", broken)
    argv = ["simulate", "--duration", "0.1", "--out", str(tmp_path)]
    status, _, err = run_cli(argv, capsys)
    line = assert_one_line(err)
    assert status == 1 and "internal error (TypeError: unsupported operand)" in line
    monkeypatch.setenv(TRACEBACK_ENV, "1")
    with pytest.raises(TypeError):
        main(argv)


@pytest.mark.parametrize("exc, status", [
    (BadInput("x"), 2), (RunFailed("x"), 1), (ValueError("x"), 2), (MemoryError("x"), 1),
    (FileNotFoundError(2, "No such file or directory", "/x"), 1), (RuntimeError("x"), 1),
    (KeyError("x"), 1), (ImportError("writing a GIF needs pillow"), 1),
    (TimeoutError("no answer to STEP"), 1),
])
def test_exit_status_table(exc, status):
    """One table maps exceptions to statuses: input errors 2, run-time failures 1, and the
    reason is a single line even when the message has several."""
    got, reason = exit_status(exc)
    assert got == status and "\n" not in reason


def test_exit_status_of_a_diverged_run_and_a_missing_compiler():
    from msrm_sym.artifacts.build import CompilerNotFoundError
    from msrm_sym.simulation import SimulationDiverged

    diverged = SimulationDiverged(1.5, np.zeros(40), "phi_2", 3, float("nan"))
    assert exit_status(diverged)[0] == 1 and "\n" not in exit_status(diverged)[1]
    assert exit_status(CompilerNotFoundError("no C compiler found")) == (
        1, "no C compiler found")


def test_set_values_parse_as_json_or_one_bare_word():
    """--set takes JSON values or one bare word (``controller=sm``); malformed JSON is an
    error instead of a string, and null is refused instead of meaning 'not given'."""
    assert parse_assignments(["duration=2.5", "controller=sm", 'profile="table2-invariable"',
                              "initial_q=[0.1, 0, 0, 0]"]) == {
        "duration": 2.5, "controller": "sm", "profile": "table2-invariable",
        "initial_q": [0.1, 0, 0, 0]}
    for bad in ("duration={", "x=null", "initial_q=[1,", "controller=s m"):
        with pytest.raises(BadInput):
            parse_assignments([bad])


def test_output_dir_is_created_and_checked(tmp_path):
    made = output_dir(tmp_path / "a" / "b")
    assert made.is_dir() and list(made.iterdir()) == []  # the write probe leaves nothing
    (tmp_path / "f").write_text("")
    with pytest.raises(BadInput, match="not a directory"):
        output_dir(tmp_path / "f")


def test_every_option_of_every_subcommand_has_a_help_text_and_shows_its_default():
    """Options without a help text (codegen --n-modules, montecarlo --pu --seed --backend,
    ...) showed bare names in --help; montecarlo --seed, --runs, --scenario and --out did
    not say their defaults. Every option now has a text, and every one that is neither a
    flag nor required shows its default in --help (its own words, or "(default: X)")."""
    import argparse

    from msrm_sym.cli import build_parser

    parser = build_parser()
    missing, silent = [], []
    for name, sub in parser.subcommands.items():
        formatter = sub._get_formatter()
        shown = sub.format_help()  # every text formats (a stray % would raise here)
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            where = f"{name} {'/'.join(action.option_strings) or action.dest}"
            if not action.help:
                missing.append(where)
                continue
            flag = action.nargs == 0
            if action.option_strings and not flag and not action.required:
                text = formatter._expand_help(action)
                if "default" not in text:
                    silent.append(where)
        assert name in shown
    assert missing == [] and silent == []
    montecarlo = parser.subcommands["montecarlo"].format_help()
    for shown in ("(default: 1000)", "(default: out/montecarlo)", "(default: paper)",
                  "default: the scenario's uncertainty.level"):
        assert shown in " ".join(montecarlo.split())


def test_an_interrupted_study_says_where_its_runs_are_and_how_to_resume(monkeypatch, capsys,
                                                                         tmp_path):
    """Ctrl-C ended a study with "interrupted" alone; now the line says how many finished
    runs are saved in --out and that the same command resumes them (status 130); or that
    none had finished. (tests/test_studies_cli.py interrupts a real study.)"""
    from msrm_sym.analysis.studies.store import ProgressFile

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(studies_package, "montecarlo", interrupted)
    out = tmp_path / "mc"
    assert main(["montecarlo", "--runs", "4", "--out", str(out)]) == 130
    err = capsys.readouterr().err.strip()
    assert err == f"msrm-sym montecarlo: interrupted (no run had finished; nothing is saved " \
        f"in {out})"
    out.mkdir(exist_ok=True)  # made by the first call's --out check
    saved = ProgressFile(out / ".progress.jsonl", "a study")
    saved.append([((0, k, "sm"), {"IAE": 1.0}) for k in range(3)])
    saved.close()
    assert main(["montecarlo", "--runs", "4", "--no-resume", "--out", str(out)]) == 130
    err = capsys.readouterr().err.strip()
    assert f"(3 finished runs are saved in {out}; the same command resumes them, without " \
        "--no-resume)" in err and "\n" not in err


def test_progress_of_another_study_is_named_before_it_is_dropped(tmp_path, capsys):
    """A progress file of another study was silently started afresh; now a line says how
    many runs of another study it held."""
    from msrm_sym.analysis.studies.store import ProgressFile

    path = tmp_path / ".progress.jsonl"
    first = ProgressFile(path, "study-a")
    first.append([(("absm", 0), {"IAE": 1.0}), (("absm", 1), {"IAE": 2.0})])
    first.close()
    capsys.readouterr()
    second = ProgressFile(path, "study-b")
    second.close()
    assert "held 2 runs of another study" in capsys.readouterr().err
    again = ProgressFile(path, "study-b")  # its own progress: nothing said
    again.close()
    assert capsys.readouterr().err == ""
