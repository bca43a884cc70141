/* Instanced fleets (mirrors sandbox/render/fleets.py): every ship of every visible fleet
 * grouped by mesh seed, one draw call per distinct seed. */
#ifndef RENDER_FLEETS_H
#define RENDER_FLEETS_H
#include "render_frame.h"
#include "render_meshes.h"
#include "timeline_state.h"

int fleets_init(void); /* 0 on success */
/* The ships of `fleets` (visible fleets in scene order); returns the draw calls. */
int fleets_draw(const Frame *frame, const ObjectState *const *fleets, int count,
                const WorldState *world);
/* The same ships with the shadow map's program "ship_caster" (render_shadows.c). */
int fleets_draw_casters(const Frame *frame, const ObjectState *const *fleets, int count,
                        const WorldState *world);
void fleets_free(void);
/* The generated ship of `seed` on the GPU (FleetRenderer.batch: shader objects of mesh
 * "ship" draw it too); NULL when the generator could not make it. */
const GpuMesh *fleets_mesh(int seed);
/* colour_variation: a stable value in [0, 1) per ship (an integer hash of seed and index). */
double fleet_colour_variation(int seed, int index);
#endif
