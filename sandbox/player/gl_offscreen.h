/* Headless frames (mirrors sandbox/gl/offscreen.py + `sandbox still`). */
#ifndef GL_OFFSCREEN_H
#define GL_OFFSCREEN_H

/* Render time t at width x height into an offscreen target exactly as `sandbox still` does
 * and write it as binary PPM (P6); 0 on success. Needs platform_headless_gl() first. */
int offscreen_still(double t, int width, int height, const char *path);
#endif
