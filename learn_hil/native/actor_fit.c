/* actor_fit.c - the LEARN actor's forward pass and its gradient for a training minibatch, float32 (see common.h).
 *
 * learn_hil/policy/model.py documents the actor's equations (LearnActor: three tanh encoders, three-token attention
 * with a residual and LayerNorm, a tanh head); learn_hil/policy/fit_kernel.py calls these functions from the fitting
 * loop and is the torch autograd Function around them. Torch's own autograd of LearnActor is the reference the tests
 * hold this file to (forward and every gradient).
 *
 * Why: torch spends most of a fitting step of 2,048 samples on per-operation costs (about 60 operations forward and
 * backward on matrices of 32 columns). Here a minibatch is cut into tiles of FIT_TILE samples that stay in cache,
 * each tile goes through the whole network in one pass, and the threads split the tiles (each with its own gradient
 * sums, added in thread order, so a result depends on the thread count but never on the scheduling).
 *
 * Layout: every activation is sample-major, as torch holds it: tokens (rows, 3, h) with rows = samples. A linear
 * layer's inner loop runs over its contiguous output (forward, transposed weights), its input (input gradient) or its
 * weight row (weight gradient), holding FIT_ROWS x FIT_LANES sums in vector registers; a dot product over h sums
 * FIT_DOT_LANES lanes, then the lanes in order. No sum is left for the compiler to reorder, so neither the vector
 * width nor the machine changes a result: the x86-64-v3 and -v4 clones (AVX2 and AVX-512, both with FMA: this file
 * contracts a * b + c) give the same bits, and so do vectors of 8 and 16 floats where h is a multiple of 16 (the
 * scalar tails of a 16-float build round some gradients differently; tests/test_policy_fit_kernel.py builds each with
 * FIT_ONE_TARGET, FIT_LANES); the default clone (no FMA) rounds each product, about 1e-7 apart.
 *
 * tanh and exp are this file's own (vecTanh, vecExp, a vector of lanes at a time; libm's are scalar calls): exp
 * within 0.9 float32 ulp over [-87, 0], tanh within 2.1e-7 absolute (4e-7 relative), measured against double
 * precision on a grid of 1e-4 and 1e-5.
 */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3", "fp-contract=fast")
#endif
#include <pthread.h>
#include <stdlib.h>

#include "common.h"

#if defined(FIT_ONE_TARGET) /* one target only (the tests' builds), e.g. -DFIT_ONE_TARGET='"arch=x86-64-v3"' */
#define FIT_CLONES __attribute__((target(FIT_ONE_TARGET)))
#elif defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define FIT_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define FIT_CLONES
#endif
#define FIT_INLINE static inline __attribute__((always_inline))

#define FIT_TILE 32   /* samples a tile */
#define FIT_TOKENS 3  /* self, neighbors, obstacles */
#define FIT_OUT 4     /* rotor outputs */
#define FIT_PARAMS 16 /* the trainable tensors, in LearnActor.parameters() order (fit_kernel.py) */
#define NORM_EPS 1e-6f
#define LAYERNORM_EPS 1e-6f

/* params[]: ws bs wn bn wo bo (the encoders, weights (h, in)), wq wk wv wa (h, h), gamma beta (h), w1 (h, 4h) b1,
 * w2 (4, h) b2, then the normalisation buffers mean std (obs_dim). grads[] the first 16 in the same shapes. */
enum { P_WS, P_BS, P_WN, P_BN, P_WO, P_BO, P_WQ, P_WK, P_WV, P_WA, P_GAMMA, P_BETA, P_W1, P_B1, P_W2, P_B2, P_MEAN,
       P_STD };

/* dims[]: obs_dim, then the (start, size) of the self, neighbor and ToF slices of an observation */
typedef struct {
  int32_t obs, start[FIT_TOKENS], size[FIT_TOKENS];
} FitDims;

/* ---------------------------------------------------------------------------------------------- vectors -- */

/* A vector is 8 floats, one AVX2 register (the x86-64-v4 clone runs it in the lower half of an AVX-512 one): with 16,
 * GCC kept the v3 clone's 64-byte sums in memory, and the fit ran 3x slower on an AVX2 machine than with 8 (the same
 * bits). */
#ifndef FIT_LANES /* (the tests build 16 too, to hold the width to its claim) */
#define FIT_LANES 8
#endif
#define FIT_DOT_LANES 16 /* fitDot's partial sums, in FIT_DOT_LANES / FIT_LANES vectors */
#define FIT_ROWS 4
typedef float FitVec __attribute__((vector_size(4 * FIT_LANES)));
typedef int32_t FitInt __attribute__((vector_size(4 * FIT_LANES))); /* FitVec's lanes as integers, and masks */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi" /* the vector helpers are always inlined: no call passes a FitVec */
#endif

FIT_INLINE FitVec vecLoad(const float *p) {
  FitVec v;
  memcpy(&v, p, sizeof v);
  return v;
}

FIT_INLINE void vecStore(float *p, FitVec v) { memcpy(p, &v, sizeof v); }

FIT_INLINE FitVec vecSplat(float f) { return (FitVec){0} + f; }

/* lane l: a[l] where mask[l] (all ones: a comparison's true), else b[l] */
FIT_INLINE FitVec vecSelect(FitInt mask, FitVec a, FitVec b) {
  FitInt ia, ib;
  memcpy(&ia, &a, sizeof ia);
  memcpy(&ib, &b, sizeof ib);
  FitInt out = (ia & mask) | (ib & ~mask);
  FitVec f;
  memcpy(&f, &out, sizeof f);
  return f;
}

/* ------------------------------------------------------------------------------------------------- math -- */

/* exp(z) for z in [-87, 0], lane by lane: z = k ln2 + r, |r| <= ln2 / 2, a degree-7 Taylor polynomial of exp(r),
 * times 2^k */
FIT_INLINE FitVec vecExp(FitVec z) {
  z = vecSelect(z < -87.0f, vecSplat(-87.0f), z);
  const float shifter = 12582912.0f; /* 1.5 * 2^23: adding it rounds to an integer */
  FitVec k = (z * 1.44269504f + shifter) - shifter;
  FitVec r = (z - k * 0.693145751953125f) - k * 1.428606765330187e-06f;
  FitVec p = vecSplat(1.0f / 5040.0f);
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  FitInt two_k = (__builtin_convertvector(k, FitInt) + 127) << 23;
  FitVec scale;
  memcpy(&scale, &two_k, sizeof scale);
  return p * scale;
}

/* tanh(x), lane by lane: the odd Taylor series for |x| < 0.625, else (1 - e) / (1 + e) with e = exp(-2 |x|) (no
 * cancellation: e <= 0.29); exactly +-1 beyond 9 */
FIT_INLINE FitVec vecTanh(FitVec x) {
  FitInt negative = x < 0.0f;
  FitVec a = vecSelect(negative, -x, x);
  FitVec s = x * x;
  FitVec p = vecSplat(-929569.0f / 638512875.0f);
  p = p * s + 21844.0f / 6081075.0f;
  p = p * s - 1382.0f / 155925.0f;
  p = p * s + 62.0f / 2835.0f;
  p = p * s - 17.0f / 315.0f;
  p = p * s + 2.0f / 15.0f;
  p = p * s - 1.0f / 3.0f;
  FitVec small = a + a * (s * p);
  FitInt inside = a < 9.0f;
  FitVec e = vecExp(-2.0f * vecSelect(inside, a, vecSplat(9.0f)));
  FitVec large = (1.0f - e) / (1.0f + e);
  FitVec t = vecSelect(a < 0.625f, small, large);
  t = vecSelect(inside, t, vecSplat(1.0f));
  return vecSelect(negative, -t, t);
}

/* x[i] = tanh(x[i]) for i < n, a vector at a time (the last one partly filled) */
FIT_INLINE void fitTanhAll(float *x, int32_t n) {
  int32_t i = 0;
  for (; i + FIT_LANES <= n; i += FIT_LANES) vecStore(x + i, vecTanh(vecLoad(x + i)));
  if (i < n) {
    FitVec tail = {0};
    memcpy(&tail, x + i, sizeof(float) * (size_t)(n - i));
    tail = vecTanh(tail);
    memcpy(x + i, &tail, sizeof(float) * (size_t)(n - i));
  }
}

/* ------------------------------------------------------------------------------------------ linear layers -- */

/* The three loops of a linear layer keep FIT_ROWS x V x FIT_LANES sums in vector registers over the loop they sum
 * along (V = FIT_COLS vectors side by side, then 1 for what is left; each value loaded is used V or FIT_ROWS times,
 * and FIT_ROWS x FIT_COLS independent sums keep the FMA units busy: with 4 x 1 each sum waited on the one before);
 * a dimension that is not a multiple of FIT_LANES ends with a scalar loop. Each sum is taken in the order of its
 * index, as a scalar loop would, so neither V nor FIT_ROWS changes a result. */
#ifndef FIT_COLS /* (a test builds 1 too, to hold the blocking to that claim) */
#define FIT_COLS 2
#endif

/* n rounded up to whole vectors */
static inline int32_t fitPad(int32_t n) { return (n + FIT_LANES - 1) / FIT_LANES * FIT_LANES; }

/* the first `bytes` of v to p: a whole vector as one store (a memcpy of a size the compiler cannot see is a call) */
FIT_INLINE void blockStore(float *p, FitVec v, size_t bytes) {
  if (bytes == sizeof v)
    vecStore(p, v);
  else
    memcpy(p, &v, bytes);
}

/* The block of sums the three linear loops share: for rows t < rows (FIT_ROWS at a time, then one) and the V vectors
 * of columns from c0 (V <= FIT_COLS),
 *     c[t][col] = init + sum_j a[t ats + j ajs] m[j ms + col]    (j = 0 .. n - 1, in that order)
 * init: bias[col] where bias is given, else what c holds (add; whole vectors only), else 0; c is written up to column
 * `cols` (the first vector is within it). */
FIT_INLINE void linBlock(int V, int32_t c0, int32_t rows, int32_t n, const float *a, int32_t ats, int32_t ajs,
                         const float *m, int32_t ms, const float *bias, int add, float *c, int32_t cs, int32_t cols) {
  size_t keep[FIT_COLS];
  for (int v = 0; v < V; v++) {
    const int32_t left = cols - c0 - v * FIT_LANES;
    keep[v] = sizeof(float) * (size_t)(left < FIT_LANES ? (left > 0 ? left : 0) : FIT_LANES);
  }
  int32_t t = 0;
  for (; t + FIT_ROWS <= rows; t += FIT_ROWS) {
    FitVec acc[FIT_ROWS][FIT_COLS];
    for (int k = 0; k < FIT_ROWS; k++)
      for (int v = 0; v < V; v++)
        acc[k][v] = bias  ? vecLoad(bias + c0 + v * FIT_LANES)
                    : add ? vecLoad(c + (int64_t)(t + k) * cs + c0 + v * FIT_LANES)
                          : (FitVec){0};
    for (int32_t j = 0; j < n; j++) {
      FitVec mv[FIT_COLS];
      for (int v = 0; v < V; v++) mv[v] = vecLoad(m + (int64_t)j * ms + c0 + v * FIT_LANES);
      for (int k = 0; k < FIT_ROWS; k++) {
        const float s = a[(int64_t)(t + k) * ats + (int64_t)j * ajs];
        for (int v = 0; v < V; v++) acc[k][v] += s * mv[v];
      }
    }
    for (int k = 0; k < FIT_ROWS; k++)
      for (int v = 0; v < V; v++) blockStore(c + (int64_t)(t + k) * cs + c0 + v * FIT_LANES, acc[k][v], keep[v]);
  }
  for (; t < rows; t++) {
    FitVec acc[FIT_COLS];
    for (int v = 0; v < V; v++)
      acc[v] = bias ? vecLoad(bias + c0 + v * FIT_LANES)
               : add ? vecLoad(c + (int64_t)t * cs + c0 + v * FIT_LANES)
                     : (FitVec){0};
    for (int32_t j = 0; j < n; j++) {
      const float s = a[(int64_t)t * ats + (int64_t)j * ajs];
      for (int v = 0; v < V; v++) acc[v] += s * vecLoad(m + (int64_t)j * ms + c0 + v * FIT_LANES);
    }
    for (int v = 0; v < V; v++) blockStore(c + (int64_t)t * cs + c0 + v * FIT_LANES, acc[v], keep[v]);
  }
}

/* y[r][o] = b[o] + sum_i x[r][i] wt[i][o] for rows r < rows; x rows xs apart, y rows ys apart; wt (in, out) with
 * rows fitPad(out) apart and b (NULL: none) fitPad(out) long, both zero beyond out */
FIT_INLINE void linForward(int32_t rows, int32_t in, int32_t out, const float *x, int32_t xs, const float *wt,
                           const float *b, float *y, int32_t ys) {
  const int32_t wts = fitPad(out);
  int32_t o0 = 0;
  for (; o0 + FIT_COLS * FIT_LANES <= wts; o0 += FIT_COLS * FIT_LANES)
    linBlock(FIT_COLS, o0, rows, in, x, xs, 1, wt, wts, b, 0, y, ys, out);
  for (; o0 < out; o0 += FIT_LANES) linBlock(1, o0, rows, in, x, xs, 1, wt, wts, b, 0, y, ys, out);
}

/* dx[r][i] (+)= sum_o dy[r][o] w[o][i]; w (out, in); `add` keeps what dx holds */
FIT_INLINE void linInputGrad(int32_t rows, int32_t in, int32_t out, const float *dy, int32_t dys, const float *w,
                             float *dx, int32_t dxs, int add) {
  int32_t i0 = 0;
  for (; i0 + FIT_COLS * FIT_LANES <= in; i0 += FIT_COLS * FIT_LANES)
    linBlock(FIT_COLS, i0, rows, out, dy, dys, 1, w, in, NULL, add, dx, dxs, in);
  for (; i0 + FIT_LANES <= in; i0 += FIT_LANES) linBlock(1, i0, rows, out, dy, dys, 1, w, in, NULL, add, dx, dxs, in);
  for (; i0 < in; i0++)
    for (int32_t r = 0; r < rows; r++) {
      float acc = add ? dx[(int64_t)r * dxs + i0] : 0.0f;
      for (int32_t o = 0; o < out; o++) acc += dy[(int64_t)r * dys + o] * w[(int64_t)o * in + i0];
      dx[(int64_t)r * dxs + i0] = acc;
    }
}

/* dw[o][i] += sum_r dy[r][o] x[r][i], db[o] += sum_r dy[r][o] (db may be NULL) */
FIT_INLINE void linWeightGrad(int32_t rows, int32_t in, int32_t out, const float *dy, int32_t dys, const float *x,
                              int32_t xs, float *dw, float *db) {
  int32_t i0 = 0;
  for (; i0 + FIT_COLS * FIT_LANES <= in; i0 += FIT_COLS * FIT_LANES)
    linBlock(FIT_COLS, i0, out, rows, dy, 1, dys, x, xs, NULL, 1, dw, in, in);
  for (; i0 + FIT_LANES <= in; i0 += FIT_LANES) linBlock(1, i0, out, rows, dy, 1, dys, x, xs, NULL, 1, dw, in, in);
  for (; i0 < in; i0++) { /* the columns beyond the last whole vector: the sums run along o instead */
    int32_t o = 0;
    for (; o + FIT_LANES <= out; o += FIT_LANES) {
      FitVec acc;
      for (int l = 0; l < FIT_LANES; l++) acc[l] = dw[(int64_t)(o + l) * in + i0];
      for (int32_t r = 0; r < rows; r++) acc += x[(int64_t)r * xs + i0] * vecLoad(dy + (int64_t)r * dys + o);
      for (int l = 0; l < FIT_LANES; l++) dw[(int64_t)(o + l) * in + i0] = acc[l];
    }
    for (; o < out; o++) {
      float acc = dw[(int64_t)o * in + i0];
      for (int32_t r = 0; r < rows; r++) acc += dy[(int64_t)r * dys + o] * x[(int64_t)r * xs + i0];
      dw[(int64_t)o * in + i0] = acc;
    }
  }
  if (db) {
    int32_t o = 0;
    for (; o + FIT_LANES <= out; o += FIT_LANES) {
      FitVec acc = vecLoad(db + o);
      for (int32_t r = 0; r < rows; r++) acc += vecLoad(dy + (int64_t)r * dys + o);
      vecStore(db + o, acc);
    }
    for (; o < out; o++) {
      float acc = db[o];
      for (int32_t r = 0; r < rows; r++) acc += dy[(int64_t)r * dys + o];
      db[o] = acc;
    }
  }
}

/* sum_j x[j] y[j] over h (y NULL: sum_j x[j]): FIT_DOT_LANES partial sums (lane l takes j = l mod FIT_DOT_LANES),
 * then the lanes in order */
FIT_INLINE float fitDot(const float *x, const float *y, int32_t h) {
  enum { VECS = FIT_DOT_LANES / FIT_LANES };
  FitVec acc[VECS];
  for (int v = 0; v < VECS; v++) acc[v] = (FitVec){0};
  int32_t j = 0;
  for (; j + FIT_DOT_LANES <= h; j += FIT_DOT_LANES)
    for (int v = 0; v < VECS; v++) {
      const float *xv = x + j + v * FIT_LANES;
      acc[v] += y ? vecLoad(xv) * vecLoad(y + j + v * FIT_LANES) : vecLoad(xv);
    }
  float sum = 0.0f;
  for (int v = 0; v < VECS; v++)
    for (int l = 0; l < FIT_LANES; l++) sum += acc[v][l];
  for (; j < h; j++) sum += y ? x[j] * y[j] : x[j];
  return sum;
}

/* out[j] = w0 x0[j] + w1 x1[j] + w2 x2[j] over h (a token mix of the attention; out is none of the x) */
FIT_INLINE void fitMix(float *restrict out, float w0, const float *restrict x0, float w1, const float *restrict x1,
                       float w2, const float *restrict x2, int32_t h) {
  for (int32_t j = 0; j < h; j++) out[j] = w0 * x0[j] + w1 * x1[j] + w2 * x2[j];
}

/* ------------------------------------------------------------------------------------------ a tile's cache -- */

/* What the forward pass keeps of a tile for the backward pass, FIT_TILE rows of each (sample-major). */
typedef struct {
  float *xn;   /* (T, obs) normalised observations */
  float *e;    /* (T, 3, h) token embeddings e_s, e_n, e_o */
  float *q, *k, *v, *o; /* (T, 3, h) queries, keys, values, A V */
  float *att;  /* (T, 3, 3) A */
  float *zhat; /* (T, 3, h) the LayerNorm's normalised input */
  float *rstd; /* (T, 3) 1 / sqrt(var + eps) */
  float *f;    /* (T, 4h) the head's input Z_0, Z_1, Z_2, e_s */
  float *hid;  /* (T, h) tanh of the head's first layer */
} FitCache;

static int64_t fitTileFloats(int32_t obs, int32_t h) {
  return (int64_t)FIT_TILE * (obs + 6 * FIT_TOKENS * h + FIT_TOKENS * FIT_TOKENS + FIT_TOKENS + 4 * h + h);
}

/* floats of the cache of n samples (whole tiles) */
int64_t actorFitCacheFloats(int32_t n, int32_t obs, int32_t h) {
  return (int64_t)((n + FIT_TILE - 1) / FIT_TILE) * fitTileFloats(obs, h);
}

static FitCache fitCacheAt(float *base, int32_t obs, int32_t h) {
  const int64_t t = FIT_TILE, th = t * FIT_TOKENS * h;
  FitCache c;
  c.xn = base;
  c.e = c.xn + t * obs;
  c.q = c.e + th;
  c.k = c.q + th;
  c.v = c.k + th;
  c.o = c.v + th;
  c.zhat = c.o + th;
  c.att = c.zhat + th;
  c.rstd = c.att + t * FIT_TOKENS * FIT_TOKENS;
  c.f = c.rstd + t * FIT_TOKENS;
  c.hid = c.f + t * 4 * h;
  return c;
}

/* ------------------------------------------------------------------------------------------------ a pass -- */

typedef struct {
  int32_t h;
  FitDims dims;
  const float *const *p;
  /* the weights transposed (in, out), rows fitPad(out) apart, and the biases, zero-padded to fitPad(out) */
  float *wt[FIT_TOKENS], *wqt, *wkt, *wvt, *wat, *w1t, *w2t;
  float *bias[FIT_TOKENS], *b1, *b2;
  float *den; /* std + eps (obs) */
  float scale;
} FitNet;

/* one tile of `rows` samples forward: obs (rows, obs) -> cache, raw (rows, 4) */
FIT_CLONES static void fitTileForward(const FitNet *net, int32_t rows, const float *obs, FitCache c, float *raw,
                                      float *u) {
  const int32_t h = net->h, nobs = net->dims.obs, th = FIT_TOKENS * h, h4 = 4 * h;
  const float *const *p = net->p;
  const float *mean = p[P_MEAN], *den = net->den;
  for (int32_t r = 0; r < rows; r++)
    for (int32_t i = 0; i < nobs; i++) c.xn[r * nobs + i] = (obs[(int64_t)r * nobs + i] - mean[i]) / den[i];
  for (int tok = 0; tok < FIT_TOKENS; tok++) {
    float *e = c.e + tok * h;
    linForward(rows, net->dims.size[tok], h, c.xn + net->dims.start[tok], nobs, net->wt[tok], net->bias[tok], e, th);
    for (int32_t r = 0; r < rows; r++) fitTanhAll(e + r * th, h);
  }
  const int32_t tr = rows * FIT_TOKENS;
  linForward(tr, h, h, c.e, h, net->wqt, NULL, c.q, h);
  linForward(tr, h, h, c.e, h, net->wkt, NULL, c.k, h);
  linForward(tr, h, h, c.e, h, net->wvt, NULL, c.v, h);
  for (int32_t r = 0; r < rows; r++) {
    const float *q = c.q + r * th, *k = c.k + r * th, *v = c.v + r * th;
    float *att = c.att + r * FIT_TOKENS * FIT_TOKENS, *o = c.o + r * th;
    for (int a = 0; a < FIT_TOKENS; a++) {
      float s[FIT_TOKENS], top = -INFINITY, sum = 0.0f;
      for (int b = 0; b < FIT_TOKENS; b++) {
        s[b] = fitDot(q + a * h, k + b * h, h) * net->scale;
        top = s[b] > top ? s[b] : top;
      }
      FitVec shifted = {0}; /* the scores less their maximum, in lanes 0-2 */
      for (int b = 0; b < FIT_TOKENS; b++) shifted[b] = s[b] - top;
      FitVec w = vecExp(shifted);
      for (int b = 0; b < FIT_TOKENS; b++) sum += w[b];
      for (int b = 0; b < FIT_TOKENS; b++) att[a * FIT_TOKENS + b] = w[b] / sum;
      fitMix(o + a * h, att[a * FIT_TOKENS], v, att[a * FIT_TOKENS + 1], v + h, att[a * FIT_TOKENS + 2], v + 2 * h, h);
    }
  }
  linForward(tr, h, h, c.o, h, net->wat, NULL, u, h); /* Y = (A V) Wa^T */
  const float *gamma = p[P_GAMMA], *beta = p[P_BETA];
  for (int32_t t = 0; t < tr; t++) {
    float *ut = u + t * h, *zh = c.zhat + t * h;
    const float *et = c.e + t * h;
    for (int32_t j = 0; j < h; j++) ut[j] += et[j];
    float mu = fitDot(ut, NULL, h) / (float)h;
    for (int32_t j = 0; j < h; j++) zh[j] = ut[j] - mu;
    float rstd = 1.0f / sqrtf(fitDot(zh, zh, h) / (float)h + LAYERNORM_EPS);
    c.rstd[t] = rstd;
    float *z = c.f + (t / FIT_TOKENS) * h4 + (t % FIT_TOKENS) * h;
    for (int32_t j = 0; j < h; j++) {
      zh[j] *= rstd;
      z[j] = zh[j] * gamma[j] + beta[j];
    }
  }
  for (int32_t r = 0; r < rows; r++) memcpy(c.f + r * h4 + th, c.e + r * th, sizeof(float) * (size_t)h);
  linForward(rows, h4, h, c.f, h4, net->w1t, net->b1, c.hid, h);
  fitTanhAll(c.hid, rows * h);
  linForward(rows, h, FIT_OUT, c.hid, h, net->w2t, net->b2, raw, FIT_OUT);
}

/* The gradient sums of one thread, laid out as the parameters (FitGrads.at[P_*]). */
typedef struct {
  float *at[FIT_PARAMS];
} FitGrads;

/* scratch of a tile's backward pass, FIT_TILE rows of each */
typedef struct {
  float *dhid, *df, *du, *de, *dq, *dk, *dv, *dob;
} FitScratch;

/* one tile backward: draw (rows, 4) = dL/draw, the tile's cache -> g += the parameters' gradients */
FIT_CLONES static void fitTileBackward(const FitNet *net, int32_t rows, FitCache c, const float *draw,
                                       FitScratch s, FitGrads *g) {
  const int32_t h = net->h, nobs = net->dims.obs, th = FIT_TOKENS * h, h4 = 4 * h, tr = rows * FIT_TOKENS;
  const float *const *p = net->p;
  linWeightGrad(rows, h, FIT_OUT, draw, FIT_OUT, c.hid, h, g->at[P_W2], g->at[P_B2]);
  linInputGrad(rows, h, FIT_OUT, draw, FIT_OUT, p[P_W2], s.dhid, h, 0);
  for (int32_t i = 0; i < rows * h; i++) s.dhid[i] *= 1.0f - c.hid[i] * c.hid[i];
  linWeightGrad(rows, h4, h, s.dhid, h, c.f, h4, g->at[P_W1], g->at[P_B1]);
  linInputGrad(rows, h4, h, s.dhid, h, p[P_W1], s.df, h4, 0);
  /* LayerNorm: dU = rstd (dZhat - mean(dZhat) - Zhat mean(dZhat Zhat)), dZhat = dZ gamma */
  const float *gamma = p[P_GAMMA];
  float *dgamma = g->at[P_GAMMA], *dbeta = g->at[P_BETA];
  for (int32_t t = 0; t < tr; t++) {
    const float *dz = s.df + (t / FIT_TOKENS) * h4 + (t % FIT_TOKENS) * h, *zh = c.zhat + t * h;
    float *du = s.du + t * h;
    for (int32_t j = 0; j < h; j++) {
      dgamma[j] += dz[j] * zh[j];
      dbeta[j] += dz[j];
      du[j] = dz[j] * gamma[j];
    }
    float m1 = fitDot(du, NULL, h) / (float)h, m2 = fitDot(du, zh, h) / (float)h;
    for (int32_t j = 0; j < h; j++) du[j] = c.rstd[t] * (du[j] - m1 - zh[j] * m2);
  }
  /* the residual: dE = dU (+ the head's e_s), and Y = O Wa^T */
  memcpy(s.de, s.du, sizeof(float) * (size_t)(tr * h));
  for (int32_t r = 0; r < rows; r++)
    for (int32_t j = 0; j < h; j++) s.de[r * th + j] += s.df[r * h4 + th + j];
  linWeightGrad(tr, h, h, s.du, h, c.o, h, g->at[P_WA], NULL);
  linInputGrad(tr, h, h, s.du, h, p[P_WA], s.dob, h, 0);
  /* attention: G = dO V^T, dS = A (G - rowsum(A G)) scale, dQ = dS K, dK = dS^T Q, dV = A^T dO */
  for (int32_t r = 0; r < rows; r++) {
    const float *q = c.q + r * th, *k = c.k + r * th, *v = c.v + r * th, *dob = s.dob + r * th;
    const float *att = c.att + r * FIT_TOKENS * FIT_TOKENS;
    float *dq = s.dq + r * th, *dk = s.dk + r * th, *dv = s.dv + r * th;
    float ds[FIT_TOKENS][FIT_TOKENS];
    for (int a = 0; a < FIT_TOKENS; a++) {
      float gab[FIT_TOKENS], dot = 0.0f;
      for (int b = 0; b < FIT_TOKENS; b++) {
        float acc = fitDot(dob + a * h, v + b * h, h);
        gab[b] = acc;
        dot += acc * att[a * FIT_TOKENS + b];
      }
      for (int b = 0; b < FIT_TOKENS; b++) ds[a][b] = att[a * FIT_TOKENS + b] * (gab[b] - dot) * net->scale;
    }
    for (int b = 0; b < FIT_TOKENS; b++) {
      fitMix(dv + b * h, att[b], dob, att[FIT_TOKENS + b], dob + h, att[2 * FIT_TOKENS + b], dob + 2 * h, h);
      fitMix(dk + b * h, ds[0][b], q, ds[1][b], q + h, ds[2][b], q + 2 * h, h);
      fitMix(dq + b * h, ds[b][0], k, ds[b][1], k + h, ds[b][2], k + 2 * h, h);
    }
  }
  linWeightGrad(tr, h, h, s.dq, h, c.e, h, g->at[P_WQ], NULL);
  linWeightGrad(tr, h, h, s.dk, h, c.e, h, g->at[P_WK], NULL);
  linWeightGrad(tr, h, h, s.dv, h, c.e, h, g->at[P_WV], NULL);
  linInputGrad(tr, h, h, s.dq, h, p[P_WQ], s.de, h, 1);
  linInputGrad(tr, h, h, s.dk, h, p[P_WK], s.de, h, 1);
  linInputGrad(tr, h, h, s.dv, h, p[P_WV], s.de, h, 1);
  /* the encoders: dPre = dE (1 - E^2) */
  static const int weight[FIT_TOKENS] = {P_WS, P_WN, P_WO};
  for (int tok = 0; tok < FIT_TOKENS; tok++) {
    float *de = s.de + tok * h;
    const float *e = c.e + tok * h;
    for (int32_t r = 0; r < rows; r++)
      for (int32_t j = 0; j < h; j++) de[r * th + j] *= 1.0f - e[r * th + j] * e[r * th + j];
    linWeightGrad(rows, net->dims.size[tok], h, de, th, c.xn + net->dims.start[tok], nobs, g->at[weight[tok]],
                  g->at[weight[tok] + 1]);
  }
}

/* ----------------------------------------------------------------------------------------------- threads -- */

typedef struct {
  const FitNet *net;
  int32_t n, tile0, tile1; /* this worker's tiles [tile0, tile1) of n samples */
  const float *obs, *draw;
  float *cache, *raw;
  float *work; /* forward: u (T, 3, h); backward: FitScratch */
  FitGrads grads;
} FitJob;

static int32_t fitRows(const FitJob *job, int32_t tile) {
  int32_t rows = job->n - tile * FIT_TILE;
  return rows < FIT_TILE ? rows : FIT_TILE;
}

static void *fitForwardJob(void *arg) {
  FitJob *job = arg;
  const FitNet *net = job->net;
  int64_t tile_floats = fitTileFloats(net->dims.obs, net->h);
  for (int32_t tile = job->tile0; tile < job->tile1; tile++) {
    int64_t row0 = (int64_t)tile * FIT_TILE;
    fitTileForward(net, fitRows(job, tile), job->obs + row0 * net->dims.obs,
                   fitCacheAt(job->cache + tile * tile_floats, net->dims.obs, net->h), job->raw + row0 * FIT_OUT,
                   job->work);
  }
  return NULL;
}

static void *fitBackwardJob(void *arg) {
  FitJob *job = arg;
  const FitNet *net = job->net;
  const int64_t t = FIT_TILE, th = t * FIT_TOKENS * net->h, tile_floats = fitTileFloats(net->dims.obs, net->h);
  FitScratch s;
  s.dhid = job->work;
  s.df = s.dhid + t * net->h;
  s.du = s.df + t * 4 * net->h;
  s.de = s.du + th;
  s.dq = s.de + th;
  s.dk = s.dq + th;
  s.dv = s.dk + th;
  s.dob = s.dv + th;
  for (int32_t tile = job->tile0; tile < job->tile1; tile++)
    fitTileBackward(net, fitRows(job, tile), fitCacheAt(job->cache + tile * tile_floats, net->dims.obs, net->h),
                    job->draw + (int64_t)tile * FIT_TILE * FIT_OUT, s, &job->grads);
  return NULL;
}

static int64_t fitScratchFloats(int32_t h) { return (int64_t)FIT_TILE * (h + 4 * h + 6 * FIT_TOKENS * h); }

static void fitSizes(int32_t h, const FitDims *d, int64_t size[FIT_PARAMS]) {
  for (int tok = 0; tok < FIT_TOKENS; tok++) {
    size[2 * tok] = (int64_t)h * d->size[tok];
    size[2 * tok + 1] = h;
  }
  size[P_WQ] = size[P_WK] = size[P_WV] = size[P_WA] = (int64_t)h * h;
  size[P_GAMMA] = size[P_BETA] = h;
  size[P_W1] = (int64_t)4 * h * h;
  size[P_B1] = h;
  size[P_W2] = (int64_t)FIT_OUT * h;
  size[P_B2] = FIT_OUT;
}

/* w (out, in) -> wt (in, fitPad(out)), zero beyond out; returns the float after wt */
static float *fitTranspose(const float *w, int32_t out, int32_t in, float *wt) {
  const int32_t pad = fitPad(out);
  memset(wt, 0, sizeof(float) * (size_t)in * (size_t)pad);
  for (int32_t o = 0; o < out; o++)
    for (int32_t i = 0; i < in; i++) wt[(int64_t)i * pad + o] = w[(int64_t)o * in + i];
  return wt + (int64_t)in * pad;
}

/* b (n) -> a zero-padded copy fitPad(n) long; returns the float after it */
static float *fitPadded(const float *b, int32_t n, float *to) {
  memset(to, 0, sizeof(float) * (size_t)fitPad(n));
  memcpy(to, b, sizeof(float) * (size_t)n);
  return to + fitPad(n);
}

/* the net of one call, its transposed weights in one block (returned, for free()); NULL when out of memory */
static float *fitNet(FitNet *net, int32_t h, const int32_t *dims, const float *const *params) {
  net->h = h;
  net->p = params;
  net->dims.obs = dims[0];
  const int64_t ph = fitPad(h);
  /* den; Wq, Wk, Wv, Wa, W1 (8h rows), b1 and the encoders' three biases; W2 (h rows), b2; then the encoders */
  int64_t total = dims[0] + (8 * h + 4) * ph + (h + 1) * (int64_t)fitPad(FIT_OUT);
  for (int tok = 0; tok < FIT_TOKENS; tok++) {
    net->dims.start[tok] = dims[1 + 2 * tok];
    net->dims.size[tok] = dims[2 + 2 * tok];
    total += (int64_t)dims[2 + 2 * tok] * ph;
  }
  float *block = malloc(sizeof(float) * (size_t)total), *at = block;
  if (!block) return NULL;
  for (int tok = 0; tok < FIT_TOKENS; tok++) {
    net->wt[tok] = at;
    at = fitTranspose(params[2 * tok], h, net->dims.size[tok], at);
    net->bias[tok] = at;
    at = fitPadded(params[2 * tok + 1], h, at);
  }
  float **square[4] = {&net->wqt, &net->wkt, &net->wvt, &net->wat};
  for (int i = 0; i < 4; i++) {
    *square[i] = at;
    at = fitTranspose(params[P_WQ + i], h, h, at);
  }
  net->w1t = at;
  at = fitTranspose(params[P_W1], h, 4 * h, at);
  net->b1 = at;
  at = fitPadded(params[P_B1], h, at);
  net->w2t = at;
  at = fitTranspose(params[P_W2], FIT_OUT, h, at);
  net->b2 = at;
  at = fitPadded(params[P_B2], FIT_OUT, at);
  net->den = at;
  for (int32_t i = 0; i < dims[0]; i++) net->den[i] = params[P_STD][i] + NORM_EPS;
  net->scale = 1.0f / sqrtf((float)h);
  return block;
}

/* run `body` over the tiles on `threads` threads (the caller's is one, none more than tiles); returns the
 * threads used */
static int fitRun(FitJob *jobs, int32_t threads, int32_t n, void *(*body)(void *)) {
  int32_t tiles = (n + FIT_TILE - 1) / FIT_TILE;
  if (threads > tiles) threads = tiles > 0 ? tiles : 1;
  pthread_t ids[64];
  int started[64] = {0};
  for (int32_t w = 0; w < threads; w++) {
    jobs[w].n = n;
    jobs[w].tile0 = (int32_t)((int64_t)tiles * w / threads);
    jobs[w].tile1 = (int32_t)((int64_t)tiles * (w + 1) / threads);
  }
  for (int32_t w = 1; w < threads; w++) started[w] = pthread_create(&ids[w], NULL, body, &jobs[w]) == 0;
  body(&jobs[0]);
  for (int32_t w = 1; w < threads; w++) {
    if (started[w])
      pthread_join(ids[w], NULL);
    else
      body(&jobs[w]); /* no thread to be had: this one does the share */
  }
  return threads;
}

static int32_t fitThreads(int32_t threads) { return threads < 1 ? 1 : threads > 64 ? 64 : threads; }

/* obs (n, obs) raw observations -> raw (n, 4) outputs; cache (actorFitCacheFloats) for actorFitBackward.
 * Returns 0, or -1 when out of memory. */
int32_t actorFitForward(int32_t n, int32_t h, int32_t threads, const int32_t *dims, const float *const *params,
                        const float *obs, float *cache, float *raw) {
  FitNet net;
  float *block = fitNet(&net, h, dims, params);
  threads = fitThreads(threads);
  int64_t work = (int64_t)FIT_TILE * FIT_TOKENS * h;
  float *scratch = malloc(sizeof(float) * (size_t)(work * threads));
  if (!block || !scratch) {
    free(block);
    free(scratch);
    return -1;
  }
  FitJob jobs[64];
  for (int32_t w = 0; w < threads; w++)
    jobs[w] = (FitJob){.net = &net, .obs = obs, .cache = cache, .raw = raw, .work = scratch + w * work};
  fitRun(jobs, threads, n, fitForwardJob);
  free(scratch);
  free(block);
  return 0;
}

/* draw (n, 4) = dL/draw and actorFitForward's cache -> grads[16] (the parameters' shapes), overwritten.
 * Returns 0, or -1 when out of memory. */
int32_t actorFitBackward(int32_t n, int32_t h, int32_t threads, const int32_t *dims, const float *const *params,
                         const float *cache, const float *draw, float *const *grads) {
  FitNet net;
  float *block = fitNet(&net, h, dims, params);
  threads = fitThreads(threads);
  int64_t size[FIT_PARAMS], gtotal = 0, work = fitScratchFloats(h);
  fitSizes(h, &net.dims, size);
  for (int i = 0; i < FIT_PARAMS; i++) gtotal += size[i];
  float *scratch = malloc(sizeof(float) * (size_t)((work + gtotal) * threads));
  if (!block || !scratch) {
    free(block);
    free(scratch);
    return -1;
  }
  memset(scratch, 0, sizeof(float) * (size_t)((work + gtotal) * threads));
  FitJob jobs[64];
  for (int32_t w = 0; w < threads; w++) {
    float *mine = scratch + w * (work + gtotal);
    jobs[w] = (FitJob){.net = &net, .draw = draw, .cache = (float *)cache, .work = mine};
    float *at = mine + work;
    for (int i = 0; i < FIT_PARAMS; i++) {
      jobs[w].grads.at[i] = at;
      at += size[i];
    }
  }
  int32_t used = fitRun(jobs, threads, n, fitBackwardJob);
  for (int i = 0; i < FIT_PARAMS; i++) {
    memcpy(grads[i], jobs[0].grads.at[i], sizeof(float) * (size_t)size[i]);
    for (int32_t w = 1; w < used; w++)
      for (int64_t j = 0; j < size[i]; j++) grads[i][j] += jobs[w].grads.at[i][j];
  }
  free(scratch);
  free(block);
  return 0;
}
