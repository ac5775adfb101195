/*
 * QEMU mps2-an386 (ARM MPS2 FPGA image AN386, Cortex-M4F), memory map as modelled by QEMU 7.2
 * (`info mtree`):
 *   0x00000000-0x003fffff  ZBT SSRAM1 4 MiB (code; vector table at 0, VTOR reset value)
 *   0x01000000-0x01003fff  block RAM 16 KiB (unused)
 *   0x20000000-0x203fffff  ZBT SSRAM2/3 4 MiB (data, heap, stack)
 *   0x21000000-0x21ffffff  PSRAM 16 MiB (.bss of the test programs: large test buffers)
 *   0x40000000...          CMSDK APB timers, dual timer, FPGA I/O, SCC
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
    XRAM  (rwx) : ORIGIN = 0x21000000, LENGTH = 16M  /* PSRAM: zero-initialised data of the test programs */
}
INCLUDE sections.ld
