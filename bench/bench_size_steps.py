"""The size of the bundled intro's release at each of a series of commits: what each step
saved, the same project built by the same compiler on the same machine.

    python bench/bench_size_steps.py REV [REV...]        e.g. $(git rev-list --reverse A^..B)

Each commit is checked out into a temporary worktree and released by its own code
(`python -m sandbox release`), with a tool cache of the run's own.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
TOTAL = re.compile(r"^total \(intro\)\s+([\d,]+)", re.MULTILINE)


def git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(HERE), *args], capture_output=True, text=True,
                          check=True).stdout.strip()  # fmt: skip


def release_size(tree: Path, out: Path, cache: Path) -> int:
    """DIR/intro's size as the commit checked out at `tree` builds it."""
    env = {**os.environ, "PYTHONPATH": str(tree), "SANDBOX_CACHE": str(cache)}
    command = [sys.executable, "-P", "-m", "sandbox", "release", str(tree), "--out", str(out)]
    result = subprocess.run(command, capture_output=True, text=True, env=env, cwd=tree)
    match = TOTAL.search(result.stdout)
    if match is None:
        raise RuntimeError(f"no size table from {tree}:\n{result.stderr[-2000:]}")
    return int(match.group(1).replace(",", ""))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("revs", nargs="+")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-steps-") as temp:
        for i, rev in enumerate(args.revs):
            tree = Path(temp) / f"tree{i}"
            git("worktree", "add", "--detach", str(tree), rev)
            try:
                size = release_size(tree, Path(temp) / f"out{i}", Path(temp) / "cache")
            finally:
                git("worktree", "remove", "--force", str(tree))
            subject = git("log", "-1", "--format=%s", rev)
            rows.append((git("rev-parse", "--short", rev), subject, size))
            print(f"{rows[-1][0]} {size:,} {subject[:70]}", file=sys.stderr, flush=True)
    print("| commit | step | DIR/intro bytes | change |\n|---|---|---:|---:|")
    previous = None
    for short, subject, size in rows:
        change = "" if previous is None else f"{size - previous:+,}"
        step = subject.split(":")[0] if ":" in subject[:40] else subject[:60]
        print(f"| {short} | {step} | {size:,} | {change} |")
        previous = size


if __name__ == "__main__":
    main()
