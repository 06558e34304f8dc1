/* Linker script: QEMU mps2-an386 (ZBT SSRAM1 as code/"flash" at 0x00000000, 4 MiB;
 * ZBT SSRAM2/3 as RAM at 0x20000000, 4 MiB).  Stack size: -Wl,--defsym=__stack_size=N. */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

__stack_size = DEFINED(__stack_size) ? __stack_size : 0x8000;

SECTIONS
{
    .text :
    {
        KEEP(*(.isr_vector))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    .data :
    {
        __data_start__ = .;
        *(.data*)
        . = ALIGN(4);
        __data_end__ = .;
    } > RAM AT > FLASH
    __data_load__ = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        __bss_start__ = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end__ = .;
    } > RAM

    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        __stack_bottom__ = .;
        . = . + __stack_size;
        . = ALIGN(8);
        __stack_top__ = .;
    } > RAM

    /* no heap: nothing provides _sbrk/end, so any malloc use fails to link */
}
