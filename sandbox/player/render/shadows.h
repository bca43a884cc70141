/* Shadows from the sun: the depth map the planet and ship shaders read (mirrors
 * sandbox/render/shadows.py). */
#ifndef RENDER_SHADOWS_H
#define RENDER_SHADOWS_H
#include "render/frame.h"
#include "timeline/state.h"

int shadows_init(void); /* 0 on success */
/* Draws the visible planets, fleets and opaque shader objects into the map (as seen from the
 * sun), binds the framebuffer that was bound before again, and gives the receiving programs
 * their uniforms; the caller sets the viewport afterwards. Returns the casters' draw calls. */
int shadows_render(const Frame *frame, const WorldState *world,
                   const ObjectState *const *planets, int planet_count,
                   const ObjectState *const *fleets, int fleet_count,
                   const ObjectState *const *objects, int object_count);
void shadows_free(void);
#endif
