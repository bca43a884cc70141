/* OpenGL 3.3 core entry points: linked from the system's libGL (GLVND dispatches them to
 * whichever context EGL made current), so no loader code is needed. */
#ifndef GL_H
#define GL_H
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#endif
