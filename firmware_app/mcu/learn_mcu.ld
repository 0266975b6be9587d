/* Memory map of the STM32F405 as mapped by learn_hil/firmware/emulate.py (flash, main RAM). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
ENTRY(learnMcuReset)
__stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .text : { *(.text*) *(.glue_7) *(.glue_7t) } > FLASH
  .rodata : { . = ALIGN(4); *(.rodata*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  .data : { . = ALIGN(4); __data_start = .; *(.data*) . = ALIGN(4); __data_end = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { . = ALIGN(4); __bss_start = .; *(.bss*) *(COMMON) . = ALIGN(4); __bss_end = .; } > RAM
  /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}
