/*
 * tfg_int.h - private helpers of the TFG translation units (not installed).
 */
#ifndef GYROKIT_TFG_INT_H
#define GYROKIT_TFG_INT_H

#include <stddef.h>
#include <stdint.h>

/* Nonzero when the byte ranges [a, a+na) and [b, b+nb) overlap (no pointer arithmetic
 * beyond the objects: compared as integers, no overflow). One copy, in tfg_demod.c. */
int gki_tfg_overlap(const void *a, size_t na, const void *b, size_t nb);

#endif /* GYROKIT_TFG_INT_H */
