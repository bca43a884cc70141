/* Headless frames (mirrors sandbox/gl/offscreen.py + `sandbox still`). */
#ifndef GL_OFFSCREEN_H
#define GL_OFFSCREEN_H

/* Render time t at width x height into an offscreen target exactly as `sandbox still` does
 * and write it as binary PPM (P6); 0 on success. Needs platform_headless_gl() first. */
int offscreen_still(double t, int width, int height, const char *path);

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
#endif
