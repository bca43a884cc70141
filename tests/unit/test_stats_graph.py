"""The stats panel's frame graph scales to the frames after the start-up ones."""

from __future__ import annotations

import pytest

from sandbox.live.ui.stats import DEFAULT_TOP_MS, HISTORY, SETTLING_FRAMES, StatsPanel


def record(panel: StatsPanel, milliseconds: list[float]) -> None:
    for ms in milliseconds:
        panel.record(ms / 1000.0, draw_calls=1, bakes=0, now=0.0)


def test_the_first_frames_do_not_set_the_scale():
    panel = StatsPanel()
    record(panel, [900.0, 400.0, *[20.0] * (SETTLING_FRAMES - 2)])  # bakes and compiles
    assert panel.graph_top_ms == DEFAULT_TOP_MS
    record(panel, [16.0, 18.0, 17.0])
    assert panel.graph_top_ms == pytest.approx(18.0 * 1.15)


def test_a_later_spike_sets_the_scale_until_it_leaves_the_graph():
    panel = StatsPanel()
    record(panel, [16.0] * (SETTLING_FRAMES + 10))
    record(panel, [120.0])  # a reload, well after the start: it should show
    assert panel.graph_top_ms == pytest.approx(120.0 * 1.15)
    record(panel, [16.0] * HISTORY)
    assert panel.graph_top_ms == pytest.approx(16.0 * 1.15)
