"""The soundtrack: MIDI loading with a tempo map, a numpy synthesiser, clock-following playback.

Pure numpy and mido: nothing here imports GL; the sound output runs in a process of its own
(output_process.py, miniaudio).
"""

from sandbox.audio.midi import GridLine, Song, TempoMap, TimeSignature, load_midi, parse_midi
from sandbox.audio.playback import AudioPlayer, Backend, SilentBackend, open_backend
from sandbox.audio.synth import Rendered, SynthSettings, render_cached, render_song
from sandbox.audio.wav import read_wav, write_wav

__all__ = [
    "AudioPlayer",
    "Backend",
    "GridLine",
    "Rendered",
    "SilentBackend",
    "Song",
    "SynthSettings",
    "TempoMap",
    "TimeSignature",
    "load_midi",
    "open_backend",
    "parse_midi",
    "read_wav",
    "render_cached",
    "render_song",
    "write_wav",
]
