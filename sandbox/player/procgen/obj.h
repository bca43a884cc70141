/* OBJ export of one generated ship (mirrors sandbox/procgen/obj.py). */
#ifndef PROCGEN_OBJ_H
#define PROCGEN_OBJ_H

/* Generate the ship of `seed` with the release's ships.* parameters and write it as OBJ,
 * the same text as sandbox/procgen/obj.py's write_obj(mesh, path, "ship_SEED"); 0 on success. */
int obj_write_ship(int seed, const char *path);
#endif
