/* The audio part of the generated data (sandbox/release/data_audio.py). */
#ifndef DATA_AUDIO_H
#define DATA_AUDIO_H
#endif
