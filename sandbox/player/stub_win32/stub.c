/* The packed intro.exe: decode the player's PE file from the payload into memory, map it
 * there as the Windows loader would (sections at their addresses, base relocations,
 * imports) and jump to its entry point. Nothing is written to disk. Freestanding: only
 * kernel32 (VirtualAlloc, LoadLibraryA, GetProcAddress, ExitProcess), no C runtime.
 *
 * The player is built without TLS and with its own entry point (platform_win32.c), so there
 * are no TLS callbacks to run; the packer refuses a PE that has a TLS directory. */
#define WIN32_LEAN_AND_MEAN
#include <windows.h>

#include "lzma_decode.h"
#include "stub.h"

/* Exit codes of a stub that cannot start the player (the player's own are 0, 1 and 2). */
enum { NO_MEMORY = 101, CORRUPT = 102, NO_IMPORT = 103 };

/* Undo the packer's call filter: each E8 (call rel32) in the code range holds its target as
 * an absolute file offset, which repeats for every call of one function and so packs better. */
static void restore_calls(unsigned char *file) {
    for (unsigned i = payload_info.call_start; i + 5 <= payload_info.call_end; i++) {
        if (file[i] != 0xE8) continue;
        unsigned *operand = (unsigned *)(file + i + 1);
        *operand -= i + 5;
        i += 4;
    }
}

static void copy(unsigned char *to, const unsigned char *from, unsigned count) {
    while (count--) *to++ = *from++;
}

/* Every imported function's address into the image's import address tables. */
static int import(unsigned char *image, const IMAGE_NT_HEADERS64 *nt) {
    const IMAGE_DATA_DIRECTORY *dir =
        &nt->OptionalHeader.DataDirectory[IMAGE_DIRECTORY_ENTRY_IMPORT];
    if (!dir->Size) return 0;
    for (const IMAGE_IMPORT_DESCRIPTOR *d =
             (const IMAGE_IMPORT_DESCRIPTOR *)(image + dir->VirtualAddress);
         d->Name; d++) {
        HMODULE library = LoadLibraryA((const char *)image + d->Name);
        if (!library) return 1;
        const ULONGLONG *names =
            (const ULONGLONG *)(image + (d->OriginalFirstThunk ? d->OriginalFirstThunk
                                                               : d->FirstThunk));
        ULONGLONG *slots = (ULONGLONG *)(image + d->FirstThunk);
        for (; *names; names++, slots++) {
            const char *name = IMAGE_SNAP_BY_ORDINAL64(*names)
                                   ? (const char *)(ULONG_PTR)IMAGE_ORDINAL64(*names)
                                   : (const char *)image + *names + 2; /* past the hint */
            FARPROC proc = GetProcAddress(library, name);
            if (!proc) return 1;
            *slots = (ULONGLONG)proc;
        }
    }
    return 0;
}

void stub_start(void) {
    unsigned char *file = VirtualAlloc(NULL, payload_info.unpacked_size, MEM_COMMIT | MEM_RESERVE,
                                       PAGE_READWRITE);
    if (!file) ExitProcess(NO_MEMORY);
    if (lzma_decode(payload, payload_info.packed_size, file, payload_info.unpacked_size,
                    payload_info.lc, payload_info.lp, payload_info.pb))
        ExitProcess(CORRUPT);
    restore_calls(file);

    const IMAGE_NT_HEADERS64 *nt =
        (const IMAGE_NT_HEADERS64 *)(file + ((const IMAGE_DOS_HEADER *)file)->e_lfanew);
    const IMAGE_OPTIONAL_HEADER64 *opt = &nt->OptionalHeader;
    /* At the player's own base (it has no relocations; the stub sits far below it), the
     * whole image read-write-execute: the player never relies on page protections. */
    unsigned char *image = VirtualAlloc((void *)opt->ImageBase, opt->SizeOfImage,
                                        MEM_COMMIT | MEM_RESERVE, PAGE_EXECUTE_READWRITE);
    if (image != (void *)opt->ImageBase) ExitProcess(NO_MEMORY);
    copy(image, file, opt->SizeOfHeaders);
    const IMAGE_SECTION_HEADER *section = IMAGE_FIRST_SECTION(nt);
    for (int i = 0; i < nt->FileHeader.NumberOfSections; i++, section++)
        copy(image + section->VirtualAddress, file + section->PointerToRawData,
             section->SizeOfRawData < section->Misc.VirtualSize || !section->Misc.VirtualSize
                 ? section->SizeOfRawData
                 : section->Misc.VirtualSize);
    nt = (const IMAGE_NT_HEADERS64 *)(image + ((const IMAGE_DOS_HEADER *)image)->e_lfanew);
    if (import(image, nt)) ExitProcess(NO_IMPORT);
    ((void (*)(void))(image + nt->OptionalHeader.AddressOfEntryPoint))();
    ExitProcess(0);
}
