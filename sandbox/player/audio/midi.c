/* The release's song from its note stream (written by sandbox/release/data_audio.py, whose
 * docstring has the layout): the tempo map first, then the notes one column at a time. */
#include "audio/midi.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data/audio.h"

/* The fields stored as their change from the same channel's previous note, in stream order. */
static const size_t CHANNEL_FIELDS[] = {
    offsetof(MidiNote, program), offsetof(MidiNote, pitch), offsetof(MidiNote, velocity),
    offsetof(MidiNote, volume), offsetof(MidiNote, pan)};
#define FIELD_COUNT (sizeof CHANNEL_FIELDS / sizeof CHANNEL_FIELDS[0])

static const unsigned char *cursor;

/* The next unsigned LEB128 varint of the stream. */
static unsigned long long varint(void) {
    unsigned long long value = 0;
    for (int shift = 0;; shift += 7) {
        unsigned char byte = *cursor++;
        value |= (unsigned long long)(byte & 0x7f) << shift;
        if (byte < 0x80) return value;
    }
}

typedef struct {
    int count;
    double *ticks, *sec_per_tick, *seconds;
} TempoMap;

/* TempoMap.ticks_to_seconds: the last change at or before `ticks`, then linear. */
static double ticks_to_seconds(const TempoMap *map, double ticks) {
    int i = 0;
    while (i + 1 < map->count && map->ticks[i + 1] <= ticks) i++;
    return map->seconds[i] + (ticks - map->ticks[i]) * map->sec_per_tick[i];
}

int midi_song(MidiSong *song) {
    memset(song, 0, sizeof *song);
    cursor = intro_notes;
    double per_second = 1e6 * (double)varint(); /* microseconds per beat to seconds per tick */
    TempoMap map = {(int)varint(), 0, 0, 0};
    double *tables = malloc(sizeof(double) * 3 * (size_t)map.count);
    song->note_count = 0;
    if (tables) {
        map.ticks = tables, map.sec_per_tick = tables + map.count;
        map.seconds = tables + 2 * map.count;
        double tick = 0.0;
        for (int i = 0; i < map.count; i++) {
            tick += (double)varint();
            map.ticks[i] = tick;
            map.sec_per_tick[i] = (double)varint() / per_second;
            /* TempoMap's cumulative sum of the spans, in the same order */
            map.seconds[i] = i ? map.seconds[i - 1] +
                                     (map.ticks[i] - map.ticks[i - 1]) * map.sec_per_tick[i - 1]
                               : 0.0;
        }
        song->duration = ticks_to_seconds(&map, (double)varint());
        song->note_count = (int)varint();
        song->notes = calloc((size_t)song->note_count + 1, sizeof(MidiNote));
    }
    if (!tables || !song->notes) {
        free(tables);
        fputs("intro: out of memory for the soundtrack's notes\n", stderr);
        return 1;
    }
    MidiNote *notes = song->notes;
    long long start = 0;
    for (int i = 0; i < song->note_count; i++) {
        unsigned long long zig = varint();
        start += zig & 1 ? -(long long)(zig >> 1) - 1 : (long long)(zig >> 1);
        notes[i].start_s = (double)start; /* ticks until the lengths are read */
    }
    for (int i = 0; i < song->note_count; i++) {
        double on = notes[i].start_s, off = on + (double)varint();
        notes[i].start_s = ticks_to_seconds(&map, on);
        notes[i].end_s = ticks_to_seconds(&map, off);
    }
    for (int i = 0; i < song->note_count; i++) notes[i].channel = *cursor++ & 15;
    unsigned char last[16][FIELD_COUNT] = {{0}};
    for (size_t field = 0; field < FIELD_COUNT; field++) {
        for (int i = 0; i < song->note_count; i++) {
            unsigned char *value = &last[notes[i].channel][field];
            *value = (unsigned char)(*value + *cursor++);
            ((unsigned char *)&notes[i])[CHANNEL_FIELDS[field]] = *value;
        }
    }
    free(tables);
    return 0;
}

void midi_free(MidiSong *song) {
    free(song->notes);
    memset(song, 0, sizeof *song);
}
