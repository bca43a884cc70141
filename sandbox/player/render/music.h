/* The music as a pure function of time, for shaders (mirrors sandbox/audio/music_clock.py):
 * beats and bars since the song's start through its tempo map, and a decaying note envelope
 * per MIDI channel (u_beat, u_bar, u_channel[16]). */
#ifndef RENDER_MUSIC_H
#define RENDER_MUSIC_H
#include <stdio.h>

#define MUSIC_CHANNELS 16

typedef struct {
    double beat, bar;
    double channels[MUSIC_CHANNELS];
} MusicValues;

/* The notes of the release's MIDI bytes; 0 on success (no music: everything stays zero). */
int music_init(void);
void music_at(double t, MusicValues *out);
/* `intro --state`'s music lines: beat, bar and the 16 envelopes at t. */
void music_write(double t, FILE *out);
void music_free(void);
#endif
