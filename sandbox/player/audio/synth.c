/* The soundtrack synthesiser (mirrors sandbox/audio/synth.py): every note rendered by
 * audio/voices.c and added into a float64 mix, a convolution reverb with seeded noise responses,
 * a soft limiter, float32 out. The same song gives the same samples as `sandbox audio`. */
#include "audio/synth.h"

#include <limits.h>
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "audio/midi.h"
#include "audio/voices.h"
#include "data/audio.h"

typedef struct {
    int rate, seed;
    double reverb;   /* wet level of the reverb send */
    double reverb_s; /* RT60-like length of the reverb tail */
    double tail_s;   /* rendered after the song's last event so releases and the reverb ring out */
} SynthSettings;

static const SynthSettings DEFAULT_SETTINGS = {44100, 1996, 0.22, 2.4, 1.5};
#define MASTER_GAIN 0.32
#define LIMIT_KNEE 0.7
#define REVERB_STREAM 0x5EB

static int out_of_memory(void) {
    fputs("intro: out of memory for the soundtrack\n", stderr);
    return 1;
}

/* How far synth_render_intro is, in 1/1000 (read from another thread: the loading bar). The
 * notes take about NOTES_SHARE of the time, the reverb the rest. */
#define NOTES_SHARE 700
static atomic_int progress;

double synth_progress(void) { return atomic_load(&progress) / 1000.0; }

/* synth.noise_seed: a drum hit's stream is its note index, the reverb's REVERB_STREAM. */
static long long noise_seed(int seed, int stream) { return ((long long)seed << 16) + stream; }

/* The song's length in frames; -1 (said why) when it does not fit an int of samples, which
 * `sandbox check` refuses long before (MAX_SONG_SECONDS): no float-to-int overflow here. */
static int render_length(const MidiSong *song, const SynthSettings *settings) {
    double frames = ceil((song->duration + settings->tail_s) * settings->rate);
    if (!(frames >= 0.0 && frames < INT_MAX / 2)) {
        fprintf(stderr, "intro: the song lasts %.0f s, too long to synthesise\n", song->duration);
        return -1;
    }
    return (int)frames;
}

/* -- reverb ---------------------------------------------------------------------------------- */

/* Split-complex buffers of n points for the FFT. */
typedef struct {
    double *re, *im;
} Spectrum;

/* Twiddles e^(-2 pi i k / 2h) of the stage with half-length h at [h, 2h), so each stage reads
 * its own contiguously; the smaller stages take every other value of the next larger one. */
static void twiddles(Spectrum tw, int n) {
    for (int k = 0; k < n / 2; k++) {
        tw.re[n / 2 + k] = cos(2 * M_PI * k / n);
        tw.im[n / 2 + k] = -sin(2 * M_PI * k / n);
    }
    for (int h = n / 4; h >= 1; h >>= 1) {
        for (int k = 0; k < h; k++) {
            tw.re[h + k] = tw.re[2 * h + 2 * k];
            tw.im[h + k] = tw.im[2 * h + 2 * k];
        }
    }
}

/* Forward FFT, decimation in frequency: natural order in, bit-reversed order out. */
static void fft_forward(Spectrum x, int n, Spectrum tw) {
    for (int h = n / 2; h >= 2; h >>= 1) {
        const Pair *wr = (const Pair *)(tw.re + h), *wi = (const Pair *)(tw.im + h);
        for (int i = 0; i < n; i += 2 * h) {
            Pair *ar = (Pair *)(x.re + i), *ai = (Pair *)(x.im + i), *br = ar + h / 2,
                 *bi = ai + h / 2;
            for (int k = 0; k < h / 2; k++) {
                Pair dr = ar[k] - br[k], di = ai[k] - bi[k];
                ar[k] += br[k];
                ai[k] += bi[k];
                br[k] = dr * wr[k] - di * wi[k];
                bi[k] = dr * wi[k] + di * wr[k];
            }
        }
    }
    for (int i = 0; i < n; i += 2) { /* the last stage's twiddle is 1 */
        double dr = x.re[i] - x.re[i + 1], di = x.im[i] - x.im[i + 1];
        x.re[i] += x.re[i + 1];
        x.im[i] += x.im[i + 1];
        x.re[i + 1] = dr;
        x.im[i + 1] = di;
    }
}

/* Inverse FFT (unscaled), decimation in time: bit-reversed order in, natural order out. Pointwise
 * products of two forward transforms need no reordering in between. */
static void fft_inverse(Spectrum x, int n, Spectrum tw) {
    for (int i = 0; i < n; i += 2) { /* the first stage's twiddle is 1 */
        double vr = x.re[i + 1], vi = x.im[i + 1];
        x.re[i + 1] = x.re[i] - vr;
        x.im[i + 1] = x.im[i] - vi;
        x.re[i] += vr;
        x.im[i] += vi;
    }
    for (int h = 2; h < n; h <<= 1) {
        const Pair *wr = (const Pair *)(tw.re + h), *wi = (const Pair *)(tw.im + h);
        for (int i = 0; i < n; i += 2 * h) {
            Pair *ar = (Pair *)(x.re + i), *ai = (Pair *)(x.im + i), *br = ar + h / 2,
                 *bi = ai + h / 2;
            for (int k = 0; k < h / 2; k++) { /* conjugate twiddles */
                Pair vr = br[k] * wr[k] + bi[k] * wi[k], vi = bi[k] * wr[k] - br[k] * wi[k];
                br[k] = ar[k] - vr;
                bi[k] = ai[k] - vi;
                ar[k] += vr;
                ai[k] += vi;
            }
        }
    }
}

/* The two decorrelated, decaying noise responses (left, right), each `length` long. */
static int impulse_responses(const SynthSettings *settings, int length, double *ir) {
    int rate = settings->rate, predelay = (int)(0.025 * rate);
    double *raw = malloc(sizeof(double) * (size_t)length * 2);
    if (!raw) return out_of_memory();
    Lcg noise;
    lcg_init(&noise, noise_seed(settings->seed, REVERB_STREAM));
    for (int c = 0; c < 2; c++) {
        for (int j = 0; j < length; j++) {
            double t = (double)j / rate;
            double decay = exp(-t * (6.91 / settings->reverb_s)); /* -60 dB at reverb_s */
            raw[c * length + j] = noise_standard_normal(&noise) * decay;
        }
    }
    for (int c = 0; c < 2; c++) {
        const double *in = raw + c * length;
        double *out = ir + c * length, energy = 0.0;
        /* Darken the tail: np.convolve(ch, np.ones(6) / 6, mode="same") removes the fizz. */
        for (int i = 0; i < length; i++) {
            double sum = 0.0;
            for (int m = i - 3 < 0 ? 0 : i - 3; m <= i + 2 && m < length; m++)
                sum += in[m] * (1.0 / 6);
            out[i] = i < predelay ? 0.0 : sum;
        }
        for (int i = 0; i < length; i++) energy += out[i] * out[i];
        double norm = sqrt(energy);
        for (int i = 0; i < length; i++) out[i] /= norm;
    }
    free(raw);
    return 0;
}

/* mix += reverb * (mean(mix, channels) convolved with the responses), from the first sounding
 * frame on (synth.py zeroes the FFT's round-off before it): synth.py's SongRenderer, overlap-add
 * of blocks at the same places (block k at k * block, n the smallest power of two of two
 * responses), from the pair of blocks that holds the first sound. The send is real, so two
 * blocks travel as one complex signal (block a + i block b): against a real response's spectrum
 * the product's inverse holds a's wet signal in its real part and b's in its imaginary part. */
static int add_reverb(double *mix, int frames, int first, const SynthSettings *settings) {
    int length = (int)(settings->reverb_s * settings->rate);
    if (length <= 0 || first >= frames) return 0;
    int n = 1;
    while (n < 2 * length) n <<= 1;
    int block = n - length + 1, span = n + block; /* a pair of blocks rings over `span` */
    double *memory = calloc((size_t)n * 10 + (size_t)span * 2, sizeof(double));
    if (!memory) return out_of_memory();
    Spectrum tw = {memory, memory + n}, left = {memory + 2 * n, memory + 3 * n};
    Spectrum right = {memory + 4 * n, memory + 5 * n}, send = {memory + 6 * n, memory + 7 * n};
    Spectrum wet = {memory + 8 * n, memory + 9 * n};
    double *pending_left = memory + 10 * n, *pending_right = pending_left + span;
    twiddles(tw, n);
    int failed = impulse_responses(settings, length, wet.re); /* wet is free until the loop */
    if (!failed) {
        for (int j = 0; j < length; j++) left.re[j] = wet.re[j], right.re[j] = wet.re[length + j];
        fft_forward(left, n, tw);
        fft_forward(right, n, tw);
        for (int j = 0; j < n; j++) { /* 1/n (a power of two: exact) scales the inverse */
            left.re[j] /= n, left.im[j] /= n, right.re[j] /= n, right.im[j] /= n;
        }
    }
    for (int start = first - first % (2 * block); !failed && start < frames; start += 2 * block) {
        int done = start > first ? start - first : 0;
        atomic_store(&progress,
                     NOTES_SHARE + (int)((1000LL - NOTES_SHARE) * done / (frames - first)));
        for (int j = 0; j < n; j++) {
            int a = start + j, b = start + block + j;
            send.re[j] = j < block && a < frames ? (mix[2 * a] + mix[2 * a + 1]) / 2 : 0.0;
            send.im[j] = j < block && b < frames ? (mix[2 * b] + mix[2 * b + 1]) / 2 : 0.0;
        }
        fft_forward(send, n, tw);
        for (int j = 0; j < n; j++) {
            double sr = send.re[j], si = send.im[j];
            wet.re[j] = sr * left.re[j] - si * left.im[j];
            wet.im[j] = sr * left.im[j] + si * left.re[j];
            send.re[j] = sr * right.re[j] - si * right.im[j];
            send.im[j] = sr * right.im[j] + si * right.re[j];
        }
        fft_inverse(wet, n, tw);
        fft_inverse(send, n, tw);
        for (int j = 0; j < n; j++) {
            pending_left[j] += wet.re[j];
            pending_left[block + j] += wet.im[j];
            pending_right[j] += send.re[j];
            pending_right[block + j] += send.im[j];
        }
        for (int j = start < first ? first - start : 0; j < 2 * block && start + j < frames;
             j++) { /* these are complete */
            mix[2 * (start + j)] += settings->reverb * pending_left[j];
            mix[2 * (start + j) + 1] += settings->reverb * pending_right[j];
        }
        int kept = span - 2 * block;
        memmove(pending_left, pending_left + 2 * block, sizeof(double) * (size_t)kept);
        memmove(pending_right, pending_right + 2 * block, sizeof(double) * (size_t)kept);
        memset(pending_left + kept, 0, sizeof(double) * (size_t)(2 * block));
        memset(pending_right + kept, 0, sizeof(double) * (size_t)(2 * block));
    }
    free(memory);
    return failed;
}

/* -- mixing ---------------------------------------------------------------------------------- */

/* Linear below LIMIT_KNEE, tanh-shaped above it, within [-1, 1]; NaN becomes silence. */
static double soft_limit(double x) {
    if (isnan(x)) return 0.0;
    if (isinf(x)) x = x > 0 ? 1.0 : -1.0;
    double mag = fabs(x);
    if (!(mag > LIMIT_KNEE)) return x;
    double shaped = LIMIT_KNEE + (1.0 - LIMIT_KNEE) * tanh((mag - LIMIT_KNEE) / (1.0 - LIMIT_KNEE));
    return x > 0 ? shaped : -shaped;
}

static int add_drum(double *mix, int frames, int start, const MidiNote *note, double level,
                    int index, const SynthSettings *settings) {
    Lcg noise;
    lcg_init(&noise, noise_seed(settings->seed, index));
    int n;
    double pan = 0.5; /* drum() sets it; an initial value keeps LTO's flow analysis quiet */
    double *hit = drum(note->pitch, &noise, settings->rate, &n, &pan);
    if (!hit) return out_of_memory();
    pan = 0.5 * pan + 0.5 * (note->pan / 127.0);
    Pair gains = {cos(pan * M_PI / 2), sin(pan * M_PI / 2)}, *out = (Pair *)mix + start;
    for (int j = 0; j < n && j < frames - start; j++)
        out[j] += level * ((Pair){hit[j], hit[j]} * gains);
    free(hit);
    return 0;
}

/* Scratch rows for one tone, grown to the longest note. */
typedef struct {
    float *left, *right;
    double *cycles;
    int capacity;
} ToneBuffer;

static int add_tone(double *mix, int frames, int start, const MidiNote *note, double level,
                    ToneBuffer *buffer, const SynthSettings *settings) {
    const Voice *voice = voice_for_program(note->program);
    double gate = note->end_s - note->start_s;
    if (!(gate >= 0.02)) gate = 0.02;
    int n = tone_frames(gate, voice, settings->rate);
    if (n > buffer->capacity) {
        float *left = realloc(buffer->left, sizeof(float) * (size_t)n);
        if (left) buffer->left = left;
        float *right = realloc(buffer->right, sizeof(float) * (size_t)n);
        if (right) buffer->right = right;
        double *cycles = realloc(buffer->cycles, sizeof(double) * (size_t)n);
        if (cycles) buffer->cycles = cycles;
        if (!left || !right || !cycles) return out_of_memory();
        buffer->capacity = n;
    }
    if (tone(note->pitch, gate, voice, settings->rate, buffer->left, buffer->right,
             buffer->cycles))
        return out_of_memory();
    /* Equal-power pan scaled so the centre keeps unity gain on each side. */
    double pan = note->pan / 127.0, root2 = sqrt(2.0);
    Pair gains = {cos(pan * M_PI / 2), sin(pan * M_PI / 2)}, *out = (Pair *)mix + start;
    const float *left = buffer->left, *right = buffer->right;
    for (int j = 0; j < n && j < frames - start; j++)
        out[j] += level * ((Pair){left[j], right[j]} * gains * root2);
    return 0;
}

static int render_song(const MidiSong *song, const SynthSettings *settings, Pcm *pcm) {
    int rate = settings->rate, frames = render_length(song, settings);
    if (frames < 0) return 1;
    double *mix = calloc((size_t)frames * 2, sizeof(double));
    if (!mix) return out_of_memory();
    ToneBuffer buffer = {NULL, NULL, NULL, 0};
    int failed = 0;
    for (int index = 0; !failed && index < song->note_count; index++) {
        atomic_store(&progress, (int)((long long)NOTES_SHARE * index / song->note_count));
        const MidiNote *note = &song->notes[index];
        int start = (int)(note->start_s * rate + 0.5);
        if (start >= frames) continue;
        double level = pow(note->velocity / 127.0, 1.5) * (note->volume / 127.0);
        failed = note->channel == MIDI_DRUM_CHANNEL
                     ? add_drum(mix, frames, start, note, level, index, settings)
                     : add_tone(mix, frames, start, note, level, &buffer, settings);
    }
    free(buffer.left);
    free(buffer.right);
    free(buffer.cycles);
    voice_caches_free();
    if (!failed && settings->reverb > 0 && frames) {
        int first = 0;
        while (first < frames && mix[2 * first] == 0.0 && mix[2 * first + 1] == 0.0) first++;
        failed = add_reverb(mix, frames, first, settings);
    }
    if (!failed) {
        pcm->samples = malloc(sizeof(float) * (size_t)frames * 2);
        if (!pcm->samples) failed = out_of_memory();
    }
    if (!failed) {
        for (long i = 0; i < 2L * frames; i++)
            pcm->samples[i] = (float)soft_limit(mix[i] * MASTER_GAIN);
        pcm->frames = frames;
    }
    free(mix);
    return failed;
}

int synth_render_intro(Pcm *pcm) {
    memset(pcm, 0, sizeof *pcm);
    pcm->channels = 2;
    pcm->rate = DEFAULT_SETTINGS.rate;
    atomic_store(&progress, 0);
    int failed = 0;
    if (intro_notes_size) { /* no music: no frames, as the sandbox plays silence */
        MidiSong song;
        failed = midi_song(&song) || render_song(&song, &DEFAULT_SETTINGS, pcm);
        midi_free(&song);
    }
    atomic_store(&progress, 1000);
    return failed;
}

void pcm_free(Pcm *pcm) {
    free(pcm->samples);
    pcm->samples = NULL;
    pcm->frames = 0;
}
