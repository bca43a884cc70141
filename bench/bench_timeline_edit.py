"""What one step of a drag on the timeline costs: the edit of the scene file's text (tomlkit,
then parsed and validated once, as `sandbox check` does), the engine's timeline rebuilt from
the scene session (the edited file's Scene handed over by the edit, the other files not read
or parsed again), and the whole step as the window runs it; against reloading the scenes from
disk (what an outside save of a scene file costs). A drag applies a step only when its
snapped time changes, not every frame; the lanes' layout is computed every frame.

    python bench/bench_timeline_edit.py [--repeat 60]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from benchlib import median_seconds

from sandbox.audio.midi import load_midi
from sandbox.core.params import Registry
from sandbox.core.project import Project, new_project
from sandbox.files.presets import Preset
from sandbox.files.scene_edit import At, edit_event
from sandbox.files.scene_session import SceneSession
from sandbox.files.scenes import load_scenes
from sandbox.live.clock import Clock
from sandbox.live.timeline_editor import EventKey
from sandbox.live.workbench import Workbench

PX_PER_S = 12.0


class TimelineOnly:
    """The engine's scene side (Engine.load_scenes, word for word), without GL."""

    def __init__(self, project: Project):
        self.project = project
        self.registry, self.preset, self.preset_path = Registry(), Preset(), project.default_preset
        self.song = load_midi(project.music_file)
        self.scene_session = SceneSession(project.scenes)
        self.load_scenes()

    @property
    def duration(self) -> float:
        return self.timeline.duration

    def load_scenes(self) -> bool:
        bar_beat = self.song.tempo_map.bar_beat_to_seconds
        self.timeline = self.scene_session.load(bar_beat)
        return True

    def world(self, t: float):
        return self.timeline.evaluate(t)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=60)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        project = new_project(Path(folder) / "intro")
        engine = TimelineOnly(project)
        wb = Workbench(engine, Clock(engine.duration))
        path = project.scenes / "04_earth.toml"  # the largest file, with bar:beat times
        text = path.read_text()
        tempo = engine.song.tempo_map
        key = EventKey(path, 3)  # fleet launch, "22:3" to "24:1"
        row = wb.events.row(key)
        targets = [row.start + 0.5, row.start + 1.0]
        flip = iter(range(10**9))

        def edit() -> None:
            edit_event(text, path, 3, {"start": At(targets[next(flip) % 2])}, tempo)

        edited = edit_event(text, path, 3, {"start": At(targets[0])}, tempo)
        bar_beat = tempo.bar_beat_to_seconds

        def rebuild() -> None:
            engine.scene_session.set_text(path, edited.text, edited.parsed, bar_beat)
            engine.load_scenes()

        def from_disk() -> None:
            load_scenes(project.scenes, bar_beat)

        wb.events.begin_drag(key, "move", row.start)

        def step() -> None:
            wb.events.drag_to(row.start + 0.5 + 0.5 * (next(flip) % 2), PX_PER_S, free=True)

        def lanes() -> None:
            wb.events.layout(PX_PER_S, 9.0)

        times = {
            "edit the text (tomlkit + validation)": median_seconds(edit, args.repeat, True),
            "rebuild the timeline (the edit's Scene)": median_seconds(rebuild, args.repeat, True),
            "one drag step in the window (both, and the lanes' rows)": median_seconds(
                step, args.repeat, True
            ),
            "baseline: reload the scenes from disk (an outside save)": median_seconds(
                from_disk, args.repeat, True
            ),
            "the lanes' layout (every frame)": median_seconds(lanes, args.repeat * 10, True),
        }
        wb.events.end_drag()
    baseline = times["baseline: reload the scenes from disk (an outside save)"]
    load = os.getloadavg()[0]
    print(f"04_earth.toml (its launch event), median of {args.repeat}; load average {load:.1f}\n")
    print("| part | median | × reload from disk |")
    print("|---|---:|---:|")
    for name, seconds in times.items():
        print(f"| {name} | {seconds * 1e3:.2f} ms | {seconds / baseline:.2f} |")
    print(
        "\nA drag applies a step only when its snapped time changes (a beat crossed), not every "
        "frame. Of the edit, tomlkit's parse of the file is about two thirds; the edited text is "
        "validated once and its Scene handed to the timeline, the other files are neither read "
        f"nor parsed again ({time.perf_counter() - started:.0f} s in all)."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
