/* Linux platform: EGL for every GL context (on an X11 window, or surfaceless for the test
 * faces), X11 for the window and keys, ALSA for sound. */
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <stdio.h>
#include <time.h>

#include "platform.h"

static EGLDisplay egl_display = EGL_NO_DISPLAY;
static EGLContext egl_context = EGL_NO_CONTEXT;

static const EGLint CONTEXT_ATTRIBS[] = {
    EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};

/* Bind desktop GL and create a 3.3 core context on the initialised egl_display. */
static int create_context(EGLConfig config) {
    if (!eglBindAPI(EGL_OPENGL_API)) return fputs("intro: EGL has no desktop OpenGL\n", stderr), 1;
    egl_context = eglCreateContext(egl_display, config, EGL_NO_CONTEXT, CONTEXT_ATTRIBS);
    if (egl_context == EGL_NO_CONTEXT)
        return fputs("intro: no OpenGL 3.3 core context (EGL)\n", stderr), 1;
    return 0;
}

int platform_headless_gl(void) {
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (get_platform_display)
        egl_display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (egl_display == EGL_NO_DISPLAY || !eglInitialize(egl_display, NULL, NULL))
        return fputs("intro: cannot open a headless EGL display (Mesa's libegl-mesa0)\n", stderr), 1;
    static const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = NULL;
    EGLint found = 0;
    eglChooseConfig(egl_display, config_attribs, &config, 1, &found);
    if (create_context(found ? config : NULL)) return 1;
    if (!eglMakeCurrent(egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_context))
        return fputs("intro: cannot make the headless context current\n", stderr), 1;
    return 0;
}

double platform_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
