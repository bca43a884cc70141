/* Lens flare: glare and ghosts, dimmed by the scene's depth around the sun (mirrors
 * sandbox/render/flare.py). */
#ifndef RENDER_FLARE_H
#define RENDER_FLARE_H
#include "render/frame.h"
#include "timeline/state.h"

int flare_init(void); /* 0 on success */
/* Copies the bound framebuffer's depth over (0, 0, width, height) into the flare's depth
 * texture, then adds the flare on top (the caller sets additive blending); draw calls. */
int flare_draw(const Frame *frame, const SunState *sun, int width, int height);
void flare_free(void);
#endif
