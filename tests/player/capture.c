/* Preloaded (LD_PRELOAD) into the shipped intro by the tests, which drive that very file from
 * outside instead of through test faces compiled into it (tests/player/capture.py):
 *
 *   INTRO_CAPTURE_TIMES=T1,T2,...  ascending seconds: the intro's clock (the main thread's reads
 *       of CLOCK_MONOTONIC from the intro's own code) reads 0 first (run()'s zero), then T1, T2,
 *       ... one a read; the frame swapped after the read that gave Tk is read back from the back
 *       buffer and written as INTRO_CAPTURE_DIR/frame_k.ppm (k from 0). After the last one the
 *       process ends with status 0.
 *   INTRO_CAPTURE_WAV=F.wav  ALSA is replaced by a recorder: every sample the intro hands to
 *       snd_pcm_writei is kept and, once the intro's writer has handed them all (its closing
 *       snd_pcm_delay, from a thread other than the main one), written as a 16-bit WAV the way
 *       the intro's own `--wav` did (sandbox/player/audio/wav.c). Without it, opening ALSA fails
 *       and the intro plays silently (its clock is then the monotonic one, as above).
 *
 * With the recorder the intro's clock is the device's: the writer has handed everything at
 * once, so the intro reads position_then (0: the recorder's delay is everything it holds) plus
 * the monotonic clock's advance since then (the writer's read of it: 0 too), which is Tk. Until
 * the writer is done the intro asks the delay instead of the clock: those frames are not read.
 */
#define _GNU_SOURCE
#include <EGL/egl.h>
#include <alsa/asoundlib.h>
#include <dlfcn.h>
#include <errno.h>
#include <link.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#define GL_READ_FRAMEBUFFER 0x8CA8
#define GL_PACK_ALIGNMENT 0x0D05
#define GL_RGB 0x1907
#define GL_UNSIGNED_BYTE 0x1401

static double times[4096];
static int time_count, times_given, captured;
static int capture_pending = -1; /* the index of the time handed out since the last swap */
static const char *frame_dir, *wav_path;
static uintptr_t exe_low, exe_high; /* the intro's own code: whose clock reads are faked */

static void die(const char *what) {
    fprintf(stderr, "capture: %s\n", what);
    _exit(99);
}

static int main_program(struct dl_phdr_info *info, size_t size, void *unused) {
    (void)size, (void)unused;
    for (int i = 0; i < info->dlpi_phnum; i++) {
        const ElfW(Phdr) *ph = &info->dlpi_phdr[i];
        if (ph->p_type != PT_LOAD || !(ph->p_flags & PF_X)) continue;
        uintptr_t low = info->dlpi_addr + ph->p_vaddr;
        if (!exe_low || low < exe_low) exe_low = low;
        if (low + ph->p_memsz > exe_high) exe_high = low + ph->p_memsz;
    }
    return 1; /* the first object is the program itself */
}

__attribute__((constructor)) static void capture_init(void) {
    dl_iterate_phdr(main_program, NULL);
    frame_dir = getenv("INTRO_CAPTURE_DIR");
    wav_path = getenv("INTRO_CAPTURE_WAV");
    const char *list = getenv("INTRO_CAPTURE_TIMES");
    for (char *end; list && *list && time_count < (int)(sizeof times / sizeof times[0]);) {
        times[time_count++] = strtod(list, &end);
        if (end == list) die("INTRO_CAPTURE_TIMES: not a list of numbers");
        list = *end == ',' ? end + 1 : end;
    }
    if (time_count && !frame_dir) die("INTRO_CAPTURE_TIMES without INTRO_CAPTURE_DIR");
}

static int is_main_thread(void) { return syscall(SYS_gettid) == getpid(); }

/* ---- the clock --------------------------------------------------------------------------- */

int clock_gettime(clockid_t clock, struct timespec *ts) {
    static int (*real)(clockid_t, struct timespec *);
    if (!real) real = (int (*)(clockid_t, struct timespec *))dlsym(RTLD_NEXT, "clock_gettime");
    uintptr_t caller = (uintptr_t)__builtin_return_address(0);
    if (clock != CLOCK_MONOTONIC || caller < exe_low || caller >= exe_high || !time_count)
        return real(clock, ts);
    double value = 0.0;
    if (is_main_thread() && times_given++ > 0) { /* the first read is run()'s zero */
        int k = times_given - 2;
        if (k >= time_count) die("the intro read its clock again after the last time");
        value = times[k];
        capture_pending = k;
    }
    ts->tv_sec = (time_t)floor(value);
    ts->tv_nsec = (long)((value - floor(value)) * 1e9);
    /* platform_seconds() adds them back as tv_sec + 1e-9 * tv_nsec: hand out a value that
     * sums to the exact double (whole and fractional parts each exact for these times). */
    double back = (double)ts->tv_sec + 1e-9 * (double)ts->tv_nsec;
    for (int step = 0; back != value && step < 4; step++) {
        ts->tv_nsec += back < value ? 1 : -1;
        back = (double)ts->tv_sec + 1e-9 * (double)ts->tv_nsec;
    }
    if (back != value) die("a time that the intro's clock cannot read exactly");
    return 0;
}

/* ---- the frame at the swap ---------------------------------------------------------------
 * What the intro draws to the window (framebuffer 0) goes to a target of ours instead, made as
 * `sandbox still`'s is (sandbox/gl/offscreen.py: multisampled RGBA8 + 24-bit depth, resolved by
 * a blit), so the frame read back is the one `sandbox still` makes, not the window system's
 * own resolve; at each swap it is resolved, read when a frame is due, and shown in the window. */

#define GL_FRAMEBUFFER 0x8D40
#define GL_DRAW_FRAMEBUFFER 0x8CA9
#define GL_RENDERBUFFER 0x8D41
#define GL_COLOR_ATTACHMENT0 0x8CE0
#define GL_DEPTH_ATTACHMENT 0x8D00
#define GL_RGBA8 0x8058
#define GL_DEPTH_COMPONENT24 0x81A6
#define GL_MAX_SAMPLES 0x8D57
#define GL_DRAW_FRAMEBUFFER_BINDING 0x8CA6
#define GL_READ_FRAMEBUFFER_BINDING 0x8CAA
#define GL_COLOR_BUFFER_BIT 0x4000
#define GL_NEAREST 0x2600

typedef void (*Proc)(void);
static Proc (*real_proc)(const char *);
static void (*bind_fb)(unsigned, unsigned);
static unsigned target_msaa, target_plain; /* framebuffers; 0 while there is none */
static int target_w, target_h;

static Proc gl(const char *name) {
    if (!real_proc) real_proc = (Proc (*)(const char *))dlsym(RTLD_NEXT, "eglGetProcAddress");
    Proc f = real_proc(name);
    if (!f) die(name);
    return f;
}

static void bind_framebuffer(unsigned target, unsigned framebuffer) {
    bind_fb(target, framebuffer ? framebuffer : target_msaa);
}

Proc eglGetProcAddress(const char *name) {
    if (!strcmp(name, "glBindFramebuffer") && time_count) {
        bind_fb = (void (*)(unsigned, unsigned))gl(name);
        return (Proc)bind_framebuffer;
    }
    return gl(name);
}

static unsigned renderbuffer(unsigned format, int samples) {
    unsigned rb;
    ((void (*)(int, unsigned *))gl("glGenRenderbuffers"))(1, &rb);
    ((void (*)(unsigned, unsigned))gl("glBindRenderbuffer"))(GL_RENDERBUFFER, rb);
    ((void (*)(unsigned, int, unsigned, int, int))gl("glRenderbufferStorageMultisample"))(
        GL_RENDERBUFFER, samples, format, target_w, target_h);
    return rb;
}

static unsigned framebuffer(unsigned colour, unsigned depth) {
    unsigned fb;
    void (*attach)(unsigned, unsigned, unsigned, unsigned) =
        (void (*)(unsigned, unsigned, unsigned, unsigned))gl("glFramebufferRenderbuffer");
    ((void (*)(int, unsigned *))gl("glGenFramebuffers"))(1, &fb);
    bind_fb(GL_FRAMEBUFFER, fb);
    attach(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    if (depth) attach(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    return fb;
}

EGLBoolean eglMakeCurrent(EGLDisplay display, EGLSurface draw, EGLSurface read, EGLContext context) {
    static EGLBoolean (*real)(EGLDisplay, EGLSurface, EGLSurface, EGLContext);
    if (!real)
        real = (EGLBoolean (*)(EGLDisplay, EGLSurface, EGLSurface, EGLContext))dlsym(
            RTLD_NEXT, "eglMakeCurrent");
    EGLBoolean ok = real(display, draw, read, context);
    if (!ok || !time_count || draw == EGL_NO_SURFACE || target_msaa) return ok;
    if (!bind_fb) bind_fb = (void (*)(unsigned, unsigned))gl("glBindFramebuffer");
    eglQuerySurface(display, draw, EGL_WIDTH, &target_w);
    eglQuerySurface(display, draw, EGL_HEIGHT, &target_h);
    const char *wanted = getenv("INTRO_CAPTURE_SAMPLES");
    int samples = wanted ? atoi(wanted) : 4, most = 0;
    ((void (*)(unsigned, int *))gl("glGetIntegerv"))(GL_MAX_SAMPLES, &most);
    if (samples > most) samples = most;
    unsigned colour = renderbuffer(GL_RGBA8, samples);
    unsigned msaa = framebuffer(colour, renderbuffer(GL_DEPTH_COMPONENT24, samples));
    target_plain = framebuffer(renderbuffer(GL_RGBA8, 0), 0);
    target_msaa = msaa;
    bind_fb(GL_FRAMEBUFFER, target_msaa);
    return ok;
}

static void write_frame(const unsigned char *rgb, int k) {
    char path[4096], temp[4200];
    snprintf(path, sizeof path, "%s/frame_%d.ppm", frame_dir, k);
    snprintf(temp, sizeof temp, "%s.part", path);
    FILE *out = fopen(temp, "wb");
    if (!out) die("cannot write a frame");
    fprintf(out, "P6\n%d %d\n255\n", target_w, target_h);
    for (int row = target_h - 1; row >= 0; --row) /* GL's rows run bottom-up */
        fwrite(rgb + (size_t)row * target_w * 3, 3, (size_t)target_w, out);
    if (fclose(out) || rename(temp, path)) die("cannot write a frame");
}

/* Resolve our target, read it when a frame is due, and show it in the window. */
static void present(EGLDisplay display, EGLSurface surface) {
    EGLint w = 0, h = 0;
    eglQuerySurface(display, surface, EGL_WIDTH, &w);
    eglQuerySurface(display, surface, EGL_HEIGHT, &h);
    if (w != target_w || h != target_h) die("the window changed size");
    int drawing = 0, reading = 0; /* a bake may be under way (its bands show the loading bar) */
    void (*get)(unsigned, int *) = (void (*)(unsigned, int *))gl("glGetIntegerv");
    get(GL_DRAW_FRAMEBUFFER_BINDING, &drawing);
    get(GL_READ_FRAMEBUFFER_BINDING, &reading);
    void (*blit)(int, int, int, int, int, int, int, int, unsigned, unsigned) =
        (void (*)(int, int, int, int, int, int, int, int, unsigned, unsigned))gl(
            "glBlitFramebuffer");
    bind_fb(GL_READ_FRAMEBUFFER, target_msaa);
    bind_fb(GL_DRAW_FRAMEBUFFER, target_plain);
    blit(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    bind_fb(GL_FRAMEBUFFER, target_plain);
    if (capture_pending >= 0) {
        unsigned char *rgb = malloc((size_t)w * h * 3);
        if (!rgb) die("no memory for a frame");
        ((void (*)(unsigned, int))gl("glPixelStorei"))(GL_PACK_ALIGNMENT, 1);
        ((void (*)(int, int, int, int, unsigned, unsigned, void *))gl("glReadPixels"))(
            0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rgb);
        write_frame(rgb, capture_pending);
        free(rgb);
        capture_pending = -1;
        if (++captured == time_count) _exit(0);
    }
    bind_fb(GL_DRAW_FRAMEBUFFER, 0);
    blit(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    bind_fb(GL_DRAW_FRAMEBUFFER, (unsigned)drawing);
    bind_fb(GL_READ_FRAMEBUFFER, (unsigned)reading);
}

EGLBoolean eglSwapBuffers(EGLDisplay display, EGLSurface surface) {
    static EGLBoolean (*real)(EGLDisplay, EGLSurface);
    if (!real) real = (EGLBoolean (*)(EGLDisplay, EGLSurface))dlsym(RTLD_NEXT, "eglSwapBuffers");
    if (target_msaa) present(display, surface);
    return real(display, surface);
}

/* ---- ALSA: a recorder, or no device ------------------------------------------------------ */

static float *recorded;
static long recorded_frames, recorded_capacity;
static unsigned wav_channels, wav_rate;
static int fake_pcm; /* its address is the handle */

int snd_pcm_open(snd_pcm_t **pcm, const char *name, snd_pcm_stream_t stream, int mode) {
    (void)name, (void)stream, (void)mode;
    if (!wav_path) return -ENODEV;
    *pcm = (snd_pcm_t *)&fake_pcm;
    return 0;
}

int snd_pcm_set_params(snd_pcm_t *pcm, snd_pcm_format_t format, snd_pcm_access_t access,
                       unsigned channels, unsigned rate, int resample, unsigned latency) {
    (void)pcm, (void)resample, (void)latency;
    if (format != SND_PCM_FORMAT_FLOAT || access != SND_PCM_ACCESS_RW_INTERLEAVED)
        die("the intro asked ALSA for samples other than interleaved floats");
    wav_channels = channels, wav_rate = rate;
    return 0;
}

int snd_pcm_get_params(snd_pcm_t *pcm, snd_pcm_uframes_t *buffer, snd_pcm_uframes_t *period) {
    (void)pcm;
    *buffer = 4096, *period = 1024;
    return 0;
}

snd_pcm_sframes_t snd_pcm_writei(snd_pcm_t *pcm, const void *buffer, snd_pcm_uframes_t frames) {
    (void)pcm;
    long need = (recorded_frames + (long)frames) * wav_channels;
    if (need > recorded_capacity) {
        recorded_capacity = need * 2;
        recorded = realloc(recorded, (size_t)recorded_capacity * sizeof *recorded);
        if (!recorded) die("no memory for the samples");
    }
    memcpy(recorded + recorded_frames * wav_channels, buffer, frames * wav_channels * sizeof(float));
    recorded_frames += (long)frames;
    return (snd_pcm_sframes_t)frames;
}

static short to_int16(float sample) { /* as sandbox/player/audio/wav.c (numpy's round) */
    double v = isnan(sample) ? 0.0 : (double)sample;
    v = v < -1.0 ? -1.0 : v > 1.0 ? 1.0 : v;
    return (short)rint(v * 32767.0);
}

static void write_wav(void) {
    uint32_t data = (uint32_t)(recorded_frames * wav_channels * 2);
    uint32_t header[11] = {0x46464952 /* RIFF */, 36 + data, 0x45564157 /* WAVE */,
                           0x20746d66 /* fmt */, 16, 1 | wav_channels << 16, wav_rate,
                           wav_rate * wav_channels * 2, (wav_channels * 2) | 16 << 16,
                           0x61746164 /* data */, data};
    char temp[4200];
    snprintf(temp, sizeof temp, "%s.part", wav_path);
    FILE *out = fopen(temp, "wb");
    if (!out) die("cannot write the WAV file");
    fwrite(header, sizeof header, 1, out);
    for (long i = 0; i < recorded_frames * (long)wav_channels; i++) {
        short s = to_int16(recorded[i]);
        fwrite(&s, 2, 1, out);
    }
    if (fclose(out) || rename(temp, wav_path)) die("cannot write the WAV file");
}

int snd_pcm_delay(snd_pcm_t *pcm, snd_pcm_sframes_t *delay) {
    (void)pcm;
    *delay = recorded_frames; /* nothing played yet: the clock stays at 0 until all is handed */
    if (!is_main_thread()) { /* the writer's closing call: it has handed everything */
        write_wav();
        if (!time_count) _exit(0);
    }
    return 0;
}

int snd_pcm_recover(snd_pcm_t *pcm, int err, int silent) { return (void)pcm, (void)silent, err; }
int snd_pcm_prepare(snd_pcm_t *pcm) { return (void)pcm, 0; }
int snd_pcm_drop(snd_pcm_t *pcm) { return (void)pcm, 0; }
int snd_pcm_close(snd_pcm_t *pcm) { return (void)pcm, 0; }
