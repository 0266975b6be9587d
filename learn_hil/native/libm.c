/* libm.c - elementwise libm functions for numpy arrays (see common.h and native/libm.py). */
#include "common.h"

/* ---------------------------------------------------------------------------------------------
 * numpy's AVX-512 builds compute pow, exp, log, atan, asin and atan2 of float64 with their own
 * vectorised routines (SVML), which round differently from libm in the last bit on a few percent
 * of inputs; on every other x86-64 CPU numpy calls libm. These loops call libm everywhere, so a
 * computation that needs the same bits on every machine (the training recipe's) gets them.
 * n elements, C-contiguous float64.
 * ------------------------------------------------------------------------------------------- */

void libmPow(int64_t n, const double *base, const double *exponent, double *out) {
  for (int64_t i = 0; i < n; i++) out[i] = pow(base[i], exponent[i]);
}

void libmAtan2(int64_t n, const double *y, const double *x, double *out) {
  for (int64_t i = 0; i < n; i++) out[i] = atan2(y[i], x[i]);
}
