"""The stub leaves the descriptors its caller gave it alone (issue 29): the unnamed-file
fallback once reopened its file through a fixed descriptor number (9), dup2'ing over and then
closing whatever the caller had passed there, so the intro started without it."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from tests.unit.test_packer import build_program, packed_program
from tests.unit.test_stub_safety import refuse_memfd

# Reads what arrives on each inherited descriptor 5..12 (a line each) and prints it.
READER = r"""
#include <stdio.h>
#include <unistd.h>
int main(void) {
    for (int fd = 5; fd <= 12; fd++) {
        char text[32] = {0};
        long n = read(fd, text, sizeof text - 1);
        printf("%d=%s\n", fd, n > 0 ? text : "closed");
    }
    return 0;
}
"""
PASSED = (5, 9, 12)


@pytest.fixture(scope="module")
def reader(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("stub-fds")
    return packed_program(folder, build_program(folder, READER))


def _run_with_descriptors(intro: Path, env: dict[str, str], memfd: bool) -> str:
    """The intro run with a pipe's read end at each of PASSED (a marker waiting in each)."""
    ends = {}
    for fd in PASSED:
        read_end, write_end = os.pipe()
        os.write(write_end, f"mine{fd}".encode())
        os.close(write_end)
        ends[fd] = read_end

    def in_child() -> None:
        for fd, read_end in ends.items():
            os.dup2(read_end, fd)
        if not memfd:
            refuse_memfd()

    try:
        result = subprocess.run(
            [str(intro)], capture_output=True, text=True, env=env, preexec_fn=in_child,
            pass_fds=PASSED, timeout=60,
        )  # fmt: skip
    finally:
        for read_end in ends.values():
            os.close(read_end)
    assert result.returncode == 0, result.stderr
    return result.stdout


@pytest.mark.parametrize("memfd", [True, False], ids=["from memory", "from an unnamed file"])
def test_the_caller_s_descriptors_reach_the_intro(reader, tmp_path, memfd):
    runtime = tmp_path / "runtime"
    runtime.mkdir(mode=0o700)
    out = _run_with_descriptors(reader, {**os.environ, "XDG_RUNTIME_DIR": str(runtime)}, memfd)
    lines = dict(line.split("=", 1) for line in out.splitlines())
    assert {fd: lines[str(fd)] for fd in PASSED} == {fd: f"mine{fd}" for fd in PASSED}
    assert all(lines[str(fd)] == "closed" for fd in range(5, 13) if fd not in PASSED)
    assert list(runtime.iterdir()) == []
