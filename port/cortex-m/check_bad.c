/*
 * check_bad.c - deliberately breaks every rule that `make target-check` enforces on lib/
 * (heap, stdio, exit, mutable global state, a variable-length array, direct and mutual
 * recursion). target-check runs the same checker on this object and requires it to report
 * each violation: the check is shown to be able to fail. Never part of the library.
 */
#include <stdio.h>
#include <stdlib.h>

int bad_counter;     /* .bss: mutable global state */
int bad_seeded = 42; /* .data: mutable global state */

int bad_heap(int n);
int bad_vla(int n);
int bad_fact(int n);
int bad_even(int n);
int bad_odd(int n);

int bad_heap(int n)
{
    int *p = malloc((size_t)n * sizeof *p);
    if (p == NULL) {
        exit(1);
    }
    p[0] = n;
    printf("%d\n", p[0]);
    free(p);
    return bad_counter++;
}

int bad_vla(int n)
{
    volatile int a[n];
    a[0] = n;
    return a[0] + bad_seeded;
}

/* Two self-calls: GCC can turn at most one into a loop (a single tail-recursive call would be
 * compiled to a loop at -Os, and then the machine code really is not recursive). */
int bad_fact(int n) { return n < 2 ? n : bad_fact(n - 1) + bad_fact(n - 2); }

int bad_even(int n) { return n == 0 ? 1 : bad_odd(n - 1); }

int bad_odd(int n) { return n == 0 ? 0 : bad_even(n - 1); }
