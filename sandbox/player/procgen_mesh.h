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

void mesh_free(Mesh *mesh);
#endif
