/* The triangle mesh every generator returns (mirrors sandbox/procgen/mesh.py): float32
 * attributes, uint32 indices, counter-clockwise winding seen from outside, unit normals. */
#ifndef PROCGEN_MESH_H
#define PROCGEN_MESH_H

typedef struct {
    int vertex_count;
    int triangle_count;
    float *positions;    /* vertex_count * 3 */
    float *normals;      /* vertex_count * 3 */
    float *uvs;          /* vertex_count * 2 */
    unsigned char *part; /* vertex_count, or NULL: 0 hull, 1 engine, 2 joint, 3 wing, 4 dome */
    unsigned *indices;   /* triangle_count * 3 */
} Mesh;

void mesh_free(Mesh *mesh); /* frees the arrays and zeroes *mesh; a zeroed Mesh is fine */

/* unit_quad(): two triangles over [-1, 1]^2 facing +z, uv over [0, 1]^2; 0 on success. */
int unit_quad(Mesh *out);

/* A flat-shaded mesh from `count` float64 triangles (corners count * 9, uvs count * 6, part
 * count or NULL), as Python's flat_mesh: normals by the right-hand rule in float64, every
 * attribute stored as float32, three unshared vertices a triangle. 0 on success. */
int flat_mesh(Mesh *out, const double *corners, const double *uvs, const unsigned char *part,
              int count);
/* Reflect `count` triangles (corners count * 9) from `src` into `dst` across the plane
 * axis = 0 (0 x, 1 y, 2 z), reversing the corner order to keep the winding. */
void mirror_triangles(double *dst, const double *src, int count, int axis);
/* numpy's linspace(start, stop, num) bit for bit: i * step + start, the last exactly stop. */
void linspace(double *out, double start, double stop, int num);
#endif
