/* Instanced fleets (mirrors sandbox/render/fleets.py): every ship of every visible fleet
 * grouped by mesh seed, one draw call per distinct seed. */
#ifndef RENDER_FLEETS_H
#define RENDER_FLEETS_H
#include "render/frame.h"
#include "render/meshes.h"
#include "timeline/state.h"

int fleets_init(void); /* 0 on success */
/* The ships of `fleets` (visible fleets in scene order); returns the draw calls. */
int fleets_draw(const Frame *frame, const ObjectState *const *fleets, int count,
                const WorldState *world);
/* The same ships with the shadow map's program "ship_caster" (render/shadows.c). */
int fleets_draw_casters(const Frame *frame, const ObjectState *const *fleets, int count,
                        const WorldState *world);
void fleets_free(void);
#endif
