/* UV spheres for planets and clouds and the inside-out skydome (mirrors
 * sandbox/procgen/sphere.py): polar axis +y, rows from the north pole (v = 1) to the south
 * pole (v = 0), slices + 1 vertices a row (the seam duplicated). */
#ifndef PROCGEN_SPHERE_H
#define PROCGEN_SPHERE_H
#include "procgen/mesh.h"

/* A smooth sphere seen from outside, as uv_sphere(stacks, slices, radius): the planets use
 * uv_sphere(128, 256, 1.0). 0 on success; non-zero (message on stderr) for stacks < 2,
 * slices < 3, radius <= 0 or out of memory. */
int uv_sphere(Mesh *out, int stacks, int slices, double radius);
/* The same sphere seen from inside (inward normals, reversed winding), as the sky draws
 * skydome(16, 32, 1.0). */
int skydome(Mesh *out, int stacks, int slices, double radius);
#endif
