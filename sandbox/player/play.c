/* The intro itself: the whole song synthesised first, a window, every scene drawn once before
 * the clock starts (so neither a scene change nor the music's start hitches), then frames at
 * the audio device's position until the calendar ends or the person presses Esc. */
#include <stdio.h>

#include "audio_synth.h"
#include "gl.h"
#include "platform.h"
#include "render_constants.h"
#include "render_scene.h"
#include "timeline_calendar.h"

int play(int width, int height);

static WorldState world;

/* Frames of each scene (early, middle, late: objects come and go within one) drawn into the
 * back buffer and never shown, so the driver compiles every program and uploads every mesh
 * and texture before the clock starts. The calendar names only the playing scene, so the
 * scenes' spans are found by sampling it. */
#define PREWARM_STEP 0.125
static void prewarm(int width, int height) {
    double first[MAX_SCENES], last[MAX_SCENES];
    int seen[MAX_SCENES] = {0};
    for (double t = calendar_start(); t < calendar_end(); t += PREWARM_STEP) {
        calendar_evaluate(t, &world);
        int i = world.scene.index;
        if (i < 0 || i >= MAX_SCENES) continue;
        if (!seen[i]) first[i] = t, seen[i] = 1;
        last[i] = t;
    }
    static const double fractions[] = {0.1, 0.5, 0.9};
    for (int i = 0; i < MAX_SCENES; i++)
        for (int k = 0; seen[i] && k < 3; k++) {
            calendar_evaluate(first[i] + fractions[k] * (last[i] - first[i]), &world);
            scene_renderer_draw(&world, width, height);
        }
    glFinish();
}

int play(int width, int height) {
    Pcm song = {0};
    if (synth_render_intro(&song)) fputs("intro: no music; playing silently\n", stderr);
    calendar_init();
    int rc = 1;
    if (platform_open_window(&width, &height)) goto done;
    if (scene_renderer_init()) goto closed;
    prewarm(width, height);

    double start = calendar_start(), end = calendar_end();
    int first = (int)(start * song.rate);
    int audio = song.frames > first &&
                !platform_audio_start(song.samples + (long)first * song.channels,
                                      song.frames - first, song.channels, song.rate);
    double clock_zero = platform_seconds();
    for (;;) {
        double t = start + (audio ? platform_audio_position() : platform_seconds() - clock_zero);
        if (t >= end) break;
        calendar_evaluate(t, &world);
        platform_drawable_size(&width, &height);
        scene_renderer_draw(&world, width, height);
        if (!platform_swap()) break;
    }
    rc = 0;
    if (audio) platform_audio_stop();
    scene_renderer_free();
closed:
    platform_close_window();
done:
    pcm_free(&song);
    return rc;
}
