/* Planets, cloud shells and atmosphere shells (mirrors sandbox/render/planets.py). */
#ifndef RENDER_PLANETS_H
#define RENDER_PLANETS_H
#include "render/frame.h"
#include "timeline/state.h"

int planets_init(void); /* 0 on success */
/* Each returns its draw calls; `planets` are the visible planets in scene order. */
int planets_draw(const Frame *frame, const ObjectState *const *planets, int count);
/* The same planets with the shadow map's program "planet_caster" (render/shadows.c). */
int planets_draw_casters(const Frame *frame, const ObjectState *const *planets, int count);
int planets_draw_clouds(const Frame *frame, const ObjectState *const *planets, int count);
int planets_draw_atmospheres(const Frame *frame, const ObjectState *const *planets, int count);
void planets_free(void);
#endif
