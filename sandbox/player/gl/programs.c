/* GL programs: compile, link, report; uniforms by name. */
#include "gl/programs.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data/params.h"

static GLuint compile_stage(const char *name, GLenum type, const char *text) {
    GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &text, NULL);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096] = "";
        glGetShaderInfoLog(shader, sizeof log, NULL, log);
        fprintf(stderr, "intro: program %s: %s shader does not compile:\n%s\n", name,
                type == GL_VERTEX_SHADER ? "vertex" : "fragment", log);
        glDeleteShader(shader);
        return 0;
    }
    return shader;
}

GLuint program_build(const char *name, const char *vertex, const char *fragment) {
    GLuint vs = compile_stage(name, GL_VERTEX_SHADER, vertex);
    GLuint fs = vs ? compile_stage(name, GL_FRAGMENT_SHADER, fragment) : 0;
    if (!fs) {
        glDeleteShader(vs);
        return 0;
    }
    GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs); /* flagged: freed with the program */
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096] = "";
        glGetProgramInfoLog(program, sizeof log, NULL, log);
        fprintf(stderr, "intro: program %s does not link:\n%s\n", name, log);
        glDeleteProgram(program);
        return 0;
    }
    return program;
}

static GLuint *built; /* render_program_count of them, 0 until built */

GLuint program_at(int index) {
    if (!built && !(built = calloc((size_t)render_program_count, sizeof *built))) return 0;
    const ProgramSource *source = &render_programs[index];
    if (!built[index]) {
        built[index] = program_build(source->name, source->vertex, source->fragment);
        if (built[index]) { /* its @param values (programs_set_params: each frame) */
            glUseProgram(built[index]);
            uniform_params(built[index], source->params);
        }
    }
    return built[index];
}

GLuint program_named(const char *name) {
    for (int i = 0; i < render_program_count; ++i)
        if (!strcmp(render_programs[i].name, name)) return program_at(i);
    fprintf(stderr, "intro: the release has no program %s\n", name);
    return 0;
}

void programs_set_params(void) {
    for (int i = 0; built && i < render_program_count; ++i)
        if (built[i]) glUseProgram(built[i]), uniform_params(built[i], render_programs[i].params);
}

void programs_free(void) {
    for (int i = 0; built && i < render_program_count; ++i)
        glDeleteProgram(built[i]);
    free(built);
    built = NULL;
}

/* -1 (removed by the compiler, or never declared) makes every glUniform* a no-op. */
static GLint at(GLuint program, const char *name) { return glGetUniformLocation(program, name); }

void uniform_1i(GLuint program, const char *name, int v) { glUniform1i(at(program, name), v); }
void uniform_1f(GLuint program, const char *name, double v) {
    glUniform1f(at(program, name), (float)v);
}
void uniform_2f(GLuint program, const char *name, double x, double y) {
    glUniform2f(at(program, name), (float)x, (float)y);
}
void uniform_3f(GLuint program, const char *name, const double v[3]) {
    glUniform3f(at(program, name), (float)v[0], (float)v[1], (float)v[2]);
}
void uniform_3fv(GLuint program, const char *name, const float v[3]) {
    glUniform3fv(at(program, name), 1, v);
}
void uniform_1fv(GLuint program, const char *name, const float *v, int count) {
    glUniform1fv(at(program, name), count, v);
}
void uniform_mat4(GLuint program, const char *name, const float m[16]) {
    glUniformMatrix4fv(at(program, name), 1, GL_FALSE, m);
}

void uniform_params(GLuint program, ParamUniforms table) {
    for (int i = 0; i < table.count; ++i) {
        const ParamUniform *u = &table.items[i];
        const double *v = intro_params[u->param].v;
        GLint where = at(program, u->uniform);
        switch (u->type) {
        case UNIFORM_INT: glUniform1i(where, (int)v[0]); break;
        case UNIFORM_FLOAT: glUniform1f(where, (float)v[0]); break;
        case UNIFORM_VEC2: glUniform2f(where, (float)v[0], (float)v[1]); break;
        case UNIFORM_VEC3: glUniform3f(where, (float)v[0], (float)v[1], (float)v[2]); break;
        case UNIFORM_VEC4:
            glUniform4f(where, (float)v[0], (float)v[1], (float)v[2], (float)v[3]);
            break;
        }
    }
}
