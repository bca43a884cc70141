/* Lens flare: glare and ghosts, dimmed by the scene's depth around the sun (mirrors
 * sandbox/render/flare.py). */
#ifndef RENDER_FLARE_H
#define RENDER_FLARE_H
#include "render_frame.h"
#include "timeline_state.h"

/* DepthCopy (flare.py): a single-sample depth texture the size of the frame, filled by a
 * blit from the bound framebuffer (multisampled or not: the blit takes one sample). */
typedef struct {
    GLuint texture, framebuffer;
    int width, height;
} DepthCopy;

/* Copy the bound framebuffer's depth over (0, 0, width, height); it stays bound. */
void depth_copy(DepthCopy *copy, int width, int height);
void depth_copy_free(DepthCopy *copy);

int flare_init(void); /* 0 on success */
/* Copies the bound framebuffer's depth over (0, 0, width, height) into the flare's depth
 * texture, then adds the flare on top (the caller sets additive blending); draw calls. */
int flare_draw(const Frame *frame, const SunState *sun, int width, int height);
void flare_free(void);
#endif
