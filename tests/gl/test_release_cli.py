"""The release commands end to end on a copy of the bundled intro: audio, export, budget (a
real release build; `sandbox release` itself is tested in tests/player), render (video with
its music, and a PNG sequence)."""

import json
import math
import re
from pathlib import Path

import imageio_ffmpeg
import mido
import numpy as np
import pytest
from PIL import Image

from sandbox.audio.wav import read_wav
from sandbox.cli import main
from sandbox.core.project import new_project, open_project
from sandbox.engine.engine import Engine
from sandbox.engine.offline import probe
from sandbox.gl.context import headless_context
from sandbox.gl.offscreen import Offscreen

pytestmark = pytest.mark.gl

PASSES = ("stars", "milkyway", "sky", "mars", "earth", "clouds", "sun")
FAST = [f"--set={name}.resolution=64" for name in PASSES]


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    return new_project(tmp_path_factory.mktemp("release") / "intro").root


def test_audio_renders_any_midi_file_to_wav(tmp_path):
    midi = mido.MidiFile(ticks_per_beat=480)
    track = mido.MidiTrack()
    midi.tracks.append(track)
    track += [
        mido.Message("note_on", note=60, velocity=100, time=480),  # starts at 0.5 s (120 BPM)
        mido.Message("note_off", note=60, velocity=0, time=480),
    ]
    midi.save(tmp_path / "one.mid")
    out = tmp_path / "one.wav"
    assert main(["audio", "--midi", str(tmp_path / "one.mid"), "--out", str(out)]) == 0
    pcm, rate = read_wav(out)
    assert 1.0 <= len(pcm) / rate <= 3.5
    assert np.abs(pcm[: int(0.45 * rate)]).max() == 0.0, "silent before the note"
    assert np.abs(pcm[int(0.5 * rate) : int(0.9 * rate)]).max() > 0.05


def test_audio_names_a_corrupt_midi_file(tmp_path, capsys):
    bad = tmp_path / "bad.mid"
    bad.write_bytes(b"MThd\x00\x00\x00\x06garbage")
    assert main(["audio", "--midi", str(bad), "--out", str(tmp_path / "x.wav")]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "Traceback" not in err
    assert not (tmp_path / "x.wav").exists()


def test_export_writes_the_players_data_and_json(project, tmp_path, capsys):
    out = tmp_path / "export"
    assert main(["export", str(project), "--out", str(out), "--set", "earth.fraction=0.3"]) == 0
    assert capsys.readouterr().out.split() == ["wrote", str(out / "intro_data.c"),
                                               "wrote", str(out / "intro_params.json")]  # fmt: skip
    data = json.loads((out / "intro_params.json").read_text())
    assert data["params"]["earth.fraction"]["value"] == 0.3
    assert len(data["events"]) > 10 and data["ship_seeds"]
    source = (out / "intro_data.c").read_text()
    assert source.startswith(f'#line 1 "{out / "intro_data.c"}"\n')
    for symbol in ("intro_param_steps[]", "intro_params[]", "intro_param_count"):
        assert symbol in source  # the parts the player's data/data.h declares
    assert '"u_time"' not in source  # the release's short names are applied


def test_export_refuses_a_project_with_problems_and_keeps_the_last_export(tmp_path, capsys):
    broken = new_project(tmp_path / "broken").root
    out = tmp_path / "export"
    assert main(["export", str(broken), "--out", str(out), *FAST]) == 0
    kept = {p.name: p.read_text() for p in out.iterdir()}
    shader = broken / "shaders" / "objects" / "planet.frag"
    shader.write_text(shader.read_text() + "\nthis is not glsl;\n")
    capsys.readouterr()
    assert main(["export", str(broken), "--out", str(out), *FAST]) == 1
    err = capsys.readouterr().err
    assert re.search(rf"^{re.escape(str(shader))}:\d+: ", err, re.M), err
    assert "nothing was compiled" in err and "Traceback" not in err
    assert {p.name: p.read_text() for p in out.iterdir()} == kept


def test_budget_reports_a_real_build_against_64_kib(project, capsys):
    assert main(["budget", str(project), *FAST]) == 0
    out = capsys.readouterr().out
    assert "of 65,536" in out and "headroom" in out
    for part in ("code + ELF", "params", "timeline", "audio", "render", "stub"):
        assert part in out
    assert "item (defined in)" not in out


def test_budget_detail_lists_functions_and_data_items(project, capsys):
    assert main(["budget", str(project), "--detail", "400", *FAST]) == 0
    out = capsys.readouterr().out
    detail = out[out.index("item (defined in)") :]
    assert "play() (app/play.c)" in detail  # a C function and its file
    assert "shaders/objects/planet.frag" in detail  # a shader of the render part
    assert "intro_params" in detail and "dynamic linking" in detail
    assert detail.splitlines()[-1].startswith("by part: code ")


def stills(project: Path, times, size: tuple[int, int]) -> dict[float, np.ndarray]:
    """What `sandbox still --time T --size WxH` draws at each time (the same engine and
    target), with the FAST settings of these tests."""
    engine = Engine(headless_context(), open_project(project), overrides=[s[6:] for s in FAST])
    engine.load()
    target = Offscreen(engine.ctx, size)
    frames = {}
    for t in times:
        target.use()
        engine.render(t, size)
        frames[t] = target.read()
    target.release()
    engine.release()
    return frames


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return math.inf if mse == 0 else 10 * math.log10(255.0**2 / mse)


def test_render_a_range_to_video_with_music(project, tmp_path):
    """The video's frames are `sandbox still`'s at the same times, through H.264: each decoded
    frame is close to the still of its own time, and closer to it than to its neighbours'
    (ships lift off at 11 s)."""
    out = tmp_path / "part.mp4"
    argv = ["render", str(project), "--out", str(out), "--size", "128x72", "--fps", "4"]
    assert main([*argv, "--from", "11", "--to", "12", *FAST]) == 0
    info = probe(out)
    assert (info.width, info.height, info.frames) == (128, 72, 4)
    assert info.audio_seconds == pytest.approx(1.0, abs=0.05), "the music is muxed in"
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    decoded = [np.frombuffer(f, np.uint8).reshape(72, 128, 3) for f in reader]
    assert meta["size"] == (128, 72) and len(decoded) == 4
    times = [11.0 + n / 4 for n in range(-1, 5)]
    expected = stills(project, times, (128, 72))
    for n, frame in enumerate(decoded):
        own = psnr(frame, expected[times[n + 1]])
        neighbours = max(psnr(frame, expected[times[n]]), psnr(frame, expected[times[n + 2]]))
        print(f"frame {n}: {own:.1f} dB against its still, {neighbours:.1f} against a neighbour's")
        assert own >= 30.0 and own > neighbours, n


def test_render_frames_to_png_sequence(project, tmp_path):
    """Lossless: each PNG is exactly what `sandbox still` draws at its frame's time."""
    folder = tmp_path / "frames"
    argv = ["render", str(project), "--frames", str(folder), "--size", "64x36", "--fps", "4"]
    assert main([*argv, "--from", "30", "--to", "31", *FAST]) == 0
    names = sorted(p.name for p in folder.glob("*.png"))
    assert names == [f"frame_{n:06d}.png" for n in range(120, 124)]
    expected = stills(project, [n / 4 for n in range(120, 124)], (64, 36))
    for n, name in zip(range(120, 124), names, strict=True):
        frame = np.asarray(Image.open(folder / name).convert("RGB"))
        assert frame.shape == (36, 64, 3)
        assert np.array_equal(frame, expected[n / 4]), f"{name}: {psnr(frame, expected[n / 4])}"


def test_render_rejects_a_range_outside_the_intro(project, capsys):
    assert main(["render", str(project), "--from", "70", "--to", "90", *FAST]) == 2
    assert "--from 70" in capsys.readouterr().err
