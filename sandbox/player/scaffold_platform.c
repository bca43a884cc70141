/* SCAFFOLDING (delete when play.c and the window/audio half of platform_linux.c exist). */
#include <stdio.h>
#include "platform.h"
int play(int width, int height);
int play(int width, int height) { (void)width; (void)height; fputs("intro: player window not built yet\n", stderr); return 1; }
int platform_open_window(int *width, int *height) { (void)width; (void)height; return 1; }
int platform_swap(void) { return 0; }
void platform_close_window(void) {}
int platform_audio_start(const float *samples, int frames, int channels, int rate) { (void)samples; (void)frames; (void)channels; (void)rate; return 1; }
double platform_audio_position(void) { return -1.0; }
void platform_audio_stop(void) {}
