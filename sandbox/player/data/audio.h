/* The audio part of the generated data (sandbox/release/data_audio.py): the project's music
 * as a note stream (its layout is in data_audio.py's docstring), read by audio_midi.c. */
#ifndef DATA_AUDIO_H
#define DATA_AUDIO_H

extern const unsigned char intro_notes[]; /* intro_notes_size 0: no music */
extern const unsigned intro_notes_size;
#endif
