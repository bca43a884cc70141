"""The Windows intro against the Linux one, in one run: packed sizes (both size tables), the
stub's bytes and its decoder's, the unpacking time, and frame time under Wine against the
Linux player on the same frames.

- sizes: `sandbox release` for both targets of the bundled intro;
- stub: intro.exe less its coded stream (PE headers, imports, loader, decoder, the packed
  opcode tables); the decoder's machine code (decode.h and model.h) and the whole stub's as
  the stub's compiler makes them (`.text` of each object);
- unpack: the stub's decoder (decode.h, the same source and optimisation) built for this
  machine decoding the payload, median of `--repeats` runs (a fresh process each: the model
  starts from zeroed tables); and under Wine, `intro.exe --state 0` against
  `intro-unpacked.exe --state 0` (the difference: unpacking and mapping, plus noise);
- frames: bench_player_frames.py's frame driver (the player's sources but app/main.c), built for
  Linux and for Windows; the Windows one runs under Wine (WGL on Xvfb, the same Mesa
  llvmpipe through GLX), the two taking turns, one timed draw of each frame per round.

Needs Xvfb and Wine (apt: xvfb wine wine64) besides the release's tools; makes its own Wine
prefix and X display.

Usage: python bench/bench_windows.py [--repeats N] [--size WxH] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from bench_player_frames import DRIVER, TIMES, build_driver
from benchlib import parse_size

from sandbox.release import cm
from sandbox.release.build import build_release, player_names
from sandbox.release.compile import PLAYER_DIR, find_gcc
from sandbox.release.data import generate_parts, write_data
from sandbox.release.inputs import load_inputs
from sandbox.release.pack_pe import STUB_DIR, STUB_FLAGS, code_range
from sandbox.release.sizes import format_table
from sandbox.release.windows import compile_windows, find_mingw

DECODER = """#include "decode.h"
void decode(const Payload *p, Model *m, uint8_t *out) { cm_decode(p, m, out); }
"""
DECODE_DRIVER = r"""
#include <stdio.h>
#include <time.h>
#include "decode.h"
static uint8_t in[1 << 22] __attribute__((aligned(64))), out[MAX_INPUT];
static Model model;
int main(void) { /* < payload: the decoding's seconds */
    if (fread(in, 1, sizeof in - 4, stdin) < sizeof(Payload)) return 1;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    cm_decode((const Payload *)in, &model, out);
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("%.9f\n", (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec));
    return 0;
}
"""
OPTIMISATION = next(f for f in STUB_FLAGS if f.startswith("-O"))


@contextlib.contextmanager
def wine_session(folder: Path):
    """Xvfb on a free display and a fresh Wine prefix; yields the environment for `wine`."""
    number = next(n for n in range(90, 200) if not Path(f"/tmp/.X11-unix/X{n}").exists())
    server = subprocess.Popen(
        ["Xvfb", f":{number}", "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    env = {
        **os.environ,
        "DISPLAY": f":{number}",
        "WINEPREFIX": str(folder / "wineprefix"),
        "WINEDEBUG": "-all",
        "WINEDLLOVERRIDES": "mscoree,mshtml=",
    }
    try:
        while not Path(f"/tmp/.X11-unix/X{number}").exists():
            time.sleep(0.05)
        subprocess.run(["wineboot", "-i"], env=env, capture_output=True, check=True)
        # A persistent server, and Wine's services started once with no pipes of ours (they
        # stay, and would hold a captured program's output open): no start-up per program.
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        subprocess.run(["wineserver", "-p"], env=env, check=True, **quiet)
        subprocess.run(["wine", "cmd", "/c", "exit"], env=env, check=True, **quiet)
        yield env
    finally:
        subprocess.run(["wineserver", "-k"], env=env, capture_output=True)
        server.terminate()
        server.wait()


def text_bytes(source: Path, gcc: str) -> int:
    """The machine code the stub's compiler makes of `source` (`.text*` of the object)."""
    with tempfile.TemporaryDirectory() as tmp:
        obj = Path(tmp) / "x.o"
        flags = [f for f in STUB_FLAGS if not f.startswith(("-Wl,", "-s"))]
        subprocess.run([gcc, *flags, "-c", str(source), "-o", str(obj)], check=True)
        dump = subprocess.run(
            ["x86_64-w64-mingw32-objdump", "-h", str(obj)], capture_output=True, text=True
        ).stdout
    return sum(int(m[1], 16) for m in re.finditer(r"\s\.text\S*\s+([0-9a-f]+)\s", dump))


def host_decode_seconds(exe: bytes, repeats: int, folder: Path) -> tuple[float, int]:
    """Median seconds of the stub's decoder, built for this machine, on the payload of `exe`."""
    payload = cm.encode(exe, code_range(exe), folder).payload
    (folder / "decode.c").write_text(DECODE_DRIVER)
    decoder = folder / "decode"
    command = [find_gcc(), OPTIMISATION, "-fwrapv", f"-I{cm.PACKER_DIR}", str(folder / "decode.c")]
    subprocess.run([*command, "-o", str(decoder)], check=True)
    runs = [
        float(subprocess.run([str(decoder)], input=payload, capture_output=True, check=True).stdout)
        for _ in range(repeats)
    ]
    return statistics.median(runs), len(payload)


def wine_seconds(env: dict, exe: Path, *args: str) -> float:
    started = time.perf_counter()
    subprocess.run(["wine", str(exe), *args], env=env, capture_output=True, check=True)
    return time.perf_counter() - started


def frame_lines(command: list[str], env: dict | None = None) -> dict[float, float]:
    out = subprocess.run(command, env=env, capture_output=True, text=True, check=True).stdout
    return {float(t): float(s) for t, s in (line.split() for line in out.splitlines())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--size", type=parse_size, default=(480, 270))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    report: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        tables = {}
        for target in ("linux", "windows"):
            tables[target] = build_release(
                folder / target, target=target, progress=lambda line: None
            )
        report["tables"] = {k: format_table(v) for k, v in tables.items()}
        linux, windows = tables["linux"].total, tables["windows"].total
        report["sizes"] = {"linux": linux, "windows": windows, "windows/linux": windows / linux}
        gcc = find_mingw()
        (folder / "decoder.c").write_text(DECODER)
        decoder, whole = text_bytes(folder / "decoder.c", gcc), text_bytes(STUB_DIR / "stub.c", gcc)
        report["stub"] = {
            "stub share of intro.exe (opcode tables included)": tables["windows"].stub,
            "all the stub's code (stub.c, .text)": whole,
            "of it the decoder (decode.h, model.h)": decoder,
            "of it the loader": whole - decoder,
        }
        unpacked = folder / "windows" / "intro-unpacked.exe"
        host, stream = host_decode_seconds(unpacked.read_bytes(), args.repeats, folder)
        report["unpack"] = {"host decode ms": 1000 * host, "stream bytes": stream}

        inputs = load_inputs(None)
        (folder / "linux-driver").mkdir()
        linux_driver = build_driver(folder / "linux-driver", inputs)
        data_c = write_data(generate_parts(inputs), folder)
        # The player's sources with the frame driver in app/main.c's place, built as the release.
        driver_dir = folder / "windows-driver"
        shutil.copytree(PLAYER_DIR, driver_dir, ignore=shutil.ignore_patterns("app/main.c"))
        (driver_dir / "bench_frames.c").write_text(DRIVER)
        names, salt = player_names(inputs, PLAYER_DIR)
        windows_driver = compile_windows(
            [data_c], folder / "bench_frames.exe", driver_dir, names, salt
        )
        size = [str(args.size[0]), str(args.size[1]), "1", *map(repr, TIMES)]
        with wine_session(folder) as env:
            packed, plain = [], []
            for _ in range(args.repeats):
                packed.append(wine_seconds(env, folder / "windows" / "intro.exe", "--state", "0"))
                plain.append(wine_seconds(env, unpacked, "--state", "0"))
            report["unpack"]["wine: packed --state 0 s"] = statistics.median(packed)
            report["unpack"]["wine: unpacked --state 0 s"] = statistics.median(plain)
            wine_ms: dict[float, list[float]] = {t: [] for t in TIMES}
            linux_ms: dict[float, list[float]] = {t: [] for t in TIMES}
            for _ in range(args.repeats):
                for t, s in frame_lines(["wine", str(windows_driver), *size], env).items():
                    wine_ms[t].append(1000 * s)
                for t, s in frame_lines([str(linux_driver), *size]).items():
                    linux_ms[t].append(1000 * s)
        scenes = {t: inputs.engine.world(t).scene.name for t in TIMES}
        report["frames"] = [
            {
                "time": t,
                "scene": scenes[t],
                "linux ms": statistics.median(linux_ms[t]),
                "wine ms": statistics.median(wine_ms[t]),
                "wine/linux": statistics.median(wine_ms[t]) / statistics.median(linux_ms[t]),
            }
            for t in TIMES
        ]
    if args.json:
        print(json.dumps(report, indent=2))
        return
    for target, table in report["tables"].items():
        print(f"{target}:\n```\n{table}\n```\n")
    s = report["sizes"]
    print(f"intro.exe {s['windows']:,} bytes, Linux intro {s['linux']:,} bytes: ", end="")
    print(f"{s['windows/linux']:.3f}x\n")
    print("| stub | bytes |\n|---|---:|")
    for name, value in report["stub"].items():
        print(f"| {name} | {value:,} |")
    u = report["unpack"]
    print(
        f"\n| unpacking | |\n|---|---:|\n| the stub's decoder on this CPU, "
        f"{u['stream bytes']:,}-byte",
        end=" ",
    )
    print(f"stream, median of {args.repeats} | {u['host decode ms']:.1f} ms |")
    print(f"| under Wine: intro.exe --state 0 | {u['wine: packed --state 0 s']:.3f} s |")
    print(f"| under Wine: intro-unpacked.exe --state 0 | {u['wine: unpacked --state 0 s']:.3f} s |")
    print(f"\nframes at {args.size[0]}x{args.size[1]}, median of {args.repeats} rounds:\n")
    print("| t (s) | scene | Linux player ms | Windows player under Wine ms | Wine/Linux |")
    print("|---:|---|---:|---:|---:|")
    for row in report["frames"]:
        print(
            f"| {row['time']:.1f} | {row['scene']} | {row['linux ms']:.1f} | "
            f"{row['wine ms']:.1f} | {row['wine/linux']:.2f} |"
        )


if __name__ == "__main__":
    main()
