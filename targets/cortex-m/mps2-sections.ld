/* mps2-sections.ld — sections of the firmware images, included by the
 * board scripts (mps2-an386.ld, mps2-an500.ld), which define the FLASH and
 * RAM regions and FW_STACK_SIZE. No heap: nothing here defines end/_end or
 * a heap region, and no _sbrk exists, so a malloc pulled in fails to link. */
ENTRY(Reset_Handler)

SECTIONS
{
  .text : ALIGN(4)
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
    KEEP(*(.init)) KEEP(*(.fini))
  } > FLASH

  .rodata : ALIGN(4)
  {
    *(.rodata .rodata.*)
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .preinit_array : ALIGN(4)
  {
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
  } > FLASH
  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . += FW_STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  /* The RAM model of the checkpoint flash (fw_store.cpp), apart from .bss:
   * it stands for the part's flash; images without it have it empty. */
  .fw_flash (NOLOAD) : ALIGN(8)
  {
    KEEP(*(.fw_flash))
  } > RAM

  /DISCARD/ : { *(.fini_array*) *(.note.GNU-stack) }
}
