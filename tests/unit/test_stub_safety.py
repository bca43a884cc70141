"""The packed intro's stub, tried as a hostile local user and a hostile machine would: every
path the old dropper used (`/tmp/I<pid>`) planted with a symlink and with a file of our own,
/tmp full (a 64 KiB tmpfs) and mounted noexec (in a mount namespace of the test's own), no
`xzcat` (nor anything else) on the PATH, a file-size limit, memory files refused (a seccomp
filter making memfd_create fail as on a kernel without it), and the intro killed while it runs.
Every path the stub can take is taken: from memory; from an unnamed file in $XDG_RUNTIME_DIR or
/tmp; a clear message and status 126 when it cannot run; and nothing left behind either way."""

from __future__ import annotations

import ctypes
import os
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.unit.test_packer import build_program, packed_program

# Prints where it runs from, then waits for a line on stdin (so a test can kill it mid-run).
WAITER = r"""
#include <stdio.h>
#include <string.h>
#include <unistd.h>
int main(int argc, char **argv) {
    char exe[256] = {0};
    readlink("/proc/self/exe", exe, sizeof exe - 1);
    printf("exe=%s\n", exe);
    fflush(stdout);
    if (argc > 1 && !strcmp(argv[1], "wait")) pause();
    return 0;
}
"""
MEMFD_CREATE = 319  # x86-64
ENOSYS, EINVAL = 38, 22


@pytest.fixture(scope="module")
def intro(tmp_path_factory) -> Path:
    """A packed program (the stub behaves the same whatever it unpacks)."""
    folder = tmp_path_factory.mktemp("stub")
    return packed_program(folder, build_program(folder, WAITER))


class _Filter(ctypes.Structure):
    _fields_ = [("code", ctypes.c_ushort), ("jt", ctypes.c_ubyte), ("jf", ctypes.c_ubyte),
                ("k", ctypes.c_uint)]  # fmt: skip


class _Program(ctypes.Structure):
    _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.POINTER(_Filter))]


RET_ERRNO, RET_ALLOW = 0x00050000, 0x7FFF0000
MFD_EXEC = 0x10


def install_seccomp(rules: list[tuple[int, int, int, int]]) -> None:
    """In the child before exec: a seccomp filter of classic BPF `rules` (code, jt, jf, k)."""
    libc = ctypes.CDLL(None, use_errno=True)
    pr_set_no_new_privs, pr_set_seccomp, seccomp_mode_filter = 38, 22, 2
    program = _Program(len(rules), (_Filter * len(rules))(*(_Filter(*r) for r in rules)))
    if libc.prctl(pr_set_no_new_privs, 1, 0, 0, 0) or libc.prctl(
        pr_set_seccomp, seccomp_mode_filter, ctypes.byref(program), 0, 0
    ):
        raise OSError(ctypes.get_errno(), "seccomp filter refused")


def refuse_memfd() -> None:
    """In the child before exec: memfd_create fails with ENOSYS, as on a kernel without it."""
    install_seccomp([
        (0x20, 0, 0, 0),  # load the system call number
        (0x15, 0, 1, MEMFD_CREATE),  # memfd_create?
        (0x06, 0, 0, RET_ERRNO | ENOSYS),  # then fail with ENOSYS
        (0x06, 0, 0, RET_ALLOW),  # everything else runs
    ])  # fmt: skip


def refuse_mfd_exec() -> None:
    """In the child before exec: memfd_create with MFD_EXEC fails with EINVAL, as on a kernel
    older than that flag (6.3); without it, it works."""
    install_seccomp([
        (0x20, 0, 0, 0),  # load the system call number
        (0x15, 0, 3, MEMFD_CREATE),  # memfd_create?
        (0x20, 0, 0, 24),  # load its flags (the second argument's low half)
        (0x45, 0, 1, MFD_EXEC),  # MFD_EXEC set?
        (0x06, 0, 0, RET_ERRNO | EINVAL),  # then fail with EINVAL
        (0x06, 0, 0, RET_ALLOW),
    ])  # fmt: skip


def run(intro: Path, *args: str, env=None, preexec=None, timeout: float = 60):
    return subprocess.run(
        [str(intro), *args],
        capture_output=True,
        text=True,
        env=env if env is not None else os.environ.copy(),
        preexec_fn=preexec,
        timeout=timeout,
    )


def listing(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


def in_mount_namespace(script: str, intro: Path, env: dict[str, str] | None = None):
    """`script` run by sh in a mount namespace of its own (so it can mount over /tmp); INTRO in
    it is the intro as an open file (/proc/self/fd/N: reachable whatever is mounted over /tmp)."""
    if shutil.which("unshare") is None:
        pytest.skip("needs unshare (util-linux) for a private mount namespace")
    probe = subprocess.run(["unshare", "--mount", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip(f"no private mount namespace here: {probe.stderr.decode().strip()}")
    with open(intro, "rb") as handle:
        script = script.replace("INTRO", f"/proc/self/fd/{handle.fileno()}")
        return subprocess.run(
            ["unshare", "--mount", "--propagation", "private", "sh", "-c", script],
            capture_output=True,
            text=True,
            pass_fds=(handle.fileno(),),
            env=env or os.environ.copy(),
            timeout=60,
        )


def test_planted_symlinks_and_files_at_the_old_paths_are_left_alone(intro, tmp_path):
    """The old dropper wrote to /tmp/I<its pid>: a symlink planted there made it overwrite the
    target, a file planted there was run instead. The stub uses no path at all."""
    victim = tmp_path / "victim"
    victim.write_text("precious\n")
    planted = tmp_path / "planted"
    planted.write_text("#!/bin/sh\necho planted ran\n")
    planted.chmod(0o755)
    for make in ("symlink", "file"):

        def plant(make: str = make) -> None:  # in the child: its pid is the intro's
            path = Path(f"/tmp/I{os.getpid()}")
            if make == "symlink":
                path.symlink_to(victim)
            else:
                shutil.copy(planted, path)

        child = subprocess.Popen([str(intro)], stdout=subprocess.PIPE, preexec_fn=plant)
        try:
            out, _ = child.communicate(timeout=60)
            assert child.returncode == 0
            assert out == b"exe=/memfd:intro (deleted)\n"  # not "planted ran"
            assert victim.read_text() == "precious\n"
        finally:
            Path(f"/tmp/I{child.pid}").unlink()


def test_a_kernel_without_mfd_exec_still_runs_it_from_memory(intro):
    probe = (
        "import os; from tests.unit.test_stub_safety import refuse_mfd_exec; refuse_mfd_exec()\n"
    )
    probe += "try:\n    os.memfd_create('x', 0x10)\nexcept OSError as e:\n    print(e.errno)\n"
    probe += "print(os.memfd_create('y', 0) >= 0)"
    seen = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert seen.stdout.split() == [str(EINVAL), "True"], seen.stderr  # the filter is in force
    result = run(intro, preexec=refuse_mfd_exec)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "exe=/memfd:intro (deleted)\n"


def test_runs_with_nothing_on_the_path(intro):
    result = run(intro, env={"PATH": "/nonexistent"})
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("exe=/memfd:intro")


def test_refused_memory_files_fall_back_to_an_unnamed_file_in_xdg_runtime_dir(intro, tmp_path):
    runtime = tmp_path / "runtime"
    runtime.mkdir(mode=0o700)
    env = {**os.environ, "XDG_RUNTIME_DIR": str(runtime)}
    result = run(intro, env=env, preexec=refuse_memfd)
    assert result.returncode == 0, result.stderr
    # An O_TMPFILE: it never had a name in the folder, and the folder stays empty.
    assert result.stdout.startswith(f"exe={runtime}/#") and result.stdout.endswith("(deleted)\n")
    assert listing(runtime) == set()


def without_memfd(command: str) -> str:
    """A shell command that runs `command` (a program and its arguments, no shell syntax) with
    memfd_create refused."""
    code = f"import os, sys; sys.path.insert(0, {str(Path.cwd())!r}); "
    code += "from tests.unit.test_stub_safety import refuse_memfd; refuse_memfd(); "
    code += f"os.execv({command.split()[0]!r}, {command.split()!r})"
    return f'{sys.executable} -c "{code}"'


def test_then_to_an_unnamed_file_in_tmp(intro):
    env = {k: v for k, v in os.environ.items() if k != "XDG_RUNTIME_DIR"}
    script = f"mount -t tmpfs tmpfs /tmp && {without_memfd('INTRO')}; echo status=$?; ls -A /tmp"
    result = in_mount_namespace(script, intro, env)
    lines = result.stdout.splitlines()
    assert lines[0].startswith("exe=/tmp/#") and lines[0].endswith("(deleted)"), result.stderr
    assert lines[1:] == ["status=0"]  # and nothing in /tmp


def test_a_file_size_limit_is_a_clear_message_and_status_126(intro):
    def small_files() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_DFL)  # as a shell leaves it
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    result = run(intro, preexec=small_files)
    assert result.returncode == 126
    assert result.stderr == "intro: no space to unpack\n" and result.stdout == ""


def test_tmp_full_runs_from_memory_and_without_memory_says_no_space(intro):
    fill = (
        "mount -t tmpfs -o size=64k tmpfs /tmp && head -c 65536 /dev/zero > /tmp/fill 2>/dev/null;"
    )
    result = in_mount_namespace(f"{fill} INTRO", intro)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("exe=/memfd:intro")

    env = {k: v for k, v in os.environ.items() if k != "XDG_RUNTIME_DIR"}
    script = (
        f'{fill} {sys.executable} -c "import os, sys; sys.path.insert(0, {str(Path.cwd())!r}); '
    )
    script += "from tests.unit.test_stub_safety import refuse_memfd; refuse_memfd(); "
    script += "os.execv('INTRO', ['intro'])\"; echo status=$?; ls -A /tmp"
    result = in_mount_namespace(script, intro, env)
    assert "intro: no space to unpack" in result.stderr
    assert result.stdout.splitlines() == ["status=126", "fill"]  # nothing else left in /tmp


def test_tmp_noexec_without_memory_files_says_so_and_runs_nothing(intro):
    env = {k: v for k, v in os.environ.items() if k != "XDG_RUNTIME_DIR"}
    script = f'mount -t tmpfs -o size=4m,noexec tmpfs /tmp && {sys.executable} -c "import os, sys; '
    script += f"sys.path.insert(0, {str(Path.cwd())!r}); "
    script += "from tests.unit.test_stub_safety import refuse_memfd; refuse_memfd(); "
    script += "os.execv('INTRO', ['intro'])\"; echo status=$?; ls -A /tmp"
    result = in_mount_namespace(script, intro, env)
    assert "intro: cannot run from memory or /tmp (noexec?)" in result.stderr
    assert result.stdout.splitlines() == ["status=126"]  # ran nothing, left nothing


@pytest.mark.parametrize("memory", [True, False], ids=["from memory", "from an unnamed file"])
def test_killed_while_running_leaves_nothing_behind(intro, memory):
    """Killed (SIGKILL: no trap could run) while it runs, from memory or from an unnamed file
    in /tmp (a private, empty one): /tmp is as empty afterwards as before."""
    env = {k: v for k, v in os.environ.items() if k != "XDG_RUNTIME_DIR"}
    run_it = "INTRO wait" if memory else without_memfd("INTRO wait")
    script = "mount -t tmpfs tmpfs /tmp && mkdir /tmp/.test && "
    script += f"{{ {run_it} > /tmp/.test/out & }}; pid=$!; "
    script += "until grep -q exe /tmp/.test/out; do sleep 0.05; done; "
    script += "kill -9 $pid; wait $pid; echo killed=$?; cat /tmp/.test/out; ls -A /tmp"
    result = in_mount_namespace(script, intro, env)
    lines = result.stdout.splitlines()
    assert lines[0] == "killed=137", result.stderr
    assert lines[1].startswith("exe=/memfd:intro" if memory else "exe=/tmp/#")
    assert lines[2:] == [".test"]  # the test's own folder, nothing else
