/* UV spheres and the skydome (mirrors sandbox/procgen/sphere.py). */
#include "procgen/sphere.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* Counter-clockwise (from outside) triangles of the (stacks+1) x (slices+1) vertex grid: the
 * upper triangle of every quad but the north pole row's, then the lower one of every quad but
 * the south pole row's (the degenerate halves of the pole fans). */
static void grid_indices(unsigned *out, int stacks, int slices) {
    unsigned row = (unsigned)slices + 1;
    for (int i = 1; i < stacks; i++)
        for (int j = 0; j < slices; j++) {
            unsigned a = i * row + j, b = a + row;
            *out++ = a, *out++ = b, *out++ = a + 1;
        }
    for (int i = 0; i < stacks - 1; i++)
        for (int j = 0; j < slices; j++) {
            unsigned a = i * row + j, b = a + row;
            *out++ = a + 1, *out++ = b, *out++ = b + 1;
        }
}

int uv_sphere(Mesh *out, int stacks, int slices, double radius) {
    *out = (Mesh){0};
    if (stacks < 2 || slices < 3) {
        fprintf(stderr, "intro: uv_sphere needs stacks >= 2 and slices >= 3, got %d, %d\n",
                stacks, slices);
        return 1;
    }
    if (!(radius > 0)) {
        fprintf(stderr, "intro: uv_sphere radius must be positive, got %g\n", radius);
        return 1;
    }
    int row = slices + 1, n = (stacks + 1) * row;
    out->vertex_count = n;
    out->triangle_count = 2 * (stacks - 1) * slices;
    out->positions = malloc(sizeof(float) * 3 * n);
    out->normals = malloc(sizeof(float) * 3 * n);
    out->uvs = malloc(sizeof(float) * 2 * n);
    out->indices = malloc(sizeof(unsigned) * 3 * out->triangle_count);
    double *u = malloc(sizeof(double) * (row + stacks + 1)), *v = u ? u + row : NULL;
    if (!out->positions || !out->normals || !out->uvs || !out->indices || !u) {
        free(u);
        mesh_free(out);
        fputs("intro: out of memory for a sphere\n", stderr);
        return 1;
    }
    linspace(v, 1.0, 0.0, stacks + 1);
    linspace(u, 0.0, 1.0, row);
    for (int i = 0; i <= stacks; i++) {
        double polar = (1.0 - v[i]) * M_PI; /* 0 at the north pole */
        /* exact poles, so welded checks see one point */
        double sin_polar = (i == 0 || i == stacks) ? 0.0 : sin(polar), cos_polar = cos(polar);
        for (int j = 0; j < row; j++) {
            double azimuth = u[j] * 2.0 * M_PI;
            double unit[3] = {sin_polar * cos(azimuth), cos_polar, -sin_polar * sin(azimuth)};
            int vertex = i * row + j;
            for (int d = 0; d < 3; d++) {
                out->positions[3 * vertex + d] = (float)(unit[d] * radius);
                out->normals[3 * vertex + d] = (float)unit[d];
            }
            out->uvs[2 * vertex] = (float)u[j];
            out->uvs[2 * vertex + 1] = (float)v[i];
        }
    }
    free(u);
    grid_indices(out->indices, stacks, slices);
    return 0;
}

int skydome(Mesh *out, int stacks, int slices, double radius) {
    if (uv_sphere(out, stacks, slices, radius)) return 1;
    for (int k = 0; k < 3 * out->vertex_count; k++) out->normals[k] = -out->normals[k];
    for (int t = 0; t < out->triangle_count; t++) {
        unsigned *tri = out->indices + 3 * t, first = tri[0];
        tri[0] = tri[2];
        tri[2] = first;
    }
    return 0;
}
