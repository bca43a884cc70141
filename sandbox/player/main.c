/* The final intro: plays the release fullscreen with its music, or one of the test faces
 * that the suite compares with the sandbox (see usage()). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "audio_synth.h"
#include "audio_wav.h"
#include "gl_offscreen.h"
#include "platform.h"
#include "procgen_obj.h"
#include "render_music.h"
#include "timeline_calendar.h"

int play(int width, int height); /* play.c */

static int usage(void) {
    fputs("usage: intro [--window WxH]        play (fullscreen by default; Esc quits)\n"
          "       intro --still T --size WxH --out F.ppm   one frame, headless (EGL)\n"
          "       intro --wav F.wav                        the whole soundtrack\n"
          "       intro --obj SEED F.obj                   one generated ship\n"
          "       intro --state T                          the world's state at T, as text\n",
          stderr);
    return 2;
}

static int parse_size(const char *text, int *w, int *h) {
    return sscanf(text, "%dx%d", w, h) == 2 && *w > 0 && *h > 0;
}

int main(int argc, char **argv) {
    if (argc >= 2 && !strcmp(argv[1], "--wav") && argc == 3) {
        Pcm pcm;
        if (synth_render_intro(&pcm)) return 1;
        int rc = wav_write(argv[2], &pcm);
        pcm_free(&pcm);
        return rc;
    }
    if (argc == 4 && !strcmp(argv[1], "--obj")) return obj_write_ship(atoi(argv[2]), argv[3]);
    if (argc == 3 && !strcmp(argv[1], "--state")) {
        static WorldState world;
        calendar_init();
        calendar_evaluate(atof(argv[2]), &world);
        state_write(&world, stdout);
        if (music_init()) return 1;
        music_write(atof(argv[2]), stdout);
        music_free();
        return 0;
    }
    if (argc == 7 && !strcmp(argv[1], "--still") && !strcmp(argv[3], "--size") &&
        !strcmp(argv[5], "--out")) {
        int w, h;
        if (!parse_size(argv[4], &w, &h)) return usage();
        if (platform_headless_gl()) return 1;
        return offscreen_still(atof(argv[2]), w, h, argv[6]);
    }
    if (argc == 3 && !strcmp(argv[1], "--window")) {
        int w, h;
        if (!parse_size(argv[2], &w, &h)) return usage();
        return play(w, h);
    }
    if (argc == 1) return play(0, 0);
    return usage();
}
