/* radio.c - the P2P radio schedule and delivery (see common.h). */
#include "common.h"

/* ---------------------------------------------------------------------------------------------
 * P2P radio (sim/radio.py): the broadcast schedule and the delivery of one broadcast round.
 * ------------------------------------------------------------------------------------------- */

/* Drones whose next send time is due (<= now + eps) send now: sent (M,) uint8 out, next_send
 * (M,) advanced by whole periods past now. Returns the number sent; *next_min the new minimum. */
int32_t radioDue(int32_t m, double *next_send, double now_s, double period_s, double eps, uint8_t *sent,
                 double *next_min) {
  int32_t count = 0;
  double lo = HUGE_VAL;
  for (int32_t i = 0; i < m; i++) {
    const uint8_t due = next_send[i] <= now_s + eps;
    sent[i] = due;
    if (due) {
      const double late = now_s + eps - next_send[i];
      next_send[i] += period_s * (floor(late / period_s) + 1.0);
      count++;
    }
    lo = minD(lo, next_send[i]);
  }
  *next_min = lo;
  return count;
}

/* Deliver one round in each of W worlds of N drones: receiver r hears sender s != r when s sent
 * (sent (W, N) uint8) and, with loss > 0, uniforms[(w N + r) N + s] >= loss (uniforms (W, N, N)).
 * Stores (rule 1) into the tables (W N, N slots: slot s = drone s) and sets changed (W N,) uint8
 * (OR-ed in). pos, vel (W, N, 3) the senders' packets. Returns the number of deliveries. */
int64_t radioDeliver(int32_t w, int32_t n, const uint8_t *sent, double loss, const double *uniforms,
                     const double *pos, const double *vel, double now_s, double *t_pos, double *t_vel, double *heard,
                     uint8_t *valid, uint8_t *changed) {
  int64_t delivered = 0;
  for (int32_t wi = 0; wi < w; wi++) {
    const size_t base = (size_t)wi * (size_t)n;
    for (int32_t r = 0; r < n; r++) {
      const size_t row = base + (size_t)r;
      for (int32_t s = 0; s < n; s++) {
        if (s == r || !sent[base + (size_t)s]) continue;
        if (loss > 0.0 && uniforms[row * (size_t)n + (size_t)s] < loss) continue;
        const size_t slot = row * (size_t)n + (size_t)s;
        memcpy(t_pos + 3 * slot, pos + 3 * (base + (size_t)s), 3 * sizeof(double));
        memcpy(t_vel + 3 * slot, vel + 3 * (base + (size_t)s), 3 * sizeof(double));
        heard[slot] = now_s;
        valid[slot] = 1;
        changed[row] = 1;
        delivered++;
      }
    }
  }
  return delivered;
}
