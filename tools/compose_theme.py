"""Write the intro's original theme, `music/theme.mid`: a slow, ominous march in D minor.

Two bars of silence at 60 BPM (8 s) for the sunrise, then 96 BPM:
  bars  1-4   drone, bass ostinato, timpani-like toms; the choir creeps in      (8-18 s)
  bars  5-12  theme on a theremin-like lead, marching snare and kick          (18-38 s)
  bars 13-20  theme again, brass an octave below, string ostinato, hi-hats    (38-58 s)
  bar  21     one bar of 2/4: a snare roll                                     (58-59 s)
  bars 22-25  climax an octave up, organ, full kit; slowing to 88 BPM        (59-69 s)
  bar  26     final D minor chord with the Martian tritone, 76 BPM, to 75 s    (69-75 s)
The melody leans on the raised fourth (G#) against D minor for its alien colour.
Bar numbers above count from the music's start; in the file they are 2 higher.

Run: python tools/compose_theme.py [--out music/theme.mid]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mido

TPB = 480  # ticks per quarter note
BAR = 4 * TPB
START = 2 * BAR  # the music starts after two silent bars at 60 BPM = 8 s
END_S = 75.0

# channel: (track name, General MIDI program, volume CC7, pan CC10)
BASS, LEAD, CHOIR, STRINGS, BRASS, ORGAN, DRONE, DRUMS = 0, 1, 2, 3, 4, 5, 6, 9
PARTS = {
    BASS: ("Bass", 33, 112, 64),
    LEAD: ("Theremin", 80, 110, 60),
    CHOIR: ("Choir", 52, 92, 40),
    STRINGS: ("Strings", 48, 84, 88),
    BRASS: ("Brass", 61, 96, 50),
    ORGAN: ("Organ", 19, 70, 74),
    DRONE: ("Drone", 89, 100, 64),
    DRUMS: ("Drums", 0, 110, 64),
}

# Chords as (bass root, upper voicing); a bar holds one chord or two half-bar chords.
DM = (38, (57, 62, 65))
BB = (34, (58, 62, 65))
GM = (31, (58, 62, 67))
AM = (33, (57, 61, 64))
DM_TRITONE = (26, (50, 57, 62, 65, 68))

THEME = [  # (pitch or None for a rest, beats), one list per bar
    [(62, 1.5), (64, 0.5), (65, 1), (69, 1)],
    [(68, 2), (69, 1), (65, 1)],
    [(64, 1.5), (65, 0.5), (62, 1), (61, 1)],
    [(62, 3), (None, 1)],
    [(69, 1.5), (70, 0.5), (69, 1), (65, 1)],
    [(74, 2), (73, 1), (70, 1)],
    [(69, 1), (68, 1), (65, 1), (64, 1)],
    [(62, 2), (57, 2)],
]
THEME_CHORDS = [[DM], [BB], [GM, AM], [DM], [DM], [BB], [AM], [DM]]
CLIMAX = [
    [(74, 1.5), (76, 0.5), (77, 1), (81, 1)],
    [(80, 2), (81, 1), (77, 1)],
    [(76, 1), (77, 1), (73, 1), (70, 1)],
    [(69, 2), (73, 1), (76, 1)],
]
CLIMAX_CHORDS = [[DM], [BB], [GM, AM], [AM]]
INTRO_CHORDS = [[DM], [DM], [BB], [AM]]

KICK, SNARE, HAT, OPEN_HAT, CRASH, CRASH2 = 36, 38, 42, 46, 49, 57
TOMS = (50, 48, 47, 45, 43, 41)  # high to low


def bar_tick(bar: int) -> int:
    """First tick of a music bar (1-based); bar 21 is the single bar of 2/4."""
    if bar <= 21:
        return START + (bar - 1) * BAR
    return START + 20 * BAR + BAR // 2 + (bar - 22) * BAR


class Score:
    """Notes per channel as (on tick, off tick, pitch, velocity)."""

    def __init__(self) -> None:
        self.notes: dict[int, list[tuple[int, int, int, int]]] = {ch: [] for ch in PARTS}

    def note(self, ch: int, bar: int, beat: float, beats: float, pitch: int, vel: int) -> None:
        """Add a note at a 0-based `beat` of a music bar, `beats` long."""
        on = bar_tick(bar) + round(beat * TPB)
        off = on + max(1, round(beats * TPB) - (8 if ch != DRUMS else 0))  # slight détaché
        self.notes[ch].append((on, off, pitch, max(1, min(127, vel))))

    def hit(self, bar: int, beat: float, pitch: int, vel: int) -> None:
        """A drum hit (drums ignore note length)."""
        self.note(DRUMS, bar, beat, 0.25, pitch, vel)


def melody(score: Score, ch: int, first_bar: int, bars: list, shift: int, vel: int) -> None:
    """Write a melody, accenting each bar's first note."""
    for i, notes in enumerate(bars):
        beat = 0.0
        for pitch, beats in notes:
            if pitch is not None:
                score.note(ch, first_bar + i, beat, beats, pitch + shift, vel + (8 * (beat == 0)))
            beat += beats


def chord_halves(chords: list) -> list[tuple[float, float, tuple[int, tuple[int, ...]]]]:
    """(start beat, length, chord) for each chord of a bar."""
    span = 4.0 / len(chords)
    return [(i * span, span, chord) for i, chord in enumerate(chords)]


def harmony(score: Score, first_bar: int, progression: list, parts: dict[int, int]) -> None:
    """Bass ostinato, choir, strings and organ over a chord progression; `parts` ch → velocity."""
    for i, chords in enumerate(progression):
        bar = first_bar + i
        for start, span, (root, upper) in chord_halves(chords):
            if BASS in parts:
                v = parts[BASS]
                # A limping march figure: long-short on the root, then the fifth an octave up.
                for beat, length, pitch, acc in (
                    (0, 0.7, root, 10), (0.75, 0.25, root, 0), (1, 0.9, root + 7, 4),
                ):  # fmt: skip
                    if beat < span:
                        score.note(BASS, bar, start + beat, length, pitch, v + acc)
                if span == 4.0:
                    score.note(BASS, bar, 2, 0.7, root, v + 6)
                    score.note(BASS, bar, 2.75, 0.25, root, v)
                    score.note(BASS, bar, 3, 0.9, root + 6, v + 2)  # the tritone, a lurch
            if CHOIR in parts:
                for pitch in upper:
                    score.note(CHOIR, bar, start, span, pitch, parts[CHOIR])
            if ORGAN in parts:
                for pitch in (root + 12, *upper):
                    score.note(ORGAN, bar, start, span, pitch, parts[ORGAN])
            if STRINGS in parts:
                figure = (upper[0] + 12, upper[1] + 12, upper[2] + 12, upper[1] + 12)
                for k in range(int(span * 2)):
                    pitch = figure[k % 4]
                    score.note(STRINGS, bar, start + k * 0.5, 0.5, pitch, parts[STRINGS])


def drums(score: Score) -> None:
    """The kit: toms alone at first, the march from bar 5, hats from 13, everything at 22."""
    for bar in range(1, 5):  # timpani-like toms, growing
        for beat in (0, 2):
            score.hit(bar, beat, 41, 60 + bar * 9)
    for k in range(8):  # a soft roll into the theme
        score.hit(4, 2 + k * 0.25, SNARE, 30 + k * 7)
    for bar in range(5, 21):
        score.hit(bar, 0, KICK, 96)
        score.hit(bar, 2, KICK, 88)
        for beat, vel in ((0, 92), (0.75, 58), (1, 70), (1.5, 56), (2, 88), (2.75, 58), (3, 68)):
            score.hit(bar, beat, SNARE, vel + (bar >= 13) * 8)
        if bar >= 13:
            score.hit(bar, 2.5, KICK, 70)
            for k in range(8):
                score.hit(bar, k * 0.5, HAT, 44 + 10 * (k % 2 == 0))
        if bar in (8, 12):
            for k in range(4):
                score.hit(bar, 3 + k * 0.25, SNARE, 60 + k * 10)
        elif bar in (16, 20):
            for k, tom in enumerate(TOMS):
                score.hit(bar, 2.5 + k * 0.25, tom, 84 + k * 4)
        else:
            score.hit(bar, 3.5, SNARE, 64)
    for bar in (5, 13, 17):
        score.hit(bar, 0, CRASH, 100)
    for k in range(8):  # bar 21, 2/4: a crescendo roll
        score.hit(21, k * 0.25, SNARE, 50 + k * 10)
    score.hit(21, 0, KICK, 90)
    for bar in range(22, 26):
        score.hit(bar, 0, CRASH if bar % 2 == 0 else CRASH2, 110)
        for beat in range(4):
            score.hit(bar, beat, KICK, 104)
        for beat in (1, 3):
            score.hit(bar, beat, SNARE, 110)
        for beat in (0.75, 1.75, 2.75):
            score.hit(bar, beat, SNARE, 52)
        for k in range(7):
            score.hit(bar, k * 0.5, HAT, 60)
        score.hit(bar, 3.5, OPEN_HAT, 70)
    for k, tom in enumerate(TOMS):
        score.hit(25, 2.5 + k * 0.25, tom, 96 + k * 4)
    for pitch in (KICK, CRASH, CRASH2, 41):
        score.hit(26, 0, pitch, 120)


def compose() -> Score:
    """The whole score."""
    s = Score()
    for first in (1, 5, 9, 13, 17):  # a low drone, four bars at a time
        for pitch in (26, 33):
            s.note(DRONE, first, 0, 16, pitch, 70 + first * 2)
    harmony(s, 1, INTRO_CHORDS[:2], {BASS: 70})
    harmony(s, 3, INTRO_CHORDS[2:], {BASS: 76, CHOIR: 50})
    harmony(s, 5, THEME_CHORDS, {BASS: 86, CHOIR: 62})
    melody(s, LEAD, 5, THEME, 0, 88)
    harmony(s, 13, THEME_CHORDS, {BASS: 94, CHOIR: 72, STRINGS: 66})
    melody(s, LEAD, 13, THEME, 0, 96)
    melody(s, BRASS, 13, THEME, -12, 80)
    for pitch in (33, 45):  # bar 21: hold the dominant under the roll
        s.note(BASS, 21, 0, 2, pitch, 100)
    for pitch in AM[1]:
        s.note(CHOIR, 21, 0, 2, pitch, 80)
        s.note(STRINGS, 21, 0, 2, pitch + 12, 80)
    harmony(s, 22, CLIMAX_CHORDS, {BASS: 104, CHOIR: 84, STRINGS: 80, ORGAN: 76})
    melody(s, LEAD, 22, CLIMAX, 0, 104)
    melody(s, BRASS, 22, CLIMAX, -12, 98)
    root, upper = DM_TRITONE
    for ch, pitches, vel in (
        (BASS, (root, root + 12), 110), (CHOIR, upper, 90), (ORGAN, upper, 84),
        (BRASS, (50, 57, 62), 100), (STRINGS, tuple(p + 12 for p in upper), 84), (LEAD, (74,), 104),
    ):  # fmt: skip
        for pitch in pitches:
            s.note(ch, 26, 0, 5, pitch, vel)
    drums(s)
    return s


def tempo_track(end_tick: int) -> mido.MidiTrack:
    """Track 0: name, time signatures and tempo changes."""
    events = [
        (0, mido.MetaMessage("track_name", name="Martian March (tempo)")),
        (0, mido.MetaMessage("time_signature", numerator=4, denominator=4)),
        (0, mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(60))),
        (START, mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(96))),
        (bar_tick(21), mido.MetaMessage("time_signature", numerator=2, denominator=4)),
        (bar_tick(22), mido.MetaMessage("time_signature", numerator=4, denominator=4)),
        (bar_tick(25), mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(88))),
        (bar_tick(26), mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(76))),
    ]
    return _track(events, end_tick)


def end_tick() -> int:
    """The tick at END_S seconds (the last tempo, 76 BPM, holds from bar 26)."""
    t26 = 8.0 + 20 * 2.5 + 1.25 + 3 * 2.5 + 4 * 60 / 88
    return bar_tick(26) + round((END_S - t26) * 76 / 60 * TPB)


def part_track(ch: int, notes: list[tuple[int, int, int, int]], end: int) -> mido.MidiTrack:
    """One instrument's track: name, program, volume, pan and its notes."""
    name, program, volume, pan = PARTS[ch]
    events = [
        (0, mido.MetaMessage("track_name", name=name)),
        (0, mido.Message("program_change", channel=ch, program=program)),
        (0, mido.Message("control_change", channel=ch, control=7, value=volume)),
        (0, mido.Message("control_change", channel=ch, control=10, value=pan)),
    ]
    offs = [
        (off, mido.Message("note_off", channel=ch, note=p, velocity=0)) for _, off, p, _ in notes
    ]
    ons = [(on, mido.Message("note_on", channel=ch, note=p, velocity=v)) for on, _, p, v in notes]
    return _track(events + offs + ons, end)  # offs first so a repeated pitch is not cut short


def _track(events: list[tuple[int, mido.Message]], end: int) -> mido.MidiTrack:
    track = mido.MidiTrack()
    now = 0
    for tick, msg in sorted(events, key=lambda e: e[0]):  # stable: keeps offs before ons
        track.append(msg.copy(time=tick - now))
        now = tick
    track.append(mido.MetaMessage("end_of_track", time=max(0, end - now)))
    return track


def build() -> mido.MidiFile:
    """The theme as a format 1 MidiFile."""
    score = compose()
    end = end_tick()
    mid = mido.MidiFile(type=1, ticks_per_beat=TPB)
    mid.tracks.append(tempo_track(end))
    for ch, notes in score.notes.items():
        mid.tracks.append(part_track(ch, notes, end))
    return mid


def main(argv: list[str] | None = None) -> int:
    """Write the theme and print its size and length."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = Path(__file__).resolve().parents[1] / "music" / "theme.mid"
    parser.add_argument("--out", type=Path, default=default)
    args = parser.parse_args(argv)
    mid = build()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    mid.save(args.out)
    notes = sum(len(t) for t in mid.tracks)
    print(f"{args.out}: {args.out.stat().st_size} bytes, {mid.length:.2f} s, {notes} events")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
