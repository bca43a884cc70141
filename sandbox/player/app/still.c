/* `intro --still`: `sandbox still`'s one frame (sandbox/cli/commands.py), written as binary
 * PPM. */
#include "app/still.h"

#include <stdio.h>
#include <stdlib.h>

#include "app/outputs.h"
#include "gl/offscreen.h"
#include "render/scene.h"
#include "timeline/calendar.h"

typedef struct {
    const unsigned char *rgb;
    int width, height;
} Image;

static int write_ppm(FILE *out, const void *data) {
    const Image *image = data;
    int ok = fprintf(out, "P6\n%d %d\n255\n", image->width, image->height) > 0;
    size_t width = (size_t)image->width;
    for (int row = image->height - 1; ok && row >= 0; --row) /* GL's rows run bottom-up */
        ok = fwrite(image->rgb + (size_t)row * width * 3, 3, width, out) == width;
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
                   : output_file(path, "the image", write_ppm, &(Image){rgb, width, height});
    free(rgb);
    scene_renderer_free();
    offscreen_free(&target);
    return rc;
}
