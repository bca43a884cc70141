/* Voices, envelopes, drums and noise (mirrors sandbox/audio/voices.py operation for operation:
 * where numpy works in float32 this does too, everything else is double). */
#include "audio/voices.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SAW(count, tilt) .harmonic_count = count, .saw_tilt = tilt
#define ONE_COPY .copies = 1, .detune_cents = {0.0}

static const Voice PIANO = {"piano", SAW(12, 1.6), .attack = 0.004, .decay = 1.4, .sustain = 0.0,
                            .release = 0.35, ONE_COPY, .gain = 0.9};
static const Voice BELL = {"bell", .harmonic_count = 8,
                           .harmonics = {1.0, 0.0, 0.35, 0.0, 0.0, 0.2, 0.0, 0.12},
                           .attack = 0.002, .decay = 1.8, .sustain = 0.0, .release = 0.6,
                           ONE_COPY, .gain = 0.7};
static const Voice ORGAN = {"organ", .harmonic_count = 8,
                            .harmonics = {1.0, 0.8, 0.5, 0.4, 0.0, 0.25, 0.0, 0.2},
                            .attack = 0.02, .decay = 0.1, .sustain = 0.9, .release = 0.1,
                            ONE_COPY, .gain = 0.5};
static const Voice PLUCK = {"pluck", SAW(10, 1.4), .attack = 0.003, .decay = 0.6, .sustain = 0.0,
                            .release = 0.15, ONE_COPY, .gain = 0.8};
static const Voice BASS = {"bass", SAW(14, 1.25), .attack = 0.008, .decay = 0.3, .sustain = 0.7,
                           .release = 0.09, ONE_COPY, .gain = 1.1};
static const Voice STRINGS = {"strings", SAW(24, 1.0), .attack = 0.12, .decay = 0.3,
                              .sustain = 0.85, .release = 0.35, .copies = 3,
                              .detune_cents = {-9.0, 0.0, 9.0}, .vibrato_hz = 5.5,
                              .vibrato_cents = 10.0, .vibrato_delay = 0.3, .gain = 0.45};
static const Voice CHOIR = {"choir", .harmonic_count = 6,
                            .harmonics = {1.0, 0.55, 0.7, 0.25, 0.12, 0.06}, .attack = 0.35,
                            .decay = 0.4, .sustain = 0.9, .release = 0.6, .copies = 2,
                            .detune_cents = {-7.0, 7.0}, .vibrato_hz = 5.0, .vibrato_cents = 9.0,
                            .vibrato_delay = 0.2, .gain = 0.5};
static const Voice BRASS = {"brass", SAW(20, 0.9), .attack = 0.05, .decay = 0.25, .sustain = 0.75,
                            .release = 0.15, .copies = 2, .detune_cents = {-5.0, 5.0},
                            .gain = 0.45};
static const Voice REED = {"reed", .harmonic_count = 6,
                           .harmonics = {1.0, 0.15, 0.55, 0.1, 0.25, 0.05}, .attack = 0.04,
                           .decay = 0.1, .sustain = 0.9, .release = 0.12, ONE_COPY,
                           .vibrato_hz = 5.0, .vibrato_cents = 8.0, .gain = 1.0};
static const Voice THEREMIN = {"theremin", .harmonic_count = 4,
                               .harmonics = {1.0, 0.18, 0.08, 0.03}, .attack = 0.09,
                               .decay = 0.2, .sustain = 0.9, .release = 0.3, ONE_COPY,
                               .vibrato_hz = 6.2, .vibrato_cents = 28.0, .vibrato_delay = 0.12,
                               .gain = 0.8};
static const Voice PAD = {"pad", SAW(16, 1.6), .attack = 0.8, .decay = 1.0, .sustain = 0.9,
                          .release = 1.2, .copies = 4, .detune_cents = {-11.0, -4.0, 4.0, 11.0},
                          .vibrato_hz = 0.3, .vibrato_cents = 6.0, .gain = 0.5};

/* General MIDI program ranges (exclusive upper bound) to voices. */
static const struct {
    int end;
    const Voice *voice;
} PROGRAM_RANGES[] = {
    {8, &PIANO},     {16, &BELL},  {24, &ORGAN},     {32, &PLUCK},  {40, &BASS},  {52, &STRINGS},
    {56, &CHOIR},    {64, &BRASS}, {80, &REED},      {88, &THEREMIN}, {104, &PAD}, {128, &PLUCK},
};

const Voice *voice_for_program(int program) {
    for (size_t i = 0; i < sizeof PROGRAM_RANGES / sizeof PROGRAM_RANGES[0]; i++)
        if (program < PROGRAM_RANGES[i].end) return PROGRAM_RANGES[i].voice;
    return &PLUCK;
}

/* -- wavetables ------------------------------------------------------------------------------ */

typedef struct {
    const Voice *voice;
    int harmonics;
    float table[VOICE_TABLE_SIZE + 1], slope[VOICE_TABLE_SIZE + 1];
} Wavetable;

/* voices.py keeps its tables in an lru_cache; so does this, or every note would recompute. */
enum { CACHED_TABLES = 64 };
static Wavetable *table_cache[CACHED_TABLES];
static int table_cache_next;

static double harmonic(const Voice *voice, int k) {
    return voice->saw_tilt > 0.0 ? 1.0 / pow((double)k, voice->saw_tilt) : voice->harmonics[k - 1];
}

/* One cycle of the first `count` harmonics, peak-normalised, with the slope to the next entry
 * (the entry after the last is table[1]), both cast to float32 as numpy does. */
static const Wavetable *wavetable(const Voice *voice, int count) {
    int harmonics = count > 1 ? count : 1;
    if (harmonics > voice->harmonic_count) harmonics = voice->harmonic_count;
    for (int i = 0; i < CACHED_TABLES && table_cache[i]; i++)
        if (table_cache[i]->voice == voice && table_cache[i]->harmonics == harmonics)
            return table_cache[i];
    Wavetable *entry = table_cache[table_cache_next];
    if (!entry && !(entry = malloc(sizeof *entry))) return NULL;
    table_cache[table_cache_next] = entry;
    table_cache_next = (table_cache_next + 1) % CACHED_TABLES;
    double table[VOICE_TABLE_SIZE + 1] = {0.0}, step = 2 * M_PI / VOICE_TABLE_SIZE, peak = 0.0;
    for (int k = 1; k <= harmonics; k++) {
        double amp = harmonic(voice, k);
        if (amp == 0.0) continue;
        for (int j = 0; j <= VOICE_TABLE_SIZE; j++) table[j] += amp * sin(k * (j * step));
    }
    for (int j = 0; j <= VOICE_TABLE_SIZE; j++)
        if (fabs(table[j]) > peak) peak = fabs(table[j]);
    if (peak > 0.0)
        for (int j = 0; j <= VOICE_TABLE_SIZE; j++) table[j] /= peak;
    for (int j = 0; j <= VOICE_TABLE_SIZE; j++) {
        double next = j < VOICE_TABLE_SIZE ? table[j + 1] : table[1];
        entry->table[j] = (float)table[j];
        entry->slope[j] = (float)(next - table[j]);
    }
    entry->voice = voice;
    entry->harmonics = harmonics;
    return entry;
}

/* -- tones ----------------------------------------------------------------------------------- */

static double clip01(double x) { return x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x; }

/* What depends only on the voice and the sample's time since the note-on, memoised over notes
 * (the very values numpy recomputes for each note): the vibrato's frequency factor
 * 2^(bend / 1200) and the envelope while the key is held. */
typedef struct {
    const Voice *voice;
    int rate, length;
    double *vibrato, *held;
} VoiceCurves;

enum { CURVE_SLOTS = sizeof PROGRAM_RANGES / sizeof PROGRAM_RANGES[0] };
static VoiceCurves voice_curves[CURVE_SLOTS];

static const VoiceCurves *curves_for(const Voice *voice, int rate, int n) {
    VoiceCurves *c = voice_curves, *last = voice_curves + CURVE_SLOTS - 1;
    while (c < last && c->voice && (c->voice != voice || c->rate != rate)) c++;
    if (c->voice && (c->voice != voice || c->rate != rate)) c->voice = NULL; /* all taken */
    if (c->voice && c->length >= n) return c;
    double *vibrato = realloc(c->vibrato, sizeof(double) * (size_t)n);
    if (vibrato) c->vibrato = vibrato;
    double *held = realloc(c->held, sizeof(double) * (size_t)n);
    if (held) c->held = held;
    if (!vibrato || !held) return NULL;
    if (!c->voice) c->voice = voice, c->rate = rate, c->length = 0;
    double a = voice->attack > 1e-3 ? voice->attack : 1e-3;
    double d = voice->decay > 1e-3 ? voice->decay : 1e-3, s = voice->sustain;
    double w = 2 * M_PI * voice->vibrato_hz;
    for (int j = c->length; j < n; j++) {
        double t = (double)j / rate;
        double fade = clip01((t - voice->vibrato_delay) / 0.4);
        double bend = fade * voice->vibrato_cents * sin(w * t);
        c->vibrato[j] = exp2(bend / 1200.0);
        c->held[j] = t < a ? t / a : s + (1.0 - s) * exp(-(t - a) * (3.0 / d));
    }
    c->length = n;
    return c;
}

typedef float FloatPair __attribute__((vector_size(8), may_alias));
typedef int IntPair __attribute__((vector_size(8)));

/* One unison copy, detuned by `ratio`, added into left/right with its (float32) pan gains; two
 * samples at a time, each lane doing the scalar loop's operations (the tail and notes too long
 * for int32 cycles take the scalar loop). Not inlined: inside tone() its pointers spill. */
__attribute__((noinline)) static void add_copy(const double *restrict cycles, int n,
                                               double ratio, double offset,
                                               const Wavetable *restrict wt, double to_left,
                                               double to_right, float *restrict left,
                                               float *restrict right) {
    const float *table = wt->table, *slope = wt->slope;
    int j = 0;
    if (n > 0 && cycles[n - 1] * ratio + offset < 2147483647.0) {
        for (; j + 1 < n; j += 2) {
            Pair x = *(const Pair *)(cycles + j) * ratio + offset;
            Pair phase = x - __builtin_convertvector(__builtin_convertvector(x, IntPair), Pair);
            FloatPair pos = __builtin_convertvector(phase * VOICE_TABLE_SIZE, FloatPair);
            IntPair i0 = __builtin_convertvector(pos, IntPair);
            Pair base = {table[i0[0]], table[i0[1]]}, rise = {slope[i0[0]], slope[i0[1]]};
            Pair frac = __builtin_convertvector(pos, Pair) - __builtin_convertvector(i0, Pair);
            Pair wave = base + rise * frac;
            FloatPair *l = (FloatPair *)(left + j), *r = (FloatPair *)(right + j);
            *l = __builtin_convertvector(__builtin_convertvector(*l, Pair) + wave * to_left,
                                         FloatPair);
            *r = __builtin_convertvector(__builtin_convertvector(*r, Pair) + wave * to_right,
                                         FloatPair);
        }
    }
    for (; j < n; j++) {
        double x = cycles[j] * ratio + offset;
        double phase = x - (double)(long long)x; /* exactly Python's x % 1.0 for x >= 0 */
        float pos = (float)(phase * VOICE_TABLE_SIZE);
        int i0 = (int)pos; /* pos may round up to TABLE_SIZE: the extra entry covers it */
        double wave = (double)table[i0] + (double)slope[i0] * ((double)pos - i0);
        left[j] = (float)((double)left[j] + wave * to_left);
        right[j] = (float)((double)right[j] + wave * to_right);
    }
}

int tone_frames(double gate, const Voice *voice, int rate) {
    double release = voice->release > 5e-3 ? voice->release : 5e-3;
    return (int)ceil((gate + release) * rate) + 1;
}

int tone(int pitch, double gate, const Voice *voice, int rate, float *left, float *right,
         double *cycles) {
    int n = tone_frames(gate, voice, rate);
    const VoiceCurves *curves = curves_for(voice, rate, n);
    if (!curves) return 1;
    double freq = 440.0 * pow(2.0, (pitch - 69) / 12.0);
    if (voice->vibrato_cents != 0.0) {
        double sum = 0.0;
        for (int j = 0; j < n; j++) {
            sum += freq * curves->vibrato[j]; /* np.cumsum */
            cycles[j] = sum / rate;
        }
    } else {
        for (int j = 0; j < n; j++) cycles[j] = freq * ((double)j / rate);
    }
    double spread = voice->detune_cents[0]; /* max(detune_cents, key=abs): the first largest */
    for (int i = 1; i < voice->copies; i++)
        if (fabs(voice->detune_cents[i]) > fabs(spread)) spread = voice->detune_cents[i];
    spread += voice->vibrato_cents;
    int count = (int)(0.45 * rate / (freq * pow(2.0, fabs(spread) / 1200)));
    const Wavetable *wt = wavetable(voice, count);
    if (!wt) return 1;

    /* Copy by copy over the whole note, as numpy does: each sample's float32 sum of copies
     * is rounded in the same order, and no loop carries a float32 chain. */
    memset(left, 0, sizeof(float) * (size_t)n);
    memset(right, 0, sizeof(float) * (size_t)n);
    int copies = voice->copies;
    for (int i = 0; i < copies; i++) {
        double p = copies == 1 ? 0.5 : (double)i / (copies - 1);
        /* phase offsets i * 0.37 avoid the comb-filter flam of identical starting phases */
        float to_left = (float)cos(p * M_PI / 2), to_right = (float)sin(p * M_PI / 2);
        add_copy(cycles, n, pow(2.0, voice->detune_cents[i] / 1200.0), i * 0.37, wt, to_left,
                 to_right, left, right);
    }

    /* adsr(): 0 -> attack -> decay -> sustain -> release -> 0 */
    double a = voice->attack > 1e-3 ? voice->attack : 1e-3;
    double d = voice->decay > 1e-3 ? voice->decay : 1e-3, s = voice->sustain;
    double r = voice->release > 5e-3 ? voice->release : 5e-3;
    double level_at_gate = gate < a ? gate / a : s + (1.0 - s) * exp(-(gate - a) * (3.0 / d));
    double gain = voice->gain / sqrt((double)copies);
    int released = (int)(gate * rate); /* the first sample with t >= gate */
    while (released > 0 && (double)(released - 1) / rate >= gate) released--;
    while (released < n && (double)released / rate < gate) released++;
    for (int j = 0; j < n - 1; j++) {
        double env;
        if (j < released) {
            env = curves->held[j];
        } else {
            double fall = clip01(1.0 - ((double)j / rate - gate) / r);
            env = level_at_gate * (fall * fall);
        }
        float scale = (float)(env * gain);
        left[j] *= scale;
        right[j] *= scale;
    }
    left[n - 1] *= 0.0f; /* env[-1] = 0: every note ends at zero */
    right[n - 1] *= 0.0f;
    return 0;
}

/* -- noise ----------------------------------------------------------------------------------- */

double noise_standard_normal(Lcg *noise) {
    /* Four uniform draws (multiples of 2^-24: the sum is exact), unit variance. */
    double sum = lcg_random(noise);
    sum += lcg_random(noise);
    sum += lcg_random(noise);
    sum += lcg_random(noise);
    return (sum - 2.0) * sqrt(3.0);
}

/* -- drums (General MIDI percussion key map, channel 10) ------------------------------------ */

typedef enum { KICK, SNARE, HAT, TOM, CRASH, RIDE, TICK } DrumKind;

static DrumKind drum_kind(int pitch) {
    switch (pitch) {
    case 35: case 36: return KICK;
    case 37: case 38: case 39: case 40: return SNARE; /* snares, side stick, clap */
    case 42: case 44: case 46: return HAT;            /* closed, pedal, open */
    case 41: case 43: case 45: case 47: case 48: case 50: return TOM;
    case 49: case 52: case 55: case 57: return CRASH; /* crash, china, splash, crash 2 */
    case 51: case 53: case 59: return RIDE;           /* rides, bell */
    default: return TICK;                             /* everything else: a short tick */
    }
}

/* What every hit of one key shares, memoised over hits (the values numpy recomputes for
 * each): the envelope exp(-t / tau) and the noise-free part (a pitch sweep, a ping, a tom's
 * whole body); a kick's click envelope too. */
typedef struct {
    int rate, n; /* n = 0: not made yet */
    double *env, *body, *click;
} DrumShape;

static DrumShape drum_shapes[128];

/* sin(2 pi cumsum(freq) / rate) for freq = base + depth * exp(-t * speed), times `decay`. */
static void sweep(double *out, const double *decay, int n, int rate, double base, double depth,
                  double speed) {
    double cycles = 0.0;
    for (int j = 0; j < n; j++) {
        cycles += base + depth * exp(-((double)j / rate) * speed);
        out[j] = sin(2 * M_PI * cycles / rate) * decay[j];
    }
}

static const DrumShape *drum_shape(int pitch, int rate) {
    DrumShape *shape = &drum_shapes[pitch & 127];
    if (shape->n && shape->rate == rate) return shape;
    DrumKind kind = drum_kind(pitch);
    double length = 0.15, tau = 0.03;
    switch (kind) {
    case KICK: length = 0.45, tau = 0.12; break;
    case SNARE: length = 0.3, tau = pitch != 37 ? 0.07 : 0.02; break;
    case HAT: length = pitch == 46 ? 0.5 : 0.12, tau = pitch == 46 ? 0.18 : 0.03; break;
    case TOM: length = 0.7, tau = 0.22; break;
    case CRASH: length = pitch != 55 ? 2.6 : 1.0, tau = pitch != 55 ? 0.7 : 0.25; break;
    case RIDE: length = 1.2, tau = 0.35; break;
    case TICK: break;
    }
    int n = (int)(length * rate);
    free(shape->env);
    shape->env = malloc(sizeof(double) * (size_t)n * 3);
    if (!shape->env) return NULL;
    shape->rate = rate;
    shape->n = n;
    shape->body = shape->env + n;
    shape->click = shape->body + n;
    for (int j = 0; j < n; j++) shape->env[j] = exp(-((double)j / rate) / tau);
    if (kind == KICK) {
        sweep(shape->body, shape->env, n, rate, 44.0, 110.0, 28.0);
        for (int j = 0; j < n; j++) shape->click[j] = exp(-((double)j / rate) / 0.004);
    } else if (kind == SNARE) {
        for (int j = 0; j < n; j++) shape->click[j] = exp(-((double)j / rate) / 0.05);
        sweep(shape->body, shape->click, n, rate, 175.0, 60.0, 40.0);
    } else if (kind == TOM) {
        double base = 70.0 * pow(2.0, (pitch - 41) / 9.0);
        sweep(shape->body, shape->env, n, rate, base, base * 0.6, 18.0);
        for (int j = 0; j < n; j++) shape->body[j] *= 0.9;
    } else if (kind == RIDE) {
        for (int j = 0; j < n; j++) {
            double t = (double)j / rate;
            shape->body[j] = sin(2 * M_PI * 3200.0 * t) * exp(-t / 0.15) * 0.08;
        }
    }
    return shape;
}

static void fill_noise(double *x, int n, Lcg *noise) {
    for (int j = 0; j < n; j++) x[j] = noise_standard_normal(noise);
}

/* np.diff(x, prepend=0.0), `times` times, in place. */
static void highpass(double *x, int n, int times) {
    while (times--)
        for (int j = n - 1; j > 0; j--) x[j] -= x[j - 1];
}

/* np.convolve(x, np.ones(width) / width, mode="same") into out, summed in numpy's order. */
static void smooth(const double *x, double *out, int n, int width) {
    double k = 1.0 / width;
    int off = (width - 1) / 2;
    for (int i = 0; i < n; i++) {
        int lo = i + off - (width - 1), hi = i + off;
        double sum = 0.0;
        for (int m = lo < 0 ? 0 : lo; m <= hi && m < n; m++) sum += x[m] * k;
        out[i] = sum;
    }
}

/* np.linspace(start, stop, count)[j] */
static double linspace_at(double start, double stop, int count, int j) {
    return j == count - 1 ? stop : j * ((stop - start) / (count - 1)) + start;
}

/* Force a hit to start and end at zero. */
static void fade(double *x, int n, int rate, double fade_in, double fade_out) {
    int n_in = (int)(fade_in * rate), n_out = (int)(fade_out * rate);
    if (n_in < 2) n_in = 2;
    if (n_out < 2) n_out = 2;
    for (int j = 0; j < n_in; j++) x[j] *= linspace_at(0.0, 1.0, n_in, j);
    for (int j = 0; j < n_out; j++) x[n - n_out + j] *= linspace_at(1.0, 0.0, n_out, j);
}

double *drum(int pitch, Lcg *noise, int rate, int *frames, double *pan) {
    const DrumShape *shape = drum_shape(pitch, rate);
    if (!shape) return NULL;
    int n = shape->n;
    const double *env = shape->env, *body = shape->body;
    double *x = malloc(sizeof(double) * (size_t)n * 2), *filtered = x + n, fade_out = 0.01;
    if (!x) return NULL;
    switch (drum_kind(pitch)) {
    case KICK:
        fill_noise(x, n, noise);
        highpass(x, n, 1);
        for (int j = 0; j < n; j++) x[j] = body[j] + x[j] * shape->click[j] * 0.3;
        *pan = 0.5;
        break;
    case SNARE:
        fill_noise(filtered, n, noise);
        highpass(filtered, n, 1);
        smooth(filtered, x, n, 3);
        for (int j = 0; j < n; j++) x[j] = 0.8 * (x[j] * env[j]) + 0.5 * body[j];
        *pan = 0.45;
        break;
    case HAT:
        fill_noise(x, n, noise);
        highpass(x, n, 2);
        for (int j = 0; j < n; j++) x[j] = x[j] * env[j] * 0.22;
        *pan = 0.65;
        break;
    case TOM:
        memcpy(x, body, sizeof(double) * (size_t)n);
        *pan = 0.25 + (pitch - 41) * 0.055;
        break;
    case CRASH:
        fill_noise(x, n, noise);
        highpass(x, n, 1);
        for (int j = 0; j < n; j++) x[j] = x[j] * env[j] * 0.4;
        fade_out = 0.05;
        *pan = pitch == 49 ? 0.35 : 0.7;
        break;
    case RIDE:
        fill_noise(x, n, noise);
        highpass(x, n, 2);
        for (int j = 0; j < n; j++) x[j] = body[j] + x[j] * env[j] * 0.12;
        fade_out = 0.05;
        *pan = 0.7;
        break;
    case TICK:
        fill_noise(filtered, n, noise);
        highpass(filtered, n, 1);
        smooth(filtered, x, n, 2);
        for (int j = 0; j < n; j++) x[j] = x[j] * env[j] * 0.3;
        *pan = 0.5;
        break;
    }
    fade(x, n, rate, 0.001, fade_out);
    *frames = n;
    return x;
}

void voice_caches_free(void) {
    for (size_t i = 0; i < sizeof voice_curves / sizeof voice_curves[0]; i++) {
        free(voice_curves[i].vibrato);
        free(voice_curves[i].held);
    }
    memset(voice_curves, 0, sizeof voice_curves);
    for (int i = 0; i < CACHED_TABLES; i++) free(table_cache[i]);
    memset(table_cache, 0, sizeof table_cache);
    table_cache_next = 0;
    for (int i = 0; i < 128; i++) free(drum_shapes[i].env);
    memset(drum_shapes, 0, sizeof drum_shapes);
}
