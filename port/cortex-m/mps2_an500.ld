/*
 * QEMU mps2-an500 (ARM MPS2 FPGA image AN500, Cortex-M7 with FPv5-D16), memory map as modelled
 * by QEMU 7.2 (`info mtree`):
 *   0x00000000-0x003fffff  ZBT SSRAM1 4 MiB (code; vector table at 0)
 *   0x20000000-0x203fffff  ZBT SSRAM2/3 4 MiB (data, heap, stack)
 *   0x60000000-0x60ffffff  PSRAM 16 MiB (.bss of the test programs: large test buffers)
 *   0x40000000...          CMSDK APB timers, dual timer, FPGA I/O, SCC
 * (0x01000000 block RAM and 0x21000000 PSRAM of the AN385/386 map are unimplemented here.)
 * QEMU models no caches or TCMs, so no cache set-up is needed.
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
    XRAM  (rwx) : ORIGIN = 0x60000000, LENGTH = 16M  /* PSRAM: zero-initialised data of the test programs */
}
INCLUDE sections.ld
