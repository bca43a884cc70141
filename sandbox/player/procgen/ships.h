/* Seeded alien spaceships (mirrors sandbox/procgen/ships.py): the same seed and parameters
 * give the same closed, flat-shaded, mirror-symmetric mesh as Python, with part ids
 * (0 hull, 1 engine, 2 joint, 3 wing, 4 dome). */
#ifndef PROCGEN_SHIPS_H
#define PROCGEN_SHIPS_H
#include "procgen/mesh.h"

/* Python's ShipSpec: a [2] pair is a (low, high) range, integer ranges include both ends. */
typedef struct {
    int seed;
    double length[2], width[2], height[2];
    int parts[2], segments[2];
    double weight_hull, weight_engine, weight_joint, weight_wing;
    double bulge[2], taper[2], rib[2];
    double dome_chance;
    int sides, rings;
} ShipSpec;

/* The spec of `seed` from the release's ships.* parameters (core/params.h), as Python's
 * ship_spec_from_params(registry.group("ships"), seed=seed); 0 on success, non-zero with a
 * message on stderr when the values make no ship (an empty range, ...). */
int ship_spec_from_params(ShipSpec *spec, int seed);
/* The ship of `spec` into *out (free it with mesh_free); 0 on success. */
int generate_ship(const ShipSpec *spec, Mesh *out);
/* Both in one: the ship of `seed` with the release's parameters (what fleets draw). */
int ship_mesh(int seed, Mesh *out);
#endif
