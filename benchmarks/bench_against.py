"""Today's code against an earlier commit, side by side: ``python benchmarks/bench_against.py REV``.

Both trees run the same public calls (``ms.simulate("paper")``, a small ``ms.montecarlo``) in
child processes that alternate round by round, each with its own artifact cache (built in a
warm-up round that is not timed), so load on the shared machine hits both alike. Reported:
per call the CPU-time minimum and the wall median of each tree, and their ratio (earlier /
today: above 1 means today is faster). The earlier tree is extracted with ``git archive``
into a temporary directory; without the history the script says so and exits 2.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

#: The child: time each call ``rounds`` times in this process, print JSON.
CHILD = r"""
import json, resource, sys, time
import msrm_sym as ms

def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime

calls = {
    "simulate paper (fused, 10 s)": lambda: ms.simulate("paper", controller="absm"),
    "montecarlo 16 runs x 3 controllers (1 worker)": lambda: ms.montecarlo(
        runs=16, pu=0.25, duration=2.0, workers=1, progress=False, seed=1),
}
rounds = int(sys.argv[1])
out = {}
for name, call in calls.items():
    call()  # warm: libraries loaded (built in the warm-up process), handles made
    cpus, walls = [], []
    for _ in range(rounds):
        c0, w0 = cpu(), time.perf_counter()
        call()
        cpus.append(cpu() - c0)
        walls.append(time.perf_counter() - w0)
    out[name] = {"cpu": cpus, "wall": walls}
print("RESULT " + json.dumps(out))
"""


def _extract(rev: str, into: Path) -> Path:
    data = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", rev],
                          capture_output=True, check=False)
    if data.returncode != 0:
        sys.exit(f"bench_against: cannot extract {rev}: {data.stderr.decode().strip()}")
    tree = into / "tree"
    tree.mkdir()
    with tarfile.open(fileobj=__import__("io").BytesIO(data.stdout)) as tar:
        tar.extractall(tree, filter="data")
    return tree


def _run(tree: Path, cache: Path, rounds: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree), "MSRM_SYM_CACHE": str(cache)}
    proc = subprocess.run([sys.executable, "-c", CHILD, str(rounds)], env=env, cwd=tree,
                          capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        sys.exit(f"bench_against: the run in {tree} failed:\n{proc.stderr[-3000:]}")
    line = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")][-1]
    return json.loads(line[len("RESULT "):])


def main(argv: list[str] | None = None) -> int:
    """Time both trees, alternating, and print the table.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default: sys.argv[1:]).

    Returns
    -------
    int
        0.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the earlier commit (e.g. 7ae7359)")
    parser.add_argument("--alternations", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=3, help="timed calls per child")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="msrm-against-") as tmp:
        tmp = Path(tmp)
        trees = {args.rev: _extract(args.rev, tmp), "today": ROOT}
        caches = {label: tmp / f"cache-{i}" for i, label in enumerate(trees)}
        for label, tree in trees.items():  # warm-up: builds each tree's artifacts
            _run(tree, caches[label], 1)
        samples: dict = {label: {} for label in trees}
        for _ in range(args.alternations):
            for label, tree in trees.items():
                for name, s in _run(tree, caches[label], args.rounds).items():
                    got = samples[label].setdefault(name, {"cpu": [], "wall": []})
                    got["cpu"] += s["cpu"]
                    got["wall"] += s["wall"]
    cpu_model = next((line.split(":", 1)[1].strip() for line in
                      Path("/proc/cpuinfo").read_text().splitlines()
                      if line.startswith("model name")), "unknown CPU")
    print(f"# {args.rev} against today, {args.alternations} alternations x {args.rounds} "
          f"rounds, {cpu_model}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    print("| call | earlier CPU min [ms] | today CPU min [ms] | ratio (CPU min) | "
          "earlier wall median [ms] | today wall median [ms] |")
    print("|---|---|---|---|---|---|")
    for name in samples["today"]:
        old, new = samples[args.rev][name], samples["today"][name]
        print(f"| {name} | {1e3 * min(old['cpu']):.1f} | {1e3 * min(new['cpu']):.1f} | "
              f"{min(old['cpu']) / min(new['cpu']):.3f} | "
              f"{1e3 * np.median(old['wall']):.1f} | {1e3 * np.median(new['wall']):.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
