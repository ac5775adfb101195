/* symcheck_bad.c - negative control for host_tests/symcheck.sh: an object that calls the heap
 * and stdio, which the symbol check must reject. Never linked into anything. */
#include <stdio.h>
#include <stdlib.h>

int symcheck_bad(int n);

int symcheck_bad(int n)
{
    int *p = malloc(sizeof *p * (size_t)n);
    if (p == NULL) return -1;
    printf("%d\n", n);
    free(p);
    return 0;
}
