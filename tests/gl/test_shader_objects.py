"""Shader objects and the post chain, as a person adds them: a shader file and a scene entry,
no Python. Each test writes its own files into a copy of the bundled intro and looks at what
was drawn (where, what colour, that it moves, that it follows the music)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from sandbox.audio.music_clock import MusicClock
from sandbox.core.project import new_project
from sandbox.engine.engine import Engine
from sandbox.gl.offscreen import Offscreen

pytestmark = pytest.mark.gl

SIZE = (160, 90)
PASSES = ("stars", "milkyway", "sky", "mars", "earth", "clouds", "sun")
SMALL = [f"{name}.resolution=64" for name in PASSES] + ["shadows.resolution=256"]
T = 47.0  # deep space: the camera at (5, 2, 8)-ish looking down -z, nothing in the middle
# The unlit emissive programs the tests add, each a vertex/fragment pair or a fragment alone.
FLAT_FRAG = """#version 330 core
uniform vec3 u_colour; // @param 0..1 = (1.0, 0.0, 1.0) color "Colour"
uniform float u_opacity;
out vec4 f_color;
void main() { f_color = vec4(u_colour, u_opacity); }
"""


@pytest.fixture
def project(tmp_path):
    return new_project(tmp_path / "intro")


def scene_file(project, index: int = 2) -> Path:
    return sorted(project.scenes.glob("*.toml"))[index]


def add_object(project, table: str, index: int = 2, post_free: bool = True) -> None:
    """Append `table` to scene `index`, whose bundled post chain is dropped when `post_free`
    (so a test sees its object's pixels as written)."""
    path = scene_file(project, index)
    text = path.read_text()
    if post_free:
        for post in ("bloom", "grade"):
            text = re.sub(rf'\[\[objects\]\]\nid = "{post}"\n(?:(?!\[\[).*\n?)*', "", text)
        text = text.replace('program = "post/nebula"', 'program = "post/nebula"\nopacity = 0.0')
    path.write_text(text + "\n" + table)


def write_shader(project, name: str, text: str) -> Path:
    path = project.shaders / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def load(ctx, project, sets=()) -> Engine:
    engine = Engine(ctx, project, overrides=[*SMALL, *sets])
    engine.load()
    return engine


def saved(engine: Engine, *paths: Path) -> None:
    """Route a save, and swap in every program it rebuilds (the window's next frames do, as
    each background build is through)."""
    engine.files_changed(set(paths))
    while engine.renderer.programs.build_next():
        pass


def frame(engine: Engine, t: float = T) -> np.ndarray:
    target = Offscreen(engine.ctx, SIZE, samples=1)
    target.use()
    engine.render(t, SIZE)
    image = target.read()
    target.release()
    return image.astype(int)


def magenta(image: np.ndarray) -> np.ndarray:
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (r > 200) & (g < 60) & (b > 200)


SPHERES = """[[objects]]
id = "balls"
type = "shader"
program = "objects/flat"
mesh = "sphere"
count = {count}
position = [0.3, 1.2, -26.0]
scale = 0.8
"""


def test_a_shader_object_on_a_mesh_is_drawn_where_it_stands_and_instanced(ctx, project):
    write_shader(project, "objects/flat.frag", FLAT_FRAG)
    write_shader(
        project,
        "objects/flat.vert",
        """#version 330 core
in vec3 in_position;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
void main() {
    vec3 offset = vec3(float(gl_InstanceID) * 2.5, 0.0, 0.0);  // a row, one ball each
    gl_Position = u_proj * u_view * u_model * vec4(in_position + offset, 1.0);
}
""",
    )
    add_object(project, SPHERES.format(count=1))
    engine = load(ctx, project)
    try:
        assert not engine.problems(), engine.problems()
        one = magenta(frame(engine)).mean()
        assert 0.002 < one < 0.2, one
        assert engine.registry.spec("flat.colour").type == "color"
    finally:
        engine.release()
    add_object(project, SPHERES.format(count=3).replace('"balls"', '"more"'), post_free=False)
    engine = load(ctx, project)
    try:
        three = magenta(frame(engine)).mean()
        assert three > 1.8 * one, (one, three)
        engine.registry.set("flat.colour", (0.0, 1.0, 0.0))
        assert magenta(frame(engine)).mean() == 0.0
    finally:
        engine.release()


def test_a_shadertoy_fragment_runs_as_pasted(ctx, project):
    write_shader(
        project,
        "objects/toy.frag",
        """// pasted from Shadertoy
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    fragColor = vec4(uv.x, uv.y, 0.5 + 0.5 * sin(iTime), 1.0);
}
""",
    )
    add_object(project, '[[objects]]\nid = "toy"\ntype = "shader"\nprogram = "objects/toy"\n'
                        'blend = "alpha"\n')  # fmt: skip
    engine = load(ctx, project)
    try:
        assert not engine.problems(), engine.problems()
        image = frame(engine)
        top_left, bottom_right = image[2, 2], image[-3, -3]
        assert top_left[0] < 20 and top_left[1] > 230, top_left  # uv = (0, 1)
        assert bottom_right[0] > 230 and bottom_right[1] < 20, bottom_right  # uv = (1, 0)
        blue = 255 * (0.5 + 0.5 * np.sin(T))
        assert abs(image[45, 80, 2] - blue) < 4
        assert abs(frame(engine, T + 1.0)[45, 80, 2] - 255 * (0.5 + 0.5 * np.sin(T + 1))) < 4
    finally:
        engine.release()


def test_samplers_bind_baked_textures_by_name_and_channels(ctx, project):
    write_shader(
        project,
        "objects/tex.frag",
        """#version 330 core
in vec2 v_uv;
uniform sampler2D u_tex_mars;
uniform sampler2D iChannel0;
out vec4 f_color;
void main() {
    vec3 a = textureLod(u_tex_mars, vec2(0.5), 20.0).rgb;  // the texture's mean colour
    vec3 b = textureLod(iChannel0, vec2(0.5), 20.0).rgb;
    f_color = vec4(v_uv.x < 0.5 ? a : b, 1.0);
}
""",
    )
    add_object(project, '[[objects]]\nid = "tex"\ntype = "shader"\nprogram = "objects/tex"\n'
                        'channels = ["earth"]\n')  # fmt: skip
    engine = load(ctx, project)
    try:
        assert not engine.problems(), engine.problems()
        image = frame(engine)
        mars = engine.bakes.read("mars")[..., :3].reshape(-1, 3).mean(axis=0)
        earth = engine.bakes.read("earth")[..., :3].reshape(-1, 3).mean(axis=0)
        # Ships and the flare pass in front here and there: the typical pixel of each half.
        left = np.median(image[:, :70].reshape(-1, 3), axis=0)
        right = np.median(image[:, 90:].reshape(-1, 3), axis=0)
        assert np.abs(left - mars).max() < 12, (left, mars)
        assert np.abs(right - earth).max() < 12, (right, earth)
    finally:
        engine.release()


def test_music_uniforms_pulse_with_the_notes(ctx, project):
    write_shader(
        project,
        "objects/pulse.frag",
        """#version 330 core
uniform float u_channel[16];
uniform float u_beat;
out vec4 f_color;
void main() { f_color = vec4(u_channel[9], fract(u_beat), 0.0, 1.0); }
""",
    )
    add_object(project, '[[objects]]\nid = "pulse"\ntype = "shader"\nprogram = "objects/pulse"\n')
    engine = load(ctx, project)
    try:
        clock = MusicClock(engine.song, float(engine.registry.values["music.envelope_decay"]))
        levels = []
        for t in np.linspace(44.0, 48.0, 9):
            image = frame(engine, float(t))
            values = clock.at(float(t))
            assert abs(image[45, 80, 0] - 255 * values.channels[9]) <= 2, t
            assert abs(image[45, 80, 1] - 255 * (values.beat % 1.0)) <= 2, t
            levels.append(values.channels[9])
        assert max(levels) > 0.3 and min(levels) < 0.5 * max(levels), "the drums must pulse"
    finally:
        engine.release()


def test_calendar_actions_move_and_fade_shader_objects(ctx, project):
    write_shader(project, "objects/flat.frag", FLAT_FRAG)
    add_object(
        project,
        SPHERES.format(count=1)
        + """
[[events]]
start = 5.0
end = 6.0
target = "balls"
action = "move_to"
params = [-3.0, 1.2, -26.0]

[[events]]
start = 8.0
end = 9.0
target = "balls"
action = "fade"
params = [0.0]
""",
    )
    engine = load(ctx, project)
    try:

        def centre_x(image):
            xs = np.nonzero(magenta(image))[1]
            return xs.mean() if len(xs) else None

        before, after = centre_x(frame(engine, 44.0)), centre_x(frame(engine, 46.5))
        assert before is not None and after is not None and after < before - 10
        assert centre_x(frame(engine, 49.5)) is None, "faded out"
        assert engine.world(46.5).objects["balls"].position[0] == pytest.approx(-3.0)
    finally:
        engine.release()


def test_the_post_chain_reads_the_frame_and_its_depth(ctx, project):
    write_shader(
        project,
        "post/invert.frag",
        """#version 330 core
in vec2 v_uv;
uniform sampler2D u_scene;
out vec4 f_color;
void main() { f_color = vec4(1.0 - clamp(texture(u_scene, v_uv).rgb, 0.0, 1.0), 1.0); }
""",
    )
    write_shader(
        project,
        "post/depth.frag",
        """#version 330 core
in vec2 v_uv;
uniform sampler2D u_depth;
out vec4 f_color;
void main() { f_color = vec4(vec3(texture(u_depth, v_uv).r < 1.0 ? 1.0 : 0.0), 1.0); }
""",
    )
    write_shader(project, "objects/flat.frag", FLAT_FRAG)
    add_object(project, SPHERES.format(count=1))
    engine = load(ctx, project)
    try:
        plain = frame(engine)
    finally:
        engine.release()
    add_object(project, '[[objects]]\nid = "inv"\ntype = "shader"\nlayer = "post"\n'
                        'program = "post/invert"\n', post_free=False)  # fmt: skip
    engine = load(ctx, project)
    try:
        inverted = frame(engine)
        assert np.abs((255 - inverted) - plain).mean() < 2.0
    finally:
        engine.release()
    add_object(project, '[[objects]]\nid = "d"\ntype = "shader"\nlayer = "post"\n'
                        'program = "post/depth"\n', post_free=False)  # fmt: skip
    engine = load(ctx, project)
    try:
        covered = frame(engine)[..., 0] > 128  # where the scene wrote depth: ball and ships
        ball = magenta(plain)
        assert covered[ball].mean() > 0.95 and covered.mean() < 0.6
    finally:
        engine.release()


FLARE_OFF = ("flare.glare=0.0", "flare.ghost_strength=0.0")


def test_an_opaque_shader_object_hides_the_flare(ctx, project):
    """A big ball between the camera and the sun: the flare (dimmed by the scene's depth at
    the sun) goes. Without the ball, turning the flare off changes the frame; with it, not."""
    write_shader(project, "objects/flat.frag", FLAT_FRAG)
    engine = load(ctx, project)
    try:
        world = engine.world(12.0)
        sun, camera = np.array(world.sun.direction), np.array(world.camera.position)
    finally:
        engine.release()

    def flare_share(project) -> float:
        frames = []
        for sets in ((), FLARE_OFF):
            engine = load(ctx, project, sets)
            try:
                frames.append(frame(engine, 12.0))
            finally:
                engine.release()
        return float((np.abs(frames[0] - frames[1]).max(axis=2) > 8).mean())

    assert flare_share(project) > 0.05, "the flare shows where nothing hides the sun"
    where = [float(v) for v in camera + sun * 6.0]
    table = SPHERES.format(count=1).replace("[0.3, 1.2, -26.0]", str(where))
    add_object(project, table.replace("scale = 0.8", "scale = 1.5"), index=0, post_free=False)
    assert flare_share(project) < 0.002, "the ball hides the sun: no flare"


def test_an_opaque_shader_object_casts_a_shadow(ctx, project):
    """The same ball on the Martian ground at sunrise, opaque (in the shadow map) and alpha
    (not): only the ground behind it, towards the camera, darkens."""
    write_shader(project, "objects/flat.frag", FLAT_FRAG)
    frames = {}
    for blend in ("opaque", "alpha"):
        table = SPHERES.format(count=1).replace("[0.3, 1.2, -26.0]", "[0.0, 30.5, -5.0]")
        table = table.replace("scale = 0.8", f'scale = 0.3\nblend = "{blend}"')
        add_object(project, table.replace('"balls"', f'"ball_{blend}"'), index=0)
        engine = load(ctx, project)
        try:
            frames[blend] = frame(engine, 12.0)
        finally:
            engine.release()
        project = new_project(project.root.parent / f"again_{blend}")
        write_shader(project, "objects/flat.frag", FLAT_FRAG)
    cast, free = frames["opaque"], frames["alpha"]
    assert magenta(cast).mean() > 0.002 and np.array_equal(magenta(cast), magenta(free))
    darker = (free - cast).max(axis=2) > 10
    assert darker.sum() >= 8, "the shadow must show on the ground"
    ball_rows = np.nonzero(magenta(cast))[0]
    assert np.nonzero(darker)[0].min() >= ball_rows.min(), "on the ground, not in the sky"
    assert ((cast - free).max(axis=2) > 10).mean() < 0.0005, "nothing lightens"


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ('program = "objects/missing"\n', "no file shaders/objects/missing.frag"),
        ('program = "objects/flat"\nchannels = ["nothing"]\n', "no baked texture 'nothing'"),
        ('program = "objects/flat"\nlayer = "post"\nmesh = "sphere"\n', "fullscreen pass"),
        ('program = "../outside"\n', "no extension, no .."),
        ('program = "objects/flat"\nchannels = ["scene"]\n', "only for layer"),
    ],
)
def test_a_bad_shader_object_is_reported_at_its_scene_line(ctx, project, table, message):
    write_shader(project, "objects/flat.frag", FLAT_FRAG)
    path = scene_file(project)
    line = path.read_text().count("\n") + 2
    add_object(project, f'[[objects]]\nid = "bad"\ntype = "shader"\n{table}', post_free=False)
    engine = load(ctx, project)
    try:
        found = [p for p in engine.problems() if message in p.message]
        assert found, [str(p) for p in engine.problems()]
        assert found[0].path == str(path) and line <= found[0].line <= line + 6
    finally:
        engine.release()


def test_saving_a_shader_object_reloads_it_and_a_broken_save_keeps_the_last_good(ctx, project):
    frag = write_shader(project, "objects/flat.frag", FLAT_FRAG)
    add_object(project, SPHERES.format(count=1))
    engine = load(ctx, project)
    try:
        full = magenta(frame(engine)).mean()
        assert full > 0.002
        frag.write_text(FLAT_FRAG.replace("u_colour, u_opacity", "vec3(0.0, 1.0, 0.0), 1.0"))
        saved(engine, frag)
        green = frame(engine)
        assert magenta(green).mean() == 0.0
        frag.write_text(FLAT_FRAG.replace("void main()", "void main() { oops; }\nvoid other()"))
        saved(engine, frag)
        assert any("flat.frag" in p.path for p in engine.problems())
        assert np.array_equal(frame(engine), green), "the last good program keeps drawing"
        # A vertex shader of its own, saved later, replaces the mesh's default one.
        vert = write_shader(
            project,
            "objects/flat.vert",
            """#version 330 core
in vec3 in_position;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
void main() { gl_Position = u_proj * u_view * u_model * vec4(in_position * 0.3, 1.0); }
""",
        )
        frag.write_text(FLAT_FRAG)
        saved(engine, frag, vert)
        assert not engine.problems(), engine.problems()
        assert 0.0 < magenta(frame(engine)).mean() < 0.3 * full
        vert.unlink()  # back to the mesh's default vertex shader
        saved(engine, vert)
        assert magenta(frame(engine)).mean() == pytest.approx(full)
    finally:
        engine.release()
