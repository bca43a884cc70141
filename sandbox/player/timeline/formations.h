/* Where each ship of a fleet is (mirrors sandbox/timeline/formations.py): formation slots
 * (blended along the formation's `previous` chain), lift-off from a planet, per-ship jitter,
 * tilt and wobble. Computed in double, stored as float as Python stores float32. */
#ifndef TIMELINE_FORMATIONS_H
#define TIMELINE_FORMATIONS_H
#include "timeline/state.h"

/* Every ship's model matrix into out[fleet->count * 16]: ship i at out + 16 * i, each matrix
 * COLUMN-MAJOR as GL wants (out[16*i + 4*col + row], translation in out[16*i + 12..14]), so
 * the renderer uploads it as a mat4 instance attribute as is. Python's
 * fleet_instance_matrices returns the same numbers row-major (M[row, col]), i.e. transposed.
 * `world` supplies the planet a lifting fleet rises from (fleet->lift.planet indexes
 * world->objects). `fleet` must be an OBJECT_FLEET. */
void fleet_instance_matrices(const ObjectState *fleet, const WorldState *world, float *out);
/* colour_variation: a stable value in [0, 1) per ship (an integer hash of seed and index). */
double fleet_colour_variation(int seed, int index);
#endif
