/* GL programs (mirrors sandbox/gl/programs.py, without live reloading: the release's shaders
 * are fixed) and the uniform setters every draw uses. Uniforms the compiler removed are
 * skipped, as ProgramSlot.set_uniforms skips them. */
#ifndef GL_PROGRAMS_H
#define GL_PROGRAMS_H
#include "data/render.h"
#include "gl/gl.h"

/* Compile and link; on failure print the driver's log with `name` on stderr and return 0. */
GLuint program_build(const char *name, const char *vertex, const char *fragment);
/* The object program `name` of data/render.h's render_programs, built once (0: failed). */
GLuint program_named(const char *name);
/* The program at `index` of render_programs, built once (0: failed). */
GLuint program_at(int index);
/* Every built program's @param uniforms again: animated parameters (timeline/keys.c) move
 * them, so they are set each frame, after calendar_evaluate, not only when built. */
void programs_set_params(void);
void programs_free(void);

/* Setters for the program in use (glUseProgram first). */
void uniform_1i(GLuint program, const char *name, int v);
void uniform_1f(GLuint program, const char *name, double v);
void uniform_2f(GLuint program, const char *name, double x, double y);
void uniform_3f(GLuint program, const char *name, const double v[3]);
void uniform_3fv(GLuint program, const char *name, const float v[3]);
void uniform_mat4(GLuint program, const char *name, const float m[16]);
/* A float array; an array the compiler shortened takes its first elements only. */
void uniform_1fv(GLuint program, const char *name, const float *v, int count);
/* Every parameter of `table` from the release's values (core/params.h). */
void uniform_params(GLuint program, ParamUniforms table);
#endif
