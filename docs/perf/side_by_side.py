"""Side by side: cold synthetic landings (``mjland bench``'s own child), an old tree against a new one.

Usage: ``python docs/perf/side_by_side.py N OLD_TREE [NEW_TREE]`` (e.g. after
``git worktree add /tmp/perf_base <commit>``); each landing runs in a fresh process with
``PYTHONPATH=<tree>`` from /tmp (so the tree, not the checkout, is imported), old and new
alternating with the order swapped every round, N rounds of the at-sea target condition and
of the default landing; prints the median real-time factor (sim s per wall s) of each.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys

from mjland.bench.landing import _CHILD, _at_sea_bench


def cold_rtf(tree: str, overrides: dict) -> float:
    """One synthetic landing, no recording, in a fresh process importing ``tree``'s mjland."""
    check = f"import mjland\nassert mjland.__file__.startswith({tree!r}), mjland.__file__\n"
    out = f"/tmp/side_by_side_{os.getpid()}"
    env = dict(os.environ, PYTHONPATH=tree, MUJOCO_GL="egl")
    proc = subprocess.run(
        [sys.executable, "-c", check + _CHILD, "synthetic", "0", out, json.dumps(overrides)],
        capture_output=True, text=True, env=env, cwd="/tmp",
    )
    subprocess.run(["rm", "-rf", out], check=True)
    if proc.returncode:
        sys.exit(proc.stderr[-2000:])
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    return r["sim_time_s"] / r["wall_time_s"]


def main(argv: list[str]) -> None:
    n = int(argv[1]) if len(argv) > 1 else 7
    old = argv[2] if len(argv) > 2 else "/tmp/perf_base"
    trees = {"old": old, "new": argv[3] if len(argv) > 3 else os.getcwd()}
    cases = {"at_sea": _at_sea_bench(), "default": {}}
    res: dict[tuple[str, str], list[float]] = {(t, c): [] for t in trees for c in cases}
    for i in range(n):
        for case, overrides in cases.items():
            order = list(trees.items()) if i % 2 == 0 else list(reversed(trees.items()))
            for name, tree in order:
                res[(name, case)].append(cold_rtf(tree, overrides))
    for (name, case), v in res.items():
        print(f"{case:8s} {name:4s} median rtf {statistics.median(v):.1f} "
              f"(min {min(v):.1f} max {max(v):.1f}, n={len(v)})")


if __name__ == "__main__":
    main(sys.argv)
