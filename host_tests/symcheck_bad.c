/* symcheck_bad.c - negative control for the symbol checks of `make test`: an object that
 * calls the heap and stdio (host_tests/symcheck.sh must reject it) and exports a gk_ function
 * no public header declares plus an unprefixed one (host_tests/exportcheck.py must reject
 * both). Never linked into anything. */
#include <stdio.h>
#include <stdlib.h>

int symcheck_bad(int n);
int gk_not_declared(int n);

int symcheck_bad(int n)
{
    int *p = malloc(sizeof *p * (size_t)n);
    if (p == NULL) return -1;
    printf("%d\n", n);
    free(p);
    return 0;
}

int gk_not_declared(int n) { return n + 1; }
