"""Budget panel: the packed size of a real release build against 64 KiB, rebuilt after each
save, and where the bytes go (the size profile: the C functions and data items with the
largest packed share, sandbox/release/profile.py).

The build (`python -m sandbox.release.budget`) runs in a child process with the panel's current
values written to a temporary preset: it loads the project on a GL context of its own and
compiles with gcc, which would starve the frame loop on a thread (moderngl holds the GIL
through GL calls). After the first build the player's code comes from the tool cache, so a
save costs the data's compile, a link and the packer (bench/README.md, "budget meter"). A
thread only waits for the child; the panel shows the last finished table, and a save during a
build queues exactly one more.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any

from imgui_bundle import imgui

from sandbox.files.presets import save_preset
from sandbox.release.sizes import SizeTable

TOP_ITEMS = 25  # profile rows the panel lists


class BudgetMeter:
    """Holds the latest SizeTable; `request(engine)` after a change, `draw()` each frame."""

    def __init__(self) -> None:
        self.table: SizeTable | None = None
        self.error: str | None = None
        self._lock = threading.Lock()
        self._running = False
        self._again = False
        self._idle = threading.Event()
        self._idle.set()

    def request(self, engine: Any) -> None:
        """Measure again soon (now, or right after the build in progress)."""
        with self._lock:
            if self._running:
                self._again = True
                return
            self._running = True
            self._idle.clear()
        threading.Thread(target=self._measure, args=(engine,), daemon=True).start()

    def wait(self, timeout: float = 120.0) -> bool:
        """Block until no build is running (tests and benchmarks); False on timeout."""
        return self._idle.wait(timeout)

    def _measure(self, engine: Any) -> None:
        while True:
            self._build(engine)
            with self._lock:
                if not self._again:
                    self._running = False
                    self._idle.set()
                    return
                self._again = False

    def _build(self, engine: Any) -> None:
        with tempfile.TemporaryDirectory(prefix="sandbox-budget-") as folder:
            preset = Path(folder) / "values.toml"
            save_preset(preset, engine.registry)  # the values as tuned now, saved or not
            command = [
                sys.executable,
                "-P",
                "-m",
                "sandbox.release.budget",
                str(engine.project.root),
            ]
            result = subprocess.run(
                [*command, "--preset", str(preset)], capture_output=True, text=True
            )
        try:
            answer = json.loads(result.stdout.strip().splitlines()[-1])
        except (IndexError, ValueError):
            tail = result.stderr.strip().splitlines()[-1:] or ["no output"]
            answer = {"error": f"the budget build failed: {tail[0]}"}
        if "error" in answer:  # a broken shader: keep the last figure, say why
            self.error = answer["error"]
        else:
            self.table, self.error = SizeTable.from_json(answer), None

    def draw(self) -> None:
        # The title carries the figure, so even the collapsed window is a meter ("###" keeps
        # the window's identity, and so its saved place, while the text changes).
        table = self.table
        figure = "" if table is None else f" {table.fraction:.0%} of 64 KiB"
        warning = " OVER" if table is not None and table.over_limit else ""
        if imgui.begin(f"Budget{figure}{warning}###Budget")[0]:
            self._body()
        imgui.end()

    def _body(self) -> None:
        table = self.table
        if table is None:
            imgui.text_unformatted(self.error or "building the release…")
            return
        label = f"{table.total:,} of {table.limit:,} bytes ({table.fraction:.0%})"
        colour = (0.85, 0.2, 0.2, 1.0) if table.over_limit else (0.25, 0.65, 0.3, 1.0)
        imgui.push_style_color(imgui.Col_.plot_histogram, imgui.ImVec4(*colour))
        imgui.progress_bar(min(table.fraction, 1.0), imgui.ImVec2(-1, 0), label)
        imgui.pop_style_color()
        verdict = "OVER THE LIMIT by" if table.over_limit else "headroom"
        imgui.text_wrapped(f"{verdict} {abs(table.headroom):,} bytes (packed release build)")
        for row in table.rows:
            imgui.text_wrapped(f"{row.name:<12} {row.packed:>7,} B packed  ({row.raw:,} in ELF)")
        imgui.text_wrapped(f"{'stub':<12} {table.stub:>7,} B (headers and decoder)")
        if self.error:
            imgui.text_colored(imgui.ImVec4(1.0, 0.5, 0.3, 1.0), self.error)
        if table.items:
            imgui.separator()
            imgui.text_wrapped(
                f"where the bytes go: the {min(TOP_ITEMS, len(table.items))} largest"
            )
            draw_profile(table)


def profile_rows(table: SizeTable, top: int = TOP_ITEMS) -> list[tuple[str, str]]:
    """(packed bytes, what and where, with its share and its bytes in the ELF) of the `top`
    largest items of the profile."""
    rows = []
    for item in table.items[:top]:
        share = item.packed / table.payload if table.payload else 0.0
        where = f" ({item.where})" if item.where else ""
        text = f"{item.group}: {item.name}{where}, {share:.1%}, {item.raw:,} B in ELF"
        rows.append((f"{item.packed:,.0f}", text))
    return rows


def draw_profile(table: SizeTable) -> None:
    """The profile's largest items as a table: the packed bytes, then what it is, wrapped to
    the panel's width (the names are what a person acts on, so they are never cut off)."""
    if not imgui.begin_table("profile", 2, imgui.TableFlags_.row_bg):
        return
    imgui.table_setup_column("packed", imgui.TableColumnFlags_.width_fixed)
    imgui.table_setup_column(
        "item (defined in), share, in ELF", imgui.TableColumnFlags_.width_stretch
    )
    imgui.table_headers_row()
    for packed, text in profile_rows(table):
        imgui.table_next_row()
        imgui.table_next_column()
        imgui.text(packed)
        imgui.table_next_column()
        imgui.text_wrapped(text)
    imgui.end_table()
