/* Offscreen targets (mirrors sandbox/gl/offscreen.py) and the depth copy. */
#ifndef GL_OFFSCREEN_H
#define GL_OFFSCREEN_H
#include "gl/gl.h"

/* The target itself (Offscreen): colour + depth, multisampled as the sandbox's, resolved into
 * a plain colour buffer on read. */
typedef struct {
    unsigned msaa, resolved;           /* framebuffers */
    unsigned colour, depth, plain;     /* renderbuffers */
    int width, height;
} Offscreen;

int offscreen_create(Offscreen *target, int width, int height); /* 0 on success */
void offscreen_use(const Offscreen *target);                     /* bind it for drawing */
/* Resolve and read the image as RGB bytes, first row at the bottom (GL's order). */
void offscreen_read(const Offscreen *target, unsigned char *rgb);
void offscreen_free(Offscreen *target);
/* DepthCopy (flare.py): a single-sample depth texture the size of the frame, filled by a
 * blit from the bound framebuffer (multisampled or not: the blit takes one sample). */
typedef struct {
    GLuint texture, framebuffer;
    int width, height;
} DepthCopy;

/* Copy the bound framebuffer's depth over (0, 0, width, height); it stays bound. */
void depth_copy(DepthCopy *copy, int width, int height);
void depth_copy_free(DepthCopy *copy);
#endif
