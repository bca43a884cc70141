/* WAV writer (mirrors sandbox/audio/wav.py). */
#ifndef AUDIO_WAV_H
#define AUDIO_WAV_H
#include <stdio.h>

#include "audio/synth.h"

/* Write `pcm` to `out` as a WAV file in the same sample format as `sandbox audio`; 0 on
 * success (app/outputs.c opens and names the file). */
int wav_write(FILE *out, const Pcm *pcm);
#endif
