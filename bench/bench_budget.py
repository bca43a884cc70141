"""The panel's budget meter: CPU seconds of its child process (`python -m sandbox.release.budget`,
everything it runs included: gcc, strip, the packer) for the first measurement and for each
one after a save (a tuned value changed), this checkout against another one run in turns.

    python bench/bench_budget.py [--saves 3] [--against DIR]

`--against DIR` is another checkout of the sandbox (e.g. `git worktree add /tmp/base REV`): its
own code measures the same project, so the two are compared on the same machine at the same
time. This checkout's player code comes from a tool cache that starts empty for the run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from sandbox.core.project import new_project

HERE = Path(__file__).resolve().parents[1]


def child_cpu(source: Path, project: Path, preset: Path, cache: Path) -> float:
    """User + system seconds of one budget measurement by the checkout at `source`."""
    env = {**os.environ, "PYTHONPATH": str(source), "SANDBOX_CACHE": str(cache)}
    command = [sys.executable, "-P", "-m", "sandbox.release.budget", str(project)]
    process = subprocess.Popen(
        [*command, "--preset", str(preset)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _, status, usage = os.wait4(process.pid, 0)
    if status:
        raise RuntimeError(f"the budget child of {source} failed ({status})")
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--saves", type=int, default=3)
    parser.add_argument("--against", type=Path, help="another checkout to measure in turns")
    args = parser.parse_args()
    sources = [("this checkout", HERE)]
    if args.against:
        sources.append((f"{args.against}", args.against))
    with tempfile.TemporaryDirectory(prefix="bench-budget-") as temp:
        project = new_project(Path(temp) / "intro").root
        default = (project / "presets" / "default.toml").read_text()
        cache = Path(temp) / "cache"
        first: dict[str, float] = {}
        saves: dict[str, list[float]] = {name: [] for name, _ in sources}
        for i in range(args.saves + 1):
            preset = Path(temp) / f"values{i}.toml"  # a save: one tuned value changed
            preset.write_text(default.replace("fraction = 0.3", f"fraction = 0.3{i + 1}", 1))
            for name, source in sources:
                seconds = child_cpu(source, project, preset, cache)
                if i == 0:
                    first[name] = seconds
                else:
                    saves[name].append(seconds)
    print(f"Budget meter, CPU seconds of its child (median of {args.saves} saves):\n")
    print("| code | first measurement | per save after |\n|---|---:|---:|")
    for name, _ in sources:
        print(f"| {name} | {first[name]:.1f} | {statistics.median(saves[name]):.1f} |")


if __name__ == "__main__":
    main()
