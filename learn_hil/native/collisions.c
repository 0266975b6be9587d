/* collisions.c - collisions: detection, onsets, responses (see common.h). */
#include "common.h"

/* ---------------------------------------------------------------------------------------------
 * Collisions (collisions.py, module docstring): detection, onset counting and the responses of
 * one control step for W worlds x N drones x O obstacle slots, in the order quad-quad,
 * quad-obstacle, walls/ceiling, floor (each sees the previous one's changes).
 *
 * geo: [0] (2 arm)^2 + tol, [1] arm, [2] floor deceleration mu g dt, [3..8] spin ranges
 *      (qq lo, hi, qo lo, hi, wall lo, hi), [9..10] speed factor range, [11] velocity noise ratio.
 * pos, vel, omega (W, N, 3) updated in place; cyl_xy (W, O, 2); reach (W, O) arm + r, < 0 absent;
 * upper, lower (W, 3) the box of centres without a wall/ceiling/floor contact.
 * State (in/out): qq_contact (W, N, N), qo_contact (W, N, O), wall_contact, floor_contact,
 * crashed, collided (W, N) uint8; counters qq, qo, wall, floor (W, N) and qq_pair (W, N, N) int64.
 * Randomness from pools: normals[*n_normal ..], uniforms[*n_uniform ..] (U[0, 1)), the indices
 * advanced by what was used (at most 15 normals and 6 uniforms per drone per call).
 * scratch: 4 N doubles. Returns 1 when an event (a new contact, or the floor) happened.
 * ------------------------------------------------------------------------------------------- */
typedef struct {
  const double *normals, *uniforms;
  int64_t *n_normal, *n_uniform;
} rand_pool_t;

static double poolNormal(rand_pool_t *r) { return r->normals[(*r->n_normal)++]; }
static double poolUniform(rand_pool_t *r, double lo, double hi) {
  return lo + (hi - lo) * r->uniforms[(*r->n_uniform)++];
}

/* omega <- a random direction with |omega| ~ U[lo, hi] */
static void randomSpin(rand_pool_t *r, double lo, double hi, double *w) {
  double d[3] = {poolNormal(r), poolNormal(r), poolNormal(r)};
  const double mag = poolUniform(r, lo, hi) / (sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) + 1e-12);
  for (int a = 0; a < 3; a++) w[a] = d[a] * mag;
}

/* v <- (v + N(0, (ratio |v|)^2) per axis) * U[lo, hi] */
static void perturb(rand_pool_t *r, double ratio, double lo, double hi, double *v) {
  const double speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int a = 0; a < 3; a++) v[a] += poolNormal(r) * ratio * speed;
  const double f = poolUniform(r, lo, hi);
  for (int a = 0; a < 3; a++) v[a] *= f;
}

int32_t simCollide(int32_t w, int32_t n, int32_t n_obs, const double *geo, double *pos, double *vel, double *omega,
                   const double *cyl_xy, const double *reach, const double *upper, const double *lower,
                   uint8_t *qq_contact, uint8_t *qo_contact, uint8_t *wall_contact, uint8_t *floor_contact,
                   uint8_t *crashed, uint8_t *collided, int64_t *qq_count, int64_t *qo_count, int64_t *wall_count,
                   int64_t *floor_count, int64_t *qq_pair, const double *normals, int64_t *n_normal,
                   const double *uniforms, int64_t *n_uniform, double *scratch) {
  rand_pool_t rp = {normals, uniforms, n_normal, n_uniform};
  const double qq_d2 = geo[0], arm = geo[1], decel = geo[2];
  const double sf_lo = geo[9], sf_hi = geo[10], noise = geo[11];
  (void)arm;
  int32_t event_any = 0;
  for (int32_t wi = 0; wi < w; wi++) {
    const size_t base = (size_t)wi * (size_t)n;
    double *p = pos + 3 * base, *v = vel + 3 * base, *om = omega + 3 * base;
    int32_t event = 0;
    /* quad-quad: responses from the velocities before any of them (scratch: new v, flags) */
    double *new_v = scratch, *respond = scratch + 3 * (size_t)n;
    for (int32_t i = 0; i < n; i++) {
      int32_t nearest = -1, touching = 0;
      double best = HUGE_VAL;
      for (int32_t j = 0; j < n; j++) {
        const size_t ij = (base + (size_t)i) * (size_t)n + (size_t)j;
        if (j == i) {
          qq_contact[ij] = 0;
          continue;
        }
        const double dx = p[3 * i] - p[3 * j], dy = p[3 * i + 1] - p[3 * j + 1], dz = p[3 * i + 2] - p[3 * j + 2];
        double d2 = dx * dx + dy * dy;
        d2 += dz * dz;
        const uint8_t c = d2 <= qq_d2;
        if (c && !qq_contact[ij]) {
          qq_count[base + (size_t)i]++;
          qq_pair[ij]++;
          event = 1;
        }
        qq_contact[ij] = c;
        touching |= c;
        if (d2 < best) {
          best = d2;
          nearest = j;
        }
      }
      respond[i] = 0.0;
      if (!touching || nearest < 0) continue;
      double nrm[3], vn = 0.0, len = 0.0;
      for (int a = 0; a < 3; a++) {
        nrm[a] = p[3 * i + a] - p[3 * nearest + a];
        len += nrm[a] * nrm[a];
      }
      len = sqrt(len) + 1e-12;
      for (int a = 0; a < 3; a++) {
        nrm[a] /= len;
        vn += (v[3 * i + a] - v[3 * nearest + a]) * nrm[a];
      }
      if (!(vn < 0.0)) continue; /* separating */
      for (int a = 0; a < 3; a++) new_v[3 * i + a] = v[3 * i + a] - vn * nrm[a]; /* exchange of normal parts */
      respond[i] = 1.0;
    }
    for (int32_t i = 0; i < n; i++) {
      if (respond[i] == 0.0) continue;
      for (int a = 0; a < 3; a++) v[3 * i + a] = new_v[3 * i + a];
      perturb(&rp, noise, sf_lo, sf_hi, v + 3 * i);
      randomSpin(&rp, geo[3], geo[4], om + 3 * i);
    }
    /* quad-obstacle: the nearest touching cylinder pushes the drone back onto its surface */
    const double *cxy = cyl_xy + base / (size_t)n * (size_t)n_obs * 2;
    const double *rch = reach + (size_t)wi * (size_t)n_obs;
    for (int32_t i = 0; i < n; i++) {
      int32_t k_best = -1;
      double gap_best = HUGE_VAL;
      for (int32_t o = 0; o < n_obs; o++) {
        const size_t io = (base + (size_t)i) * (size_t)n_obs + (size_t)o;
        const double dx = p[3 * i] - cxy[2 * o], dy = p[3 * i + 1] - cxy[2 * o + 1];
        const double hd2 = dx * dx + dy * dy;
        const uint8_t c = rch[o] >= 0.0 && hd2 <= rch[o] * rch[o];
        if (c && !qo_contact[io]) {
          qo_count[base + (size_t)i]++;
          event = 1;
        }
        qo_contact[io] = c;
        if (c && sqrt(hd2) - rch[o] < gap_best) {
          gap_best = sqrt(hd2) - rch[o];
          k_best = o;
        }
      }
      if (k_best < 0) continue;
      double d[2] = {p[3 * i] - cxy[2 * k_best], p[3 * i + 1] - cxy[2 * k_best + 1]};
      const double dn = sqrt(d[0] * d[0] + d[1] * d[1]);
      double nrm[2] = {1.0, 0.0};
      if (dn > 1e-9) {
        nrm[0] = d[0] / dn;
        nrm[1] = d[1] / dn;
      }
      const double r_out = rch[k_best] + 1e-6;
      p[3 * i] = cxy[2 * k_best] + nrm[0] * r_out;
      p[3 * i + 1] = cxy[2 * k_best + 1] + nrm[1] * r_out;
      const double vn = v[3 * i] * nrm[0] + v[3 * i + 1] * nrm[1];
      if (!(vn < 0.0)) continue;
      v[3 * i] -= 2.0 * vn * nrm[0]; /* reflection about the surface */
      v[3 * i + 1] -= 2.0 * vn * nrm[1];
      perturb(&rp, noise, sf_lo, sf_hi, v + 3 * i);
      randomSpin(&rp, geo[5], geo[6], om + 3 * i);
    }
    /* walls and ceiling: put back inside; an outward velocity component is reversed */
    const double *hi = upper + 3 * (size_t)wi, *lo = lower + 3 * (size_t)wi;
    for (int32_t i = 0; i < n; i++) {
      double *pi = p + 3 * i, *vi = v + 3 * i;
      const size_t d = base + (size_t)i;
      uint8_t wall = 0, flip[3] = {0, 0, 0};
      for (int a = 0; a < 3; a++) {
        const int out = pi[a] > hi[a] || pi[a] < lo[a];
        if (!out) continue;
        if (a < 2) {
          const int out_hi = pi[a] > 0.0, out_lo = pi[a] < 0.0;
          wall |= (uint8_t)(out_hi || out_lo);
          flip[a] = (uint8_t)((out_hi && vi[a] > 0.0) || (out_lo && vi[a] < 0.0));
        } else if (pi[2] > 0.0) { /* ceiling (below the floor's box edge: the floor, next) */
          wall = 1;
          flip[2] = (uint8_t)(vi[2] > 0.0);
        }
      }
      if (wall && !wall_contact[d]) {
        wall_count[d]++;
        event = 1;
      }
      wall_contact[d] = wall;
      if (wall) {
        for (int a = 0; a < 2; a++) pi[a] = clampD(pi[a], -hi[a], hi[a]);
        pi[2] = minD(pi[2], hi[2]);
        if (flip[0] || flip[1] || flip[2]) {
          for (int a = 0; a < 3; a++) {
            if (flip[a]) vi[a] = -vi[a];
          }
          const double f = poolUniform(&rp, sf_lo, sf_hi);
          for (int a = 0; a < 3; a++) vi[a] *= f;
          randomSpin(&rp, geo[7], geo[8], om + 3 * i);
        }
      }
      /* floor: a crash; no downward velocity, Coulomb friction, rates zeroed */
      const uint8_t floor = pi[2] <= 0.0;
      if (floor && !floor_contact[d]) floor_count[d]++;
      floor_contact[d] = floor;
      if (floor) {
        event = 1;
        crashed[d] = 1;
        pi[2] = 0.0;
        vi[2] = maxD(vi[2], 0.0);
        const double speed = sqrt(vi[0] * vi[0] + vi[1] * vi[1]);
        const double keep = maxD(0.0, 1.0 - decel / maxD(speed, 1e-12));
        vi[0] *= keep;
        vi[1] *= keep;
        for (int a = 0; a < 3; a++) om[3 * i + a] = 0.0;
      }
    }
    if (event) {
      event_any = 1;
      for (int32_t i = 0; i < n; i++) {
        const size_t d = base + (size_t)i;
        collided[d] |= (uint8_t)(qq_count[d] > 0 || qo_count[d] > 0 || wall_count[d] > 0 || crashed[d]);
      }
    }
  }
  return event_any;
}
