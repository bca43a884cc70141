"""The soak of bench/soak.py, short: 40 reload cycles alternating good and broken files.

Four rounds of ten saves (a texture pass, an included library, an object shader, a scene file:
each broken, then good again; the scene also with an invalid action) while the playback time
loops through the intro and a frame is drawn per cycle. One run is shared by the tests below.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import moderngl
import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench" / "soak.py"
CYCLES, WARMUP = 40, 10
MIDDLE = (WARMUP + CYCLES) // 2
# A leak grows with every cycle, so in both halves after warm-up; the resident set otherwise
# moves by a few MiB in one step or another (allocator, driver caches, another test's garbage
# freed late in a long suite: over 200 cycles alone it grows 7 MiB in all, see bench/soak.py).
HALF_GROWTH_KIB = 8 * 1024


def _import_soak():
    spec = importlib.util.spec_from_file_location("bench_soak", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


soak = _import_soak()


@pytest.fixture(scope="module")
def report(gl_session_context: moderngl.Context):
    ctx = gl_session_context
    result = soak.run_soak(  # ~2 loops of the intro
        CYCLES, warmup=WARMUP, step_s=4.1, ctx=ctx, sample_every=MIDDLE
    )
    ctx.enable_only(moderngl.NOTHING)  # as the conftest's `ctx` fixture leaves it
    ctx.blend_func = moderngl.DEFAULT_BLENDING
    ctx.depth_func = "<"
    return result


def test_every_cycle_ran_without_a_gl_error(report):
    assert [r.index for r in report.records] == list(range(1, CYCLES + 1))
    assert report.baseline_problems == []
    assert {r.gl_error for r in report.records} == {"GL_NO_ERROR"}


def test_the_cycles_cover_every_kind_of_save(report):
    labels = {r.label for r in report.records}
    assert {"earth.glsl broken", "noise.glsl broken", "planet.frag broken"} <= labels
    assert any("broken toml" in label for label in labels)
    assert any("broken action" in label for label in labels)
    assert sum(r.broken for r in report.records) == CYCLES // 2


def test_a_broken_save_shows_a_problem_in_the_saved_file(report):
    for record in (r for r in report.records if r.broken):
        assert record.expected_problem, (record.index, record.label, record.problems)
        where = f"{record.path}:{record.error_line}:" if record.error_line else record.path
        assert any(p.startswith(where) for p in record.problems), (record.label, record.problems)


def test_a_good_save_clears_every_problem(report):
    for record in (r for r in report.records if not r.broken):
        assert record.problems == [], (record.index, record.label)


def test_the_picture_stays_the_good_picture(report):
    """Good saves change nothing visible; broken ones keep the last good program/timeline."""
    for image in report.references:
        assert image.std() > 10 and len(np.unique(image.reshape(-1, 3), axis=0)) > 100
    assert [(r.index, r.picture_diff) for r in report.records if r.picture_diff] == []


def test_gl_objects_are_flat_after_warm_up(report):
    warm, end = report.snapshot(WARMUP), report.snapshot(CYCLES)
    assert warm.gl["Program"] > 0 and warm.gl["Texture"] > 0
    assert end.gl == warm.gl
    assert end.wrappers == warm.wrappers


def test_nothing_is_left_after_release(report):
    assert set(report.after_release.values()) == {0}, report.after_release


def test_memory_growth_is_bounded(report):
    warm, middle, end = (report.snapshot(i) for i in (WARMUP, MIDDLE, CYCLES))
    halves = [middle.rss_kib - warm.rss_kib, end.rss_kib - middle.rss_kib]
    assert min(halves) < HALF_GROWTH_KIB, f"KiB grown in each half after warm-up: {halves}"
    assert end.python_objects - warm.python_objects < 100
