/* The skydome and the sun billboard (mirrors sandbox/render/sky.py). */
#ifndef RENDER_SKY_H
#define RENDER_SKY_H
#include "render/frame.h"
#include "timeline/state.h"

int sky_init(void); /* 0 on success */
int sky_draw_dome(const Frame *frame, const ObjectState *dome); /* returns draw calls */
int sky_draw_sun(const Frame *frame, const SunState *sun);
void sky_free(void);
#endif
