"""The 64 KiB budget: the packed size of a real release build, part by part, and (with
`detail`) where the bytes go, function by function and item by item (sandbox/release/profile.py).

`measure_release` runs `sandbox release` into a temporary folder (the same data, compiler,
strip and packer), so the figure is the size the intro will have, not an estimate. The
player's code comes from the tool cache after the first build (sandbox/release/compile.py), so
a measurement after a save compiles only the data. The panel runs it in a child process
(`python -m sandbox.release.budget PROJECT --preset F`): the build loads the project on a GL
context of its own, and moderngl holds the GIL through GL calls, so on a thread of the live
window it would starve (or stall) the frame loop.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import signal
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from sandbox.core.errors import SandboxError
from sandbox.release.sizes import SizeTable


def measure_release(
    project: str | Path | None,
    preset: str | Path | None = None,
    sets: Sequence[str] = (),
    progress: Callable[[str], None] = lambda line: None,
    detail: bool = False,
    target: str = "linux",
) -> SizeTable:
    """Build the release of `project` for `target` in a temporary folder and return its size
    table (with the size profile when `detail`)."""
    from sandbox.release.build import build_release

    with tempfile.TemporaryDirectory(prefix="intro-budget-") as folder:
        return build_release(
            Path(folder), project, preset, sets, progress=progress, detail=detail, target=target
        )


PR_SET_PDEATHSIG = 1


def _end_with_parent() -> None:
    """End when the process that started this one ends (the live window closed): a build takes
    tens of seconds, and one left running would only burn CPU."""
    parent = os.getppid()
    ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:  # it ended before the line above
        sys.exit(1)


def main(argv: Sequence[str] | None = None) -> int:
    """The child-process face: the size table with its profile as JSON on stdout, or
    {"error": ...}."""
    from sandbox.release.inputs import ProjectRefused

    _end_with_parent()
    parser = argparse.ArgumentParser(prog="python -m sandbox.release.budget")
    parser.add_argument("project")
    parser.add_argument("--preset")
    args = parser.parse_args(argv)
    try:
        table = measure_release(args.project, args.preset, detail=True)
    except ProjectRefused as refused:
        first = refused.problems[0]
        print(json.dumps({"error": f"{refused}: first: {first}"}))
        return 1
    except SandboxError as exc:
        print(json.dumps({"error": str(exc)}))
        return 1
    print(json.dumps(table.to_json()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
