/*
 * learn_core.c - the LEARN policy core (see learn_core.h for the math and the contract).
 * Pure C11, float32, no heap; the only library calls are expf, sqrtf, cosf, sinf, fabsf, fmaf (tanhf).
 */
#define LEARN_WEIGHTS_DEFINE_ARRAYS
#include "learn_core.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#if LEARN_WEIGHTS_OBS_DIM != LEARN_OBS_DIM
#error "learn_weights.h was generated for another observation layout"
#endif
#if LEARN_BLOCK_ROWS != 8 || (LEARN_HIDDEN % LEARN_BLOCK_ROWS) != 0
#error "learn_weights.h: the hidden width must be a multiple of the 8-row weight blocks"
#endif

/* Fused multiply-add where the hardware has it (Cortex-M4F vfma, x86 with FMA): the host
 * library and the MCU build then round the dot products identically. */
#if defined(__FP_FAST_FMAF)
#define LEARN_FMA(a, b, c) fmaf((a), (b), (c))
#else
#define LEARN_FMA(a, b, c) ((c) + (a) * (b))
#endif

static float clampf(float v, float lo, float hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

/* y = W x + b for W (n_out, n_in) row-major; four rows share each load of x. Every row is
 * accumulated in input order with one fused multiply-add per term. */
static void matvec(const float *w, const float *b, const float *x, int n_out, int n_in, float *y) {
  int o = 0;
  for (; o + 4 <= n_out; o += 4) {
    const float *w0 = w + (size_t)o * (size_t)n_in;
    const float *w1 = w0 + n_in;
    const float *w2 = w1 + n_in;
    const float *w3 = w2 + n_in;
    float a0 = 0.0f, a1 = 0.0f, a2 = 0.0f, a3 = 0.0f;
    for (int i = 0; i < n_in; i++) {
      const float xi = x[i];
      a0 = LEARN_FMA(w0[i], xi, a0);
      a1 = LEARN_FMA(w1[i], xi, a1);
      a2 = LEARN_FMA(w2[i], xi, a2);
      a3 = LEARN_FMA(w3[i], xi, a3);
    }
    y[o] = a0;
    y[o + 1] = a1;
    y[o + 2] = a2;
    y[o + 3] = a3;
  }
  for (; o < n_out; o++) {
    const float *wr = w + (size_t)o * (size_t)n_in;
    float a = 0.0f;
    for (int i = 0; i < n_in; i++) {
      a = LEARN_FMA(wr[i], x[i], a);
    }
    y[o] = a;
  }
  if (b != NULL) {
    for (int k = 0; k < n_out; k++) {
      y[k] += b[k];
    }
  }
}

/* The same for a matrix exported in row blocks of eight, interleaved (LEARN_BLOCK_ROWS in
 * learn_weights.h): element (r, i) sits at ((r / 8) * n_in + i) * 8 + r % 8, so one pointer walks
 * the block and eight accumulators share each x[i] (~2.5 instructions per multiply-add on the M4). */
static void matvecBlocked(const float *w, const float *b, const float *x, int n_out, int n_in, float *y) {
  for (int o = 0; o < n_out; o += LEARN_BLOCK_ROWS) {
    const float *wb = w + (size_t)o * (size_t)n_in;
    float a0 = 0.0f, a1 = 0.0f, a2 = 0.0f, a3 = 0.0f, a4 = 0.0f, a5 = 0.0f, a6 = 0.0f, a7 = 0.0f;
    int i = 0;
    for (; i + 2 <= n_in; i += 2) { /* two inputs per iteration: less loop overhead */
      const float xi = x[i];
      const float xj = x[i + 1];
      a0 = LEARN_FMA(wb[0], xi, a0);
      a1 = LEARN_FMA(wb[1], xi, a1);
      a2 = LEARN_FMA(wb[2], xi, a2);
      a3 = LEARN_FMA(wb[3], xi, a3);
      a4 = LEARN_FMA(wb[4], xi, a4);
      a5 = LEARN_FMA(wb[5], xi, a5);
      a6 = LEARN_FMA(wb[6], xi, a6);
      a7 = LEARN_FMA(wb[7], xi, a7);
      a0 = LEARN_FMA(wb[8], xj, a0);
      a1 = LEARN_FMA(wb[9], xj, a1);
      a2 = LEARN_FMA(wb[10], xj, a2);
      a3 = LEARN_FMA(wb[11], xj, a3);
      a4 = LEARN_FMA(wb[12], xj, a4);
      a5 = LEARN_FMA(wb[13], xj, a5);
      a6 = LEARN_FMA(wb[14], xj, a6);
      a7 = LEARN_FMA(wb[15], xj, a7);
      wb += 2 * LEARN_BLOCK_ROWS;
    }
    if (i < n_in) {
      const float xi = x[i];
      a0 = LEARN_FMA(wb[0], xi, a0);
      a1 = LEARN_FMA(wb[1], xi, a1);
      a2 = LEARN_FMA(wb[2], xi, a2);
      a3 = LEARN_FMA(wb[3], xi, a3);
      a4 = LEARN_FMA(wb[4], xi, a4);
      a5 = LEARN_FMA(wb[5], xi, a5);
      a6 = LEARN_FMA(wb[6], xi, a6);
      a7 = LEARN_FMA(wb[7], xi, a7);
    }
    float *yo = &y[o];
    yo[0] = a0;
    yo[1] = a1;
    yo[2] = a2;
    yo[3] = a3;
    yo[4] = a4;
    yo[5] = a5;
    yo[6] = a6;
    yo[7] = a7;
  }
  if (b != NULL) {
    for (int k = 0; k < n_out; k++) {
      y[k] += b[k];
    }
  }
}

static float dot(const float *a, const float *b, int n) {
  float s = 0.0f;
  for (int i = 0; i < n; i++) {
    s = LEARN_FMA(a[i], b[i], s);
  }
  return s;
}

/* tanh through one expf: tanh|x| = 1 - 2 / (exp(2|x|) + 1), absolute error below 1e-7 (checked
 * against torch by the parity tests); about half the instructions of newlib's tanhf (expm1f) on
 * the M4. Build with -DLEARN_USE_LIBM_TANH to use tanhf instead. */
static float tanhEncoder(float x) {
#ifdef LEARN_USE_LIBM_TANH
  return tanhf(x);
#else
  const float ax = fabsf(x);
  if (ax > 9.0f) { /* 1 - tanh(9) < 3e-8: 1.0f */
    return x > 0.0f ? 1.0f : -1.0f;
  }
  const float t = 1.0f - 2.0f / (expf(2.0f * ax) + 1.0f);
  return x < 0.0f ? -t : t;
#endif
}

static void tanhInPlace(float *v, int n) {
  for (int i = 0; i < n; i++) {
    v[i] = tanhEncoder(v[i]);
  }
}

/* Encode one token: normalise the raw part of the observation, linear + tanh, cache projections. */
static void encodeToken(learn_token_t *tok, const float *raw, int offset, int dim, const float *w,
                        const float *b) {
  float x[LEARN_TOF_DIM]; /* the widest part */
  for (int i = 0; i < dim; i++) {
    x[i] = (raw[i] - learnWeightObsMean[offset + i]) * learnWeightObsInvStd[offset + i];
  }
  matvecBlocked(w, b, x, LEARN_HIDDEN, dim, tok->e);
  tanhInPlace(tok->e, LEARN_HIDDEN);
  matvecBlocked(learnWeightAttnG, NULL, tok->e, LEARN_HIDDEN, LEARN_HIDDEN, tok->u);
  matvecBlocked(learnWeightAttnF, NULL, tok->e, LEARN_HIDDEN, LEARN_HIDDEN, tok->w);
}

static void defaultParams(learn_params_t *p) {
  p->thrust_offset = 0.0f;
  p->ablate_neighbors = 0;
  p->tof_alpha = 1.0f;
  p->stale_ms = LEARN_DEFAULT_STALE_MS;
  p->neighbor_timeout_ms = (uint16_t)LEARN_NEIGHBOR_TIMEOUT_MS;
}

void learnCoreInit(learn_ctx_t *ctx) {
  memset(ctx, 0, sizeof(*ctx));
  defaultParams(&ctx->params);
  for (int i = 0; i < LEARN_TOF_DIM; i++) {
    ctx->tof_m[i] = LEARN_TOF_MAX_RANGE_M;
    ctx->tof_mm[i] = (int16_t)(LEARN_TOF_MAX_RANGE_M * 1000.0f);
  }
  ctx->self_id = -1;
  ctx->nbr_dirty = 1;
  ctx->tof_dirty = 1;
  ctx->mode = LEARN_MODE_IDLE;
}

void learnCoreSetParams(learn_ctx_t *ctx, const learn_params_t *params) {
  ctx->params = *params;
}

/* Ranges in metres: clip to [0, max], then the exponential filter (learn_hil.onboard.observation.filter_tof). */
void learnCoreConfigure(learn_ctx_t *ctx, float thrust_offset, uint8_t ablate_neighbors, float tof_alpha,
                        uint16_t stale_ms) {
  ctx->params.thrust_offset = thrust_offset;
  ctx->params.ablate_neighbors = ablate_neighbors;
  ctx->params.tof_alpha = tof_alpha;
  ctx->params.stale_ms = stale_ms;
}

void learnCoreSetTofMeters(learn_ctx_t *ctx, const float m[LEARN_TOF_DIM]) {
  const float a = clampf(ctx->params.tof_alpha, 0.0f, 1.0f);
  const float b = 1.0f - a;
  for (int i = 0; i < LEARN_TOF_DIM; i++) {
    const float r = clampf(m[i], 0.0f, LEARN_TOF_MAX_RANGE_M);
    ctx->tof_m[i] = ctx->tof_seen ? a * r + b * ctx->tof_m[i] : r;
  }
  ctx->tof_seen = 1;
  ctx->tof_dirty = 1;
  ctx->tof_frames++;
}

/* A frame in mm: m = mm / 1000, zones with a status other than 5 or 9 read the max range, clip. */
void learnCoreSetTofFrame(learn_ctx_t *ctx, const int16_t mm[LEARN_TOF_DIM], const uint8_t *status) {
  float m[LEARN_TOF_DIM];
  for (int i = 0; i < LEARN_TOF_DIM; i++) {
    const int valid = status == NULL || status[i] == LEARN_TOF_VALID_STATUS_A ||
                      status[i] == LEARN_TOF_VALID_STATUS_B;
    m[i] = valid ? clampf((float)mm[i] / 1000.0f, 0.0f, LEARN_TOF_MAX_RANGE_M) : LEARN_TOF_MAX_RANGE_M;
    ctx->tof_mm[i] = mm[i];
  }
  learnCoreSetTofMeters(ctx, m);
}

void learnCoreNeighborUpdate(learn_ctx_t *ctx, uint8_t id, const float pos_m[3], const float vel_mps[3],
                             uint32_t now_ms) {
  if ((int32_t)id == ctx->self_id) {
    return; /* a drone never stores itself */
  }
  int slot = -1;
  for (int i = 0; i < LEARN_NEIGHBOR_TABLE_SIZE && slot < 0; i++) {
    if (ctx->table[i].used && ctx->table[i].id == id) {
      slot = i;
    }
  }
  for (int i = 0; i < LEARN_NEIGHBOR_TABLE_SIZE && slot < 0; i++) {
    if (!ctx->table[i].used) {
      slot = i;
    }
  }
  if (slot < 0) { /* table full: forget the entry heard longest ago */
    slot = 0;
    for (int i = 1; i < LEARN_NEIGHBOR_TABLE_SIZE; i++) {
      if ((uint32_t)(now_ms - ctx->table[i].heard_ms) > (uint32_t)(now_ms - ctx->table[slot].heard_ms)) {
        slot = i;
      }
    }
  }
  learn_neighbor_entry_t *e = &ctx->table[slot];
  e->id = id;
  e->used = 1;
  e->heard_ms = now_ms;
  for (int k = 0; k < 3; k++) {
    e->pos_m[k] = pos_m[k];
    e->vel_mps[k] = vel_mps[k];
  }
  ctx->nbr_dirty = 1;
  ctx->nbr_updates++;
}

void learnCoreNeighborUpdateBatch(learn_ctx_t *ctxs, int32_t n_packets, const int32_t *drones,
                                  const uint8_t *ids, const float *pos_m, const float *vel_mps,
                                  uint32_t now_ms) {
  for (int32_t k = 0; k < n_packets; k++) {
    learnCoreNeighborUpdate(&ctxs[drones[k]], ids[k], &pos_m[3 * k], &vel_mps[3 * k], now_ms);
  }
}

void learnCoreSetNeighborObs(learn_ctx_t *ctx, const float obs[LEARN_NEIGHBOR_DIM]) {
  memcpy(ctx->nbr_direct, obs, sizeof(ctx->nbr_direct));
  ctx->nbr_direct_active = 1;
  ctx->nbr_dirty = 1;
}

void learnCoreSetSelfId(learn_ctx_t *ctx, int32_t id) {
  ctx->self_id = id;
}

static void placeholder(float *slot6) {
  slot6[0] = LEARN_NEIGHBOR_PLACEHOLDER_DP_X_M;
  slot6[1] = LEARN_NEIGHBOR_PLACEHOLDER_DP_Y_M;
  slot6[2] = LEARN_NEIGHBOR_PLACEHOLDER_DP_Z_M;
  slot6[3] = 0.0f;
  slot6[4] = 0.0f;
  slot6[5] = 0.0f;
}

/* A world-frame vector u into the heading frame of a yaw with cosine c and sine sn: Rz(-yaw) u. */
static void turnToHeading(float u[3], float c, float sn) {
  const float u0 = u[0];
  u[0] = c * u0 + sn * u[1];
  u[1] = c * u[1] - sn * u0;
}

/* Drop entries not heard for neighbor_timeout_ms; returns 1 when one was dropped. */
static int ageTable(learn_ctx_t *ctx, uint32_t now_ms) {
  int dropped = 0;
  for (int i = 0; i < LEARN_NEIGHBOR_TABLE_SIZE; i++) {
    learn_neighbor_entry_t *e = &ctx->table[i];
    if (e->used && (uint32_t)(now_ms - e->heard_ms) > (uint32_t)ctx->params.neighbor_timeout_ms) {
      e->used = 0;
      dropped = 1;
    }
  }
  return dropped;
}

/* The K = 2 nearest entries by |dp| (ties: lower id first), dp and dv turned into the heading frame of
 * the goal yaw, clipped; placeholder for missing. */
static void buildNeighborObs(learn_ctx_t *ctx, const float p_self[3], const float v_self[3], float yaw_goal) {
  int best[LEARN_NEIGHBOR_K];
  float best_d2[LEARN_NEIGHBOR_K];
  for (int k = 0; k < LEARN_NEIGHBOR_K; k++) {
    best[k] = -1;
    best_d2[k] = 0.0f;
  }
  if (!ctx->params.ablate_neighbors) {
    for (int i = 0; i < LEARN_NEIGHBOR_TABLE_SIZE; i++) {
      const learn_neighbor_entry_t *e = &ctx->table[i];
      if (!e->used) {
        continue;
      }
      const float dx = e->pos_m[0] - p_self[0];
      const float dy = e->pos_m[1] - p_self[1];
      const float dz = e->pos_m[2] - p_self[2];
      const float d2 = dx * dx + dy * dy + dz * dz;
      int pos = LEARN_NEIGHBOR_K;
      for (int k = LEARN_NEIGHBOR_K - 1; k >= 0; k--) {
        const int closer = best[k] < 0 || d2 < best_d2[k] ||
                           (d2 == best_d2[k] && e->id < ctx->table[best[k]].id);
        if (closer) {
          pos = k;
        }
      }
      if (pos < LEARN_NEIGHBOR_K) {
        for (int k = LEARN_NEIGHBOR_K - 1; k > pos; k--) {
          best[k] = best[k - 1];
          best_d2[k] = best_d2[k - 1];
        }
        best[pos] = i;
        best_d2[pos] = d2;
      }
    }
  }
  ctx->nbr_count = 0;
  const float c = cosf(yaw_goal);
  const float sn = sinf(yaw_goal);
  for (int k = 0; k < LEARN_NEIGHBOR_K; k++) {
    float *out = &ctx->nbr_obs[k * LEARN_NEIGHBOR_FEATURES];
    if (best[k] < 0) {
      placeholder(out);
      continue;
    }
    const learn_neighbor_entry_t *e = &ctx->table[best[k]];
    float dp[3], dv[3];
    for (int j = 0; j < 3; j++) {
      dp[j] = e->pos_m[j] - p_self[j];
      dv[j] = e->vel_mps[j] - v_self[j];
    }
    turnToHeading(dp, c, sn);
    turnToHeading(dv, c, sn);
    for (int j = 0; j < 3; j++) {
      out[j] = clampf(dp[j], -LEARN_NEIGHBOR_POS_CLIP_M, LEARN_NEIGHBOR_POS_CLIP_M);
      out[3 + j] = clampf(dv[j], -LEARN_NEIGHBOR_VEL_CLIP_MPS, LEARN_NEIGHBOR_VEL_CLIP_MPS);
    }
    ctx->nbr_count++;
  }
}

/* self (18), in the heading frame of the goal yaw: p - p_goal (norm capped at LEARN_GOAL_POS_ERROR_CLIP_M,
 * direction kept), v - v_goal, (Rz(-yaw_goal) R - I) row-major, omega - omega_goal (body). */
static void buildSelfObs(const float s[LEARN_STATE_DIM], const float g[LEARN_GOAL_DIM], float out[LEARN_SELF_DIM]) {
  for (int i = 0; i < 3; i++) {
    out[i] = s[i] - g[i];
    out[3 + i] = s[3 + i] - g[3 + i];
    out[15 + i] = s[10 + i] - g[9 + i];
  }
  const float dn = sqrtf(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
  if (dn > LEARN_GOAL_POS_ERROR_CLIP_M) {
    const float scale = LEARN_GOAL_POS_ERROR_CLIP_M / dn;
    out[0] *= scale;
    out[1] *= scale;
    out[2] *= scale;
  }
  const float c = cosf(g[12]);
  const float sn = sinf(g[12]);
  turnToHeading(&out[0], c, sn);
  turnToHeading(&out[3], c, sn);
  float qx = s[6], qy = s[7], qz = s[8], qw = s[9];
  const float n = sqrtf(qx * qx + qy * qy + qz * qz + qw * qw);
  if (n < 1e-6f) {
    qx = 0.0f;
    qy = 0.0f;
    qz = 0.0f;
    qw = 1.0f;
  } else {
    qx /= n;
    qy /= n;
    qz /= n;
    qw /= n;
  }
  const float r[9] = {
      1.0f - 2.0f * (qy * qy + qz * qz), 2.0f * (qx * qy - qz * qw), 2.0f * (qx * qz + qy * qw),
      2.0f * (qx * qy + qz * qw), 1.0f - 2.0f * (qx * qx + qz * qz), 2.0f * (qy * qz - qx * qw),
      2.0f * (qx * qz - qy * qw), 2.0f * (qy * qz + qx * qw), 1.0f - 2.0f * (qx * qx + qy * qy),
  };
  for (int j = 0; j < 3; j++) {
    const float r0 = r[j], r1 = r[3 + j];
    out[6 + j] = (c * r0 + sn * r1) - (j == 0 ? 1.0f : 0.0f);
    out[9 + j] = (c * r1 - sn * r0) - (j == 1 ? 1.0f : 0.0f);
    out[12 + j] = r[6 + j] - (j == 2 ? 1.0f : 0.0f);
  }
}

static void layerNorm(const float *in, float *out) {
  float mean = 0.0f;
  for (int i = 0; i < LEARN_HIDDEN; i++) {
    mean += in[i];
  }
  mean /= (float)LEARN_HIDDEN;
  float var = 0.0f;
  for (int i = 0; i < LEARN_HIDDEN; i++) {
    const float d = in[i] - mean;
    var = LEARN_FMA(d, d, var);
  }
  var /= (float)LEARN_HIDDEN;
  const float inv = 1.0f / sqrtf(var + 1e-6f);
  for (int i = 0; i < LEARN_HIDDEN; i++) {
    out[i] = (in[i] - mean) * inv * learnWeightLnGamma[i] + learnWeightLnBeta[i];
  }
}

uint8_t learnCoreStep(learn_ctx_t *ctx, const float state[LEARN_STATE_DIM], const float goal[LEARN_GOAL_DIM],
                      uint32_t now_ms, float thrust[LEARN_ACTION_DIM], float attention[LEARN_ATTENTION_DIM]) {
  /* obstacle token, only on a new ToF frame (the frame time is this step's time) */
  if (ctx->tof_dirty) {
    ctx->tof_dirty = 0;
    if (ctx->tof_seen) {
      ctx->tof_ms = now_ms;
    }
    encodeToken(&ctx->tok[2], ctx->tof_m, LEARN_TOF_OFFSET, LEARN_TOF_DIM, learnWeightTofW, learnWeightTofB);
    ctx->tof_encodes++;
  }

  /* neighbor token, only when the observation changes */
  if (!ctx->nbr_direct_active && ageTable(ctx, now_ms)) {
    ctx->nbr_dirty = 1;
  }
  if (ctx->ablate_applied != ctx->params.ablate_neighbors) {
    ctx->ablate_applied = ctx->params.ablate_neighbors;
    ctx->nbr_dirty = 1;
  }
  if (ctx->nbr_dirty) {
    ctx->nbr_dirty = 0;
    if (ctx->params.ablate_neighbors) {
      placeholder(&ctx->nbr_obs[0]);
      placeholder(&ctx->nbr_obs[LEARN_NEIGHBOR_FEATURES]);
      ctx->nbr_count = 0;
    } else if (ctx->nbr_direct_active) {
      memcpy(ctx->nbr_obs, ctx->nbr_direct, sizeof(ctx->nbr_obs));
      ctx->nbr_count = 0;
      for (int k = 0; k < LEARN_NEIGHBOR_K; k++) {
        const float *o = &ctx->nbr_obs[k * LEARN_NEIGHBOR_FEATURES];
        const int is_placeholder = o[0] == LEARN_NEIGHBOR_PLACEHOLDER_DP_X_M &&
                                   o[1] == LEARN_NEIGHBOR_PLACEHOLDER_DP_Y_M &&
                                   o[2] == LEARN_NEIGHBOR_PLACEHOLDER_DP_Z_M;
        ctx->nbr_count = (uint8_t)(ctx->nbr_count + (is_placeholder ? 0 : 1));
      }
    } else {
      buildNeighborObs(ctx, &state[0], &state[3], goal[12]);
    }
    encodeToken(&ctx->tok[1], ctx->nbr_obs, LEARN_NEIGHBOR_OFFSET, LEARN_NEIGHBOR_DIM, learnWeightNbrW,
                learnWeightNbrB);
    ctx->nbr_encodes++;
  }

  /* stale ToF: hover at the position (and goal yaw) of the first stale step */
  ctx->mode = LEARN_MODE_LEARN;
  const uint32_t tof_age = learnCoreTofAgeMs(ctx, now_ms);
  if (ctx->params.stale_ms > 0 && tof_age > ctx->params.stale_ms) {
    ctx->mode = LEARN_MODE_STALE_HOLD;
    if (!ctx->hold_active) {
      ctx->hold_active = 1;
      memset(ctx->hold_goal, 0, sizeof(ctx->hold_goal));
      ctx->hold_goal[0] = state[0];
      ctx->hold_goal[1] = state[1];
      ctx->hold_goal[2] = state[2];
      ctx->hold_goal[12] = goal[12];
    }
    goal = ctx->hold_goal;
  } else {
    ctx->hold_active = 0;
  }

  /* self token, every step */
  buildSelfObs(state, goal, ctx->self_obs);
  encodeToken(&ctx->tok[0], ctx->self_obs, LEARN_SELF_OFFSET, LEARN_SELF_DIM, learnWeightSelfW, learnWeightSelfB);

  /* attention over the three tokens: A_ij = softmax_j(u_i . e_j), Y_i = sum_j A_ij w_j */
  float head_in[LEARN_HEAD_IN];
  for (int i = 0; i < LEARN_ATTENTION_TOKENS; i++) {
    float s[LEARN_ATTENTION_TOKENS];
    float m = 0.0f;
    for (int j = 0; j < LEARN_ATTENTION_TOKENS; j++) {
      s[j] = dot(ctx->tok[i].u, ctx->tok[j].e, LEARN_HIDDEN);
      m = (j == 0 || s[j] > m) ? s[j] : m;
    }
    float sum = 0.0f;
    for (int j = 0; j < LEARN_ATTENTION_TOKENS; j++) {
      s[j] = expf(s[j] - m);
      sum += s[j];
    }
    for (int j = 0; j < LEARN_ATTENTION_TOKENS; j++) {
      ctx->attention[i * LEARN_ATTENTION_TOKENS + j] = s[j] / sum;
    }
    const float *a = &ctx->attention[i * LEARN_ATTENTION_TOKENS];
    float res[LEARN_HIDDEN];
    for (int h = 0; h < LEARN_HIDDEN; h++) {
      float y = a[0] * ctx->tok[0].w[h];
      y = LEARN_FMA(a[1], ctx->tok[1].w[h], y);
      y = LEARN_FMA(a[2], ctx->tok[2].w[h], y);
      res[h] = ctx->tok[i].e[h] + y;
    }
    layerNorm(res, &head_in[i * LEARN_HIDDEN]);
  }
  memcpy(&head_in[3 * LEARN_HIDDEN], ctx->tok[0].e, sizeof(float) * LEARN_HIDDEN);

  /* head */
  float hid[LEARN_HIDDEN];
  float act[LEARN_ACTION_DIM];
  matvecBlocked(learnWeightHead1W, learnWeightHead1B, head_in, LEARN_HIDDEN, LEARN_HEAD_IN, hid);
  tanhInPlace(hid, LEARN_HIDDEN);
  matvec(learnWeightHead2W, learnWeightHead2B, hid, LEARN_ACTION_DIM, LEARN_HIDDEN, act);
  for (int k = 0; k < LEARN_ACTION_DIM; k++) {
    ctx->thrust[k] = clampf(0.5f * (clampf(act[k], -1.0f, 1.0f) + 1.0f) + ctx->params.thrust_offset, 0.0f, 1.0f);
    thrust[k] = ctx->thrust[k];
  }
  memcpy(attention, ctx->attention, sizeof(ctx->attention));

  ctx->steps++;
  ctx->last_step_ms = now_ms;
  return ctx->mode;
}

/* One row of a batch / sequence: optional new inputs, then the step. */
static void stepRow(learn_ctx_t *ctx, size_t r, const float *states, const float *goals, const uint32_t *now_ms,
                    const int16_t *tof_mm, const uint8_t *tof_new, const float *nbr_obs, const uint8_t *nbr_new,
                    float *thrust, float *attention, float *nbr_out, uint8_t *modes) {
  if (tof_mm != NULL && tof_new != NULL && tof_new[r]) {
    learnCoreSetTofFrame(ctx, &tof_mm[r * LEARN_TOF_DIM], NULL);
  }
  if (nbr_obs != NULL && nbr_new != NULL && nbr_new[r]) {
    learnCoreSetNeighborObs(ctx, &nbr_obs[r * LEARN_NEIGHBOR_DIM]);
  }
  const uint8_t mode = learnCoreStep(ctx, &states[r * LEARN_STATE_DIM], &goals[r * LEARN_GOAL_DIM], now_ms[r],
                                     &thrust[r * LEARN_ACTION_DIM], &attention[r * LEARN_ATTENTION_DIM]);
  if (nbr_out != NULL) {
    learnCoreNeighborObs(ctx, &nbr_out[r * LEARN_NEIGHBOR_DIM]);
  }
  if (modes != NULL) {
    modes[r] = mode;
  }
}

void learnCoreStepBatch(learn_ctx_t *ctxs, int32_t n, const float *states, const float *goals,
                        const uint32_t *now_ms, const int16_t *tof_mm, const uint8_t *tof_new,
                        const float *nbr_obs, const uint8_t *nbr_new, float *thrust, float *attention,
                        float *nbr_out, uint8_t *modes) {
  for (int32_t d = 0; d < n; d++) {
    stepRow(&ctxs[d], (size_t)d, states, goals, now_ms, tof_mm, tof_new, nbr_obs, nbr_new, thrust, attention,
            nbr_out, modes);
  }
}

void learnCoreStepSequence(learn_ctx_t *ctx, int32_t n_steps, const float *states, const float *goals,
                           const uint32_t *now_ms, const int16_t *tof_mm, const uint8_t *tof_new,
                           const float *nbr_obs, const uint8_t *nbr_new, float *thrust, float *attention,
                           float *nbr_out, uint8_t *modes) {
  for (int32_t t = 0; t < n_steps; t++) {
    stepRow(ctx, (size_t)t, states, goals, now_ms, tof_mm, tof_new, nbr_obs, nbr_new, thrust, attention, nbr_out,
            modes);
  }
}

void learnCoreNeighborObs(const learn_ctx_t *ctx, float out[LEARN_NEIGHBOR_DIM]) {
  memcpy(out, ctx->nbr_obs, sizeof(ctx->nbr_obs));
}

void learnCoreObservation(const learn_ctx_t *ctx, float out[LEARN_OBS_DIM]) {
  memcpy(&out[LEARN_SELF_OFFSET], ctx->self_obs, sizeof(ctx->self_obs));
  memcpy(&out[LEARN_NEIGHBOR_OFFSET], ctx->nbr_obs, sizeof(ctx->nbr_obs));
  memcpy(&out[LEARN_TOF_OFFSET], ctx->tof_m, sizeof(ctx->tof_m));
}

uint8_t learnCoreNeighborCount(const learn_ctx_t *ctx) {
  return ctx->nbr_count;
}

uint32_t learnCoreTofAgeMs(const learn_ctx_t *ctx, uint32_t now_ms) {
  return ctx->tof_seen ? (uint32_t)(now_ms - ctx->tof_ms) : 65535u;
}

uint32_t learnCorePolicyHash(void) {
  return LEARN_POLICY_HASH;
}

int32_t learnCoreHidden(void) {
  return LEARN_HIDDEN;
}

int32_t learnCoreContextSize(void) {
  return (int32_t)sizeof(learn_ctx_t);
}
