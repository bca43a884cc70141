/* `intro --still`: one frame headless, as `sandbox still` renders it. */
#ifndef APP_STILL_H
#define APP_STILL_H
/* Render time t at width x height into an offscreen target exactly as `sandbox still` does
 * and write it as binary PPM (P6); 0 on success. Needs platform_headless_gl() first. */
int offscreen_still(double t, int width, int height, const char *path);
#endif
