/* attention.c - the actor's three-token attention core for a batch, and its gradient (see common.h).
 *
 * learn_hil/policy/attention.py documents the equations and is the torch reference on other devices:
 *
 *     A = softmax(Q K^T * scale) row-wise (max subtracted first),   O = A V
 *
 * for n samples of T = 3 tokens of width h. q, k, v, o, dq, dk, dv (n, 3, h); a, da (n, 3, 3); float32, as torch
 * trains. One batched call replaces torch's batched matmuls of 3 x h matrices, which cost about a microsecond a
 * sample each on the fitting step's 2,048-sample minibatches.
 */
#include "common.h"

#define ATT_T 3
#define ATT_LANES 8 /* partial sums of a dot product, so the compiler can keep them in one vector register */

static float attDot(const float *x, const float *y, int32_t h) {
  float acc[ATT_LANES] = {0.0f};
  int32_t c = 0;
  for (; c + ATT_LANES <= h; c += ATT_LANES)
    for (int l = 0; l < ATT_LANES; l++) acc[l] += x[c + l] * y[c + l];
  float sum = 0.0f;
  for (int l = 0; l < ATT_LANES; l++) sum += acc[l];
  for (; c < h; c++) sum += x[c] * y[c];
  return sum;
}

/* out[c] = w0 x0[c] + w1 x1[c] + w2 x2[c], the three tokens' rows of width h */
static void attMix(float *out, float w0, const float *x0, float w1, const float *x1, float w2, const float *x2,
                   int32_t h) {
  for (int32_t c = 0; c < h; c++) out[c] = w0 * x0[c] + w1 * x1[c] + w2 * x2[c];
}

void attnForward(int32_t n, int32_t h, const float *q, const float *k, const float *v, float scale, float *a,
                 float *o) {
  for (int32_t b = 0; b < n; b++) {
    int64_t t3 = (int64_t)b * ATT_T * h;
    const float *qb = q + t3, *kb = k + t3, *vb = v + t3;
    float *ab = a + (int64_t)b * ATT_T * ATT_T, *ob = o + t3;
    for (int i = 0; i < ATT_T; i++) {
      float s[ATT_T], top = -INFINITY, sum = 0.0f;
      for (int j = 0; j < ATT_T; j++) {
        s[j] = attDot(qb + i * h, kb + j * h, h) * scale;
        if (s[j] > top) top = s[j];
      }
      for (int j = 0; j < ATT_T; j++) {
        s[j] = expf(s[j] - top);
        sum += s[j];
      }
      float *row = ab + i * ATT_T;
      for (int j = 0; j < ATT_T; j++) row[j] = s[j] / sum;
      attMix(ob + i * h, row[0], vb, row[1], vb + h, row[2], vb + 2 * h, h);
    }
  }
}

/* The gradient of a loss L through attnForward: dout = dL/dO (n, 3, h), da = dL/dA (n, 3, 3) or NULL (A unused)
 * -> dq, dk, dv. With G = dout V^T + da:  dS = A * (G - rowsum(A * G)) * scale,  dQ = dS K,  dK = dS^T Q,
 * dV = A^T dout. */
void attnBackward(int32_t n, int32_t h, const float *q, const float *k, const float *v, const float *a, float scale,
                  const float *dout, const float *da, float *dq, float *dk, float *dv) {
  for (int32_t b = 0; b < n; b++) {
    int64_t t3 = (int64_t)b * ATT_T * h, t9 = (int64_t)b * ATT_T * ATT_T;
    const float *qb = q + t3, *kb = k + t3, *vb = v + t3, *ab = a + t9, *gb = dout + t3;
    float ds[ATT_T][ATT_T];
    for (int i = 0; i < ATT_T; i++) {
      float g[ATT_T], dot = 0.0f;
      for (int j = 0; j < ATT_T; j++) {
        g[j] = attDot(gb + i * h, vb + j * h, h) + (da ? da[t9 + i * ATT_T + j] : 0.0f);
        dot += g[j] * ab[i * ATT_T + j];
      }
      for (int j = 0; j < ATT_T; j++) ds[i][j] = ab[i * ATT_T + j] * (g[j] - dot) * scale;
    }
    for (int j = 0; j < ATT_T; j++) {
      attMix(dv + t3 + j * h, ab[j], gb, ab[ATT_T + j], gb + h, ab[2 * ATT_T + j], gb + 2 * h, h);
      attMix(dk + t3 + j * h, ds[0][j], qb, ds[1][j], qb + h, ds[2][j], qb + 2 * h, h);
      attMix(dq + t3 + j * h, ds[j][0], kb, ds[j][1], kb + h, ds[j][2], kb + 2 * h, h);
    }
  }
}
