/* The self-extracting stub ahead of the packed intro: decodes the payload that follows it in
 * the file (model.h, the same model the encoder ran), undoes the x86 filter, and runs the
 * result from memory: memfd_create + execveat, so nothing is written to a path anyone could
 * plant a symlink or a file at, and nothing is left behind however the intro ends. Where the
 * kernel refuses memory files (memfd_create missing or blocked, or vm.memfd_noexec), it falls
 * back to an unnamed O_TMPFILE in $XDG_RUNTIME_DIR, then in /tmp (reopened read-only through
 * /proc, as a file open for writing cannot be run); the caller's descriptors are left alone. When nothing works it says why and exits
 * 126, having run nothing. A damaged file (a size field out of bounds, bits that run past the
 * file's end, decoded bytes whose check differs, or a file cut short, which faults when the
 * decoder reads past its end) says "intro: damaged file" and exits 126, having run nothing.
 *
 * No libc: raw system calls, entered at _start. Built by sandbox/release/stub.py with stub.ld
 * (code, constants and data from STUB_BASE; the payload right after them in the file; the
 * tables in .bss at a fixed address above the largest payload, a segment of their own). */
#include "decode.h"

#define SYS_write 1
#define SYS_open 2
#define SYS_close 3
#define SYS_rt_sigaction 13
#define SYS_exit 60
#define SYS_memfd_create 319
#define SYS_execveat 322
#define MFD_CLOEXEC 1u
#define MFD_EXEC 0x10u          /* kernels with vm.memfd_noexec: ask for an executable one */
#define O_RDONLY_CLOEXEC 02000000
#define O_TMPFILE_RDWR 020200002 /* O_TMPFILE | O_RDWR */
#define AT_EMPTY_PATH 0x1000
#define SIGBUS 7
#define SIGSEGV 11
#define SIGXFSZ 25
#define SA_RESTORER 0x04000000 /* x86-64's kernel delivers no signal without one */
#define EINVAL 22

extern const Payload payload; /* stub.ld: right after the stub's own bytes */
static uint8_t decoded[MAX_INPUT];
static Model model;

static long sys(long n, long a, long b, long c, long d, long e) {
    register long r10 __asm__("r10") = d, r8 __asm__("r8") = e;
    long ret;
    __asm__ volatile("syscall"
                     : "=a"(ret)
                     : "a"(n), "D"(a), "S"(b), "d"(c), "r"(r10), "r"(r8)
                     : "rcx", "r11", "memory");
    return ret;
}

/* The whole ELF into fd; 0, or the negative errno of the write that failed. */
static long write_all(long fd) {
    for (uint32_t done = X86_TABLES; done < payload.size;) {
        long n = sys(SYS_write, fd, (long)(decoded + done), payload.size - done, 0, 0);
        if (n <= 0) return n ? n : -28; /* no progress: as ENOSPC */
        done += (uint32_t)n;
    }
    return 0;
}

static char **argv_of, **envp_of;
static long xfsz_action[4]; /* SIGXFSZ's action as we found it, for the intro */

/* Run the ELF in fd (returns only on failure, with the negative errno). */
static long run(long fd) {
    sys(SYS_rt_sigaction, SIGXFSZ, (long)xfsz_action, 0, 8, 0);
    return sys(SYS_execveat, fd, (long)"", (long)argv_of, (long)envp_of, AT_EMPTY_PATH);
}

static const char *env(const char *name) {
    for (char **e = envp_of; *e; e++) {
        const char *a = *e, *b = name;
        while (*b && *a == *b) a++, b++;
        if (!*b && *a == '=') return a + 1;
    }
    return 0;
}

/* An unnamed file in `dir`, filled and reopened read-only; -errno when that fails. */
static long unnamed_file(const char *dir) {
    long fd = sys(SYS_open, (long)dir, O_TMPFILE_RDWR, 0700, 0, 0);
    if (fd < 0) return fd;
    long err = write_all(fd);
    /* Reopened through its /proc path by its own number, so that no descriptor the caller
     * passed in is touched (a fixed spare number once closed the caller's). */
    static const char proc[] = "/proc/self/fd/";
    char path[32], *p = path + 31;
    *p = 0;
    unsigned v = (unsigned)fd;
    do *--p = (char)('0' + v % 10); while (v /= 10);
    for (int i = sizeof proc - 1; i--;) *--p = proc[i];
    long ro = err ? err : sys(SYS_open, (long)p, O_RDONLY_CLOEXEC, 0, 0, 0);
    sys(SYS_close, fd, 0, 0, 0, 0);
    return ro;
}

static void say(const char *text) {
    long n = 0;
    while (text[n]) n++;
    sys(SYS_write, 2, (long)text, n, 0, 0);
}

__attribute__((noreturn)) static void fail(const char *text) {
    say(text);
    sys(SYS_exit, 126, 0, 0, 0, 0);
    __builtin_unreachable();
}

/* A fault while decoding: the file was cut short (its pages past the end fault) or decodes to
 * garbage the filter trips on. Never returns, so its restorer is never used. */
static void faulted(int signal) {
    (void)signal;
    fail("intro: damaged file\n");
}

__attribute__((noreturn, used)) void start(long *stack) {
    argv_of = (char **)(stack + 1);
    envp_of = argv_of + stack[0] + 1;
    long ignore[4] = {1}; /* SIG_IGN: a file-size limit fails a write instead of killing us */
    sys(SYS_rt_sigaction, SIGXFSZ, (long)ignore, (long)xfsz_action, 8, 0);
    long fault[4] = {(long)faulted, SA_RESTORER, (long)faulted}; /* exec resets them */
    sys(SYS_rt_sigaction, SIGSEGV, (long)fault, 0, 8, 0);
    sys(SYS_rt_sigaction, SIGBUS, (long)fault, 0, 8, 0);
    /* The file's end, from our first program header (stub.py): the file ends in four zero
     * bytes, which the decoder may read past the bits' end. */
    const uint8_t *end = (const uint8_t *)0x400000 + *(const uint64_t *)(0x400000 + 64 + 32);
    if (cm_decode(&payload, &model, decoded, end)) fail("intro: damaged file\n");
    long fd = sys(SYS_memfd_create, (long)"intro", MFD_CLOEXEC | MFD_EXEC, 0, 0, 0);
    if (fd == -EINVAL) fd = sys(SYS_memfd_create, (long)"intro", MFD_CLOEXEC, 0, 0, 0);
    long err = fd;
    if (fd >= 0) err = write_all(fd), err = err ? err : run(fd);
    const char *dirs[2] = {env("XDG_RUNTIME_DIR"), "/tmp"};
    for (int i = 0; i < 2; i++) {
        if (!dirs[i]) continue;
        long ro = unnamed_file(dirs[i]);
        if (ro >= 0) ro = run(ro);
        if (ro != -2 && ro != -21 && ro != -95) err = ro; /* no such folder, no O_TMPFILE */
    }
    fail(err == -28 || err == -27 || err == -122 ? "intro: no space to unpack\n"
         : err == -13 || err == -1                 ? "intro: cannot run from memory or /tmp (noexec?)\n"
                                                   : "intro: cannot unpack\n");
}

__asm__(".pushsection .text.start,\"ax\"\n"
        ".globl _start\n"
        "_start:\n"
        "  mov %rsp, %rdi\n"
        "  and $-16, %rsp\n"
        "  call start\n"
        ".popsection\n");
