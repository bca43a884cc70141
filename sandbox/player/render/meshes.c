/* GPU meshes: interleaved float attributes, uint32 indices. */
#include "render/meshes.h"

#include "procgen/ships.h"
#include "render/constants.h"

#include <stdio.h>
#include <stdlib.h>


static int width_of(int attribute) {
    return attribute == ATTR_UVS ? 2 : attribute == ATTR_PART ? 1 : 3;
}

static int stride_of(int attributes) {
    int floats = 0;
    for (int a = ATTR_POSITIONS; a <= ATTR_PART; a <<= 1)
        if (attributes & a) floats += width_of(a);
    return floats;
}

void gpu_mesh_upload(GpuMesh *gpu, const Mesh *mesh, int attributes) {
    /* The index buffer binding is VAO state: a mesh made mid-frame (a ship batch) must not
     * land in the VAO the last draw left bound. */
    glBindVertexArray(0);
    int stride = stride_of(attributes), n = mesh->vertex_count;
    float *data = malloc(sizeof *data * (size_t)(stride * (n ? n : 1)));
    if (!data) {
        fputs("intro: out of memory uploading a mesh\n", stderr);
        exit(1);
    }
    for (int i = 0; i < n; ++i) {
        float *v = data + i * stride;
        if (attributes & ATTR_POSITIONS)
            for (int k = 0; k < 3; ++k) *v++ = mesh->positions[3 * i + k];
        if (attributes & ATTR_NORMALS)
            for (int k = 0; k < 3; ++k) *v++ = mesh->normals[3 * i + k];
        if (attributes & ATTR_UVS)
            for (int k = 0; k < 2; ++k) *v++ = mesh->uvs[2 * i + k];
        if (attributes & ATTR_PART) *v++ = mesh->part ? (float)mesh->part[i] : 0.0f;
    }
    glGenBuffers(1, &gpu->vbo);
    glBindBuffer(GL_ARRAY_BUFFER, gpu->vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof *data * (size_t)(stride * n)), data,
                 GL_STATIC_DRAW);
    free(data);
    glGenBuffers(1, &gpu->ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu->ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 (GLsizeiptr)(sizeof(unsigned) * 3 * (size_t)mesh->triangle_count), mesh->indices,
                 GL_STATIC_DRAW);
    gpu->attributes = attributes;
    gpu->vertex_count = n;
    gpu->triangle_count = mesh->triangle_count;
}

static void attribute(GLuint program, const char *name, int size, int stride, int offset,
                      int divisor) {
    GLint location = glGetAttribLocation(program, name);
    if (location < 0) return; /* removed by the compiler: skip_errors */
    int columns = size == 16 ? 4 : 1; /* a mat4 takes four vec4 locations */
    for (int c = 0; c < columns; ++c) {
        GLuint at = (GLuint)location + (GLuint)c;
        glEnableVertexAttribArray(at);
        glVertexAttribPointer(at, columns == 4 ? 4 : size, GL_FLOAT, GL_FALSE,
                              (GLsizei)(stride * sizeof(float)),
                              (const void *)(sizeof(float) * (size_t)(offset + 4 * c)));
        glVertexAttribDivisor(at, (GLuint)divisor);
    }
}

GLuint gpu_mesh_vao(const GpuMesh *gpu, GLuint program, GLuint instances) {
    static const char *const names[] = {"in_position", "in_normal", "in_uv", "in_part"};
    GLuint vao;
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, gpu->vbo);
    int stride = stride_of(gpu->attributes), offset = 0, index = 0;
    for (int a = ATTR_POSITIONS; a <= ATTR_PART; a <<= 1, ++index) {
        if (!(gpu->attributes & a)) continue;
        attribute(program, names[index], width_of(a), stride, offset, 0);
        offset += width_of(a);
    }
    if (instances) {
        glBindBuffer(GL_ARRAY_BUFFER, instances);
        attribute(program, "in_model", 16, SHIP_INSTANCE_FLOATS, 0, 1);
        attribute(program, "in_variation", 1, SHIP_INSTANCE_FLOATS, 16, 1);
        attribute(program, "in_opacity", 1, SHIP_INSTANCE_FLOATS, 17, 1);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu->ibo);
    glBindVertexArray(0);
    return vao;
}

void gpu_mesh_draw(const GpuMesh *gpu, GLuint vao, int instances) {
    glBindVertexArray(vao);
    if (instances)
        glDrawElementsInstanced(GL_TRIANGLES, 3 * gpu->triangle_count, GL_UNSIGNED_INT, NULL,
                                instances);
    else
        glDrawElements(GL_TRIANGLES, 3 * gpu->triangle_count, GL_UNSIGNED_INT, NULL);
}

void gpu_mesh_free(GpuMesh *gpu) {
    glDeleteBuffers(1, &gpu->vbo);
    glDeleteBuffers(1, &gpu->ibo);
    gpu->vbo = gpu->ibo = 0;
}

static struct {
    int seed, ok;
    GpuMesh mesh;
} ship_meshes[MAX_SEEDS];
static int ship_mesh_count;

const GpuMesh *ship_gpu_mesh(int seed) {
    for (int i = 0; i < ship_mesh_count; ++i)
        if (ship_meshes[i].seed == seed) return ship_meshes[i].ok ? &ship_meshes[i].mesh : NULL;
    if (ship_mesh_count == MAX_SEEDS) {
        fprintf(stderr, "intro: more than %d ship seeds\n", MAX_SEEDS);
        return NULL;
    }
    int i = ship_mesh_count++;
    ship_meshes[i].seed = seed;
    ship_meshes[i].ok = 0;
    Mesh mesh = {0};
    if (ship_mesh(seed, &mesh)) return NULL; /* reported by the generator */
    gpu_mesh_upload(&ship_meshes[i].mesh, &mesh, ATTR_POSITIONS | ATTR_NORMALS | ATTR_PART);
    mesh_free(&mesh);
    ship_meshes[i].ok = 1;
    return &ship_meshes[i].mesh;
}

void ship_gpu_meshes_free(void) {
    for (int i = 0; i < ship_mesh_count; ++i)
        if (ship_meshes[i].ok) gpu_mesh_free(&ship_meshes[i].mesh);
    ship_mesh_count = 0;
}
