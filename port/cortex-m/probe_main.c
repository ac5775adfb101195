/*
 * probe_main.c - entry of the size/stack probe image. The image is linked with -u for every
 * global library function (so all of them, and exactly the libm/libgcc/libc code they need, are
 * kept by --gc-sections) and without the test start-up code; it is analysed, never run.
 */
void Reset_Handler(void);
void Reset_Handler(void)
{
    for (;;) {
    }
}

/* Only needed when the analysed code pulls in exit() (the checker's bad example does). */
void _init(void);
void _fini(void);
void _init(void) {}
void _fini(void) {}
