/* The bake passes (mirrors sandbox/render/bake.py's BakeCache.update on a fresh cache): every
 * procedural texture rendered once, inputs first, @level uniforms calibrated by measuring
 * the pass's field. */
#ifndef BAKE_H
#define BAKE_H
#include "gl/gl.h"

int bake_all(void);                    /* needs a current GL context; 0 on success */
GLuint bake_texture(const char *name); /* the baked texture `name`, or 0 if there is none */
void bake_free(void);
#endif
