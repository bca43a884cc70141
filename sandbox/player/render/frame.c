/* Frame uniforms and texture lookup. */
#include "render/frame.h"

#include <string.h>

#include "render/bake.h"
#include "data/render.h"
#include "gl/programs.h"
#include "gl/textures.h"

void frame_uniforms(const Frame *frame, GLuint program) {
    uniform_mat4(program, "u_view", frame->view);
    uniform_mat4(program, "u_proj", frame->proj);
    uniform_3f(program, "u_camera_pos", frame->camera_pos);
    uniform_3fv(program, "u_light_dir", frame->light_dir);
    uniform_3f(program, "u_light_color", frame->light_color);
    uniform_3f(program, "u_ambient_light", frame->ambient_light);
    uniform_1f(program, "u_time", frame->time);
    uniform_2f(program, "u_resolution", frame->width, frame->height);
    uniform_1f(program, "u_beat", frame->music.beat);
    uniform_1f(program, "u_bar", frame->music.bar);
    float channels[MUSIC_CHANNELS];
    for (int c = 0; c < MUSIC_CHANNELS; ++c) channels[c] = (float)frame->music.channels[c];
    uniform_1fv(program, "u_channel", channels, MUSIC_CHANNELS);
    uniform_1f(program, "u_near", render_constants.near);
    uniform_1f(program, "u_far", render_constants.far);
}

GLuint frame_texture(const char *name) {
    GLuint texture = bake_texture(name);
    if (texture) return texture;
    /* FALLBACK_RGBA: lit surfaces white, layers added or blended on top neutral */
    if (!strcmp(name, "sky")) return fallback_texture(0x000000FFu);
    if (!strcmp(name, "clouds")) return fallback_texture(0xFFFFFF00u);
    if (!strcmp(name, "sun")) return fallback_texture(0x00000000u);
    return fallback_texture(0xFFFFFFFFu);
}
