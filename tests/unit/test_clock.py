"""The clock: play/pause/seek/speed/loop with a fake time source."""

from sandbox.live.clock import Clock, LoopRegion


class FakeTime:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_play_pause_seek_speed():
    source = FakeTime()
    clock = Clock(75.0, source)
    assert clock.time == 0.0
    clock.play()
    source.now += 2.0
    assert clock.time == 2.0
    clock.set_speed(2.0)
    source.now += 1.0
    assert clock.time == 4.0
    clock.pause()
    source.now += 5.0
    assert clock.time == 4.0
    clock.seek(70.0)
    clock.play()
    source.now += 10.0
    assert clock.time == 75.0 and clock.at_end
    clock.seek(-3)
    assert clock.time == 0.0


def test_loop_region_wraps():
    source = FakeTime()
    clock = Clock(75.0, source)
    clock.set_loop(LoopRegion(10.0, 20.0))
    assert clock.time == 10.0
    clock.play()
    source.now += 12.0
    assert abs(clock.time - 12.0) < 1e-9


def test_speed_is_bounded():
    clock = Clock(10.0, FakeTime())
    clock.set_speed(100.0)
    assert clock.speed == 4.0
    clock.set_speed(0.0)
    assert clock.speed == 0.1
