/* dynamics.c - rigid-body dynamics and the estimator rows (see common.h). */
#include "common.h"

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
