/* The GL function pointers of gl_functions.h, looked up by name through the platform's lookup. */
#include <stdio.h>
#include <string.h>

#include "gl/gl.h"

void (*gl_functions[GL_FUNCTION_COUNT])(void);

int gl_load(void (*(*lookup)(const char *name))(void)) {
    const char *name = GL_FUNCTION_NAMES;
    for (int i = 0; i < GL_FUNCTION_COUNT; i++, name += strlen(name) + 1)
        if (!(gl_functions[i] = lookup(name)))
            return fprintf(stderr, "intro: OpenGL has no %s\n", name), 1;
    return 0;
}
