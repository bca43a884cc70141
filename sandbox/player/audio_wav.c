/* 16-bit little-endian PCM WAV (mirrors sandbox/audio/wav.py, whose `wave` module writes this
 * same 44-byte header): samples clipped to [-1, 1], scaled by 32767 and rounded half to even. */
#include "audio_wav.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void put_u16(unsigned char *p, unsigned v) {
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
}

static void put_u32(unsigned char *p, unsigned long v) {
    put_u16(p, (unsigned)(v & 0xffff));
    put_u16(p + 2, (unsigned)(v >> 16));
}

static short to_int16(float sample) {
    double v = isnan(sample) ? 0.0 : (double)sample;
    v = v < -1.0 ? -1.0 : v > 1.0 ? 1.0 : v;
    return (short)rint(v * 32767.0); /* rint: numpy's round, half to even */
}

int wav_write(const char *path, const Pcm *pcm) {
    unsigned long data_bytes = (unsigned long)pcm->frames * (unsigned long)pcm->channels * 2;
    unsigned char header[44];
    memcpy(header, "RIFF", 4);
    put_u32(header + 4, 36 + data_bytes);
    memcpy(header + 8, "WAVEfmt ", 8);
    put_u32(header + 16, 16);
    put_u16(header + 20, 1); /* PCM */
    put_u16(header + 22, (unsigned)pcm->channels);
    put_u32(header + 24, (unsigned long)pcm->rate);
    put_u32(header + 28, (unsigned long)pcm->rate * (unsigned long)pcm->channels * 2);
    put_u16(header + 32, (unsigned)pcm->channels * 2);
    put_u16(header + 34, 16);
    memcpy(header + 36, "data", 4);
    put_u32(header + 40, data_bytes);

    FILE *out = fopen(path, "wb");
    int ok = out && fwrite(header, sizeof header, 1, out) == 1;
    long count = (long)pcm->frames * pcm->channels;
    unsigned char chunk[8192];
    for (long i = 0; ok && i < count;) {
        size_t used = 0;
        for (; i < count && used < sizeof chunk; i++, used += 2)
            put_u16(chunk + used, (unsigned)(unsigned short)to_int16(pcm->samples[i]));
        ok = fwrite(chunk, 1, used, out) == used;
    }
    int saved = errno;
    if (out && fclose(out)) ok = 0, saved = errno;
    if (!ok) fprintf(stderr, "%s: cannot write the WAV file: %s\n", path, strerror(saved));
    return !ok;
}
