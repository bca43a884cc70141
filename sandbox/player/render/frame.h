/* What every object's draw code shares in one frame (mirrors sandbox/render/frame.py). */
#ifndef RENDER_FRAME_H
#define RENDER_FRAME_H
#include "gl/gl.h"
#include "render/camera.h"
#include "render/music.h"

typedef struct {
    Mat4 view, proj;
    double camera_pos[3];
    Vec3f light_dir;        /* glm.normalize(glm.vec3(sun.direction)) */
    double light_color[3];  /* colour × intensity */
    double ambient_light[3];
    double time;
    int width, height;  /* the target's size in pixels (u_resolution) */
    MusicValues music; /* u_beat, u_bar, u_channel */
} Frame;

/* Frame.uniforms into the program in use. */
void frame_uniforms(const Frame *frame, GLuint program);
/* The baked texture `name`, or frame.py's fallback for a texture that is not baked. */
GLuint frame_texture(const char *name);
#endif
