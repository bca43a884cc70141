"""Budget panel: the compressed release payload against 64 KiB, recomputed after each save.

The measurement (minify + LZMA) never touches GL, so it runs on a worker thread and the panel
shows the last finished result; a save during a measurement queues exactly one more.
"""

from __future__ import annotations

import threading
from typing import Any

from imgui_bundle import imgui

from sandbox.errors import SandboxError
from sandbox.export import events_from_timeline, seeds_from_timeline
from sandbox.export.budget import Budget, compute_budget


class BudgetMeter:
    """Holds the latest Budget; `request(engine)` after a change, `draw()` each frame."""

    def __init__(self) -> None:
        self.budget: Budget | None = None
        self.error: str | None = None
        self._lock = threading.Lock()
        self._running = False
        self._again = False
        self._idle = threading.Event()
        self._idle.set()

    def request(self, engine: Any) -> None:
        """Measure again soon (now, or right after the measurement in progress)."""
        with self._lock:
            if self._running:
                self._again = True
                return
            self._running = True
            self._idle.clear()
        threading.Thread(target=self._measure, args=(engine,), daemon=True).start()

    def wait(self, timeout: float = 10.0) -> bool:
        """Block until no measurement is running (tests and benchmarks); False on timeout."""
        return self._idle.wait(timeout)

    def _measure(self, engine: Any) -> None:
        while True:
            try:
                timeline = engine.timeline
                events = events_from_timeline(timeline) if timeline else []
                seeds = seeds_from_timeline(timeline) if timeline else []
                budget = compute_budget(engine.project, engine.registry, events, seeds)
                self.budget, self.error = budget, None
            except SandboxError as exc:  # a broken shader: keep the last figure, say why
                self.error = str(exc)
            with self._lock:
                if not self._again:
                    self._running = False
                    self._idle.set()
                    return
                self._again = False

    def draw(self) -> None:
        # The title carries the figure, so even the collapsed window is a meter ("###" keeps
        # the window's identity, and so its saved place, while the text changes).
        budget = self.budget
        figure = "" if budget is None else f" {budget.fraction:.0%} of 64 KiB"
        warning = " OVER" if budget is not None and budget.over_budget else ""
        if imgui.begin(f"Budget{figure}{warning}###Budget")[0]:
            self._body()
        imgui.end()

    def _body(self) -> None:
        budget = self.budget
        if budget is None:
            imgui.text_unformatted(self.error or "measuring…")
            return
        label = f"{budget.used:,} of {budget.limit:,} bytes ({budget.fraction:.0%})"
        colour = (0.85, 0.2, 0.2, 1.0) if budget.over_budget else (0.25, 0.65, 0.3, 1.0)
        imgui.push_style_color(imgui.Col_.plot_histogram, imgui.ImVec4(*colour))
        imgui.progress_bar(min(budget.fraction, 1.0), imgui.ImVec2(-1, 0), label)
        imgui.pop_style_color()
        verdict = "OVER BUDGET by" if budget.over_budget else "headroom"
        imgui.text(f"{verdict} {abs(budget.headroom):,} bytes; player code {budget.allowance:,}")
        for part in budget.parts:
            imgui.text(f"{part.name:<22} {part.compressed:>7,} B packed  ({part.raw:,} raw)")
        if self.error:
            imgui.text_colored(imgui.ImVec4(1.0, 0.5, 0.3, 1.0), self.error)
