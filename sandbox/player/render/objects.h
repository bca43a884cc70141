/* Shader objects (mirrors sandbox/render/shader_objects.py): each object's program on its
 * standard mesh, with the standard uniforms, its samplers and the GL state of its blend. */
#ifndef RENDER_OBJECTS_H
#define RENDER_OBJECTS_H
#include "render/frame.h"
#include "timeline/state.h"

/* Build the program (and shadow caster) of every shader object of the calendar; 0 on success. */
int objects_init(void);
/* Draw `objects` in order, each with its blend's GL state; `caster`: into the shadow map
 * with the caster programs of those that cast. Returns the draw calls. */
int objects_draw(const Frame *frame, const ObjectState *const *objects, int count, int caster);
/* The uniforms of one object's draw into `program` (in use), besides its samplers. */
void objects_uniforms(const Frame *frame, const ObjectState *object, GLuint program);
/* Bind every sampler2D `program` reads, by name order from texture unit 7: u_scene and
 * u_depth (when not 0), u_tex_<name>, iChannel0..3 from `channels`; and iChannelResolution. */
void objects_bind_samplers(GLuint program, const int *channels, GLuint scene, GLuint depth);
/* Draw the fullscreen mesh with `program` (in use): post passes use it too. */
void objects_draw_fullscreen(GLuint program);
/* The program of a shader object, or 0. */
GLuint objects_program(const ObjectState *object);
/* The program slots shader objects draw with (shadows.py's receivers), and how many. */
int objects_programs(GLuint *out, int capacity);
void objects_free(void);
#endif
