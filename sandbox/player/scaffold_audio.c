/* SCAFFOLDING (delete when audio_*.c exist): placeholders so the player links meanwhile. */
#include <stdio.h>
#include "audio_synth.h"
#include "audio_wav.h"
int synth_render_intro(Pcm *pcm) { (void)pcm; fputs("intro: synth not built yet\n", stderr); return 1; }
void pcm_free(Pcm *pcm) { (void)pcm; }
int wav_write(const char *path, const Pcm *pcm) { (void)path; (void)pcm; return 1; }
