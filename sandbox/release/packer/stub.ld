/* The stub's layout (sandbox/release/stub.py writes the ELF header and its two program headers
 * in the first 176 bytes): code, constants and data right after them, the payload after those
 * in the file, and the zeroed tables at a fixed address beyond the largest payload (a segment
 * of their own, with no bytes in the file). */
ENTRY(_start)
SECTIONS {
  . = 0x400000 + 176;
  .image : {
    *(.text.start)
    *(.text*)
    *(.rodata*)
    *(.data*)
    payload = .;
  }
  . = 0x400000 + 0x400000;
  .bss (NOLOAD) : { *(.bss*) *(COMMON) }
  /DISCARD/ : { *(.comment) *(.note*) *(.eh_frame*) }
}
