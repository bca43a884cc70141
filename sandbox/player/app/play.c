/* The intro itself: a window with a loading bar while the song is synthesised on a thread of
 * its own and the main thread bakes the textures and draws a frame of every scene (so that
 * neither a scene change nor the music's start hitches); then frames at the audio device's
 * position until the calendar ends or the person presses Esc. */
#include <stdatomic.h>
#include <stdio.h>

#include "audio/synth.h"
#include "data/render.h"
#include "gl/gl.h"
#include "core/loading.h"
#include "platform/platform.h"
#include "render/constants.h"
#include "render/scene.h"
#include "timeline/calendar.h"

int play(int width, int height);

static WorldState world;

/* ---- the loading bar ----------------------------------------------------------------------
 * Half of it is the synthesiser's progress, half the GPU's work done (the bands of each bake,
 * the @level measurements' too, and the warm-up frames: a loading_step each). Drawn with
 * scissored clears: no program, no buffers. */

static int quit_asked;

static void scissored(int x, int y, int w, int h, float grey) {
    glScissor(x, y, w, h);
    glClearColor(grey, grey * 0.55f, grey * 0.35f, 1.0f); /* a Martian orange */
    glClear(GL_COLOR_BUFFER_BIT);
}

static void loading_draw(void) {
    double done = 0.5 * (loading_fraction() + synth_progress());
    GLint framebuffer, viewport[4];
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &framebuffer);
    glGetIntegerv(GL_VIEWPORT, viewport);
    int w, h;
    platform_drawable_size(&w, &h);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, w, h);
    glEnable(GL_SCISSOR_TEST);
    int bar_w = w / 3, bar_h = h / 60 + 2, x = (w - bar_w) / 2, y = h / 2 - bar_h / 2;
    scissored(0, 0, w, h, 0.0f);
    scissored(x, y, bar_w, bar_h, 0.3f); /* the track, then what is done */
    scissored(x, y, (int)(bar_w * done), bar_h, 1.0f);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)framebuffer);
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    if (!platform_swap()) quit_asked = 1;
}

/* ---- the synthesiser's thread ------------------------------------------------------------- */

typedef struct {
    Pcm song;
    atomic_int finished;
} Synthesis;

static int synthesise(void *arg) {
    Synthesis *synthesis = arg;
    int failed = synth_render_intro(&synthesis->song);
    atomic_store(&synthesis->finished, 1);
    return failed;
}

/* ---- warm-up ----------------------------------------------------------------------------
 * Frames of each scene (early, middle, late: objects come and go within one) drawn into the
 * back buffer and never shown, so the driver compiles every program and uploads every mesh
 * and texture before the clock starts. The calendar names only the playing scene, so the
 * scenes' spans are found by sampling it. */

#define PREWARM_STEP 0.125
#define PREWARM_FRAMES 3
#define PREWARM_UNITS 4 /* a warm-up frame (its programs' first draws) weighs four bake bands */

typedef struct {
    double first[MAX_SCENES], last[MAX_SCENES];
    int seen[MAX_SCENES], count;
} SceneSpans;

static void scene_spans(SceneSpans *spans) {
    for (double t = calendar_start(); t < calendar_end(); t += PREWARM_STEP) {
        calendar_evaluate(t, &world);
        int i = world.scene.index;
        if (i < 0 || i >= MAX_SCENES) continue;
        if (!spans->seen[i]) spans->first[i] = t, spans->seen[i] = 1, spans->count++;
        spans->last[i] = t;
    }
}

static void prewarm(const SceneSpans *spans, int width, int height) {
    static const double fractions[PREWARM_FRAMES] = {0.1, 0.5, 0.9};
    for (int i = 0; i < MAX_SCENES; i++)
        for (int k = 0; spans->seen[i] && k < PREWARM_FRAMES; k++) {
            calendar_evaluate(spans->first[i] + fractions[k] * (spans->last[i] - spans->first[i]),
                              &world);
            scene_renderer_draw(&world, width, height);
            glFinish();
            loading_step(PREWARM_UNITS);
        }
}

/* Frames at the audio device's position (or the clock's, in silence) to the calendar's end. */
static void run(const Pcm *song, int width, int height) {
    double start = calendar_start(), end = calendar_end();
    int first = (int)(start * song->rate);
    int audio = song->frames > first &&
                !platform_audio_start(song->samples + (long)first * song->channels,
                                      song->frames - first, song->channels, song->rate);
    double clock_zero = platform_seconds();
    for (;;) {
        double t = start + (audio ? platform_audio_position() : platform_seconds() - clock_zero);
        if (t >= end) break;
        calendar_evaluate(t, &world);
        platform_drawable_size(&width, &height);
        scene_renderer_draw(&world, width, height);
        if (!platform_swap()) break;
    }
    if (audio) platform_audio_stop();
}

int play(int width, int height) {
    calendar_init();
    if (platform_open_window(&width, &height)) return 1;
    static Synthesis synthesis;
    PlatformThread *thread = platform_thread_start(synthesise, &synthesis);
    if (!thread) synthesise(&synthesis); /* no thread: synthesise first, as before */
    static SceneSpans spans;
    scene_spans(&spans);
    int pieces = PREWARM_UNITS * PREWARM_FRAMES * spans.count;
    for (int i = 0; i < bake_pass_count; i++)
        pieces += LOADING_BANDS * (1 + (bake_passes[i].level_count > 0));
    loading_begin(pieces, loading_draw);
    int drawn = !scene_renderer_init();
    if (drawn) prewarm(&spans, width, height);
    while (!quit_asked && !atomic_load(&synthesis.finished)) loading_draw(), platform_sleep(0.05);
    loading_end();
    if (drawn && !quit_asked) {
        if (thread && platform_thread_join(thread)) fputs("intro: no music; playing silently\n", stderr);
        thread = NULL;
        run(&synthesis.song, width, height);
    }
    scene_renderer_free();
    platform_close_window(); /* before waiting for a synthesiser the person did not wait for */
    if (thread) platform_thread_join(thread);
    pcm_free(&synthesis.song);
    return !drawn;
}
