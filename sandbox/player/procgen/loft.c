/* Lofting (mirrors sandbox/procgen/loft.py): a grid of rings (one per station) by columns
 * (the section's steps + 1), cut into two triangles a quad; a tip ring drops the degenerate
 * triangle of each of its quads. */
#include "procgen/loft.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "procgen/mesh.h"

#define SNAP 1e-12 /* exact cut planes: cos(pi/2) is not 0.0 in floats */

static double sign(double x) { return (x > 0) - (x < 0); }

static int reserve(TriangleList *list, int extra) {
    if (list->count + extra <= list->capacity) return 0;
    int capacity = list->capacity ? list->capacity : 256;
    while (capacity < list->count + extra) capacity *= 2;
    double *corners = realloc(list->corners, sizeof(double) * 9 * capacity);
    if (corners) list->corners = corners;
    double *uvs = realloc(list->uvs, sizeof(double) * 6 * capacity);
    if (uvs) list->uvs = uvs;
    unsigned char *part = realloc(list->part, (size_t)capacity);
    if (part) list->part = part;
    if (!corners || !uvs || !part) {
        fputs("intro: out of memory while lofting\n", stderr);
        return 1;
    }
    list->capacity = capacity;
    return 0;
}

/* One triangle of grid ids a, b, c into the list. */
static void emit(TriangleList *list, const double *grid, const double *grid_uv, int a, int b,
                 int c, unsigned char part) {
    int ids[3] = {a, b, c};
    double *corner = list->corners + 9 * list->count;
    double *uv = list->uvs + 6 * list->count;
    for (int k = 0; k < 3; k++) {
        for (int d = 0; d < 3; d++) corner[3 * k + d] = grid[3 * ids[k] + d];
        uv[2 * k] = grid_uv[2 * ids[k]];
        uv[2 * k + 1] = grid_uv[2 * ids[k] + 1];
    }
    list->part[list->count++] = part;
}

int loft(const double *y, const double *rx, const double *rz, int count, const Section *section,
         unsigned char part, TriangleList *out) {
    int columns = section->steps + 1;
    int status = 1;
    double *angle = malloc(sizeof(double) * (columns * 3 + count));
    double *grid = malloc(sizeof(double) * count * columns * 5);
    if (!angle || !grid) {
        fputs("intro: out of memory while lofting\n", stderr);
        goto done;
    }
    double *unit = angle + columns; /* (columns, 2) superellipse offsets for unit radii */
    double *grid_uv = grid + 3 * count * columns;
    linspace(angle, section->start, section->end, columns);
    for (int j = 0; j < columns; j++) {
        double c = cos(angle[j]), s = sin(angle[j]);
        if (fabs(c) < SNAP) c = 0.0;
        if (fabs(s) < SNAP) s = 0.0;
        unit[2 * j] = sign(c) * pow(fabs(c), section->exponent);
        unit[2 * j + 1] = sign(s) * pow(fabs(s), section->exponent);
    }
    for (int i = 0; i < count; i++) {
        if (i > 0 && i < count - 1 && rx[i] == 0.0 && rz[i] == 0.0) {
            fputs("intro: loft: only the first and last station may be a tip\n", stderr);
            goto done;
        }
        for (int j = 0; j < columns; j++) {
            double *point = grid + 3 * (i * columns + j);
            point[0] = section->centre_x + rx[i] * unit[2 * j];
            point[1] = y[i];
            point[2] = section->centre_z + rz[i] * unit[2 * j + 1];
        }
    }
    double *u = angle, *v = unit + 2 * columns; /* u reuses the angles' room */
    linspace(u, 0.0, 1.0, columns);
    linspace(v, 0.0, 1.0, count);
    for (int i = 0; i < count; i++)
        for (int j = 0; j < columns; j++) {
            grid_uv[2 * (i * columns + j)] = u[j];
            grid_uv[2 * (i * columns + j) + 1] = v[i];
        }
    int front_tip = rx[0] == 0.0 && rz[0] == 0.0;
    int back_tip = rx[count - 1] == 0.0 && rz[count - 1] == 0.0;
    if (reserve(out, 2 * (count - 1) * (columns - 1))) goto done;
    /* All first triangles (a, a+1, b+1) ring by ring, then all second ones (a, b+1, b). */
    for (int i = front_tip ? 1 : 0; i < count - 1; i++)
        for (int j = 0; j < columns - 1; j++) {
            int a = i * columns + j, b = a + columns;
            emit(out, grid, grid_uv, a, a + 1, b + 1, part);
        }
    for (int i = 0; i < count - 1 - (back_tip ? 1 : 0); i++)
        for (int j = 0; j < columns - 1; j++) {
            int a = i * columns + j, b = a + columns;
            emit(out, grid, grid_uv, a, b + 1, b, part);
        }
    status = 0;
done:
    free(angle);
    free(grid);
    return status;
}

void triangle_list_free(TriangleList *list) {
    free(list->corners);
    free(list->uvs);
    free(list->part);
    *list = (TriangleList){0};
}
