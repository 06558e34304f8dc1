"""A long one-time build (more modules) says so before it starts, with an
estimate of how long it takes, instead of running silently for minutes."""

from __future__ import annotations

import pytest

from msrm_sym.artifacts import generated
from msrm_sym.runtime import loader
from msrm_sym.symbolic.model_functions import Structure


class _Stop(Exception):
    pass


@pytest.mark.parametrize(("n_modules", "expected"), [(3, "about 14 s"), (7, "about 19 min")])
def test_the_build_of_another_structure_announces_its_duration_first(
        n_modules, expected, tmp_path, monkeypatch, capsys):
    """The message comes before any generation work (generate is stopped at its start)."""
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path))

    def stop(*_args, **_kwargs):
        raise _Stop

    monkeypatch.setattr(generated, "generate", stop)
    with pytest.raises(_Stop):
        loader.generated_dir_for(Structure(n_modules=n_modules))
    err = capsys.readouterr().err
    assert f"'n_modules': {n_modules}" in err and expected in err and "one-time" in err


def test_the_estimate_grows_with_the_number_of_modules():
    """Measured values up to 5 modules, then 3x per module: never smaller for more modules."""
    def seconds(n):
        text = generated.build_time_estimate(n).split()[1:3]
        return float(text[0]) * (60 if text[1] == "min" else 1)

    values = [seconds(n) for n in range(1, 9)]
    assert values == sorted(values) and values[-1] > 30 * 60


@pytest.mark.parametrize("command", ["summary", "codegen"])
def test_cli_derivations_for_more_modules_announce_their_duration(command, monkeypatch, capsys,
                                                                   tmp_path):
    """``msrm-sym summary --n-modules 8`` / ``codegen --n-modules 8`` ran for minutes with no
    word; now the first line says it is one-time and how long (the work itself is stopped)."""
    from msrm_sym import cli
    from msrm_sym.cli import codegen, summary

    monkeypatch.setattr(summary, "model_summary",
                        lambda *_a, **_k: (_ for _ in ()).throw(_Stop))
    monkeypatch.setattr(codegen, "codegen_main", lambda *_a, **_k: (_ for _ in ()).throw(_Stop))
    argv = [command, "--n-modules", "8"] + (["--out", str(tmp_path)] if command == "codegen"
                                              else [])
    args = cli.build_parser().parse_args(argv)
    with pytest.raises(_Stop):
        args.func(args)
    err = capsys.readouterr().err
    assert "8 modules" in err and "one-time" in err and "min" in err


def test_a_stale_checkout_is_an_error_that_names_make_codegen(monkeypatch):
    """The runtime only loads: a checkout whose generated/ no longer matches its sources used
    to warn and regenerate into the cache on every load; now it is StaleGeneratedError naming
    ``make codegen``, and regenerating is asked for explicitly (allow_regenerate=True or
    $MSRM_SYM_ALLOW_REGENERATE=1), with the warning."""
    from pathlib import Path

    from msrm_sym._paths import is_installed
    from msrm_sym.runtime import StaleGeneratedError, loader
    from msrm_sym.symbolic.model_functions import Structure

    if is_installed():
        pytest.skip("an installed package is never a stale checkout")
    monkeypatch.setattr(loader, "source_hash", lambda structure: "0" * 64)
    monkeypatch.delenv(loader.ALLOW_REGENERATE_ENV, raising=False)
    built = []
    monkeypatch.setattr(loader, "generated_copy",
                        lambda structure: built.append(structure) or Path("/cached"))
    with pytest.raises(StaleGeneratedError, match="make codegen.*allow_regenerate=True"):
        loader.generated_dir_for(Structure())
    assert built == []  # refused before generating anything
    with pytest.warns(UserWarning, match="freshly generated copy"):
        assert loader.generated_dir_for(Structure(), allow_regenerate=True) == Path("/cached")
    monkeypatch.setenv(loader.ALLOW_REGENERATE_ENV, "1")
    with pytest.warns(UserWarning, match="freshly generated copy"):
        assert loader.generated_dir_for(Structure()) == Path("/cached")
