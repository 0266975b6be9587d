/*
 * common.h - shared by the host-compiled numeric kernels of learn_hil/native (built together into
 * one shared library, called through ctypes from learn_hil/native/__init__.py).
 *
 * Each kernel is the one implementation of its computation; the Python module that calls it
 * documents the equations and keeps the random draws. Arrays are C-contiguous; shapes are in
 * the comments (M = W * N drones, flat world-major).
 */
#ifndef LEARN_HIL_NATIVE_COMMON_H
#define LEARN_HIL_NATIVE_COMMON_H

#include <math.h>
#include <stdint.h>
#include <string.h>

/* min / max without libm calls (fmin / fmax are not inlined without -ffast-math); no NaN reaches them */
static inline double minD(double a, double b) { return a < b ? a : b; }
static inline double maxD(double a, double b) { return a > b ? a : b; }
static inline double clampD(double v, double lo, double hi) { return minD(maxD(v, lo), hi); }
/* numpy's maximum / minimum / clip: the first operand when equal, so a zero's sign is numpy's (sbc.c, attitude.c
 * repeat numpy's operations bit for bit) */
static inline double npMax(double a, double b) { return a >= b ? a : b; }
static inline double npMin(double a, double b) { return a <= b ? a : b; }
static inline double npClip(double v, double lo, double hi) { return npMin(npMax(v, lo), hi); }

/* Rotation matrices (b, 3, 3) -> unit quaternions x, y, z, w with w >= 0 (b, 4) (dynamics.c). */
void rotToQuat(int32_t b, const double *rot, double *out);

#endif
