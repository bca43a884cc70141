/* `intro --still`: `sandbox still`'s one frame (sandbox/cli/commands.py), written as binary
 * PPM. */
#include "app/still.h"

#include <stdio.h>
#include <stdlib.h>

#include "gl/offscreen.h"
#include "render/scene.h"
#include "timeline/calendar.h"

static int write_ppm(const char *path, const unsigned char *rgb, int width, int height) {
    FILE *out = fopen(path, "wb");
    if (!out) {
        perror(path);
        return 1;
    }
    fprintf(out, "P6\n%d %d\n255\n", width, height);
    for (int row = height - 1; row >= 0; --row) /* GL's rows run bottom-up */
        fwrite(rgb + (size_t)row * width * 3, 3, (size_t)width, out);
    if (fclose(out)) {
        perror(path);
        return 1;
    }
    return 0;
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
