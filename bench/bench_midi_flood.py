"""MIDI flood benchmark: frame time of the live window while a controller sends 10,000 CCs a
second to a mapped parameter, against no MIDI traffic, in one run.

The real WindowConfig runs in moderngl-window's `headless` window (EGL) on a copy of the
bundled intro, paused at --time, with a private JACK server (python-rtmidi's Linux wheel speaks
JACK). A mapping drives `grade.exposure` from CC 7 (no takeover, so every CC moves it). The
flood comes from another process through python-rtmidi at a steady 10,000 messages/s: a JACK
client `flood` whose output port the window opens as it opens any controller. Quiet and flood
blocks alternate so machine noise hits both alike. Each
frame is timed whole (wall and this process's CPU time, llvmpipe's threads included) and in its
MIDI part (drain + decode + feed + smoothing), with the CCs it took (a slow frame takes the
more). Prints a markdown table and the flood/quiet ratios.
Run: python bench/bench_midi_flood.py [--frames 60] [--size 640x360] [--time 40] [--rate 10000]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchlib import parse_size, percentile

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/ for the JACK server

from sandbox.core.project import new_project
from sandbox.files.midi_map import Mapping, mappings_text
from sandbox.live.app import create_window
from tests.e2e.midi_server import jack_server

BLOCKS = 4
PARAM = "grade.exposure"
FLOOD_PORT = "flood:out"  # the controller as the window sees it (JACK client:port)
SENDER = """
import sys, time, rtmidi
out = rtmidi.MidiOut(rtmidi.API_UNIX_JACK, "flood")
out.open_virtual_port("out")
print("open", flush=True)
rate = float(sys.argv[1])
while sys.stdin.readline() == "go\\n":  # a flood until the next line, then quiet again
    sent, start = 0, time.perf_counter()
    import select
    while not select.select([sys.stdin], [], [], 0)[0]:
        due = int((time.perf_counter() - start) * rate)
        while sent < due:
            out.send_message([0xB0, 7, sent % 128])
            sent += 1
        time.sleep(0.0005)
    sys.stdin.readline()
    print("quiet", flush=True)
"""


def measure(frames: int, size: tuple[int, int], at: float, rate: int) -> dict[str, dict]:
    """Per mode ("quiet", "flood"): frame times, CPU times, MIDI parts, messages per second."""
    folder = Path(tempfile.mkdtemp(prefix="bench-midi-"))
    project = new_project(folder / "intro")
    project.midi.mkdir()
    mapping = Mapping(PARAM, FLOOD_PORT, 0, "cc", 7, takeover=False)
    project.midi_mappings.write_text(mappings_text("", [mapping]))
    os.environ.update(SANDBOX_AUDIO="0", SANDBOX_TIME=str(at), XDG_CONFIG_HOME=str(folder))
    with jack_server(folder / "jackd.log") as env:
        os.environ.update(env)
        options = argparse.Namespace(preset=None, set=[], size=size)
        app = create_window(project, options, panel=True, window="headless")
        app.wb.panel_visible = False  # the picture alone: the MIDI part stands out
        midi_ms: list[float] = []  # this frame's MIDI work: drain, decode, feed and smoothing
        drained = [0]  # messages taken off the ports this frame
        midi_input, controls, workbench = app.midi, app.wb.midi, app.wb
        drain, decode_frame = midi_input.drain, controls.decode_frame
        midi_frame = workbench.midi_frame

        def timed(call, count: bool = False):
            def wrapper(*args):
                start = time.perf_counter()
                out = call(*args)
                midi_ms.append((time.perf_counter() - start) * 1e3)
                if count:
                    drained[0] += len(out)
                return out

            return wrapper

        midi_input.drain = timed(drain, count=True)
        controls.decode_frame = timed(decode_frame)
        workbench.midi_frame = timed(midi_frame)
        last = 0.0
        for _ in range(10):  # warm-up: bakes, compiles
            last = _frame(app, last)
        results: dict[str, dict[str, list[float]]] = {
            mode: {"wall": [], "cpu": [], "midi": [], "count": []} for mode in ("quiet", "flood")
        }
        # The controller, plugged in once: the window's rescan opens its port.
        sender = subprocess.Popen([sys.executable, "-c", SENDER, str(rate)], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True)  # fmt: skip
        assert sender.stdin is not None and sender.stdout is not None
        sender.stdout.readline()
        while FLOOD_PORT not in app.midi.port_names():
            last = _frame(app, last)
        for _ in range(BLOCKS):
            for mode in results:
                if mode == "flood":
                    sender.stdin.write("go\n")
                    sender.stdin.flush()
                    time.sleep(0.2)
                last = _frame(app, last)  # the backlog of the wait goes into an untimed frame
                for _ in range(max(1, frames // BLOCKS)):
                    midi_ms.clear()
                    drained[0] = 0
                    start, cpu = time.perf_counter(), time.process_time()
                    last = _frame(app, last)
                    results[mode]["wall"].append((time.perf_counter() - start) * 1e3)
                    results[mode]["cpu"].append((time.process_time() - cpu) * 1e3)
                    results[mode]["midi"].append(sum(midi_ms))
                    results[mode]["count"].append(drained[0])
                if mode == "flood":
                    sender.stdin.write("stop\n")
                    sender.stdin.flush()
                    sender.stdout.readline()
                    last = _frame(app, last)  # what was still queued
                print(f"{mode}: {results[mode]['wall'][-1]:.0f} ms last frame", file=sys.stderr)
        sender.stdin.close()
        sender.wait(timeout=10)
        value = app.engine.registry.get(PARAM)
        app.on_close()
        app.wnd.destroy()
    assert max(results["flood"]["count"]) > 0, "the flood never reached the window"
    print(f"({PARAM} ended at {value}: driven by the flood)", file=sys.stderr)
    return results


def _frame(app, last: float) -> float:
    now = time.perf_counter()
    app.wnd.use()
    app.on_render(now, now - last if last else 1 / 60)
    app.ctx.finish()
    return now


def main(argv: list[str] | None = None) -> int:
    """Parse arguments, measure, print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60, help="timed frames per mode")
    parser.add_argument("--size", default="640x360", help="window size WxH")
    parser.add_argument("--time", type=float, default=40.0, help="intro time to hold")
    parser.add_argument("--rate", type=int, default=10_000, help="CCs per second in the flood")
    args = parser.parse_args(argv)
    results = measure(args.frames, parse_size(args.size), args.time, args.rate)
    print(f"| mode ({args.size}, headless EGL, t={args.time:g} s) | CCs per frame | "
          "frame median ms | frame p95 ms | CPU median ms | MIDI part median ms | "
          "MIDI part max ms |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|")
    rows = {}
    for mode, r in results.items():
        rows[mode] = (
            statistics.median(r["wall"]),
            percentile(r["wall"], 0.95),
            statistics.median(r["cpu"]),
            statistics.median(r["midi"]),
            max(r["midi"]),
        )
        numbers = " | ".join(f"{v:.2f}" for v in rows[mode])
        print(f"| {mode} | {statistics.median(r['count']):,.0f} | {numbers} |")
    quiet, flood = rows["quiet"], rows["flood"]
    ratios = " | ".join(f"{f / q:.3f}" for q, f in zip(quiet[:3], flood[:3], strict=True))
    print(f"| flood / quiet | | {ratios} | | |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
