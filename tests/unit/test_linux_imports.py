"""linux_imports.h and linux_libc.h, generated from the player: linux.c's EGL, X11 and ALSA
functions and the player's plain libc ones, found by the GNU hash of their names in the loaded
libraries. A probe built from linux.c itself finds every one where the dynamic linker binds
the name (dlsym), a preloaded library's definition first, and names none of them in its
dynamic symbols."""

from __future__ import annotations

import os
import subprocess

from sandbox.release.compile import LIBS, PLAYER_DIR, WARNINGS, find_gcc, player_includes
from sandbox.release.linux_imports import (
    LIBC,
    SOURCE,
    gnu_hash,
    header_text,
    import_calls,
    libc_calls,
    libc_header_text,
)
from sandbox.release.player_tree import player_files

PROBE = r"""
#include <dlfcn.h>
#include "platform/linux.c"

/* Each slot (filled by linux.c's constructor) against the dynamic linker's own binding of
 * its name; then what XOpenDisplay answers (a preloaded one's 0x1234, or libX11's NULL). */
int main(void) {
    static const char *names[] = {NAMES};
    for (int i = 0; i < LINUX_IMPORT_COUNT; i++)
        if (linux_imports[i] != dlsym(RTLD_DEFAULT, names[i])) return printf("%s\n", names[i]), 1;
    Display *(*open)(const char *) = linux_imports[OPEN];
    printf("%p\n", (void *)open(":no-such-display"));
    return 0;
}
"""
FAKE = "void *XOpenDisplay(const char *name) { (void)name; return (void *)0x1234; }\n"


def test_gnu_hash_is_the_elf_tables_own():
    assert gnu_hash("") == 5381
    assert gnu_hash("printf") == 0x156B2BB8  # the value ELF GNU hash write-ups give


def test_calls_are_found_outside_comments_strings_and_macros(tmp_path):
    source = tmp_path / "linux.c"
    source.write_text(
        "/* XFromAComment(1) */ void f(void) { XOpenDisplay(0); eglSwapBuffers (d, s);\n"
        '  snd_pcm_open(&p, "x", 0, 0); DefaultScreen(d); const char *s = "XInString(";\n'
        "  XFree(v); XFree(w); glClear(1); }\n"
    )
    assert import_calls(source) == ["XFree", "XOpenDisplay", "eglSwapBuffers", "snd_pcm_open"]


def test_headers_give_each_function_its_slot_and_hash(tmp_path):
    text = header_text(["XOpenDisplay", "eglSwapBuffers"], ["free"])
    assert "#define LINUX_IMPORT_COUNT 3" in text
    hashes = ", ".join(f"0x{gnu_hash(n):08x}u" for n in ("free", "XOpenDisplay", "eglSwapBuffers"))
    assert f"#define LINUX_IMPORT_HASHES {hashes}" in text
    assert "#define eglSwapBuffers ((__typeof__(&eglSwapBuffers))linux_imports[2])" in text
    libc = libc_header_text(["free"])
    assert (
        "#include <stdlib.h>" in libc
        and "#define free ((__typeof__(&free))linux_imports[0])" in libc
    )
    (tmp_path / "a.c").write_text('void f(void *p) { free(p); /* malloc( */ puts("qsort("); }\n')
    assert libc_calls([tmp_path / "a.c"]) == ["free"]


def test_lookup_finds_what_the_dynamic_linker_binds_preloaded_first(tmp_path):
    libc = libc_calls(player_files(PLAYER_DIR, "*.[ch]"))
    names = [*libc, *import_calls(PLAYER_DIR / SOURCE)]
    assert {"XOpenDisplay", "eglSwapBuffers", "snd_pcm_writei", "malloc", "free"} <= set(names)
    assert set(libc) == set(LIBC)  # every one is called
    probe, fake = tmp_path / "probe.c", tmp_path / "fake.c"
    text = PROBE.replace("NAMES", ", ".join(f'"{n}"' for n in names))
    probe.write_text(text.replace("OPEN", str(names.index("XOpenDisplay"))))
    fake.write_text(FAKE)
    gcc = find_gcc()
    includes = player_includes(PLAYER_DIR, tmp_path)
    sources = [str(probe), str(PLAYER_DIR / "gl/gl.c")]
    command = [gcc, *WARNINGS, "-O1", "-no-pie", *includes, *sources, "-o", str(tmp_path / "probe")]
    subprocess.run([*command, "-ldl", *LIBS], check=True)
    subprocess.run(
        [gcc, "-shared", "-fPIC", str(fake), "-o", str(tmp_path / "fake.so")], check=True
    )

    alone = subprocess.run([str(tmp_path / "probe")], capture_output=True, text=True)
    assert alone.returncode == 0, alone.stdout + alone.stderr
    assert alone.stdout.strip() in ("(nil)", "0")  # libX11's own: no such display
    env = {**os.environ, "LD_PRELOAD": str(tmp_path / "fake.so")}
    preloaded = subprocess.run([str(tmp_path / "probe")], capture_output=True, text=True, env=env)
    assert preloaded.returncode == 0, preloaded.stdout + preloaded.stderr
    assert preloaded.stdout.strip() == "0x1234"

    dynamic = subprocess.run(
        ["readelf", "-d", "--dyn-syms", "-W", str(tmp_path / "probe")],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    for library in ("libEGL.so.1", "libX11.so.6", "libasound.so.2"):
        assert f"[{library}]" in dynamic  # still loaded, though nothing is imported by name
    rows = [line.split() for line in dynamic.splitlines()]  # Num: Value Size Type ... Name
    symbols = {r[7].split("@")[0] for r in rows if len(r) > 7 and r[0][:-1].isdigit()}
    assert "printf" in symbols and not symbols & set(names)


def test_a_function_missing_from_the_libraries_is_said_before_main(tmp_path):
    """A hash no loaded library has (here the first slot's, replaced): the message, status 1."""
    includes = player_includes(PLAYER_DIR, tmp_path)
    header = tmp_path / "generated" / "linux_imports.h"
    text = header.read_text()
    first = text.split("#define LINUX_IMPORT_HASHES ")[1].split(",")[0]
    header.write_text(text.replace(first, "0x00000001u", 1))
    probe = tmp_path / "probe.c"
    probe.write_text(
        '#include "platform/linux.c"\nint main(void) { return puts("main ran"), 0; }\n'
    )
    sources = [str(probe), str(PLAYER_DIR / "gl/gl.c")]
    command = [find_gcc(), *WARNINGS, "-O1", *includes, *sources, "-o", str(tmp_path / "probe")]
    subprocess.run([*command, *LIBS], check=True)
    result = subprocess.run([str(tmp_path / "probe")], capture_output=True, text=True)
    assert result.returncode == 1 and result.stdout == ""
    assert result.stderr == "intro: a function of EGL, X11, ALSA or libc is missing\n"
