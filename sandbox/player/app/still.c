/* `intro --still`: `sandbox still`'s one frame (sandbox/cli/commands.py), written as binary
 * PPM. */
#include "app/still.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl/offscreen.h"
#include "platform/platform.h"
#include "render/scene.h"
#include "timeline/calendar.h"

/* Written beside `path` and renamed over it once complete: a full disk keeps the old file. */
static int write_ppm(const char *path, const unsigned char *rgb, int width, int height) {
    char temp[4096];
    if (snprintf(temp, sizeof temp, "%s.partial", path) >= (int)sizeof temp) {
        fprintf(stderr, "%s: cannot write the image: the name is too long\n", path);
        return 1;
    }
    FILE *out = fopen(temp, "wb");
    int ok = out && fprintf(out, "P6\n%d %d\n255\n", width, height) > 0;
    for (int row = height - 1; ok && row >= 0; --row) /* GL's rows run bottom-up */
        ok = fwrite(rgb + (size_t)row * width * 3, 3, (size_t)width, out) == (size_t)width;
    int saved = errno;
    if (out && fclose(out)) ok = 0, saved = errno;
    if (ok && platform_replace_file(temp, path)) ok = 0, saved = errno;
    if (!ok) {
        if (out) remove(temp);
        fprintf(stderr, "%s: cannot write the image: %s\n", path, strerror(saved));
    }
    return !ok;
}

int offscreen_still(double t, int width, int height, const char *path) {
    static WorldState world;
    calendar_init();
    calendar_evaluate(t, &world);
    Offscreen target;
    unsigned char *rgb = malloc((size_t)width * height * 3);
    if (!rgb) {
        fprintf(stderr, "intro: no memory for a %dx%d image\n", width, height);
        return 1;
    }
    if (offscreen_create(&target, width, height) || scene_renderer_init()) {
        free(rgb);
        return 1;
    }
    offscreen_use(&target);
    scene_renderer_draw(&world, width, height);
    offscreen_read(&target, rgb);
    GLenum error = glGetError();
    int rc = error ? (fprintf(stderr, "intro: GL error 0x%x\n", error), 1)
                   : write_ppm(path, rgb, width, height);
    free(rgb);
    scene_renderer_free();
    offscreen_free(&target);
    return rc;
}
