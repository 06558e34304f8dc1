"""``msrm-sym check-impedance``: output, exit status, bad arguments."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from msrm_sym.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(argv: list[str]) -> int:
    """Exit status of ``main(argv)``, whether it returns it or argparse exits."""
    try:
        return int(main(argv))
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)


def test_json_for_table2_over_20_s_fails_with_status_1(capsys):
    status = run(["check-impedance", "--profile", "table2-variable", "--alpha", "1",
                  "--t-end", "20", "--json"])  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert status == 1
    assert out["holds"] is False and out["alpha_range"] is None
    assert out["alpha"] == 1.0 and out["alpha_rule"] == "given"
    names = [c["name"] for c in out["conditions"]]
    assert names == ["cond1", "cond2"]
    cond1, cond2 = out["conditions"]
    assert cond1["violations"] == [] and abs(cond1["max_lhs"]) < 1e-9
    assert cond2["violations"][0][0] == pytest.approx(10.99, abs=0.01)
    assert all(set(c) >= {"name", "max_lhs", "violations"} for c in out["conditions"])


def test_table_over_10_s_holds_with_status_0(capsys):
    status = run(["check-impedance", "--t-end", "10"])
    text = capsys.readouterr().out
    assert status == 0
    assert "table2-variable" in text and "verdict: holds" in text
    assert "[0.856794, 2.91785]" in text


def test_json_alpha_range_and_rule_without_alpha(capsys):
    assert run(["check-impedance", "--profile", "table2-invariable", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["alpha_rule"] == "eq34" and out["alpha"] == pytest.approx(4 / 3)
    assert out["alpha_range"][0] == 0.0 and out["alpha_range"][1] == pytest.approx(4 / 3)


def test_repair_prints_a_passing_profile(capsys):
    status = run(["check-impedance", "--t-end", "20", "--repair", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert status == 1  # the status reports the original profile
    repair = out["repair"]
    assert repair["needed"] is True and repair["check"]["holds"] is True
    assert 0 < repair["profile"]["parameters"]["k1"] < 20
    assert run(["check-impedance", "--t-end", "20", "--repair"]) == 1
    text = capsys.readouterr().out
    assert "Repaired profile:" in text and "verdict: holds" in text


def test_parameter_changes_and_derived_form(capsys):
    assert run(["check-impedance", "--set", "k1=5", "--t-end", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["profile"]["parameters"]["k1"] == 5.0
    assert run(["check-impedance", "--form", "derived", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["form"] == "derived"
    assert run(["check-impedance", "--profile", "parametric", "--set", "m0=1",
                "--set", "c0=3", "--set", "k0=2"]) == 0  # fmt: skip
    capsys.readouterr()
    assert run(["check-impedance", "--profile", "constant", "--set", "c0=25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["alpha"] == pytest.approx(25 / 15) and out["profile"]["parameters"]["k0"] == 30


def test_help(capsys):
    assert run(["check-impedance", "--help"]) == 0
    text = capsys.readouterr().out
    for option in ("--profile", "--alpha", "--t-end", "--json", "--repair", "--form"):
        assert option in text


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--profile", "table9"], "table9"),
        (["--t-end", "0"], "t-end"),
        (["--t-end", "-2"], "t-end"),
        (["--t-end", "soon"], "t-end"),
        (["--alpha", "0"], "alpha"),
        (["--n-points", "0"], "n-points"),
        (["--set", "q=1"], "NAME=VALUE"),
        (["--set", "k1=40"], "K_d must stay positive"),
        (["--form", "exact"], "form"),
        (["--bogus"], "bogus"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(capsys, argv, match):
    assert run(["check-impedance", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1


def test_unknown_profile_lists_the_valid_choices(capsys):
    assert run(["check-impedance", "--profile", "nope"]) == 2
    err = capsys.readouterr().err
    for name in ("table2-variable", "table2-invariable", "constant", "parametric"):
        assert name in err


def test_module_entry_point_in_a_subprocess():
    proc = subprocess.run(
        [sys.executable, "-m", "msrm_sym.cli", "check-impedance", "--profile",
         "table2-variable", "--alpha", "1", "--t-end", "20", "--json"],
        capture_output=True, text=True, cwd=ROOT, timeout=120, check=False,
    )  # fmt: skip
    assert proc.returncode == 1, proc.stderr
    out = json.loads(proc.stdout)
    assert out["holds"] is False and len(out["conditions"][1]["violations"]) == 2


def test_a_horizon_beyond_the_grid_cap_is_refused_not_sampled_coarsely(capsys):
    """Reproduces: ``--t-end 1e300`` capped the grid at MAX_N_POINTS samples 5e293 s apart,
    spent ~99 s on them and answered from aliases of a profile whose period is 4 s."""
    assert run(["check-impedance", "--t-end", "1e300"]) == 2
    err = capsys.readouterr().err
    assert "t_end" in err and "MAX_N_POINTS" in err and "n_points" in err
