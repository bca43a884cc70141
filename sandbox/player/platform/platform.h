/* Everything that differs between operating systems, behind one small interface:
 * a GL 3.3 core context (a window, or headless for the test faces), input, a clock and
 * audio output. platform/linux.c implements it with X11 + EGL + ALSA; a Windows build is one
 * more file (platform/win32.c), not a rewrite. */
#ifndef PLATFORM_H
#define PLATFORM_H

/* A headless GL 3.3 core context (EGL, no surface) made current and its functions loaded
 * (gl_load); 0 on success, else a message on stderr. Draw into your own framebuffer object. */
int platform_headless_gl(void);

/* A window (fullscreen at the desktop's resolution when width or height is 0) with a GL 3.3
 * core context made current and its functions loaded (gl_load); 0 on success. Its drawable
 * size goes to *width, *height. */
int platform_open_window(int *width, int *height);
/* Present the frame; returns 0 when the person asked to quit (Esc, window closed). */
int platform_swap(void);
void platform_close_window(void);
/* The window's drawable size now (a window manager may have resized it). */
void platform_drawable_size(int *width, int *height);

/* The GL function `name` (core or extension) of the current context, or NULL: what
 * gl_load() fills gl_functions.h's pointers with. */
void (*platform_gl_function(const char *name))(void);

/* Put the complete file `from` in the place of `to` in one step, replacing any file there
 * (rename; MoveFileEx on Windows, whose rename refuses to replace); 0 on success. */
int platform_replace_file(const char *from, const char *to);

/* Seconds on a monotonic clock. */
double platform_seconds(void);
/* Give the processor up for about `seconds` (the loading bar waits so, not spinning). */
void platform_sleep(double seconds);

/* A thread of the intro's own: the synthesiser runs on one while the main thread bakes the
 * textures. platform_thread_start runs run(arg) on a new thread and returns it, or NULL when
 * no thread could be started; platform_thread_join waits for it to end, frees it and returns
 * run's result. */
typedef struct PlatformThread PlatformThread;
PlatformThread *platform_thread_start(int (*run)(void *), void *arg);
int platform_thread_join(PlatformThread *thread);

/* Start playing interleaved float samples on the default audio device from its own thread;
 * the buffer must stay alive until platform_audio_stop. 0 on success; on failure the intro
 * plays silently (a message says why). */
int platform_audio_start(const float *samples, int frames, int channels, int rate);
/* Seconds of audio the device has played so far: frames written minus the device's delay
 * (the intro's clock while music plays; past the last sample it goes on by the monotonic
 * clock), or a negative number when no audio is playing. */
double platform_audio_position(void);
void platform_audio_stop(void);
#endif
