/* Bake targets (mirrors sandbox/gl/textures.py): a framebuffer with one colour texture that a
 * bake pass renders into; textures repeat in u, clamp in v, mipmapped after every bake. */
#ifndef GL_TEXTURES_H
#define GL_TEXTURES_H
#include "data/render.h"
#include "gl/gl.h"

typedef struct {
    GLuint texture, framebuffer;
    int width, height;
    TextureFormat format;
} BakeTarget;

/* (Re)allocate `target` at width x height in `format` (BakeTarget.ensure); 0 on success. */
int target_ensure(BakeTarget *target, int width, int height, TextureFormat format);
/* Draw the bound program over the whole target with `quad` (a fullscreen TRIANGLE_STRIP VAO),
 * blending, depth test and culling off, `inputs[i]` on texture unit i; then mipmaps. The
 * caller's framebuffer binding is restored. During the intro's start-up it draws in
 * LOADING_BANDS bands, a loading_step() after each. */
void target_render(const BakeTarget *target, GLuint quad, const GLuint *inputs, int count);
void target_release(BakeTarget *target);

/* The 1x1 stand-in texture of RGBA bytes (render/frame.py's FALLBACK_RGBA), made once. */
GLuint fallback_texture(unsigned rgba);
void fallback_textures_free(void);

/* A VAO of the four corners of [-1, 1]^2 at attribute `location` (textures.py QUAD). */
GLuint fullscreen_quad(GLint location);
void fullscreen_quad_free(void); /* the corners' buffer, after every quad VAO is deleted */
#endif
