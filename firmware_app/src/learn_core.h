/*
 * learn_core.h - the LEARN policy core: observation building, neighbor table, actor network.
 *
 * Pure C11, float32 only, no heap, no firmware or RTOS headers. The same file builds
 *   - into the Crazyflie app (one static learn_ctx_t, see learn_app.c),
 *   - as a host shared library for the virtual fleet and replay (N contexts, learn_hil.onboard.ccore),
 *   - as a standalone Cortex-M4F ELF executed under unicorn for parity and cost.
 *
 * Math (identical to learn_hil.policy.model.LearnActor, see TEAM.md):
 *   x = (obs - mean) / (std + 1e-6)
 *   e_s = tanh(W_s x_self + b_s), e_n = tanh(W_n x_nbr + b_n), e_o = tanh(W_o x_tof + b_o)
 *   X = [e_s; e_n; e_o]; A = softmax(Q K^T / sqrt(H)); Y = (A V) W_o; Z = LayerNorm(X + Y)
 *   h = tanh(W_1 [Z_0, Z_1, Z_2, e_s] + b_1); a = W_2 h + b_2; u = 0.5 (clip(a, -1, 1) + 1)
 * The attention weights are exported fused (G = Wk^T Wq / sqrt(H), F = Wo Wv, see
 * learn_hil/policy/export.py) so that each token's projections are computed once and cached:
 * e_o (and its projections) only on a new ToF frame, e_n only when the neighbor observation
 * changes, e_s, attention, LayerNorm and head every step.
 */
#ifndef LEARN_CORE_H
#define LEARN_CORE_H

#include <stdint.h>

#include "learn_layout.h"
#include "learn_weights.h"

#ifndef LEARN_NEIGHBOR_TABLE_SIZE
#define LEARN_NEIGHBOR_TABLE_SIZE 16 /* distinct neighbor ids remembered */
#endif

#define LEARN_HEAD_IN (4 * LEARN_HIDDEN)
#define LEARN_DEFAULT_STALE_MS 500u /* learn_hil.onboard.loop.DEFAULT_STALE_MS */

typedef struct {
  float thrust_offset; /* added to every normalised thrust before clipping to [0, 1] */
  uint8_t ablate_neighbors; /* 1: feed the placeholder instead of the neighbor table */
  float tof_alpha;     /* exponential ToF filter weight of the new frame; 1 = off */
  uint16_t stale_ms;   /* ToF older than this (or never seen): hover hold, mode STALE_HOLD; 0 = off */
  uint16_t neighbor_timeout_ms; /* entries not heard for this long are dropped */
} learn_params_t;

typedef struct {
  uint8_t id;
  uint8_t used;
  uint32_t heard_ms;
  float pos_m[3];
  float vel_mps[3];
} learn_neighbor_entry_t;

typedef struct {
  float e[LEARN_HIDDEN]; /* token embedding */
  float u[LEARN_HIDDEN]; /* G e: score of this token as query against key x_j is u . x_j */
  float w[LEARN_HIDDEN]; /* F e: value of this token after the output projection */
} learn_token_t;

typedef struct {
  learn_params_t params;
  /* neighbor table and the observation fed to the neighbor encoder */
  learn_neighbor_entry_t table[LEARN_NEIGHBOR_TABLE_SIZE];
  float nbr_obs[LEARN_NEIGHBOR_DIM];
  float nbr_direct[LEARN_NEIGHBOR_DIM];
  int32_t self_id;          /* own id (packets from it are ignored); -1: unknown */
  uint8_t nbr_dirty;
  uint8_t nbr_direct_active; /* the caller feeds the observation directly (simulator, replay) */
  uint8_t nbr_count;       /* real neighbors in nbr_obs (0..K) */
  uint8_t ablate_applied;
  /* ToF: filtered ranges in metres and the raw frame in mm */
  float tof_m[LEARN_TOF_DIM];
  int16_t tof_mm[LEARN_TOF_DIM];
  uint8_t tof_dirty;
  uint8_t tof_seen;
  uint32_t tof_ms;          /* now_ms of the step that consumed the latest frame */
  /* cached tokens: 0 self, 1 neighbor, 2 obstacle */
  learn_token_t tok[LEARN_ATTENTION_TOKENS];
  float self_obs[LEARN_SELF_DIM];
  float attention[LEARN_ATTENTION_DIM];
  float thrust[LEARN_ACTION_DIM];
  /* counters */
  uint32_t steps;
  uint32_t tof_frames;
  uint32_t nbr_updates;
  uint32_t nbr_encodes;
  uint32_t tof_encodes;
  uint32_t last_step_ms;
  float hold_goal[LEARN_GOAL_DIM]; /* hover goal while ToF is stale */
  uint8_t hold_active;
  uint8_t mode;
} learn_ctx_t;

/* Reset a context: default params, empty neighbor table, ToF all at max range. */
void learnCoreInit(learn_ctx_t *ctx);
void learnCoreSetParams(learn_ctx_t *ctx, const learn_params_t *params);
/* The app's params (learn.thrustOff, learn.ablateNbr, learn.tofAlpha, learn.staleMs) in one call. */
void learnCoreConfigure(learn_ctx_t *ctx, float thrust_offset, uint8_t ablate_neighbors, float tof_alpha,
                        uint16_t stale_ms);

/* A new frame already in metres (the simulator's tof_m): clipped, filtered. */
void learnCoreSetTofMeters(learn_ctx_t *ctx, const float m[LEARN_TOF_DIM]);

/* A new ToF frame: 32 ranges in mm (flat 8 * sensor + zone) and optional status (NULL: valid). */
void learnCoreSetTofFrame(learn_ctx_t *ctx, const int16_t mm[LEARN_TOF_DIM], const uint8_t *status);

/* A neighbor's broadcast (world frame). */
void learnCoreNeighborUpdate(learn_ctx_t *ctx, uint8_t id, const float pos_m[3], const float vel_mps[3],
                             uint32_t now_ms);

/* Many broadcasts heard at the same time (host simulation): packet k (sender ids[k], pos_m and
 * vel_mps rows 3k..3k+2) goes into ctxs[drones[k]], exactly as learnCoreNeighborUpdate. */
void learnCoreNeighborUpdateBatch(learn_ctx_t *ctxs, int32_t n_packets, const int32_t *drones,
                                  const uint8_t *ids, const float *pos_m, const float *vel_mps,
                                  uint32_t now_ms);

/* Own id: packets from it are never stored. */
void learnCoreSetSelfId(learn_ctx_t *ctx, int32_t id);

/* Feed a neighbor observation directly (replay of a recorded learnNbr, simulator tables). */
void learnCoreSetNeighborObs(learn_ctx_t *ctx, const float obs[LEARN_NEIGHBOR_DIM]);

/* One policy step, in the order of learn_hil.onboard.loop: new ToF frame -> e_o; neighbor table
 * changed (packet, expiry, ablation toggle, direct obs) -> neighbor obs + e_n; stale ToF -> hover
 * hold goal; self obs -> e_s; attention, head, thrusts. Returns the mode (LEARN_MODE_LEARN or
 * LEARN_MODE_STALE_HOLD). */
uint8_t learnCoreStep(learn_ctx_t *ctx, const float state[LEARN_STATE_DIM], const float goal[LEARN_GOAL_DIM],
                      uint32_t now_ms, float thrust[LEARN_ACTION_DIM], float attention[LEARN_ATTENTION_DIM]);

/* Many independent drones in one call (host library). Arrays are (n, dim) row-major. tof_mm and
 * tof_new may be NULL (no new frames); nbr_obs and nbr_new may be NULL (use the tables); nbr_out
 * may be NULL. */
void learnCoreStepBatch(learn_ctx_t *ctxs, int32_t n, const float *states, const float *goals,
                        const uint32_t *now_ms, const int16_t *tof_mm, const uint8_t *tof_new,
                        const float *nbr_obs, const uint8_t *nbr_new, float *thrust, float *attention,
                        float *nbr_out, uint8_t *modes);

/* One drone through n_steps consecutive steps in one call (replay of a recording); same arrays as
 * learnCoreStepBatch with rows = time steps. */
void learnCoreStepSequence(learn_ctx_t *ctx, int32_t n_steps, const float *states, const float *goals,
                           const uint32_t *now_ms, const int16_t *tof_mm, const uint8_t *tof_new,
                           const float *nbr_obs, const uint8_t *nbr_new, float *thrust, float *attention,
                           float *nbr_out, uint8_t *modes);

/* The neighbor observation fed at the last step (12 floats), and the full 62-float observation. */
void learnCoreNeighborObs(const learn_ctx_t *ctx, float out[LEARN_NEIGHBOR_DIM]);
void learnCoreObservation(const learn_ctx_t *ctx, float out[LEARN_OBS_DIM]);
uint8_t learnCoreNeighborCount(const learn_ctx_t *ctx);
uint32_t learnCoreTofAgeMs(const learn_ctx_t *ctx, uint32_t now_ms);

uint32_t learnCorePolicyHash(void);
int32_t learnCoreHidden(void);
int32_t learnCoreContextSize(void);

#endif /* LEARN_CORE_H */
