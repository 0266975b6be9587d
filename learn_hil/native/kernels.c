/*
 * kernels.c - the simulator's per-control-step inner loops, compiled for the host (double
 * precision), called through ctypes from learn_hil/sim/native.py.
 *
 * Each function is the one implementation of its computation; the Python modules that call it
 * (dynamics.py, tof.py, collisions.py, onboard/neighbors.py) document the equations and keep the
 * random draws and the rare per-contact responses. Arrays are C-contiguous; shapes are in the
 * comments (M = W * N drones, flat world-major).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

/* min / max without libm calls (fmin / fmax are not inlined without -ffast-math); no NaN reaches them */
static inline double minD(double a, double b) { return a < b ? a : b; }
static inline double maxD(double a, double b) { return a > b ? a : b; }
static inline double clampD(double v, double lo, double hi) { return minD(maxD(v, lo), hi); }

/* ---------------------------------------------------------------------------------------------
 * Rigid-body dynamics (dynamics.py, module docstring): K physics sub-steps with one held command.
 *
 * c: constants (see native.ADVANCE_CONSTS): [0] motor keep = 1 - dt / tau, [1] f_max,
 *    [2..17] mix_dt (4 x 4, row f index i, column wrench j: dv_z, d omega x, y, z per unit f / f_max),
 *    [18..20] gyro coefficients dt (Jz - Jy) / Jx, dt (Jx - Jz) / Jy, dt (Jy - Jx) / Jz,
 *    [21] rate clip, [22] dt / 2, [23] p_from_v0, [24] v_decay, [25] gravity term of p (z),
 *    [26] gravity term of v (z), [27] reortho_every (0: never), [28 ..] cp[K], then cv[K].
 * pos, vel, omega (M, 3); rot (M, 3, 3) body -> world; motor_sqrt (M, 4); sqrt_cmd (M, 4);
 * factor (K, M, 4) or NULL (1 + OU noise); thrust_n (M, 4) out; steps_before: st.steps.
 * ------------------------------------------------------------------------------------------- */
/* Rotation matrices (b, 3, 3) -> unit quaternions x, y, z, w with w >= 0 (b, 4). */
void rotToQuat(int32_t b, const double *rot, double *out) {
  for (int32_t i = 0; i < b; i++) {
    const double *m = rot + 9 * (size_t)i;
    double q[4] = {1.0 + m[0] - m[4] - m[8], 1.0 - m[0] + m[4] - m[8], 1.0 - m[0] - m[4] + m[8],
                   1.0 + m[0] + m[4] + m[8]};
    const double sgn[3] = {m[7] - m[5], m[2] - m[6], m[3] - m[1]};
    double norm = 0.0;
    for (int a = 0; a < 4; a++) {
      q[a] = sqrt(maxD(q[a], 0.0));
      if (a < 3) q[a] = copysign(q[a], sgn[a]);
      norm += q[a] * q[a];
    }
    norm = sqrt(norm);
    for (int a = 0; a < 4; a++) out[4 * (size_t)i + (size_t)a] = q[a] / norm;
  }
}

/* The estimator's state rows (m, 13): p, v, quaternion xyzw (rotToQuat), omega, plus noise
 * (m, 9) on p, v, omega (NULL: none). */
void simEstimate(int32_t m, const double *pos, const double *vel, const double *rot, const double *omega,
                 const double *noise, double *out) {
  for (int32_t i = 0; i < m; i++) {
    double *o = out + 13 * (size_t)i;
    const double *z = noise != NULL ? noise + 9 * (size_t)i : NULL;
    for (int a = 0; a < 3; a++) {
      o[a] = pos[3 * (size_t)i + (size_t)a] + (z != NULL ? z[a] : 0.0);
      o[3 + a] = vel[3 * (size_t)i + (size_t)a] + (z != NULL ? z[3 + a] : 0.0);
      o[10 + a] = omega[3 * (size_t)i + (size_t)a] + (z != NULL ? z[6 + a] : 0.0);
    }
    rotToQuat(1, rot + 9 * (size_t)i, o + 6);
  }
}

static void quatToRot(const double q[4], double r[9]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  r[0] = x * x - y * y - z * z + w * w;
  r[1] = 2.0 * (x * y - z * w);
  r[2] = 2.0 * (x * z + y * w);
  r[3] = 2.0 * (x * y + z * w);
  r[4] = -x * x + y * y - z * z + w * w;
  r[5] = 2.0 * (y * z - x * w);
  r[6] = 2.0 * (x * z - y * w);
  r[7] = 2.0 * (y * z + x * w);
  r[8] = -x * x - y * y + z * z + w * w;
}

static void matmul3(const double a[9], const double b[9], double out[9]) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      out[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    }
  }
}

void simAdvance(int32_t m, int32_t k_steps, const double *c, double *pos, double *vel, double *rot,
                double *omega, double *motor_sqrt, const double *sqrt_cmd, const double *factor,
                double *thrust_n, int64_t steps_before) {
  const double keep = c[0], f_max = c[1];
  const double *mix = c + 2;
  const double gx = c[18], gy = c[19], gz = c[20], clip = c[21], half_dt = c[22];
  const double p_from_v0 = c[23], v_decay = c[24], grav_p = c[25], grav_v = c[26];
  const int64_t reortho = (int64_t)c[27];
  const double *cp = c + 28, *cv = c + 28 + k_steps;
  const int do_reortho = reortho > 0 && (steps_before + k_steps) / reortho != steps_before / reortho;
  for (int32_t i = 0; i < m; i++) {
    double *p = pos + 3 * i, *v = vel + 3 * i, *w = omega + 3 * i, *r = rot + 9 * i, *s = motor_sqrt + 4 * i;
    const double *u = sqrt_cmd + 4 * i;
    double acc_p[3] = {0.0, 0.0, 0.0}, acc_v[3] = {0.0, 0.0, 0.0}; /* sum_k cp_k a_k, sum_k cv_k a_k */
    double f[4] = {0.0, 0.0, 0.0, 0.0};
    double keep_k = 1.0, ms_last[4] = {s[0], s[1], s[2], s[3]};
    for (int32_t k = 0; k < k_steps; k++) {
      keep_k *= keep; /* s_k = keep^k s_0 + (1 - keep^k) sqrt(u) */
      for (int j = 0; j < 4; j++) {
        ms_last[j] = keep_k * s[j] + (1.0 - keep_k) * u[j];
        f[j] = ms_last[j] * ms_last[j];
        if (factor != NULL) f[j] *= factor[((size_t)k * (size_t)m + (size_t)i) * 4 + (size_t)j];
      }
      double wrench[4];
      for (int j = 0; j < 4; j++) {
        wrench[j] = f[0] * mix[j] + f[1] * mix[4 + j] + f[2] * mix[8 + j] + f[3] * mix[12 + j];
      }
      /* Euler's equation: the gyroscopic term from the rates before this sub-step, then the clip */
      const double wx = w[0], wy = w[1], wz = w[2];
      w[0] = wx + wrench[1] - wy * wz * gx;
      w[1] = wy + wrench[2] - wz * wx * gy;
      w[2] = wz + wrench[3] - wx * wy * gz;
      for (int j = 0; j < 3; j++) w[j] = clampD(w[j], -clip, clip);
      /* thrust acts along the body z axis before this sub-step's rotation */
      for (int j = 0; j < 3; j++) {
        const double a = r[3 * j + 2] * wrench[0];
        acc_p[j] += cp[k] * a;
        acc_v[j] += cv[k] * a;
      }
      /* rotation increment exp([omega dt]x) as the unit quaternion of the half rotation vector */
      const double phi[3] = {w[0] * half_dt, w[1] * half_dt, w[2] * half_dt};
      const double h2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2];
      double ratio, cos_half; /* sin(t) / t and cos(t) of the half angle t */
      if (h2 < 0.1225) {      /* t < 0.35 rad (35 rad/s clip: t <= 0.15 at dt 5 ms): series, error < 1e-15 */
        ratio = 1.0 + h2 * (-1.0 / 6 + h2 * (1.0 / 120 + h2 * (-1.0 / 5040 + h2 * (1.0 / 362880 - h2 / 39916800))));
        cos_half = 1.0 + h2 * (-0.5 + h2 * (1.0 / 24 + h2 * (-1.0 / 720 + h2 * (1.0 / 40320 - h2 / 3628800))));
      } else {
        const double half = sqrt(h2);
        ratio = sin(half) / half;
        cos_half = cos(half);
      }
      const double q[4] = {phi[0] * ratio, phi[1] * ratio, phi[2] * ratio, cos_half};
      double inc[9], out[9];
      quatToRot(q, inc);
      matmul3(r, inc, out);
      memcpy(r, out, sizeof out);
    }
    for (int j = 0; j < 4; j++) {
      s[j] = ms_last[j];
      thrust_n[4 * i + j] = f[j] * f_max;
    }
    /* translation: closed form of the semi-implicit Euler recursion over the K sub-steps */
    for (int j = 0; j < 3; j++) {
      p[j] += v[j] * p_from_v0 + acc_p[j];
      v[j] = v[j] * v_decay + acc_v[j];
    }
    p[2] += grav_p;
    v[2] += grav_v;
    if (do_reortho) { /* one Newton-Schulz step R (3 I - R^T R) / 2 */
      double rtr[9], corr[9], out[9];
      for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) {
          rtr[3 * a + b] = r[a] * r[b] + r[3 + a] * r[3 + b] + r[6 + a] * r[6 + b];
          corr[3 * a + b] = (a == b ? 1.5 : 0.0) - 0.5 * rtr[3 * a + b];
        }
      }
      matmul3(r, corr, out);
      memcpy(r, out, sizeof out);
    }
  }
}

/* ---------------------------------------------------------------------------------------------
 * Time-of-flight rays (tof.py): 32 horizontal rays per drone against the cylinders of its world
 * and the room walls, clipped to max_range_m; a drone whose centre is inside a cylinder reads 0.
 *
 * b drones; origin (b, 2); yaw (b,); world (b,) index; cyl_xy (W, O, 2); cyl_r2 (W, O) squared
 * radius, -inf for an absent slot; half_room (W, 2); ray_cs (32, 2) cos, sin of each ray's body yaw;
 * out (b, 32) ranges in metres.
 * ------------------------------------------------------------------------------------------- */
static void castOne(double ox, double oy, double yaw, const double *cxy, const double *cr2, int32_t n_obs, double hx,
                    double hy, const double *ray_cs, int32_t n_rays, double max_range_m, double *rng) {
  double dx[64], dy[64];
  const double cy = cos(yaw), sy = sin(yaw);
  for (int32_t k = 0; k < n_rays; k++) { /* direction yaw + the ray's body yaw, by the angle-sum formulas */
    const double cr = ray_cs[2 * k], sr = ray_cs[2 * k + 1];
    dx[k] = cy * cr - sy * sr;
    dy[k] = sy * cr + cy * sr;
    const double tx = (hx - copysign(1.0, dx[k]) * ox) / fabs(dx[k]);
    const double ty = (hy - copysign(1.0, dy[k]) * oy) / fabs(dy[k]);
    rng[k] = maxD(minD(minD(tx, ty), max_range_m), 0.0);
  }
  for (int32_t o = 0; o < n_obs; o++) {
    const double r2 = cr2[o];
    if (!(r2 >= 0.0)) continue; /* absent slot (-inf) */
    const double ex = cxy[2 * o] - ox, ey = cxy[2 * o + 1] - oy;
    const double cc = ex * ex + ey * ey - r2; /* |e|^2 - r^2 */
    if (cc <= 0.0) {                          /* the ray origin is inside a cylinder: reads 0 */
      for (int32_t k = 0; k < n_rays; k++) rng[k] = 0.0;
      return;
    }
    const double r = sqrt(r2);
    if (cc > max_range_m * (max_range_m + 2.0 * r)) continue; /* cannot be hit within range */
    for (int32_t k = 0; k < n_rays; k++) {
      const double proj = dx[k] * ex + dy[k] * ey; /* d.e: the centre must be ahead */
      if (!(proj > 0.0)) continue;
      const double disc = proj * proj - cc;
      if (!(disc >= 0.0)) continue;
      const double t = proj - sqrt(disc);
      if (t < rng[k]) rng[k] = t;
    }
  }
}

void simCastRays(int32_t b, int32_t n_obs, const double *origin, const double *yaw, const int64_t *world,
                 const double *cyl_xy, const double *cyl_r2, const double *half_room, const double *ray_cs,
                 int32_t n_rays, double max_range_m, double *out) {
  for (int32_t i = 0; i < b; i++) {
    const int64_t wi = world[i];
    castOne(origin[2 * i], origin[2 * i + 1], yaw[i], cyl_xy + (size_t)wi * (size_t)n_obs * 2,
            cyl_r2 + (size_t)wi * (size_t)n_obs, n_obs, half_room[2 * wi], half_room[2 * wi + 1], ray_cs, n_rays,
            max_range_m, out + (size_t)i * (size_t)n_rays);
  }
}

/* Fresh ToF frames of the drones idx (b,) (flat, world = idx / n_per_world) from the state pos
 * (M, 3), rot (M, 3, 3) (yaw of the body x axis): ranges + noise (b, n_rays) (NULL: none),
 * clipped to [0, max], in mm rounded to nearest (ties to even), written to rows idx of tof_mm
 * (M, n_rays) int16. */
void simTofFrames(int32_t b, const int64_t *idx, int32_t n_per_world, int32_t n_obs, const double *pos,
                  const double *rot, const double *cyl_xy, const double *cyl_r2, const double *half_room,
                  const double *ray_cs, int32_t n_rays, double max_range_m, const double *noise, int16_t *tof_mm) {
  double rng[64];
  for (int32_t i = 0; i < b; i++) {
    const int64_t d = idx[i], wi = d / n_per_world;
    const double *r = rot + 9 * (size_t)d;
    castOne(pos[3 * d], pos[3 * d + 1], atan2(r[3], r[0]), cyl_xy + (size_t)wi * (size_t)n_obs * 2,
            cyl_r2 + (size_t)wi * (size_t)n_obs, n_obs, half_room[2 * wi], half_room[2 * wi + 1], ray_cs, n_rays,
            max_range_m, rng);
    int16_t *out = tof_mm + (size_t)d * (size_t)n_rays;
    for (int32_t k = 0; k < n_rays; k++) {
      double m = rng[k] + (noise != NULL ? noise[(size_t)i * (size_t)n_rays + (size_t)k] : 0.0);
      m = clampD(m, 0.0, max_range_m) * 1000.0;
      out[k] = (int16_t)((m + 0x1p52) - 0x1p52); /* round to nearest, ties to even (0 <= m < 2^51) */
    }
  }
}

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

/* ---------------------------------------------------------------------------------------------
 * Neighbor tables (onboard/neighbors.py, rules 1 and 4-7).
 * ------------------------------------------------------------------------------------------- */

/* Rules 4-7 for the rows with select[b] != 0 (select NULL: every row): self_pos, self_vel (B, 3);
 * nbr_pos, nbr_vel (B, S, 3); valid (B, S) uint8; ids (B, S) int64, or (S,) when ids_per_row = 0;
 * clip: pos, vel clip; placeholder (3,); ablate: placeholders only. Out: obs (B, 6 K) float32,
 * count (B,) int64. K <= 8. */
void nbrObservation(int32_t b, int32_t s, int32_t k_max, const double *self_pos, const double *self_vel,
                    const double *nbr_pos, const double *nbr_vel, const uint8_t *valid, const int64_t *ids,
                    int32_t ids_per_row, const uint8_t *select, double pos_clip, double vel_clip,
                    const double *placeholder, int32_t ablate, float *obs, int64_t *count) {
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
    for (int32_t q = 0; q < k_max; q++) {
      if (q < n_best) {
        const size_t slot = row * (size_t)s + (size_t)best[q];
        for (int a = 0; a < 3; a++) {
          const double dp = nbr_pos[3 * slot + a] - p0[a];
          const double dv = nbr_vel[3 * slot + a] - v0[a];
          o[6 * q + a] = (float)clampD(dp, -pos_clip, pos_clip);
          o[6 * q + 3 + a] = (float)clampD(dv, -vel_clip, vel_clip);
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

/* ---------------------------------------------------------------------------------------------
 * Differential flatness (trajectory/flat.py, module docstring): attitude and body rates from
 * acceleration, jerk, yaw and yaw rate.
 * ------------------------------------------------------------------------------------------- */
static void flatOne(const double acc[3], const double jerk[3], double yaw, double yaw_rate, double gravity,
                    double *rot, double omega[3]) {
  const double tx = acc[0], ty = acc[1], tz = acc[2] + gravity;
  const double thrust_norm = maxD(sqrt(tx * tx + ty * ty + tz * tz), 1e-6); /* free fall: keep finite */
  const double zx = tx / thrust_norm, zy = ty / thrust_norm, zz = tz / thrust_norm;
  const double c = cos(yaw), s = sin(yaw);
  double yx = -zz * s, yy = zz * c, yz = zx * s - zy * c; /* y_b = z_b x x_c / |.| */
  const double y_norm = maxD(sqrt(yx * yx + yy * yy + yz * yz), 1e-9);
  yx /= y_norm;
  yy /= y_norm;
  yz /= y_norm;
  const double xx = yy * zz - yz * zy, xy = yz * zx - yx * zz, xz = yx * zy - yy * zx; /* x_b = y_b x z_b */
  if (rot != NULL) { /* columns x_b, y_b, z_b */
    rot[0] = xx, rot[3] = xy, rot[6] = xz;
    rot[1] = yx, rot[4] = yy, rot[7] = yz;
    rot[2] = zx, rot[5] = zy, rot[8] = zz;
  }
  const double omega_x = -(jerk[0] * yx + jerk[1] * yy + jerk[2] * yz) / thrust_norm;
  omega[0] = omega_x;
  omega[1] = (jerk[0] * xx + jerk[1] * xy + jerk[2] * xz) / thrust_norm;
  double denom = xx * c + xy * s; /* x_b . x_c */
  if (fabs(denom) < 1e-9) denom = 1e-9;
  omega[2] = (omega_x * (zx * c + zy * s) + yaw_rate * (-yx * s + yy * c)) / denom;
}

/* b rows: acc, jerk (b, 3), yaw, yaw_rate (b,) -> rot (b, 3, 3), omega (b, 3). */
void flatOutputs(int32_t b, const double *acc, const double *jerk, const double *yaw, const double *yaw_rate,
                 double gravity, double *rot, double *omega) {
  for (int32_t i = 0; i < b; i++) {
    flatOne(acc + 3 * (size_t)i, jerk + 3 * (size_t)i, yaw[i], yaw_rate[i], gravity, rot + 9 * (size_t)i,
            omega + 3 * (size_t)i);
  }
}

/* b rows of derivatives 0..3 of (x, y, z, yaw), (b, 4, 4) [derivative, axis] -> the 13-value goal
 * (b, 13): p, v, a, omega_body, yaw. */
void flatGoal(int32_t b, const double *derivs, double gravity, double *goal) {
  for (int32_t i = 0; i < b; i++) {
    const double *d = derivs + 16 * (size_t)i;
    double *g = goal + 13 * (size_t)i;
    for (int k = 0; k < 3; k++) {
      for (int a = 0; a < 3; a++) g[3 * k + a] = d[4 * k + a];
    }
    flatOne(d + 8, d + 12, d[3], d[7], gravity, NULL, g + 9);
    g[12] = d[3];
  }
}

/* ---------------------------------------------------------------------------------------------
 * Trajectory batches (trajectory/piecewise.py: TrajectoryBatch): derivatives 0..3 of (x, y, z,
 * yaw) of M piecewise polynomials at C times each, and the 13-value goals from them.
 *
 * t_s: the time of (c, m) is t_s[c * t_stride_c + m * t_stride_m]; total_s (M,); starts (M, P)
 * piece start times (+inf padding); n_pieces (M,) int64; dcoeffs (M, P, 16, 8) coefficients of
 * the 16 derivative-axis rows in increasing powers of the local time. Each time is clipped to
 * [0, total]; the piece is the last one starting at or before it. Out (either may be NULL):
 * derivs (C, M, 16), goal (C, M, 13).
 * ------------------------------------------------------------------------------------------- */
void trajEvaluate(int32_t c_count, int32_t m, int32_t p, const double *t_s, int64_t t_stride_c, int64_t t_stride_m,
                  const double *total_s, const double *starts, const int64_t *n_pieces, const double *dcoeffs,
                  double gravity, double *derivs_out, double *goal_out) {
  for (int32_t c = 0; c < c_count; c++) {
    for (int32_t i = 0; i < m; i++) {
      const double t = clampD(t_s[(int64_t)c * t_stride_c + (int64_t)i * t_stride_m], 0.0, total_s[i]);
      const double *st = starts + (size_t)i * (size_t)p;
      int64_t k = 0;
      for (int32_t q = 0; q < p; q++) k += st[q] <= t;
      k = k - 1 < 0 ? 0 : k - 1;
      if (k > n_pieces[i] - 1) k = n_pieces[i] - 1;
      const double local = t - st[k];
      double pw[8];
      pw[0] = 1.0;
      for (int j = 1; j < 8; j++) pw[j] = pw[j - 1] * local;
      const double *dc = dcoeffs + ((size_t)i * (size_t)p + (size_t)k) * 128;
      double d[16];
      for (int r = 0; r < 16; r++) {
        double acc = 0.0;
        for (int j = 0; j < 8; j++) acc += dc[8 * r + j] * pw[j];
        d[r] = acc;
      }
      const size_t row = (size_t)c * (size_t)m + (size_t)i;
      if (derivs_out != NULL) memcpy(derivs_out + 16 * row, d, sizeof d);
      if (goal_out != NULL) flatGoal(1, d, gravity, goal_out + 13 * row);
    }
  }
}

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
