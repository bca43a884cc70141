/* Linux platform: EGL for every GL context (on an X11 window, or surfaceless for the test
 * faces), X11 for the window and keys, ALSA for sound. Their functions are found by a hash of
 * their names in the loaded libraries (linux_imports.h, sandbox/release/linux_imports.py). */
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <X11/Xatom.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/keysym.h>
#include <alsa/asoundlib.h>
#include <link.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <time.h>

#include "gl/gl.h"
#include "linux_imports.h"
#include "platform/platform.h"

/* ---- library functions by hash --------------------------------------------------------- */

extern ElfW(Dyn) _DYNAMIC[]; /* our own dynamic section: ld.so puts its r_debug in DT_DEBUG */
void *linux_imports[LINUX_IMPORT_COUNT];

/* The address in `lib`'s dynamic entry `tag`, or NULL. ld.so relocates the entries of the
 * objects it binds symbols to in place; the vDSO's read-only table keeps offsets from its base
 * (below it), and ld.so binds nothing to it (its clock_gettime is libc's business): NULL. */
static const void *dynamic_entry(const struct link_map *lib, ElfW(Sxword) tag) {
    for (const ElfW(Dyn) *d = lib->l_ld; d->d_tag; d++)
        if (d->d_tag == tag) return d->d_un.d_ptr < lib->l_addr ? NULL : (const void *)d->d_un.d_ptr;
    return NULL;
}

/* The first default-version definition whose GNU hash is `hash`, in link-map order (the
 * program, what LD_PRELOAD loaded, then the needed libraries): the definition ld.so itself
 * would bind a call to, found through each library's GNU hash table. */
static void *by_hash(const struct link_map *lib, uint32_t hash) {
    for (; lib; lib = lib->l_next) {
        const uint32_t *table = dynamic_entry(lib, DT_GNU_HASH);
        const ElfW(Sym) *symbols = dynamic_entry(lib, DT_SYMTAB);
        const uint16_t *versions = dynamic_entry(lib, DT_VERSYM);
        if (!table) continue; /* (a GNU hash table comes with its symbols) */
        const uint32_t *buckets = table + 4 + table[2] * (sizeof(ElfW(Addr)) / 4);
        const uint32_t *chain = buckets + table[0] - table[1]; /* indexed by symbol */
        for (uint32_t i = buckets[hash % table[0]]; i; i++) {
            /* 0x8000: a hidden (non-default) version, such as an old ABI's */
            if ((chain[i] | 1) == (hash | 1) && symbols[i].st_shndx &&
                !(versions && versions[i] & 0x8000))
                return (void *)(lib->l_addr + symbols[i].st_value);
            if (chain[i] & 1) break; /* the bucket's last */
        }
    }
    return NULL;
}

/* Fill linux_imports[] before main runs; a function not found ends the intro (status 1),
 * said by system calls of its own: libc's fputs and exit may be what is missing. */
__attribute__((constructor)) static void load_imports(void) {
    static const uint32_t hashes[LINUX_IMPORT_COUNT] = {LINUX_IMPORT_HASHES};
    const ElfW(Dyn) *d = _DYNAMIC;
    while (d->d_tag != DT_DEBUG) d++; /* the linker always writes one into an executable */
    const struct link_map *libs = ((const struct r_debug *)d->d_un.d_ptr)->r_map;
    static const char missing[] = "intro: a function of EGL, X11, ALSA or libc is missing\n";
    for (int i = 0; i < LINUX_IMPORT_COUNT; i++)
        if (!(linux_imports[i] = by_hash(libs, hashes[i]))) {
            __asm__ volatile("syscall" ::"a"(SYS_write), "D"(2), "S"(missing),
                             "d"(sizeof missing - 1) : "rcx", "r11", "memory");
            __asm__ volatile("syscall" ::"a"(SYS_exit_group), "D"(1));
            __builtin_unreachable();
        }
}

static EGLDisplay egl_display = EGL_NO_DISPLAY;
static EGLContext egl_context = EGL_NO_CONTEXT;

static const EGLint CONTEXT_ATTRIBS[] = {
    EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};

/* Bind desktop GL and create a 3.3 core context on the initialised egl_display. */
static int create_context(EGLConfig config) {
    if (!eglBindAPI(EGL_OPENGL_API)) return fputs("intro: EGL has no desktop OpenGL\n", stderr), 1;
    egl_context = eglCreateContext(egl_display, config, EGL_NO_CONTEXT, CONTEXT_ATTRIBS);
    if (egl_context == EGL_NO_CONTEXT)
        return fputs("intro: no OpenGL 3.3 core context (EGL)\n", stderr), 1;
    return 0;
}

int platform_headless_gl(void) {
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (get_platform_display)
        egl_display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (egl_display == EGL_NO_DISPLAY || !eglInitialize(egl_display, NULL, NULL))
        return fputs("intro: cannot open a headless EGL display (Mesa's libegl-mesa0)\n", stderr), 1;
    static const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = NULL;
    EGLint found = 0;
    eglChooseConfig(egl_display, config_attribs, &config, 1, &found);
    if (create_context(found ? config : NULL)) return 1;
    if (!eglMakeCurrent(egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_context))
        return fputs("intro: cannot make the headless context current\n", stderr), 1;
    return gl_load(platform_gl_function);
}

void (*platform_gl_function(const char *name))(void) { return eglGetProcAddress(name); }

int platform_replace_file(const char *from, const char *to) { return rename(from, to); }

double platform_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void platform_sleep(double seconds) {
    struct timespec ts = {(time_t)seconds, (long)((seconds - (double)(time_t)seconds) * 1e9)};
    nanosleep(&ts, NULL);
}

/* ---- threads: POSIX ---------------------------------------------------------------------- */

struct PlatformThread {
    pthread_t thread;
    int (*run)(void *);
    void *arg;
    int result;
};

static void *thread_main(void *self) {
    PlatformThread *t = self;
    t->result = t->run(t->arg);
    return NULL;
}

PlatformThread *platform_thread_start(int (*run)(void *), void *arg) {
    PlatformThread *t = malloc(sizeof *t);
    if (!t) return NULL;
    *t = (PlatformThread){.run = run, .arg = arg};
    if (pthread_create(&t->thread, NULL, thread_main, t)) {
        free(t);
        return NULL;
    }
    return t;
}

int platform_thread_join(PlatformThread *t) {
    pthread_join(t->thread, NULL);
    int result = t->result;
    free(t);
    return result;
}

/* ---- the window: X11 + an EGL window surface ------------------------------------------ */

static Display *x_display;
static Window x_window;
static Atom wm_delete_window;
static EGLSurface egl_surface = EGL_NO_SURFACE;

/* A window-capable config with depth; 4x multisampling as the offscreen target has, when the
 * driver offers it on a window. */
static EGLConfig choose_window_config(void) {
    EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_WINDOW_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                        EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                        EGL_DEPTH_SIZE, 24, EGL_SAMPLE_BUFFERS, 1, EGL_SAMPLES, 4, EGL_NONE};
    EGLConfig config = NULL;
    EGLint found = 0;
    for (int multisampled = 1; multisampled >= 0; multisampled--) {
        attribs[13] = multisampled, attribs[15] = 4 * multisampled;
        if (eglChooseConfig(egl_display, attribs, &config, 1, &found) && found) return config;
    }
    return NULL;
}

/* An invisible pointer over the fullscreen intro. */
static void hide_cursor(void) {
    static const char empty[1];
    XColor black = {0};
    Pixmap bitmap = XCreateBitmapFromData(x_display, x_window, empty, 1, 1);
    Cursor cursor = XCreatePixmapCursor(x_display, bitmap, bitmap, &black, &black, 0, 0);
    XDefineCursor(x_display, x_window, cursor);
    XFreeCursor(x_display, cursor);
    XFreePixmap(x_display, bitmap);
}

int platform_open_window(int *width, int *height) {
    x_display = XOpenDisplay(NULL);
    if (!x_display) return fputs("intro: cannot open the X display (is DISPLAY set?)\n", stderr), 1;
    int screen = DefaultScreen(x_display);
    int fullscreen = *width <= 0 || *height <= 0;
    if (fullscreen) *width = DisplayWidth(x_display, screen), *height = DisplayHeight(x_display, screen);

    egl_display = eglGetDisplay((EGLNativeDisplayType)x_display);
    if (egl_display == EGL_NO_DISPLAY || !eglInitialize(egl_display, NULL, NULL))
        return fputs("intro: EGL does not initialise on this X display\n", stderr), 1;
    EGLConfig config = choose_window_config();
    if (!config) return fputs("intro: no EGL window config with a depth buffer\n", stderr), 1;

    /* The window must have the visual EGL will draw with. */
    XVisualInfo wanted = {0};
    EGLint visual_id = 0;
    eglGetConfigAttrib(egl_display, config, EGL_NATIVE_VISUAL_ID, &visual_id);
    wanted.visualid = (VisualID)visual_id;
    int count = 0;
    XVisualInfo *visual = XGetVisualInfo(x_display, VisualIDMask, &wanted, &count);
    if (!visual) return fputs("intro: no X visual for the EGL config\n", stderr), 1;
    Window root = RootWindow(x_display, screen);
    XSetWindowAttributes attributes = {0};
    attributes.colormap = XCreateColormap(x_display, root, visual->visual, AllocNone);
    attributes.event_mask = KeyPressMask | StructureNotifyMask;
    x_window = XCreateWindow(x_display, root, 0, 0, (unsigned)*width, (unsigned)*height, 0,
                             visual->depth, InputOutput, visual->visual,
                             CWColormap | CWEventMask | CWBorderPixel, &attributes);
    XFree(visual);
    XStoreName(x_display, x_window, "intro");
    wm_delete_window = XInternAtom(x_display, "WM_DELETE_WINDOW", False);
    XSetWMProtocols(x_display, x_window, &wm_delete_window, 1);
    if (fullscreen) {
        /* A window manager makes it fullscreen; without one the screen-sized window at 0,0
         * already covers the screen. */
        Atom state = XInternAtom(x_display, "_NET_WM_STATE", False);
        Atom full = XInternAtom(x_display, "_NET_WM_STATE_FULLSCREEN", False);
        XChangeProperty(x_display, x_window, state, XA_ATOM, 32, PropModeReplace,
                        (unsigned char *)&full, 1);
        hide_cursor();
    }
    XMapRaised(x_display, x_window);
    /* Frames drawn before the server has mapped the window are lost: the loading bar's first
     * one would be, and the next comes only after seconds of baking. */
    XEvent mapped;
    do XWindowEvent(x_display, x_window, StructureNotifyMask, &mapped);
    while (mapped.type != MapNotify);

    egl_surface = eglCreateWindowSurface(egl_display, config, (EGLNativeWindowType)x_window, NULL);
    if (egl_surface == EGL_NO_SURFACE) return fputs("intro: no EGL window surface\n", stderr), 1;
    if (create_context(config)) return 1;
    if (!eglMakeCurrent(egl_display, egl_surface, egl_surface, egl_context))
        return fputs("intro: cannot make the window's context current\n", stderr), 1;
    if (gl_load(platform_gl_function)) return 1;
    eglSwapInterval(egl_display, 1); /* vsync */
    platform_drawable_size(width, height);
    return 0;
}

void platform_drawable_size(int *width, int *height) {
    EGLint w = 0, h = 0;
    eglQuerySurface(egl_display, egl_surface, EGL_WIDTH, &w);
    eglQuerySurface(egl_display, egl_surface, EGL_HEIGHT, &h);
    *width = w, *height = h;
}

int platform_swap(void) {
    eglSwapBuffers(egl_display, egl_surface);
    int running = 1;
    while (XPending(x_display)) {
        XEvent event;
        XNextEvent(x_display, &event);
        if (event.type == KeyPress && XLookupKeysym(&event.xkey, 0) == XK_Escape) running = 0;
        if (event.type == ClientMessage && (Atom)event.xclient.data.l[0] == wm_delete_window)
            running = 0;
        if (event.type == DestroyNotify) running = 0;
    }
    return running;
}

void platform_close_window(void) {
    eglMakeCurrent(egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(egl_display, egl_context);
    eglDestroySurface(egl_display, egl_surface);
    eglTerminate(egl_display);
    XDestroyWindow(x_display, x_window);
    XCloseDisplay(x_display);
}

/* ---- audio: ALSA, written from its own thread ----------------------------------------- */

static snd_pcm_t *alsa;
static pthread_t audio_thread;
static const float *audio_samples;
static int audio_frames, audio_channels, audio_rate;
static atomic_long frames_written;
static atomic_int audio_quit;
static double last_position; /* the clock never runs backwards (device delays jitter) */
/* Once everything is written the device's delay is no clock any more (an ALSA plugin may
 * report the same delay forever after the last sample): the writer notes the position and the
 * monotonic time then, and the intro goes on from there on the monotonic clock. */
static atomic_int all_written;
static double written_at, position_then;

/* Blocking writes of the whole buffer, a period at a time; an underrun (the main thread or the
 * machine stalled) is recovered and the writing goes on. Once all is written the device plays
 * out what it holds and then simply underruns: nothing more to do. */
static void *audio_writer(void *unused) {
    (void)unused;
    snd_pcm_uframes_t buffer_size = 0, period = 0;
    if (snd_pcm_get_params(alsa, &buffer_size, &period) < 0 || period == 0) period = 1024;
    long done = 0;
    while (done < audio_frames && !atomic_load(&audio_quit)) {
        long chunk = audio_frames - done < (long)period ? audio_frames - done : (long)period;
        snd_pcm_sframes_t n = snd_pcm_writei(alsa, audio_samples + done * audio_channels,
                                             (snd_pcm_uframes_t)chunk);
        if (n < 0) {
            if (snd_pcm_recover(alsa, (int)n, 1) < 0) snd_pcm_prepare(alsa);
            continue;
        }
        done += n;
        atomic_store(&frames_written, done);
    }
    snd_pcm_sframes_t delay = 0;
    if (snd_pcm_delay(alsa, &delay) < 0 || delay < 0) delay = 0;
    written_at = platform_seconds();
    position_then = (double)(done - delay) / audio_rate;
    atomic_store(&all_written, 1); /* publishes the two above */
    return NULL;
}

/* ALSA's own messages (a machine without a sound card prints several) are replaced by ours. */
static void alsa_quiet(const char *file, int line, const char *function, int err, const char *fmt,
                       ...) {
    (void)file, (void)line, (void)function, (void)err, (void)fmt;
}

int platform_audio_start(const float *samples, int frames, int channels, int rate) {
    if (frames <= 0) return 1;
    snd_lib_error_set_handler(alsa_quiet);
    int err = snd_pcm_open(&alsa, "default", SND_PCM_STREAM_PLAYBACK, 0);
    if (err >= 0)
        err = snd_pcm_set_params(alsa, SND_PCM_FORMAT_FLOAT, SND_PCM_ACCESS_RW_INTERLEAVED,
                                 (unsigned)channels, (unsigned)rate, 1, 100000);
    if (err < 0) {
        fprintf(stderr, "intro: no sound (ALSA: %s); playing silently\n", snd_strerror(err));
        if (alsa) snd_pcm_close(alsa), alsa = NULL;
        return 1;
    }
    audio_samples = samples, audio_frames = frames, audio_channels = channels, audio_rate = rate;
    atomic_store(&frames_written, 0);
    atomic_store(&audio_quit, 0);
    atomic_store(&all_written, 0);
    last_position = 0.0;
    if (pthread_create(&audio_thread, NULL, audio_writer, NULL)) {
        snd_pcm_close(alsa), alsa = NULL;
        return fputs("intro: no audio thread; playing silently\n", stderr), 1;
    }
    return 0;
}

double platform_audio_position(void) {
    if (!alsa) return -1.0;
    double position;
    if (atomic_load(&all_written)) {
        position = position_then + (platform_seconds() - written_at);
    } else {
        long written = atomic_load(&frames_written);
        snd_pcm_sframes_t delay = 0;
        if (snd_pcm_delay(alsa, &delay) < 0 || delay < 0) delay = 0;
        position = (double)(written - delay) / audio_rate;
    }
    if (position > last_position) last_position = position;
    return last_position;
}

void platform_audio_stop(void) {
    if (!alsa) return;
    atomic_store(&audio_quit, 1); /* the writer stops after its current period */
    pthread_join(audio_thread, NULL);
    snd_pcm_drop(alsa);
    snd_pcm_close(alsa);
    alsa = NULL;
}
