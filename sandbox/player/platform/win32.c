/* Windows platform: a Win32 window (or a hidden one for the test faces) with an OpenGL 3.3
 * core context from WGL, the GL entry points loaded by name, and waveOut for sound, written
 * from its own thread. It links only to system DLLs every Windows 10+ has: kernel32, user32,
 * gdi32, opengl32, winmm and msvcrt (the C runtime; no MinGW start-up code, see intro_start).
 *
 * GL: opengl32.dll exports only OpenGL 1.1, so every entry point the player calls is a pointer
 * of gl_functions.h that gl_load() fills through platform_gl_function once a context is
 * current. */
#define WIN32_LEAN_AND_MEAN
#include <windows.h>
#include <mmsystem.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl/gl.h"
#include "platform/platform.h"

/* ---- start-up: msvcrt parses the command line, then the player's own main ---------------- */

typedef struct {
    int new_mode;
} StartupInfo;
int __cdecl __getmainargs(int *argc, char ***argv, char ***env, int glob, StartupInfo *info);
int main(int argc, char **argv);

/* gcc calls __main at the top of main() to run C++ constructors (MinGW's start-up code has
 * it); C has none. */
void __main(void) {}

/* The executable's entry point (the build links with -nostartfiles -e intro_start): MinGW's
 * own start-up code is not needed, and it brings TLS callbacks that an image unpacked in
 * memory by the stub would have to run. exit() flushes stdio. */
void intro_start(void) {
    int argc = 0;
    char **argv = NULL, **env = NULL;
    StartupInfo info = {0};
    __getmainargs(&argc, &argv, &env, 0, &info);
    exit(main(argc, argv));
}

/* ---- GL: WGL contexts and the entry points ---------------------------------------------- */

#define WGL_CONTEXT_MAJOR_VERSION_ARB 0x2091
#define WGL_CONTEXT_MINOR_VERSION_ARB 0x2092
#define WGL_CONTEXT_PROFILE_MASK_ARB 0x9126
#define WGL_CONTEXT_CORE_PROFILE_BIT_ARB 0x0001
#define WGL_DRAW_TO_WINDOW_ARB 0x2001
#define WGL_SUPPORT_OPENGL_ARB 0x2010
#define WGL_DOUBLE_BUFFER_ARB 0x2011
#define WGL_PIXEL_TYPE_ARB 0x2013
#define WGL_TYPE_RGBA_ARB 0x202B
#define WGL_COLOR_BITS_ARB 0x2014
#define WGL_DEPTH_BITS_ARB 0x2022
#define WGL_SAMPLE_BUFFERS_ARB 0x2041
#define WGL_SAMPLES_ARB 0x2042

typedef HGLRC(WINAPI *CreateContextAttribs)(HDC, HGLRC, const int *);
typedef BOOL(WINAPI *ChoosePixelFormatArb)(HDC, const int *, const FLOAT *, UINT, int *, UINT *);
typedef BOOL(WINAPI *SwapInterval)(int);

static HWND window;
static HDC device;
static HGLRC context;
static volatile LONG quit_requested;

static LRESULT CALLBACK window_events(HWND hwnd, UINT message, WPARAM wparam, LPARAM lparam) {
    if ((message == WM_KEYDOWN && wparam == VK_ESCAPE) || message == WM_CLOSE) {
        quit_requested = 1;
        return 0;
    }
    int fullscreen = GetWindowLongPtrA(hwnd, GWL_STYLE) & WS_POPUP;
    if (message == WM_SETCURSOR && LOWORD(lparam) == HTCLIENT && fullscreen) {
        SetCursor(NULL); /* no pointer over the fullscreen intro */
        return TRUE;
    }
    return DefWindowProcA(hwnd, message, wparam, lparam);
}

static HWND create_window(DWORD style, int width, int height) {
    static ATOM class_atom;
    HINSTANCE instance = GetModuleHandleA(NULL);
    if (!class_atom) {
        WNDCLASSA wc = {0};
        wc.style = CS_OWNDC;
        wc.lpfnWndProc = window_events;
        wc.hInstance = instance;
        wc.hCursor = LoadCursorA(NULL, (LPCSTR)IDC_ARROW);
        wc.lpszClassName = "intro";
        class_atom = RegisterClassA(&wc);
    }
    return CreateWindowExA(0, "intro", "intro", style, 0, 0, width, height, NULL, NULL, instance,
                           NULL);
}

/* The classic pixel format (no multisampling): enough for the hidden window of the test
 * faces, which draw into their own framebuffer object. */
static int set_basic_pixel_format(HDC dc) {
    PIXELFORMATDESCRIPTOR pfd = {0};
    pfd.nSize = sizeof pfd;
    pfd.nVersion = 1;
    pfd.dwFlags = PFD_DRAW_TO_WINDOW | PFD_SUPPORT_OPENGL | PFD_DOUBLEBUFFER;
    pfd.iPixelType = PFD_TYPE_RGBA;
    pfd.cColorBits = 32;
    pfd.cDepthBits = 24;
    pfd.iLayerType = PFD_MAIN_PLANE;
    int format = ChoosePixelFormat(dc, &pfd);
    return format && SetPixelFormat(dc, format, &pfd);
}

/* A GL entry point from the driver (GL 1.2 and later) or from opengl32.dll itself (GL 1.0
 * and 1.1, which wglGetProcAddress does not return). */
void (*platform_gl_function(const char *name))(void) {
    PROC proc = wglGetProcAddress(name);
    if ((ULONG_PTR)proc <= 3 || (LONG_PTR)proc == -1)
        proc = GetProcAddress(GetModuleHandleA("opengl32.dll"), name);
    return (void (*)(void))proc;
}

static CreateContextAttribs create_context_attribs;
static ChoosePixelFormatArb choose_pixel_format;
static SwapInterval swap_interval;

/* A hidden window with a legacy context current, to reach the WGL extensions. */
static int open_bootstrap(HWND *hwnd, HDC *dc, HGLRC *legacy) {
    *hwnd = create_window(WS_OVERLAPPEDWINDOW, 64, 64);
    if (!*hwnd) return fputs("intro: cannot create a window\n", stderr), 1;
    *dc = GetDC(*hwnd);
    if (!set_basic_pixel_format(*dc)) return fputs("intro: no OpenGL pixel format\n", stderr), 1;
    *legacy = wglCreateContext(*dc);
    if (!*legacy || !wglMakeCurrent(*dc, *legacy))
        return fputs("intro: no OpenGL context (WGL)\n", stderr), 1;
    create_context_attribs = (CreateContextAttribs)(void (*)(void))wglGetProcAddress(
        "wglCreateContextAttribsARB");
    choose_pixel_format = (ChoosePixelFormatArb)(void (*)(void))wglGetProcAddress(
        "wglChoosePixelFormatARB");
    swap_interval = (SwapInterval)(void (*)(void))wglGetProcAddress("wglSwapIntervalEXT");
    if (!create_context_attribs)
        return fputs("intro: the OpenGL driver has no wglCreateContextAttribsARB\n", stderr), 1;
    return 0;
}

/* A 3.3 core context on `dc`, made current, with the entry points loaded. */
static int make_core_context(HDC dc) {
    static const int attribs[] = {WGL_CONTEXT_MAJOR_VERSION_ARB, 3, WGL_CONTEXT_MINOR_VERSION_ARB,
                                  3, WGL_CONTEXT_PROFILE_MASK_ARB,
                                  WGL_CONTEXT_CORE_PROFILE_BIT_ARB, 0};
    context = create_context_attribs(dc, NULL, attribs);
    if (!context || !wglMakeCurrent(dc, context))
        return fputs("intro: no OpenGL 3.3 core context (WGL)\n", stderr), 1;
    return gl_load(platform_gl_function);
}

int platform_headless_gl(void) {
    HGLRC legacy;
    if (open_bootstrap(&window, &device, &legacy)) return 1;
    int rc = make_core_context(device);
    wglDeleteContext(legacy);
    return rc;
}

/* A window-capable format with depth and, where the driver has it, 4x multisampling as the
 * offscreen target has. */
static int set_window_pixel_format(HDC dc) {
    int attribs[] = {WGL_DRAW_TO_WINDOW_ARB, 1, WGL_SUPPORT_OPENGL_ARB, 1, WGL_DOUBLE_BUFFER_ARB,
                     1, WGL_PIXEL_TYPE_ARB, WGL_TYPE_RGBA_ARB, WGL_COLOR_BITS_ARB, 24,
                     WGL_DEPTH_BITS_ARB, 24, WGL_SAMPLE_BUFFERS_ARB, 1, WGL_SAMPLES_ARB, 4, 0};
    for (int multisampled = 1; choose_pixel_format && multisampled >= 0; multisampled--) {
        attribs[13] = multisampled, attribs[15] = 4 * multisampled;
        int format = 0;
        UINT found = 0;
        PIXELFORMATDESCRIPTOR pfd;
        if (choose_pixel_format(dc, attribs, NULL, 1, &format, &found) && found &&
            DescribePixelFormat(dc, format, sizeof pfd, &pfd) && SetPixelFormat(dc, format, &pfd))
            return 1;
    }
    return set_basic_pixel_format(dc);
}

int platform_open_window(int *width, int *height) {
    HWND bootstrap;
    HDC bootstrap_dc;
    HGLRC legacy;
    if (open_bootstrap(&bootstrap, &bootstrap_dc, &legacy)) return 1;
    int fullscreen = *width <= 0 || *height <= 0;
    DWORD style = WS_OVERLAPPEDWINDOW;
    if (fullscreen) {
        /* A borderless window over the whole screen at the desktop's resolution. */
        *width = GetSystemMetrics(SM_CXSCREEN), *height = GetSystemMetrics(SM_CYSCREEN);
        style = WS_POPUP;
    }
    RECT frame = {0, 0, *width, *height};
    AdjustWindowRect(&frame, style, FALSE);
    window = create_window(style, frame.right - frame.left, frame.bottom - frame.top);
    if (!window) return fputs("intro: cannot create the window\n", stderr), 1;
    device = GetDC(window);
    int rc = set_window_pixel_format(device)
                 ? make_core_context(device)
                 : (fputs("intro: no OpenGL pixel format\n", stderr), 1);
    wglDeleteContext(legacy);
    ReleaseDC(bootstrap, bootstrap_dc);
    DestroyWindow(bootstrap);
    if (rc) return 1;
    if (swap_interval) swap_interval(1); /* vsync */
    ShowWindow(window, SW_SHOW);
    SetForegroundWindow(window);
    platform_drawable_size(width, height);
    return 0;
}

void platform_drawable_size(int *width, int *height) {
    RECT client;
    GetClientRect(window, &client);
    *width = client.right - client.left, *height = client.bottom - client.top;
}

int platform_swap(void) {
    SwapBuffers(device);
    MSG message;
    while (PeekMessageA(&message, NULL, 0, 0, PM_REMOVE)) {
        TranslateMessage(&message);
        DispatchMessageA(&message);
    }
    return !quit_requested;
}

void platform_close_window(void) {
    wglMakeCurrent(NULL, NULL);
    if (context) wglDeleteContext(context);
    if (window) ReleaseDC(window, device), DestroyWindow(window);
    context = NULL, window = NULL;
}

int platform_replace_file(const char *from, const char *to) {
    return MoveFileExA(from, to, MOVEFILE_REPLACE_EXISTING) ? 0 : -1;
}

double platform_seconds(void) {
    static LARGE_INTEGER frequency;
    LARGE_INTEGER now;
    if (!frequency.QuadPart) QueryPerformanceFrequency(&frequency);
    QueryPerformanceCounter(&now);
    return (double)now.QuadPart / (double)frequency.QuadPart;
}

void platform_sleep(double seconds) { Sleep((DWORD)(seconds * 1000.0)); }

/* ---- threads: Win32 ---------------------------------------------------------------------- */

struct PlatformThread {
    HANDLE handle;
    int (*run)(void *);
    void *arg;
    int result;
};

static DWORD WINAPI thread_main(void *arg) {
    PlatformThread *t = arg;
    t->result = t->run(t->arg);
    return 0;
}

PlatformThread *platform_thread_start(int (*run)(void *), void *arg) {
    PlatformThread *t = malloc(sizeof *t);
    if (!t) return NULL;
    *t = (PlatformThread){.run = run, .arg = arg};
    if (!(t->handle = CreateThread(NULL, 0, thread_main, t, 0, NULL))) {
        free(t);
        return NULL;
    }
    return t;
}

int platform_thread_join(PlatformThread *t) {
    WaitForSingleObject(t->handle, INFINITE);
    CloseHandle(t->handle);
    int result = t->result;
    free(t);
    return result;
}

/* ---- audio: waveOut, fed from its own thread -------------------------------------------- */

/* The song is queued straight from the caller's buffer, a block at a time, keeping BLOCKS
 * blocks (about 0.37 s at 44.1 kHz) queued: the thread waits for one to finish and queues the
 * next. */
#define BLOCK_FRAMES 2048
#ifndef WAVE_FORMAT_IEEE_FLOAT
#define WAVE_FORMAT_IEEE_FLOAT 3 /* mmreg.h */
#endif
#define BLOCKS 8

static HWAVEOUT wave_out;
static HANDLE audio_thread, block_done;
static WAVEHDR headers[BLOCKS];
static const float *audio_samples;
static int audio_frames, audio_channels, audio_rate;
static volatile LONG audio_quit;
static volatile LONG frames_queued; /* the writer's progress; short of audio_frames if it failed */
static volatile LONG writer_done;
static double last_position;
/* Past the last sample the device's position stops: the clock goes on from there on the
 * monotonic clock (as on Linux). */
static double ended_at;

static DWORD WINAPI audio_writer(void *unused) {
    (void)unused;
    long next = 0; /* the first frame not yet queued */
    for (int slot = 0; next < audio_frames && !audio_quit; slot = (slot + 1) % BLOCKS) {
        WAVEHDR *header = &headers[slot];
        while (header->dwFlags & WHDR_PREPARED && !(header->dwFlags & WHDR_DONE) && !audio_quit)
            WaitForSingleObject(block_done, 50);
        if (audio_quit) break;
        if (header->dwFlags & WHDR_PREPARED)
            waveOutUnprepareHeader(wave_out, header, sizeof *header);
        long frames = audio_frames - next < BLOCK_FRAMES ? audio_frames - next : BLOCK_FRAMES;
        header->lpData = (LPSTR)(audio_samples + next * audio_channels);
        header->dwBufferLength = (DWORD)(frames * audio_channels * (long)sizeof(float));
        header->dwFlags = 0;
        if (waveOutPrepareHeader(wave_out, header, sizeof *header) ||
            waveOutWrite(wave_out, header, sizeof *header))
            break; /* the device went away: the clock goes on by itself */
        next += frames;
        frames_queued = next;
    }
    writer_done = 1;
    return 0;
}

int platform_audio_start(const float *samples, int frames, int channels, int rate) {
    if (frames <= 0) return 1;
    WAVEFORMATEX format = {0};
    format.wFormatTag = WAVE_FORMAT_IEEE_FLOAT;
    format.nChannels = (WORD)channels;
    format.nSamplesPerSec = (DWORD)rate;
    format.wBitsPerSample = 32;
    format.nBlockAlign = (WORD)(channels * 4);
    format.nAvgBytesPerSec = (DWORD)(rate * channels * 4);
    block_done = CreateEventA(NULL, FALSE, FALSE, NULL);
    MMRESULT err = waveOutOpen(&wave_out, WAVE_MAPPER, &format, (DWORD_PTR)block_done, 0,
                               CALLBACK_EVENT);
    if (err != MMSYSERR_NOERROR) {
        char why[MAXERRORLENGTH] = "";
        waveOutGetErrorTextA(err, why, sizeof why);
        fprintf(stderr, "intro: no sound (waveOut: %s); playing silently\n", why);
        wave_out = NULL;
        CloseHandle(block_done);
        return 1;
    }
    audio_samples = samples, audio_frames = frames, audio_channels = channels, audio_rate = rate;
    audio_quit = 0, frames_queued = 0, writer_done = 0, last_position = 0.0, ended_at = 0.0;
    audio_thread = CreateThread(NULL, 0, audio_writer, NULL, 0, NULL);
    if (!audio_thread) {
        waveOutClose(wave_out), wave_out = NULL;
        return fputs("intro: no audio thread; playing silently\n", stderr), 1;
    }
    SetThreadPriority(audio_thread, THREAD_PRIORITY_TIME_CRITICAL);
    return 0;
}

double platform_audio_position(void) {
    if (!wave_out) return -1.0;
    MMTIME played = {0};
    played.wType = TIME_SAMPLES;
    double position = last_position;
    if (!waveOutGetPosition(wave_out, &played, sizeof played) && played.wType == TIME_SAMPLES)
        position = (double)played.u.sample / audio_rate;
    /* The end of what was queued (all of the song, unless the device failed on the way). */
    double end = (double)(writer_done ? frames_queued : audio_frames) / audio_rate;
    if (position >= end) {
        if (!ended_at) ended_at = platform_seconds();
        position = end + (platform_seconds() - ended_at);
    }
    if (position > last_position) last_position = position;
    return last_position;
}

void platform_audio_stop(void) {
    if (!wave_out) return;
    audio_quit = 1;
    SetEvent(block_done);
    WaitForSingleObject(audio_thread, INFINITE);
    CloseHandle(audio_thread);
    waveOutReset(wave_out); /* marks every queued block done */
    for (int i = 0; i < BLOCKS; i++)
        if (headers[i].dwFlags & WHDR_PREPARED)
            waveOutUnprepareHeader(wave_out, &headers[i], sizeof headers[i]);
    waveOutClose(wave_out);
    CloseHandle(block_done);
    wave_out = NULL;
}
