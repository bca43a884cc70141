/* The audio part of the generated data (sandbox/release/data_audio.py): the project's
 * music/theme.mid as it is on disk, read by audio_synth.c. */
#ifndef DATA_AUDIO_H
#define DATA_AUDIO_H

extern const unsigned char intro_midi[]; /* the .mid bytes; intro_midi_size 0: no music */
extern const unsigned intro_midi_size;
#endif
