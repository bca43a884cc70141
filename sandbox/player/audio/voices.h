/* The synthesiser's instruments (mirrors sandbox/audio/voices.py): General MIDI programs to
 * voice families, wavetable tones with ADSR envelopes and unison detune, drums, noise. Every
 * note starts and ends at zero, so notes sum into the mix without clicks. */
#ifndef AUDIO_VOICES_H
#define AUDIO_VOICES_H
#include "procgen/lcg.h"

#define VOICE_TABLE_SIZE 2048

/* Two doubles in one SSE register (GCC vector extension): the size build (-Os) does not
 * vectorise loops itself. Each lane rounds exactly as the scalar operation would. */
typedef double Pair __attribute__((vector_size(16), may_alias));
#define VOICE_MAX_HARMONICS 24
#define VOICE_MAX_COPIES 4

typedef struct {
    const char *name;
    int harmonic_count;
    double saw_tilt; /* > 0: harmonic k has amplitude 1 / k^tilt (voices.py's _saw) */
    double harmonics[VOICE_MAX_HARMONICS]; /* explicit amplitudes when saw_tilt is 0 */
    double attack, decay, sustain, release; /* seconds; sustain is a level */
    int copies;                             /* unison copies, spread across the stereo field */
    double detune_cents[VOICE_MAX_COPIES];
    double vibrato_hz, vibrato_cents, vibrato_delay, gain;
} Voice;

/* The voice a General MIDI program (0-127) plays with. */
const Voice *voice_for_program(int program);

/* Samples of a note held `gate` seconds: the envelope's length, release included. */
int tone_frames(double gate, const Voice *voice, int rate);
/* One harmonic note into left/right (tone_frames samples each, float32 as numpy's), with
 * `cycles` (as long) as scratch; 0 on success. */
int tone(int pitch, double gate, const Voice *voice, int rate, float *left, float *right,
         double *cycles);

/* Release what tone() and drum() keep between notes (wavetables, curves, drum shapes). */
void voice_caches_free(void);

/* voices.LcgNoise: the next near-Gaussian value of a stream seeded with lcg_init. */
double noise_standard_normal(Lcg *noise);

/* One percussion hit for a General MIDI drum key: malloc'd mono samples (*frames of them) and
 * its pan (0..1); NULL when out of memory. */
double *drum(int pitch, Lcg *noise, int rate, int *frames, double *pan);
#endif
