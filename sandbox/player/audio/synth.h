/* The soundtrack synthesiser (mirrors sandbox/audio/synth.py): the release's song to PCM. */
#ifndef AUDIO_SYNTH_H
#define AUDIO_SYNTH_H

typedef struct {
    float *samples; /* interleaved, frames * channels */
    int frames;
    int channels;
    int rate;
} Pcm;

/* Synthesise the whole soundtrack of the release (data/audio.h's note stream) into *pcm,
 * exactly as `sandbox audio` does; 0 on success. An intro without music gives 0 frames. */
int synth_render_intro(Pcm *pcm);
/* How far the synthesis in progress is, 0 to 1 (safe to read from another thread). */
double synth_progress(void);
void pcm_free(Pcm *pcm);
#endif
