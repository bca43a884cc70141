/* The song the synthesiser plays (mirrors sandbox/audio/midi.py's Song): its notes in play
 * order with their times in seconds, read from the note stream that sandbox/release/
 * data_audio.py makes of the project's MIDI file (the tempo map and each note in ticks; the
 * seconds worked out here as TempoMap.ticks_to_seconds does). */
#ifndef AUDIO_MIDI_H
#define AUDIO_MIDI_H

#define MIDI_DRUM_CHANNEL 9 /* "channel 10" as musicians count */

typedef struct {
    double start_s, end_s;
    unsigned char channel, program, pitch, velocity;
    unsigned char volume; /* controller 7 at the note-on, 100 by default */
    unsigned char pan;    /* controller 10 at the note-on, 64 (centre) by default */
} MidiNote;

typedef struct {
    MidiNote *notes; /* sorted by start_s, ties in pairing order (numpy's stable argsort) */
    int note_count;
    double duration; /* seconds to the last event of any track, or the last note's end */
} MidiSong;

/* The release's song (data/audio.h's stream, which has some: intro_notes_size > 0) into
 * *song; 0 on success, else 1 with a message on stderr (out of memory). */
int midi_song(MidiSong *song);
void midi_free(MidiSong *song);
#endif
