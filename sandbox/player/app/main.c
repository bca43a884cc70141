/* The final intro: plays the release fullscreen (or in a window) with its music. The test
 * faces (--still, --wav, --obj, --state) are compiled only into the checked build
 * (INTRO_FACES); the tests drive the shipped file from outside (tests/player/capture.c). */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "platform/platform.h"
#ifdef INTRO_FACES
#include "app/outputs.h"
#include "app/still.h"
#include "audio/synth.h"
#include "audio/wav.h"
#include "procgen/obj.h"
#include "render/music.h"
#include "timeline/calendar.h"
#endif

#ifdef _WIN32
/* MinGW maps strtod to its own C99 one (gdtoa: 16 KB of code); msvcrt's reads a decimal
 * number of seconds as well, and the finite check below refuses what it does not take. */
#undef strtod
#endif

int play(int width, int height); /* app/play.c */

static int usage(void) {
    fputs("usage: intro [--window WxH]        play (fullscreen by default; Esc quits)\n"
#ifdef INTRO_FACES
          "       intro --still T --size WxH --out F.ppm   one frame, headless (EGL)\n"
          "       intro --wav F.wav                        the whole soundtrack\n"
          "       intro --obj SEED F.obj                   one generated ship\n"
          "       intro --state T                          the world's state at T, as text\n"
          "T: seconds, a finite number; SEED: a whole number 0..2147483647;\n"
#endif
          "WxH: 16..8192 each, like 1280x720\n",
          stderr);
    return 2;
}

/* A bad argument: what was wrong with it, then the usage (status 2). */
static int bad(const char *option, const char *value, const char *expected) {
    fprintf(stderr, "intro: %s %s: expected %s\n", option, value, expected);
    return usage();
}

/* Digits at `text` (no blank or sign before them) as a number in
 * [low, high], `*end` after them; -1 when they are not one. */
static long parse_digits(const char *text, long low, long high, char **end) {
    if (*text < '0' || *text > '9') return -1; /* isdigit's C locale, with no import */
    long long value = 0; /* by hand, not strtol: two imports (it and errno) fewer */
    for (; *text >= '0' && *text <= '9'; text++)
        if ((value = value * 10 + (*text - '0')) > high) return -1; /* long before overflow */
    *end = (char *)text;
    return value < low ? -1 : (long)value;
}

#ifdef INTRO_FACES
static int write_wav(FILE *out, const void *pcm) { return wav_write(out, pcm); }

/* The whole of `text` as a finite number of seconds, with no blank before it (which strtod
 * would skip). */
static int parse_time(const char *text, double *out) {
    char *end;
    if (!*text || *text == ' ' || (*text >= '\t' && *text <= '\r')) return 0; /* isspace */
    errno = 0;
    double value = strtod(text, &end);
    if (end == text || *end || errno == ERANGE || !isfinite(value)) return 0;
    *out = value;
    return 1;
}
#endif

#define MIN_SIDE 16
#define MAX_SIDE 8192

/* `WxH`, each side MIN_SIDE..MAX_SIDE, and nothing before, between or after. */
static int parse_size(const char *text, int *w, int *h) {
    char *end;
    long width = parse_digits(text, MIN_SIDE, MAX_SIDE, &end);
    if (width < 0 || *end != 'x') return 0;
    long height = parse_digits(end + 1, MIN_SIDE, MAX_SIDE, &end);
    if (height < 0 || *end) return 0;
    *w = (int)width;
    *h = (int)height;
    return 1;
}

static const char *const SIZE_EXPECTED = "WxH, 16..8192 each, like 1280x720";

int main(int argc, char **argv) {
#ifdef INTRO_FACES
    static const char *const TIME_EXPECTED = "seconds, a finite number";
    if (argc == 3 && !strcmp(argv[1], "--wav")) {
        Pcm pcm;
        if (synth_render_intro(&pcm)) return 1;
        int rc = output_file(argv[2], "the WAV file", write_wav, &pcm);
        pcm_free(&pcm);
        return rc;
    }
    if (argc == 4 && !strcmp(argv[1], "--obj")) {
        char *end;
        long seed = parse_digits(argv[2], 0, INT_MAX, &end);
        if (seed < 0 || *end) return bad("--obj", argv[2], "a whole number 0..2147483647");
        return obj_write_ship((int)seed, argv[3]);
    }
    if (argc == 3 && !strcmp(argv[1], "--state")) {
        static WorldState world;
        double t;
        if (!parse_time(argv[2], &t)) return bad("--state", argv[2], TIME_EXPECTED);
        calendar_init();
        calendar_evaluate(t, &world);
        state_write(&world, stdout);
        if (music_init()) return 1;
        music_write(t, stdout); /* t is strtod's reading of argv[2], as atof's */
        music_free();
        if (fflush(stdout) || ferror(stdout)) { /* a full disk, a closed stdout: say so */
            fprintf(stderr, "intro --state: cannot write the state: %s\n", strerror(errno));
            return 1;
        }
        return 0;
    }
    if (argc == 7 && !strcmp(argv[1], "--still") && !strcmp(argv[3], "--size") &&
        !strcmp(argv[5], "--out")) {
        int w, h;
        double t;
        if (!parse_time(argv[2], &t)) return bad("--still", argv[2], TIME_EXPECTED);
        if (!parse_size(argv[4], &w, &h)) return bad("--size", argv[4], SIZE_EXPECTED);
        if (platform_headless_gl()) return 1;
        return offscreen_still(t, w, h, argv[6]);
    }
#endif
    if (argc == 3 && !strcmp(argv[1], "--window")) {
        int w, h;
        if (!parse_size(argv[2], &w, &h)) return bad("--window", argv[2], SIZE_EXPECTED);
        return play(w, h);
    }
    if (argc == 1) return play(0, 0);
    return usage();
}
