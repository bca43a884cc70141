/* OBJ export of one generated ship (mirrors sandbox/procgen/obj.py's write_obj with the name
 * ship_SEED): v, vt, vn rows with 6 decimals, 1-based `f v/vt/vn` faces, one `g` group per
 * run of triangles of the same part. */
#include "procgen/obj.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "procgen/mesh.h"
#include "procgen/ships.h"

static const char *const PART_GROUPS[] = {"hull", "engine", "joint", "wing", "dome"};

static void rows(FILE *f, const char *tag, const float *values, int count, int width) {
    for (int i = 0; i < count; i++) {
        fputs(tag, f);
        for (int d = 0; d < width; d++) fprintf(f, " %.6f", (double)values[i * width + d]);
        fputc('\n', f);
    }
}

static void write_mesh(FILE *f, const Mesh *mesh, const char *name) {
    fprintf(f, "# intro sandbox: %d vertices, %d triangles\no %s\n", mesh->vertex_count,
            mesh->triangle_count, name);
    rows(f, "v", mesh->positions, mesh->vertex_count, 3);
    rows(f, "vt", mesh->uvs, mesh->vertex_count, 2);
    rows(f, "vn", mesh->normals, mesh->vertex_count, 3);
    int group = -1;
    for (int t = 0; t < mesh->triangle_count; t++) {
        const unsigned *tri = mesh->indices + 3 * t;
        if (mesh->part && mesh->part[tri[0]] != group) {
            group = mesh->part[tri[0]];
            if (group < 5)
                fprintf(f, "g %s_%s\n", name, PART_GROUPS[group]);
            else
                fprintf(f, "g %s_part%d\n", name, group);
        }
        fprintf(f, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", tri[0] + 1, tri[0] + 1, tri[0] + 1,
                tri[1] + 1, tri[1] + 1, tri[1] + 1, tri[2] + 1, tri[2] + 1, tri[2] + 1);
    }
}

int obj_write_ship(int seed, const char *path) {
    Mesh mesh;
    if (ship_mesh(seed, &mesh)) return 1;
    char name[32];
    snprintf(name, sizeof name, "ship_%d", seed);
    FILE *f = fopen(path, "wb"); /* "\n", not "\r\n" on Windows */
    int status = 1;
    if (!f) {
        fprintf(stderr, "intro: cannot write %s: %s\n", path, strerror(errno));
    } else {
        write_mesh(f, &mesh, name);
        if (ferror(f) | fclose(f))
            fprintf(stderr, "intro: cannot write %s: %s\n", path, strerror(errno));
        else
            status = 0;
    }
    mesh_free(&mesh);
    return status;
}
