/* WAV writer (mirrors sandbox/audio/wav.py). */
#ifndef AUDIO_WAV_H
#define AUDIO_WAV_H
#include "audio/synth.h"

/* Write `pcm` as a WAV file in the same sample format as `sandbox audio`; 0 on success. */
int wav_write(const char *path, const Pcm *pcm);
#endif
