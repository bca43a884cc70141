"""Recording what the controls play as keys of the parameters' animation.

With recording armed and the intro playing, every value a mapped control writes is a sample
(the clock's time, the value). When the controls have been still for a moment (the gesture's
end, `sandbox.live.midi.controls.GESTURE_IDLE_S`), or recording is disarmed, each parameter's
take becomes keys: thinned to the few that keep the curve and snapped to the music's beat grid
(`sandbox.timeline.thinning`), they replace that parameter's keys over the span touched, one
undo step each, written to the scene files at once (`TimelineEditor.replace_keys`). While a
parameter is being recorded its live value is drawn, not its old keys (`held`).
"""

from __future__ import annotations

from typing import Any

from sandbox.core.params import Value
from sandbox.files.key_edit import NewKey
from sandbox.timeline.thinning import Sample, thin

TOLERANCE = 0.004  # of the parameter's range: the most a thinned curve strays from the take
OPEN_RANGE_TOLERANCE = 0.004  # in value units, for a parameter without a range
DIVISION = 4  # keys snap to the beat's quarters
RECORDABLE = ("float", "int", "bool")


class Recording:
    """The armed state and the takes in progress, on a workbench `wb` (its registry, clock,
    music tempo map and timeline editor)."""

    def __init__(self, wb: Any):
        self.wb = wb
        self.armed = False
        self.takes: dict[str, list[Sample]] = {}

    @property
    def held(self) -> set[str]:
        """Parameters whose take is in progress: the engine draws their live value."""
        return set(self.takes)

    def toggle(self) -> None:
        """Arm or disarm; disarming ends the takes in progress."""
        self.armed = not self.armed
        if not self.armed:
            self.finish({})
        self.wb.notice = "recording armed: play, and move a mapped control" if self.armed else (
            "recording off")  # fmt: skip

    def sample(self, param_id: str, value: Value) -> None:
        """A value a control wrote (the controls' `on_value`)."""
        spec = self.wb.registry.specs.get(param_id)
        if not self.armed or not self.wb.clock.playing or spec is None:
            return
        if spec.type not in RECORDABLE:
            return
        take = self.takes.setdefault(param_id, [])
        t = self.wb.clock.time
        if take and t < take[-1][0]:  # the loop went round: what was played so far is a take
            self.finish({}, only=param_id)
            take = self.takes.setdefault(param_id, [])
        take.append((t, float(value)))

    def finish(self, before: dict[str, Value], only: str | None = None) -> None:
        """The takes become keys. `before`: the values the controls found (the take is the
        animation, not a new tuned value, so the tuned value goes back to it)."""
        done = [p for p in self.takes if only is None or p == only]
        for param_id in done:
            samples = self.takes.pop(param_id)
            spec = self.wb.registry.specs.get(param_id)
            if spec is None or not samples:
                continue
            if param_id in before:
                self.wb.registry.set(param_id, before[param_id])
            self._write(spec, samples)

    def _write(self, spec: Any, samples: list[Sample]) -> None:
        stepped = spec.type != "float"
        ranged = spec.min is not None and spec.max is not None and spec.max > spec.min
        tolerance = TOLERANCE * (spec.max - spec.min) if ranged else OPEN_RANGE_TOLERANCE
        start, end = samples[0][0], samples[-1][0]
        tempo = self.wb.tempo
        beats = [line.seconds for line in tempo.beat_grid(start - 4.0, end + 4.0)] if tempo else []
        keys = thin(samples, tolerance, beats, DIVISION, stepped=stepped)
        span = (min(start, keys[0][0]), max(end, keys[-1][0]))
        interpolation = "step" if stepped else None
        new = [NewKey(t, (v,), interpolation) for t, v in keys]
        label = f"record {spec.id} ({len(new)} keys)"
        if self.wb.events.replace_keys(spec.id, new, span, label):
            self.wb.notice = f"recorded {spec.id}: {len(new)} keys from {len(samples)} samples"
