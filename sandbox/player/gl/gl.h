/* OpenGL 3.3 core entry points, called through pointers that gl_load() (gl/gl.c) fills
 * from the platform's lookup once a context is current (eglGetProcAddress on Linux;
 * wglGetProcAddress on Windows, whose opengl32.dll exports only GL 1.1), so the executable
 * imports one loader instead of every GL function. gl_functions.h is generated at build time
 * from the player's sources (sandbox/release/gl_functions.py): it maps each gl* function they
 * call to its pointer, so new code calls GL as always. glDelete* ignores the name 0, so the
 * player's free functions call it for names never made as well. */
#ifndef GL_H
#define GL_H
#if defined(_WIN32) && !defined(APIENTRY)
#define APIENTRY __stdcall /* else glcorearb.h includes windows.h, whose near/far break C code */
#endif
#include <GL/glcorearb.h>

#include "gl_functions.h"

/* Look every function up with the platform's `lookup` (the GL layer knows no platform);
 * 0 on success, else 1 with a message naming the missing one. */
int gl_load(void (*(*lookup)(const char *name))(void));
#endif
