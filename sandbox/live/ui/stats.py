"""Stats panel: frame-time graph (implot), draw calls, how many bakes ran in the last second, and
the per-pass GPU/CPU timings table (`draw_timings`)."""

from __future__ import annotations

from collections import deque

import numpy as np
from imgui_bundle import imgui, implot

from sandbox.gl.timings import FrameTimer, section_row, timings_table

HISTORY = 300  # frames in the graph
SETTLING_FRAMES = 30  # frames after the start that the graph's scale ignores
DEFAULT_TOP_MS = 50.0  # the graph's range until then


class StatsPanel:
    """Keeps the recent frame times and bake times; `record` once a frame, `draw` to show."""

    def __init__(self) -> None:
        self.frame_ms = np.zeros(HISTORY, dtype=np.float32)
        self.frames = 0
        self.draw_calls = 0
        self._bakes: deque[float] = deque()

    def record(self, frame_seconds: float, draw_calls: int, bakes: int, now: float) -> None:
        self.frame_ms = np.roll(self.frame_ms, -1)
        self.frame_ms[-1] = frame_seconds * 1000.0
        self.frames += 1
        self.draw_calls = draw_calls
        self._bakes.extend([now] * bakes)
        while self._bakes and self._bakes[0] < now - 1.0:
            self._bakes.popleft()

    @property
    def bakes_last_second(self) -> int:
        return len(self._bakes)

    def draw(self, timer: FrameTimer | None = None) -> None:
        """The panel; with `timer` (the engine's `timings`), its per-pass table below."""
        if imgui.begin("Stats")[0]:
            self._body()
            if timer is not None:
                draw_timings(timer)
        imgui.end()

    @property
    def graph_top_ms(self) -> float:
        """The graph's y range: the slowest frame shown, leaving out the first frames of the
        run (bakes, shader compiles), which would flatten everything after them."""
        settled = min(max(self.frames - SETTLING_FRAMES, 0), HISTORY)
        return float(np.max(self.frame_ms[-settled:])) * 1.15 if settled else DEFAULT_TOP_MS

    def _body(self) -> None:
        recent = self.frame_ms[-min(self.frames, HISTORY) :] if self.frames else self.frame_ms[:1]
        mean = float(np.mean(recent))
        fps = 1000.0 / mean if mean > 0 else 0.0
        imgui.text(f"{mean:.2f} ms ({fps:.0f} fps)   max {float(np.max(recent)):.2f} ms")
        imgui.text(
            f"draw calls {self.draw_calls}   bakes in the last second {self.bakes_last_second}"
        )
        if implot.begin_plot("frame time", imgui.ImVec2(-1, 140), implot.Flags_.no_legend):
            implot.setup_axes("frame", "ms")
            implot.setup_axis_limits(implot.ImAxis_.x1, 0, HISTORY, implot.Cond_.always)
            implot.setup_axis_limits(implot.ImAxis_.y1, 0, self.graph_top_ms, implot.Cond_.always)
            implot.plot_line("ms", self.frame_ms)
            implot.end_plot()


def draw_timings(timer: FrameTimer) -> None:
    """The table `sandbox still --timings` prints, for the newest frame whose GPU results
    arrived; bake passes that did not run in it keep their last time, marked `(last)`."""
    if timer.missing:
        imgui.text_wrapped(timer.missing)
    if timer.latest is None:
        imgui.text("timings: waiting for the first frame's results")
        return
    rows = timings_table(timer.latest)
    shown = {row[0] for row in rows}
    earlier = [t for name, t in sorted(timer.last_seen.items()) if name not in shown]
    if not imgui.begin_table("timings", 3, imgui.TableFlags_.row_bg):
        return
    # The numbers keep their width in a narrow panel; the pass names give way.
    imgui.table_setup_column(rows[0][0], imgui.TableColumnFlags_.width_stretch)
    for label in rows[0][1:]:
        imgui.table_setup_column(label, imgui.TableColumnFlags_.width_fixed)
    imgui.table_headers_row()
    body = rows[1:-1] + [section_row(t, " (last)") for t in earlier] + rows[-1:]
    for row in body:
        imgui.table_next_row()
        for cell in row:
            imgui.table_next_column()
            imgui.text(cell)
    imgui.end_table()
