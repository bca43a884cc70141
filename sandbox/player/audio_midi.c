/* Standard MIDI file parsing and note pairing (mirrors sandbox/audio/midi.py and the parts of
 * mido's reader it relies on). Only what the synthesiser reads is kept: tempo changes, note
 * on/off, program changes and controllers 7 (volume) and 10 (pan). */
#include "audio_midi.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_TEMPO 500000 /* microseconds per quarter note: 120 BPM, the MIDI default */
#define MAX_MESSAGE_LENGTH 1000000 /* mido refuses longer meta and sysex data */

typedef struct {
    const unsigned char *p, *end;
} Reader;

typedef struct {
    double tick;
    int tempo;
} TempoChange;

typedef struct {
    double tick;
    unsigned char status, a, b;
} ChannelEvent;

typedef struct {
    TempoChange *tempos;
    int tempo_count, tempo_cap;
    ChannelEvent *events;
    int event_count, event_cap;
    double length_ticks;
} Parsed;

typedef struct {
    int count;
    double *ticks, *sec_per_tick, *seconds;
} TempoMap;

static int invalid(const char *why) {
    fprintf(stderr, "intro: the embedded MIDI is not valid: %s\n", why);
    return 1;
}

static int out_of_memory(void) {
    fputs("intro: out of memory reading the embedded MIDI\n", stderr);
    return 1;
}

static int grow(void **items, int *cap, int count, size_t size) {
    if (count < *cap) return 0;
    int wanted = *cap ? *cap * 2 : 64;
    void *bigger = realloc(*items, (size_t)wanted * size);
    if (!bigger) return out_of_memory();
    *items = bigger;
    *cap = wanted;
    return 0;
}

static int read_byte(Reader *r, int *out) {
    if (r->p >= r->end) return invalid("unexpected end of file");
    *out = *r->p++;
    return 0;
}

static int read_varint(Reader *r, double *out) {
    uint64_t value = 0;
    int byte;
    do {
        if (read_byte(r, &byte)) return 1;
        value = (value << 7) | (uint64_t)(byte & 0x7f);
    } while (byte >= 0x80);
    *out = (double)value;
    return 0;
}

static int skip(Reader *r, double length) {
    if (length > MAX_MESSAGE_LENGTH) return invalid("message longer than 1000000 bytes");
    if (length > (double)(r->end - r->p)) return invalid("unexpected end of file");
    r->p += (size_t)length;
    return 0;
}

static uint32_t be32(const unsigned char *p) {
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Bytes of a channel or system common message, status included; 0 for undefined statuses. */
static int message_length(int status) {
    if (status < 0xf0) return (status & 0xf0) == 0xc0 || (status & 0xf0) == 0xd0 ? 2 : 3;
    switch (status) {
    case 0xf1: case 0xf3: return 2;
    case 0xf2: return 3;
    case 0xf6: case 0xf8: case 0xfa: case 0xfb: case 0xfc: case 0xfe: return 1;
    default: return 0;
    }
}

static int keep_event(Parsed *out, double tick, int status, const int *data) {
    int kind = status & 0xf0;
    if (status >= 0xf0 || (kind != 0x80 && kind != 0x90 && kind != 0xb0 && kind != 0xc0))
        return 0;
    if (grow((void **)&out->events, &out->event_cap, out->event_count, sizeof(ChannelEvent)))
        return 1;
    ChannelEvent *e = &out->events[out->event_count++];
    e->tick = tick;
    e->status = (unsigned char)status;
    e->a = (unsigned char)data[0];
    e->b = (unsigned char)(kind == 0xc0 ? 0 : data[1]);
    return 0;
}

static int parse_track(Reader *r, Parsed *out) {
    if (r->end - r->p < 8) return invalid("unexpected end of file");
    if (memcmp(r->p, "MTrk", 4)) return invalid("no MTrk header at start of track");
    uint32_t size = be32(r->p + 4);
    r->p += 8;
    const unsigned char *start = r->p;
    double tick = 0.0;
    int last_status = -1;
    while ((size_t)(r->p - start) != size) {
        if ((size_t)(r->p - start) > size) return invalid("a message runs past its track");
        double delta;
        int status, data[2] = {0, 0}, have = 0;
        if (read_varint(r, &delta) || read_byte(r, &status)) return 1;
        tick += delta;
        if (status < 0x80) { /* running status: this byte is the first data byte */
            if (last_status < 0) return invalid("running status without last_status");
            data[have++] = status;
            status = last_status;
        } else if (status != 0xff) {
            last_status = status;
        }
        if (status == 0xff) {
            int type;
            double length;
            if (read_byte(r, &type) || read_varint(r, &length)) return 1;
            if (type == 0x51) { /* set_tempo */
                if (length < 3 || r->end - r->p < 3) return invalid("short set_tempo");
                if (grow((void **)&out->tempos, &out->tempo_cap, out->tempo_count,
                         sizeof(TempoChange)))
                    return 1;
                out->tempos[out->tempo_count++] =
                    (TempoChange){tick, r->p[0] << 16 | r->p[1] << 8 | r->p[2]};
            }
            if (skip(r, length)) return 1;
        } else if (status == 0xf0 || status == 0xf7) {
            double length; /* like mido, a running-status byte before sysex is dropped */
            if (read_varint(r, &length) || skip(r, length)) return 1;
        } else {
            int length = message_length(status);
            if (!length) return invalid("undefined status byte");
            while (have < length - 1) {
                if (read_byte(r, &data[have])) return 1;
                have++;
            }
            for (int i = 0; i < have; i++)
                if (data[i] > 127) return invalid("data byte must be in range 0..127");
            if (keep_event(out, tick, status, data)) return 1;
        }
    }
    if (tick > out->length_ticks) out->length_ticks = tick;
    return 0;
}

/* A stable merge sort of 0..n-1 by keys (numpy's kind="stable"); order gets the permutation.
 * 1 when out of memory (the caller says so). */
static int stable_order(const double *keys, int n, int *order) {
    int *scratch = malloc(sizeof(int) * (size_t)(n ? n : 1));
    if (!scratch) return 1;
    for (int i = 0; i < n; i++) order[i] = i;
    for (int width = 1; width < n; width *= 2) {
        for (int lo = 0; lo < n; lo += 2 * width) {
            int mid = lo + width < n ? lo + width : n;
            int hi = lo + 2 * width < n ? lo + 2 * width : n;
            int i = lo, j = mid, k = lo;
            while (i < mid && j < hi)
                scratch[k++] = keys[order[j]] < keys[order[i]] ? order[j++] : order[i++];
            while (i < mid) scratch[k++] = order[i++];
            while (j < hi) scratch[k++] = order[j++];
        }
        memcpy(order, scratch, sizeof(int) * (size_t)n);
    }
    free(scratch);
    return 0;
}

/* TempoMap.__init__: sorted by tick (the last change at a tick wins), 120 BPM at tick 0. */
static int tempo_map_build(const Parsed *parsed, int ticks_per_beat, TempoMap *map) {
    int n = parsed->tempo_count;
    double *keys = malloc(sizeof(double) * (size_t)(n + 1));
    int *order = malloc(sizeof(int) * (size_t)(n + 1));
    map->ticks = malloc(sizeof(double) * (size_t)(n + 1));
    map->sec_per_tick = malloc(sizeof(double) * (size_t)(n + 1));
    map->seconds = malloc(sizeof(double) * (size_t)(n + 1));
    int *tempo = malloc(sizeof(int) * (size_t)(n + 1));
    int failed = !keys || !order || !map->ticks || !map->sec_per_tick || !map->seconds || !tempo;
    if (!failed) {
        for (int i = 0; i < n; i++) keys[i] = parsed->tempos[i].tick;
        failed = stable_order(keys, n, order);
    }
    if (failed) {
        out_of_memory();
    } else {
        map->count = 1;
        map->ticks[0] = 0.0;
        tempo[0] = DEFAULT_TEMPO;
        for (int i = 0; i < n; i++) {
            const TempoChange *change = &parsed->tempos[order[i]];
            if (change->tick != map->ticks[map->count - 1]) map->ticks[map->count++] = change->tick;
            tempo[map->count - 1] = change->tempo;
        }
        double per_second = 1e6 * ticks_per_beat;
        for (int i = 0; i < map->count; i++) map->sec_per_tick[i] = tempo[i] / per_second;
        map->seconds[0] = 0.0;
        for (int i = 1; i < map->count; i++)
            map->seconds[i] = map->seconds[i - 1] +
                              (map->ticks[i] - map->ticks[i - 1]) * map->sec_per_tick[i - 1];
    }
    free(keys);
    free(order);
    free(tempo);
    return failed;
}

static double ticks_to_seconds(const TempoMap *map, double ticks) {
    int i = 0;
    while (i + 1 < map->count && map->ticks[i + 1] <= ticks) i++;
    return map->seconds[i] + (ticks - map->ticks[i]) * map->sec_per_tick[i];
}

typedef struct {
    double on, off;
    unsigned char channel, program, pitch, velocity, volume, pan;
    int next; /* the next open note of the same channel and pitch, -1 at the end */
} NoteRow;

/* _pair_notes: note-ons matched with note-offs, first in, first out per channel and pitch;
 * `done` gets the rows in the order they closed, then the never-released ones. */
static int pair_notes(const Parsed *parsed, NoteRow **rows_out, int **done_out, int *count) {
    enum { KEYS = 16 * 128 };
    int head[KEYS], tail[KEYS], seen_order[KEYS];
    unsigned char seen[KEYS];
    int program[16] = {0}, volume[16], pan[16], seen_count = 0, rows_count = 0, rows_cap = 0;
    NoteRow *rows = NULL;
    for (int ch = 0; ch < 16; ch++) volume[ch] = 100, pan[ch] = 64;
    for (int k = 0; k < KEYS; k++) head[k] = tail[k] = -1, seen[k] = 0;
    int *order = malloc(sizeof(int) * (size_t)(parsed->event_count + 1));
    double *keys = malloc(sizeof(double) * (size_t)(parsed->event_count + 1));
    int *done = NULL, done_count = 0;
    if (!order || !keys) goto fail;
    for (int i = 0; i < parsed->event_count; i++) keys[i] = parsed->events[i].tick;
    if (stable_order(keys, parsed->event_count, order)) goto fail;
    for (int i = 0; i < parsed->event_count; i++) {
        const ChannelEvent *e = &parsed->events[order[i]];
        int kind = e->status & 0xf0, ch = e->status & 0x0f, key = ch * 128 + e->a;
        if (kind == 0xc0) {
            program[ch] = e->a;
        } else if (kind == 0xb0) {
            if (e->a == 7) volume[ch] = e->b;
            if (e->a == 10) pan[ch] = e->b;
        } else if (kind == 0x90 && e->b > 0) {
            if (grow((void **)&rows, &rows_cap, rows_count, sizeof(NoteRow))) goto fail;
            rows[rows_count] = (NoteRow){e->tick, -1.0, (unsigned char)ch,
                                         (unsigned char)program[ch], e->a, e->b,
                                         (unsigned char)volume[ch], (unsigned char)pan[ch], -1};
            if (!seen[key]) seen[key] = 1, seen_order[seen_count++] = key;
            if (tail[key] >= 0) rows[tail[key]].next = rows_count; else head[key] = rows_count;
            tail[key] = rows_count++;
        } else if (head[key] >= 0) { /* note_off, or note_on with velocity 0 */
            int row = head[key];
            head[key] = rows[row].next;
            if (head[key] < 0) tail[key] = -1;
            rows[row].off = e->tick;
            rows[row].next = done_count++; /* reused: the position in `done` */
        }
    }
    done = malloc(sizeof(int) * (size_t)(rows_count + 1));
    if (!done) goto fail;
    for (int row = 0; row < rows_count; row++)
        if (rows[row].off >= 0.0) done[rows[row].next] = row;
    for (int s = 0; s < seen_count; s++) { /* never released: they last to the end of the song */
        for (int row = head[seen_order[s]]; row >= 0; row = rows[row].next) {
            double end = parsed->length_ticks;
            rows[row].off = end > rows[row].on ? end : rows[row].on;
            done[done_count++] = row;
        }
    }
    free(order);
    free(keys);
    *rows_out = rows;
    *done_out = done;
    *count = done_count;
    return 0;
fail:
    free(order);
    free(keys);
    free(rows);
    free(done);
    return out_of_memory();
}

static int build_song(const Parsed *parsed, const TempoMap *map, MidiSong *song) {
    NoteRow *rows = NULL;
    int *done = NULL, count = 0;
    if (pair_notes(parsed, &rows, &done, &count)) return 1;
    MidiNote *paired = malloc(sizeof(MidiNote) * (size_t)(count + 1));
    double *starts = malloc(sizeof(double) * (size_t)(count + 1));
    int *order = malloc(sizeof(int) * (size_t)(count + 1));
    song->notes = malloc(sizeof(MidiNote) * (size_t)(count + 1));
    int failed = !paired || !starts || !order || !song->notes;
    for (int i = 0; !failed && i < count; i++) {
        const NoteRow *row = &rows[done[i]];
        paired[i] = (MidiNote){ticks_to_seconds(map, row->on), ticks_to_seconds(map, row->off),
                               row->channel, row->program, row->pitch, row->velocity,
                               row->volume, row->pan};
        starts[i] = paired[i].start_s;
    }
    if (!failed) failed = stable_order(starts, count, order);
    if (failed) {
        out_of_memory();
    } else {
        song->duration = ticks_to_seconds(map, parsed->length_ticks);
        for (int i = 0; i < count; i++) {
            song->notes[i] = paired[order[i]];
            if (song->notes[i].end_s > song->duration) song->duration = song->notes[i].end_s;
        }
        song->note_count = count;
    }
    free(rows);
    free(done);
    free(paired);
    free(starts);
    free(order);
    return failed;
}

int midi_parse(const unsigned char *data, unsigned size, MidiSong *song) {
    memset(song, 0, sizeof *song);
    if (!size) return invalid("empty file, not a MIDI file");
    if (size < 8 || memcmp(data, "MThd", 4)) return invalid("MThd not found");
    uint32_t header = be32(data + 4);
    if (header < 6 || size - 8 < 6) return invalid("short MThd chunk");
    int format = (int16_t)(data[8] << 8 | data[9]);
    int tracks = (int16_t)(data[10] << 8 | data[11]);
    int ticks_per_beat = (int16_t)(data[12] << 8 | data[13]);
    if (ticks_per_beat <= 0) return invalid("SMPTE time division is not supported");
    Reader r = {data + 8 + (header < size - 8 ? header : size - 8), data + size};
    Parsed parsed = {0};
    TempoMap map = {0};
    int failed = 0;
    for (int t = 0; !failed && t < tracks; t++) failed = parse_track(&r, &parsed);
    if (!failed) failed = tempo_map_build(&parsed, ticks_per_beat, &map);
    if (!failed) failed = build_song(&parsed, &map, song);
    song->format = format;
    free(parsed.tempos);
    free(parsed.events);
    free(map.ticks);
    free(map.sec_per_tick);
    free(map.seconds);
    if (failed) midi_free(song);
    return failed;
}

void midi_free(MidiSong *song) {
    free(song->notes);
    memset(song, 0, sizeof *song);
}
