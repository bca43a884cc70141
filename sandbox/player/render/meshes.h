/* Meshes on the GPU (mirrors sandbox/render/meshes.py): one interleaved VBO and an IBO per
 * mesh, and a VAO per program (attributes the program does not read are skipped). */
#ifndef RENDER_MESHES_H
#define RENDER_MESHES_H
#include "gl/gl.h"
#include "procgen/mesh.h"

enum { ATTR_POSITIONS = 1, ATTR_NORMALS = 2, ATTR_UVS = 4, ATTR_PART = 8 };

typedef struct {
    GLuint vbo, ibo;
    int attributes; /* ATTR_* in interleaving order: positions, normals, uvs, part */
    int vertex_count, triangle_count;
} GpuMesh;

/* Upload `mesh` with the attributes in `attributes` (GpuMesh(ctx, mesh, attributes)). */
void gpu_mesh_upload(GpuMesh *gpu, const Mesh *mesh, int attributes);
/* A VAO of the mesh for `program`; with `instances` (a buffer of mat4 in_model, float
 * in_variation, float in_opacity per instance: render/fleets.py INSTANCE_LAYOUT) too. */
GLuint gpu_mesh_vao(const GpuMesh *gpu, GLuint program, GLuint instances);
void gpu_mesh_draw(const GpuMesh *gpu, GLuint vao, int instances); /* instances 0: plain */
void gpu_mesh_free(GpuMesh *gpu);
/* The generated ship of `seed` on the GPU, made on first use and kept until
 * ship_gpu_meshes_free() (the release's parameters are fixed): fleets and shader objects of
 * mesh "ship" draw it. NULL when the generator could not make it. */
const GpuMesh *ship_gpu_mesh(int seed);
void ship_gpu_meshes_free(void);
#endif
