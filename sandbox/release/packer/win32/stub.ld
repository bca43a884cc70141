/* The stub in one section: import tables, code, the payload and data together (read, write,
 * execute), so the file pays the 512-byte alignment once; the decoder's tables in .bss take
 * no file space. The section is named .idata and starts with the import descriptors, because
 * that is where ld points the import directory when it is not a section of its own. */
SECTIONS
{
  . = SIZEOF_HEADERS;
  . = ALIGN(__section_alignment__);
  .idata __image_base__ + (__section_alignment__ < 0x1000 ? . : __section_alignment__) :
  {
    KEEP (SORT(*)(.idata$2))
    KEEP (SORT(*)(.idata$3))
    LONG (0); LONG (0); LONG (0); LONG (0); LONG (0); /* the end of the descriptors */
    . = ALIGN(8);
    KEEP (SORT(*)(.idata$4))
    __IAT_start__ = .;
    SORT(*)(.idata$5)
    __IAT_end__ = .;
    KEEP (SORT(*)(.idata$6))
    KEEP (SORT(*)(.idata$7))
    . = ALIGN(16);
    *(.text) *(.text$*) *(.rdata) *(.rdata$*) *(.data) *(.data$*) *(.xdata) *(.pdata)
  }
  .bss BLOCK(__section_alignment__) : { *(.bss) *(COMMON) }
  /DISCARD/ : { *(.debug*) *(.comment) *(.reloc) *(.drectve) }
}
