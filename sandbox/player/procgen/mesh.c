/* Mesh helpers the generators share (mirrors sandbox/procgen/mesh.py). */
#include "procgen/mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void mesh_free(Mesh *mesh) {
    free(mesh->positions);
    free(mesh->normals);
    free(mesh->uvs);
    free(mesh->part);
    free(mesh->indices);
    *mesh = (Mesh){0};
}

int unit_quad(Mesh *out) {
    static const float positions[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    static const float normals[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    static const float uvs[] = {0, 0, 1, 0, 1, 1, 0, 1};
    static const unsigned indices[] = {0, 1, 2, 0, 2, 3};
    *out = (Mesh){4, 2, malloc(sizeof positions), malloc(sizeof normals), malloc(sizeof uvs),
                  NULL, malloc(sizeof indices)};
    if (!out->positions || !out->normals || !out->uvs || !out->indices) {
        mesh_free(out);
        return 1;
    }
    memcpy(out->positions, positions, sizeof positions);
    memcpy(out->normals, normals, sizeof normals);
    memcpy(out->uvs, uvs, sizeof uvs);
    memcpy(out->indices, indices, sizeof indices);
    return 0;
}

void linspace(double *out, double start, double stop, int num) {
    if (num <= 0) return;
    if (num == 1) {
        out[0] = start;
        return;
    }
    int div = num - 1;
    double delta = stop - start;
    double step = delta / div;
    for (int i = 0; i < num; i++)
        out[i] = (step == 0 ? (double)i / div * delta : i * step) + start;
    out[num - 1] = stop;
}

int flat_mesh(Mesh *out, const double *corners, const double *uvs, const unsigned char *part,
              int count) {
    int n = 3 * count;
    *out = (Mesh){0};
    out->vertex_count = n;
    out->triangle_count = count;
    out->positions = malloc(sizeof(float) * 3 * (n ? n : 1));
    out->normals = malloc(sizeof(float) * 3 * (n ? n : 1));
    out->uvs = malloc(sizeof(float) * 2 * (n ? n : 1));
    out->indices = malloc(sizeof(unsigned) * 3 * (count ? count : 1));
    out->part = part ? malloc(n ? n : 1) : NULL;
    if (!out->positions || !out->normals || !out->uvs || !out->indices || (part && !out->part)) {
        mesh_free(out);
        fputs("intro: out of memory for a mesh\n", stderr);
        return 1;
    }
    for (int t = 0; t < count; t++) {
        const double *p = corners + 9 * t;
        double e1[3], e2[3], cross[3];
        for (int d = 0; d < 3; d++) {
            e1[d] = p[3 + d] - p[d];
            e2[d] = p[6 + d] - p[d];
        }
        cross[0] = e1[1] * e2[2] - e1[2] * e2[1];
        cross[1] = e1[2] * e2[0] - e1[0] * e2[2];
        cross[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double length = sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
        if (length < 1e-30) length = 1e-30; /* a degenerate triangle keeps a zero normal */
        float normal[3] = {(float)(cross[0] / length), (float)(cross[1] / length),
                           (float)(cross[2] / length)};
        for (int k = 0; k < 3; k++) {
            int vertex = 3 * t + k;
            for (int d = 0; d < 3; d++) {
                out->positions[3 * vertex + d] = (float)p[3 * k + d];
                out->normals[3 * vertex + d] = normal[d];
            }
            out->uvs[2 * vertex] = (float)uvs[6 * t + 2 * k];
            out->uvs[2 * vertex + 1] = (float)uvs[6 * t + 2 * k + 1];
            out->indices[vertex] = (unsigned)vertex;
            if (part) out->part[vertex] = part[t];
        }
    }
    return 0;
}

void mirror_triangles(double *dst, const double *src, int count, int axis) {
    for (int t = 0; t < count; t++)
        for (int k = 0; k < 3; k++)
            for (int d = 0; d < 3; d++) {
                double value = src[9 * t + 3 * (2 - k) + d];
                dst[9 * t + 3 * k + d] = d == axis ? -value : value;
            }
}
