/* Stateless GPU particles (mirrors sandbox/render/particles.py): engine exhaust and lift-off
 * dust of every ship, missiles, and the debris, shockwave and flash of exploding planets;
 * one instanced draw call per kind, added on top of the scene. */
#ifndef RENDER_PARTICLES_H
#define RENDER_PARTICLES_H
#include "render/frame.h"
#include "timeline/state.h"

int particles_init(void); /* 0 on success */
/* The particles of `fleets` (visible fleets in scene order) and of every exploding planet of
 * `world`, with the GL state the scene leaves after the atmospheres (additive blending, depth
 * test, no depth writes); returns the draw calls. */
int particles_draw(const Frame *frame, const ObjectState *const *fleets, int count,
                   const WorldState *world);
void particles_free(void);
#endif
