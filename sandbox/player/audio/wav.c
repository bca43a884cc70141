/* 16-bit little-endian PCM WAV (mirrors sandbox/audio/wav.py, whose `wave` module writes this
 * same 44-byte header): samples clipped to [-1, 1], scaled by 32767 and rounded half to even. */
#include "audio/wav.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>


/* The header as `wave` writes it; the player runs on x86-64 only, whose integers are stored
 * little-endian as WAV's are, so the fields are written as they lie in memory. */
typedef struct {
    char riff[4];
    uint32_t riff_size;
    char wave_fmt[8];
    uint32_t fmt_size;
    uint16_t format, channels;
    uint32_t rate, byte_rate;
    uint16_t block_align, bits;
    char data[4];
    uint32_t data_size;
} WavHeader;
_Static_assert(sizeof(WavHeader) == 44, "the WAV header has no padding");

static short to_int16(float sample) {
    double v = isnan(sample) ? 0.0 : (double)sample;
    v = v < -1.0 ? -1.0 : v > 1.0 ? 1.0 : v;
    return (short)rint(v * 32767.0); /* rint: numpy's round, half to even */
}

int wav_write(FILE *out, const Pcm *pcm) {
    unsigned long data_bytes = (unsigned long)pcm->frames * (unsigned long)pcm->channels * 2;
    uint32_t channels = (uint32_t)pcm->channels, rate = (uint32_t)pcm->rate;
    WavHeader header = {"RIFF", (uint32_t)(36 + data_bytes), "WAVEfmt ", 16, 1 /* PCM */,
                        (uint16_t)channels, rate, rate * channels * 2, (uint16_t)(channels * 2),
                        16, "data", (uint32_t)data_bytes};
    int ok = fwrite(&header, sizeof header, 1, out) == 1;
    long count = (long)pcm->frames * pcm->channels;
    short chunk[4096];
    for (long i = 0; ok && i < count;) {
        size_t used = 0;
        for (; i < count && used < sizeof chunk / sizeof chunk[0]; i++)
            chunk[used++] = to_int16(pcm->samples[i]);
        ok = fwrite(chunk, sizeof chunk[0], used, out) == used;
    }
    return !ok;
}
