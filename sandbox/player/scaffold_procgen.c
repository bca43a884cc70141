/* SCAFFOLDING (delete when procgen_*.c exist): placeholders so the player links meanwhile. */
#include <stdio.h>
#include "procgen_obj.h"
#include "procgen_mesh.h"
int obj_write_ship(int seed, const char *path) { (void)seed; (void)path; fputs("intro: procgen not built yet\n", stderr); return 1; }
void mesh_free(Mesh *mesh) { (void)mesh; }
