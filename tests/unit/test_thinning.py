"""Thinning a recorded control to keys and snapping them to the beat grid (pure)."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sandbox.timeline.thinning import grid_lines, rdp, snap, thin, value_at


def test_a_straight_ramp_thins_to_its_two_ends():
    samples = [(i / 60, i / 60 * 0.5) for i in range(121)]  # two seconds at 60 frames/s
    assert rdp(samples, 1e-6) == [0, 120]
    assert thin(samples, 1e-6) == [samples[0], samples[-1]]


def test_a_ramp_up_and_down_keeps_its_corner():
    up = [(i / 10, i / 10) for i in range(11)]
    down = [(1 + i / 10, 1 - i / 10) for i in range(1, 11)]
    assert thin(up + down, 0.01) == [(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)]


def test_a_sine_keeps_few_keys_within_tolerance():
    samples = [(i / 60, math.sin(i / 60 * math.pi)) for i in range(241)]  # two periods
    keys = thin(samples, 0.02)
    assert len(keys) <= len(samples) // 6  # 33 of 241
    # Every sample stays within the tolerance of the line through the keys.
    worst = max(abs(value_at(keys, t) - v) for t, v in samples)
    assert worst <= 0.02 + 1e-9


def test_keys_snap_to_the_grid_on_the_recorded_curve():
    beats = [0.0, 0.5, 1.0, 1.5, 2.0]  # 120 bpm
    assert grid_lines(beats, 2) == [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
    assert snap(0.6, grid_lines(beats, 2)) == 0.5 and snap(0.7, grid_lines(beats, 2)) == 0.75
    samples = [(0.05, 0.0), (0.98, 1.0), (1.93, 0.0)]
    keys = thin(samples, 0.01, beats, division=1)
    assert [t for t, _ in keys] == [0.0, 1.0, 2.0]
    assert keys[1][1] == pytest.approx(value_at(samples, 1.0))  # on the line played
    assert keys[0][1] == 0.0 and keys[2][1] == 0.0  # held beyond the ends


def test_two_keys_on_one_line_become_one():
    samples = [(0.0, 0.0), (0.45, 1.0), (0.55, 0.0), (1.0, 0.0)]
    keys = thin(samples, 0.01, [0.0, 0.5, 1.0], division=1)
    assert [t for t, _ in keys] == [0.0, 0.5, 1.0]


def test_nothing_recorded_is_no_keys():
    assert thin([], 0.1) == [] and rdp([], 0.1) == []


@given(
    st.lists(
        st.tuples(st.floats(0, 100), st.floats(-1e3, 1e3)),
        min_size=1,
        max_size=60,
        unique_by=lambda s: s[0],
    ),
    st.floats(0.0, 10.0),
)
def test_thinning_keeps_the_ends_and_the_tolerance(samples, tolerance):
    ordered = sorted(samples)
    keys = thin(ordered, tolerance)
    assert keys[0] == ordered[0] and keys[-1] == ordered[-1]
    assert all(a[0] < b[0] for a, b in itertools.pairwise(keys))
    for t, v in ordered:
        assert abs(value_at(keys, t) - v) <= tolerance + 1e-6 * (1 + abs(v))


def test_a_stepped_value_keeps_every_change_with_its_own_value():
    samples = [(0.0, 2.0), (0.1, 2.0), (0.26, 3.0), (0.3, 3.0), (0.74, 1.0), (0.9, 1.0)]
    assert thin(samples, 0.0, stepped=True) == [(0.0, 2.0), (0.26, 3.0), (0.74, 1.0)]
    assert thin(samples, 0.0, [0.0, 1.0], division=4, stepped=True) == [
        (0.0, 2.0),
        (0.25, 3.0),
        (0.75, 1.0),
    ]
