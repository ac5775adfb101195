/*
 * sections.ld - output sections shared by the mps2 target images (included after MEMORY).
 * Stack: top of RAM, growing down; heap (used only by newlib's stdio in the test programs,
 * never by libgyrokit) from the end of .bss up to __heap_limit.
 */
GK_STACK_SIZE = DEFINED(GK_STACK_SIZE) ? GK_STACK_SIZE : 256K;

ENTRY(Reset_Handler)

SECTIONS
{
    .text :
    {
        KEEP(*(.isr_vector))
        *(.text .text.*)
        *(.rodata .rodata.*)
        KEEP(*(.init))
        KEEP(*(.fini))
        . = ALIGN(4);
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    .init_array :
    {
        . = ALIGN(4);
        PROVIDE_HIDDEN(__preinit_array_start = .);
        KEEP(*(.preinit_array))
        PROVIDE_HIDDEN(__preinit_array_end = .);
        PROVIDE_HIDDEN(__init_array_start = .);
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array))
        PROVIDE_HIDDEN(__init_array_end = .);
        PROVIDE_HIDDEN(__fini_array_start = .);
        KEEP(*(SORT(.fini_array.*)))
        KEEP(*(.fini_array))
        PROVIDE_HIDDEN(__fini_array_end = .);
    } > FLASH

    .data :
    {
        . = ALIGN(4);
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    /* Zero-initialised data of the test programs (test_*.c, selftest_*) in the 16 MiB PSRAM,
     * so large test buffers do not compete with the library, newlib and the stack. */
    .xbss (NOLOAD) :
    {
        . = ALIGN(8);
        __xbss_start__ = .;
        *test_*.o(.bss .bss.* COMMON)
        . = ALIGN(8);
        __xbss_end__ = .;
    } > XRAM

    .bss (NOLOAD) :
    {
        . = ALIGN(4);
        __bss_start__ = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > RAM

    end = .;
    _end = .;
    __end__ = .;
    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    __stack_limit = __stack_top - GK_STACK_SIZE;
    ASSERT(__stack_limit >= end, "RAM overflow: .data + .bss + stack do not fit the board's RAM")

    /DISCARD/ : { *(.ARM.attributes.discard) }
}
