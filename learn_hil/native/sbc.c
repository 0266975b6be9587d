/* sbc.c - the safety barrier certificate's rows and its obstacle selection (see common.h). */
#include "common.h"

/* ---------------------------------------------------------------------------------------------
 * control/sbc.py holds the equations (its module docstring); this file is their one
 * implementation. Each operation is numpy's elementwise one in the same order (no contraction:
 * -ffp-contract=off) with libm's pow, asin and atan2, so the rows are what the vectorised numpy
 * code gave on x86-64 without AVX-512, on every CPU (numpy's AVX-512 builds of those three round
 * otherwise than libm on 5-9 % of inputs, so that code's labels depended on the machine). The
 * obstacles' sort stays numpy's argsort (in the Python wrapper).
 * ------------------------------------------------------------------------------------------- */

static inline double npSign(double a) { return a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : (a == 0.0 ? 0.0 : a)); }
/* numpy's remainder: the sign of the divisor */
static inline double npRemainder(double a, double b) {
  double m = fmod(a, b);
  if (m != 0.0) {
    if ((b < 0.0) != (m < 0.0)) m += b;
  } else {
    m = copysign(0.0, b);
  }
  return m;
}
static const double PI = 3.14159265358979323846; /* numpy's pi, the same double */
/* numpy's einsum of two 3-vectors sums its products as (0 + 2) + 1 */
static inline double dotEinsum(const double *a, const double *b) { return (a[0] * b[0] + a[2] * b[2]) + a[1] * b[1]; }

/* cfg: alpha_max, safety distance (drones), obstacle distance, wall distance, sensing range, class-K gain,
 * class-K power, min gap (SBCConfig; the Python wrapper packs them in this order) */
enum { CFG_ALPHA, CFG_SAFE, CFG_OBSTACLE, CFG_WALL, CFG_RANGE, CFG_GAIN, CFG_POWER, CFG_MIN_GAP, CFG_COUNT };

/* One barrier row G a <= b with value h: normal (3,) from the other agent to the drone, dist, safe distance,
 * alpha_sum, share, dv (3,) = v_i - v_other, curvature (1 / dist, or 0 for planes). */
static void barrierRow(const double *normal, double dist, double safe, double alpha_sum, double share,
                       const double *dv, double curvature, const double *cfg, double *g, double *b, double *h) {
  const double s = dotEinsum(normal, dv);
  const double gap = dist - safe;
  const double two_a = 2.0 * alpha_sum;
  const double hv = sqrt(two_a * npMax(gap, 0.0)) + s;
  const double root = sqrt(two_a * npMax(gap, cfg[CFG_MIN_GAP]));
  const double c = alpha_sum * s / root + curvature * (dotEinsum(dv, dv) - s * s);
  const double class_k = cfg[CFG_GAIN] * npSign(hv) * pow(fabs(hv), cfg[CFG_POWER]);
  for (int a = 0; a < 3; a++) g[a] = -normal[a];
  *b = share * (c + class_k);
  *h = hv;
}

/* unit vector of v (3,) (its norm floored at 1e-9) -> n, returns |v| */
static double unit3(const double *v, double *n) {
  const double norm = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const double den = npMax(norm, 1e-9);
  for (int a = 0; a < 3; a++) n[a] = v[a] / den;
  return norm;
}

/* The rows of B problems (control/sbc.py: neighbor_rows, obstacle_rows, wall_rows, all_rows), per problem the
 * k neighbor rows, then the mo obstacle rows, then (walls != 0) the 6 wall rows -x, +x, -y, +y, floor,
 * ceiling: m = k + mo + 6 walls. pos, vel (B, 3); nbr_pos, nbr_vel (B, k, 3), nbr_mask (B, k) uint8;
 * obs_xy (B, mo, 2), obs_r, obs_mask (B, mo); room (B, 3) (x, y centred, floor at 0); cfg (CFG_COUNT,).
 * Out: g (B, m, 3), b, h (B, m), active (B, m) uint8. */
void sbcRows(int32_t n_prob, int32_t k, int32_t mo, int32_t walls, const double *pos, const double *vel,
             const double *nbr_pos, const double *nbr_vel, const uint8_t *nbr_mask, const double *obs_xy,
             const double *obs_r, const uint8_t *obs_mask, const double *room, const double *cfg, double *g,
             double *b, double *h, uint8_t *active) {
  const int32_t m = k + mo + (walls ? 6 : 0);
  for (int32_t i = 0; i < n_prob; i++) {
    const size_t row = (size_t)i;
    const double *p = pos + 3 * row, *v = vel + 3 * row;
    double *gi = g + row * (size_t)m * 3, *bi = b + row * (size_t)m, *hi = h + row * (size_t)m;
    uint8_t *ai = active + row * (size_t)m;
    int32_t r = 0;
    for (int32_t j = 0; j < k; j++, r++) { /* neighbors: D_s, alpha_j = alpha_max, half the budget */
      const size_t slot = row * (size_t)k + (size_t)j;
      const double *q = nbr_pos + 3 * slot, *qv = nbr_vel + 3 * slot;
      const double delta[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
      const double dv[3] = {v[0] - qv[0], v[1] - qv[1], v[2] - qv[2]};
      double normal[3];
      const double dist = unit3(delta, normal);
      barrierRow(normal, dist, cfg[CFG_SAFE], 2.0 * cfg[CFG_ALPHA], 0.5, dv, 1.0 / npMax(dist, 1e-9), cfg,
                 gi + 3 * r, bi + r, hi + r);
      ai[r] = nbr_mask[slot] && dist <= cfg[CFG_RANGE];
    }
    for (int32_t j = 0; j < mo; j++, r++) { /* cylinders: horizontal, at rest, alpha_j = 0 */
      const size_t slot = row * (size_t)mo + (size_t)j;
      const double delta[3] = {p[0] - obs_xy[2 * slot], p[1] - obs_xy[2 * slot + 1], 0.0};
      const double dv[3] = {v[0], v[1], 0.0};
      double normal[3];
      const double dist = unit3(delta, normal);
      barrierRow(normal, dist, cfg[CFG_OBSTACLE] + obs_r[slot], cfg[CFG_ALPHA], 1.0, dv, 1.0 / npMax(dist, 1e-9),
                 cfg, gi + 3 * r, bi + r, hi + r);
      ai[r] = obs_mask[slot] && dist - obs_r[slot] <= cfg[CFG_RANGE];
    }
    if (walls) { /* half-spaces, normals into the room, no curvature */
      const double *room_i = room + 3 * row;
      const double lo[3] = {-room_i[0] / 2.0, -room_i[1] / 2.0, 0.0}, hi_w[3] = {room_i[0] / 2.0, room_i[1] / 2.0,
                                                                                 room_i[2]};
      for (int32_t q = 0; q < 6; q++, r++) {
        const int axis = q / 2;
        const double zero = q % 2 ? -0.0 : 0.0; /* numpy's -eye: its zeros are negative */
        double normal[3] = {zero, zero, zero};
        normal[axis] = q % 2 ? -1.0 : 1.0;
        const double dist = q % 2 ? hi_w[axis] - p[axis] : p[axis] - lo[axis];
        barrierRow(normal, dist, cfg[CFG_WALL], cfg[CFG_ALPHA], 1.0, v, 0.0, cfg, gi + 3 * r, bi + r, hi + r);
        ai[r] = 1;
      }
    }
  }
}

/* The surface distance of every obstacle of its world to each drone (control/sbc.py: nearest_obstacles, which
 * sorts them): pos (W, N, 3); xy (W, O, 2), r, mask (W, O) uint8. Out: surface (W, N, O), +inf where masked out. */
void sbcObstacleSurface(int32_t w, int32_t n, int32_t o, const double *pos, const double *obs_xy, const double *obs_r,
                        const uint8_t *obs_mask, double *surface) {
  for (int32_t wi = 0; wi < w; wi++) {
    const size_t world = (size_t)wi * (size_t)o;
    for (int32_t ni = 0; ni < n; ni++) {
      const size_t drone = (size_t)wi * (size_t)n + (size_t)ni;
      const double *p = pos + 3 * drone;
      double *out = surface + drone * (size_t)o;
      for (int32_t j = 0; j < o; j++) {
        const double dx = p[0] - obs_xy[2 * (world + j)], dy = p[1] - obs_xy[2 * (world + j) + 1];
        out[j] = obs_mask[world + j] ? sqrt(dx * dx + dy * dy) - obs_r[world + j] : HUGE_VAL;
      }
    }
  }
}

/* The obstacles idx (W, N, take) int64 (the nearest first) of each drone into mo slots: xy (W, N, mo, 2),
 * r (W, N, mo), mask (W, N, mo) uint8 (the surface within `range`); slots from take on hold xy 1e3, r 0, mask 0. */
void sbcGatherObstacles(int32_t w, int32_t n, int32_t o, int32_t mo, int32_t take, const int64_t *idx,
                        const double *obs_xy, const double *obs_r, const double *surface, double range, double *out_xy,
                        double *out_r, uint8_t *out_mask) {
  for (int32_t wi = 0; wi < w; wi++) {
    const size_t world = (size_t)wi * (size_t)o;
    for (int32_t ni = 0; ni < n; ni++) {
      const size_t drone = (size_t)wi * (size_t)n + (size_t)ni;
      const int64_t *id = idx + drone * (size_t)take;
      for (int32_t q = 0; q < mo; q++) {
        const size_t slot = drone * (size_t)mo + (size_t)q;
        const int in = q < take;
        const size_t j = in ? (size_t)id[q] : 0;
        out_xy[2 * slot] = in ? obs_xy[2 * (world + j)] : 1e3;
        out_xy[2 * slot + 1] = in ? obs_xy[2 * (world + j) + 1] : 1e3;
        out_r[slot] = in ? obs_r[world + j] : 0.0;
        out_mask[slot] = in && surface[drone * (size_t)o + j] <= range;
      }
    }
  }
}

/* Which of B drones' mo obstacles a ToF sector sees now (control/sbc.py: in_tof_view): pos (B, 3), yaw (B,),
 * xy (B, mo, 2), r, mask (B, mo); sensor_yaw (sensors,) body yaw of each sensor, fov, max_range. Out: seen
 * (B, mo) uint8 = mask and the cylinder's angular extent (bearing +- asin(r / d)) overlaps a sensor's field of
 * view (the offset wrapped to [-pi, pi)) and its surface is within max_range. */
void sbcTofView(int32_t n_prob, int32_t mo, const double *pos, const double *yaw, const double *xy,
                const double *r, const uint8_t *mask, int32_t sensors, const double *sensor_yaw, double fov,
                double max_range, uint8_t *seen) {
  const double two_pi = 2.0 * PI;
  for (int32_t i = 0; i < n_prob; i++) {
    const size_t row = (size_t)i;
    for (int32_t j = 0; j < mo; j++) {
      const size_t slot = row * (size_t)mo + (size_t)j;
      const double d0 = xy[2 * slot] - pos[3 * row], d1 = xy[2 * slot + 1] - pos[3 * row + 1];
      const double dist = sqrt(d0 * d0 + d1 * d1);
      const double half = asin(npMin(1.0, r[slot] / npMax(dist, 1e-9)));
      const double rel = atan2(d1, d0) - yaw[row];
      int any = 0;
      for (int32_t s = 0; s < sensors; s++) {
        const double off = fabs(npRemainder(rel - sensor_yaw[s] + PI, two_pi) - PI);
        any |= off <= fov / 2.0 + half;
      }
      seen[slot] = mask[slot] && any && dist - r[slot] <= max_range;
    }
  }
}
