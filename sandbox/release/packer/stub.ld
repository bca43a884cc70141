/* The stub's layout (sandbox/release/stub.py writes the ELF header and its one program header
 * in the first STUB_HEADERS bytes): code, constants and data right after them, the payload
 * after those in the file, and the zeroed tables at a fixed address beyond the largest payload
 * (the one segment's memory size covers them; the kernel zero-fills what the file does not). */
ENTRY(_start)
SECTIONS {
  . = 0x400000 + 120;
  .image : {
    *(.text.start)
    *(.text*)
    *(.rodata*)
    *(.data*)
    . = ALIGN(4);
    payload = .;
  }
  . = 0x400000 + 0x400000;
  .bss (NOLOAD) : { *(.bss*) *(COMMON) }
  /DISCARD/ : { *(.comment) *(.note*) *(.eh_frame*) }
}
