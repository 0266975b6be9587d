/* neighbors.c - neighbor selection (the K nearest of a table) (see common.h). */
#include "common.h"

/* ---------------------------------------------------------------------------------------------
 * Neighbor tables (onboard/neighbors.py, rules 1 and 4-7).
 * ------------------------------------------------------------------------------------------- */

/* u (3,) into the heading frame of cosine c, sine sn: Rz(-heading) u (rule 8). */
static void turnToHeading(double u[3], double c, double sn) {
  const double u0 = u[0];
  u[0] = c * u0 + sn * u[1];
  u[1] = c * u[1] - sn * u0;
}

/* Rules 4-8 for the rows with select[b] != 0 (select NULL: every row): self_pos, self_vel (B, 3);
 * nbr_pos, nbr_vel (B, S, 3); valid (B, S) uint8; ids (B, S) int64, or (S,) when ids_per_row = 0;
 * heading (B,) the receiver's heading (goal yaw, rad), dp and dv turned by -heading before the clip
 * (NULL: world axes); clip: pos, vel clip; placeholder (3,); ablate: placeholders only.
 * Out: obs (B, 6 K) float32, count (B,) int64. K <= 8. */
void nbrObservation(int32_t b, int32_t s, int32_t k_max, const double *self_pos, const double *self_vel,
                    const double *nbr_pos, const double *nbr_vel, const uint8_t *valid, const int64_t *ids,
                    int32_t ids_per_row, const uint8_t *select, const double *heading, double pos_clip,
                    double vel_clip, const double *placeholder, int32_t ablate, float *obs, int64_t *count) {
  for (int32_t bi = 0; bi < b; bi++) {
    if (select != NULL && !select[bi]) continue;
    const size_t row = (size_t)bi;
    const double *p0 = self_pos + 3 * row, *v0 = self_vel + 3 * row;
    const int64_t *id = ids + (ids_per_row ? row * (size_t)s : 0);
    int32_t best[8];
    double best_d[8];
    int32_t n_best = 0;
    for (int32_t si = 0; si < s && !ablate; si++) {
      if (!valid[row * (size_t)s + (size_t)si]) continue;
      const double *p = nbr_pos + (row * (size_t)s + (size_t)si) * 3;
      const double dx = p[0] - p0[0], dy = p[1] - p0[1], dz = p[2] - p0[2];
      const double d = dx * dx + dy * dy + dz * dz; /* |dp|^2: the same order as |dp| */
      /* insertion into the sorted K best: nearer first, equal distance -> lower id first */
      int32_t at = n_best;
      while (at > 0 && (d < best_d[at - 1] || (d == best_d[at - 1] && id[si] < id[best[at - 1]]))) at--;
      if (at >= k_max) continue;
      const int32_t last = n_best < k_max ? n_best : k_max - 1;
      for (int32_t q = last; q > at; q--) {
        best[q] = best[q - 1];
        best_d[q] = best_d[q - 1];
      }
      best[at] = si;
      best_d[at] = d;
      if (n_best < k_max) n_best++;
    }
    float *o = obs + row * (size_t)(6 * k_max);
    const double c = heading != NULL ? cos(heading[row]) : 1.0;
    const double sn = heading != NULL ? sin(heading[row]) : 0.0;
    for (int32_t q = 0; q < k_max; q++) {
      if (q < n_best) {
        const size_t slot = row * (size_t)s + (size_t)best[q];
        double dp[3], dv[3];
        for (int a = 0; a < 3; a++) {
          dp[a] = nbr_pos[3 * slot + a] - p0[a];
          dv[a] = nbr_vel[3 * slot + a] - v0[a];
        }
        if (heading != NULL) {
          turnToHeading(dp, c, sn);
          turnToHeading(dv, c, sn);
        }
        for (int a = 0; a < 3; a++) {
          o[6 * q + a] = (float)clampD(dp[a], -pos_clip, pos_clip);
          o[6 * q + 3 + a] = (float)clampD(dv[a], -vel_clip, vel_clip);
        }
      } else {
        for (int a = 0; a < 3; a++) {
          o[6 * q + a] = (float)placeholder[a];
          o[6 * q + 3 + a] = 0.0f;
        }
      }
    }
    count[row] = n_best;
  }
}
