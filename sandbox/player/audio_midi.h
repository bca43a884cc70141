/* MIDI bytes to timed notes (mirrors sandbox/audio/midi.py, the part the synthesiser reads):
 * formats 0-2, every track, running status, the tempo map merged over all tracks, note-ons
 * paired with note-offs first in, first out per channel and pitch. */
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
    int format;
    MidiNote *notes; /* sorted by start_s, ties in pairing order (numpy's stable argsort) */
    int note_count;
    double duration; /* seconds to the last event of any track, or the last note's end */
} MidiSong;

/* Parse `size` bytes into *song; 0 on success, else 1 with a message on stderr. */
int midi_parse(const unsigned char *data, unsigned size, MidiSong *song);
void midi_free(MidiSong *song);
#endif
