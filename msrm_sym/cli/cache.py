"""``msrm-sym cache info|clear``: what the artifact cache holds, and emptying it."""

from __future__ import annotations

import argparse

from ..artifacts.cache import ENTRY_KINDS, cache_dir, cache_entries, clear_cache
from .contract import BadInput


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the action (info, clear) and --kind to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("action", choices=("info", "clear"),
                   help="info: entries and sizes per kind and structure; clear: remove them "
                   "(rebuilt on their next use)")
    p.add_argument("--kind", action="append", metavar="KIND",
                   help=f"only entries of this kind ({', '.join(ENTRY_KINDS)}, partial); "
                   "repeatable; default all")


def _mb(n: int) -> str:
    return f"{n / 1e6:.1f} MB"


def run(args: argparse.Namespace) -> int:
    """Print the inventory, or clear and print what was freed.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments: ``action`` and ``kind``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    BadInput
        A --kind that is not an entry kind nor ``partial``.
    """
    kinds = None if not args.kind else set(args.kind)
    known = {*ENTRY_KINDS, "partial"}
    if kinds and not kinds <= known:
        raise BadInput(f"--kind {sorted(kinds - known)[0]!r} is not one of {sorted(known)}")
    root = cache_dir()
    if args.action == "clear":
        removed, freed = clear_cache(kinds)
        print(f"removed {removed} entries ({_mb(freed)}) from {root}")
        return 0
    entries = [e for e in cache_entries() if kinds is None or e["kind"] in kinds]
    print(f"{root}: {len(entries)} entries, {_mb(sum(e['bytes'] for e in entries))}")
    by_kind: dict[str, list[dict]] = {}
    for e in entries:
        by_kind.setdefault(e["kind"], []).append(e)
    for kind, items in sorted(by_kind.items()):
        what = ENTRY_KINDS.get(kind, "interrupted builds" if kind == "partial" else "other")
        print(f"  {kind:<14} {len(items):>5} entries {_mb(sum(e['bytes'] for e in items)):>10}"
              f"  {what}")
    structures = sorted({tuple(sorted(e["structure"].items())) for e in entries
                         if isinstance(e["structure"], dict)})
    for s in structures:
        print("  structure " + ", ".join(f"{k}={v}" for k, v in s))
    return 0
