/* Beats, bars and channel envelopes at any time: music_clock.py's arithmetic in the same
 * float64 order, from the notes audio/midi.c reads (the synthesiser's) and the tempo map's
 * tables that the release writes (data/render.h). */
#include "render/music.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "audio/midi.h"
#include "data/audio.h"
#include "data/render.h"
#include "core/params.h"

typedef struct {
    double *onsets, *peaks; /* note-on times (sorted) and the envelope's height at each */
    int count;
} Envelope;

static Envelope envelopes[MUSIC_CHANNELS];
static double decay = 1.0;

int music_init(void) {
    decay = param("music.envelope_decay");
    if (!intro_notes_size || !music_tempo_count) return 0;
    MidiSong song = {0};
    if (midi_song(&song)) return 1;
    for (int c = 0; c < MUSIC_CHANNELS; ++c) {
        Envelope *e = &envelopes[c];
        e->onsets = calloc((size_t)song.note_count + 1, sizeof *e->onsets);
        e->peaks = calloc((size_t)song.note_count + 1, sizeof *e->peaks);
        if (!e->onsets || !e->peaks) return 1;
        for (int i = 0; i < song.note_count; ++i) {
            const MidiNote *note = &song.notes[i];
            if (note->channel != c) continue;
            double level = note->velocity / 127.0;
            if (e->count && note->start_s == e->onsets[e->count - 1]) { /* a chord: its loudest */
                if (level > e->peaks[e->count - 1]) e->peaks[e->count - 1] = level;
                continue;
            }
            if (e->count) {
                double left = e->peaks[e->count - 1] *
                              exp(-(note->start_s - e->onsets[e->count - 1]) / decay);
                if (left > level) level = left;
            }
            e->onsets[e->count] = note->start_s;
            e->peaks[e->count++] = level;
        }
    }
    midi_free(&song);
    return 0;
}

void music_at(double t, MusicValues *out) {
    memset(out, 0, sizeof *out);
    if (!music_tempo_count) return;
    /* TempoMap.position_at: ticks at t, then beats and bars from the meter in play there */
    int k = 0; /* the last tempo row at or before t (bisect_right - 1, at least 0) */
    while (k + 1 < music_tempo_count && music_tempo[k + 1].seconds <= t) ++k;
    const TempoRow *row = &music_tempo[k];
    double tick = row->tick + (t - row->seconds) / row->seconds_per_tick;
    if (tick < 0.0) tick = 0.0;
    int m = 0; /* the last meter row at or before that tick */
    while (m + 1 < music_meter_count && music_meter[m + 1].tick <= tick) ++m;
    const MeterRow *seg = &music_meter[m];
    out->beat = tick / music_ticks_per_beat;
    out->bar = (seg->bar - 1.0) + (tick - seg->tick) / (seg->ticks_per_beat * seg->beats_per_bar);
    for (int c = 0; c < MUSIC_CHANNELS; ++c) {
        const Envelope *e = &envelopes[c];
        int n = 0;
        while (n < e->count && e->onsets[n] <= t) ++n;
        out->channels[c] = n ? e->peaks[n - 1] * exp(-(t - e->onsets[n - 1]) / decay) : 0.0;
    }
}

void music_write(double t, FILE *out) {
    MusicValues m;
    music_at(t, &m);
    fprintf(out, "music.beat %.17g\nmusic.bar %.17g\nmusic.channels", m.beat, m.bar);
    for (int c = 0; c < MUSIC_CHANNELS; ++c) fprintf(out, " %.17g", m.channels[c]);
    fputc('\n', out);
}

void music_free(void) {
    for (int c = 0; c < MUSIC_CHANNELS; ++c) {
        free(envelopes[c].onsets);
        free(envelopes[c].peaks);
        memset(&envelopes[c], 0, sizeof envelopes[c]);
    }
}
