/* attitude.c - the geometric attitude loop and the mixer's saturation (see common.h). */
#include "common.h"

/* ---------------------------------------------------------------------------------------------
 * control/attitude.py holds the equations (its module docstring); this file is their one
 * implementation, numpy's elementwise operations in the same order (-ffp-contract=off), so the
 * thrusts are what the vectorised numpy code gave bit for bit. The torque-to-rotor product is
 * the fused multiply-add chain of a BLAS product (what numpy's matmul gave on x86-64).
 * ------------------------------------------------------------------------------------------- */

static inline double norm3(const double *v) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
static inline void cross3(const double *a, const double *b, double *out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/* p: the loop's constants (control/attitude.py `_packed`, in this order) */
enum {
  P_MIN_VERTICAL, P_TAN_TILT, P_GRAVITY, P_MASS, P_DRAG, P_K_ROT, P_K_OMEGA = P_K_ROT + 3,
  P_INERTIA = P_K_OMEGA + 3, P_F_MAX = P_INERTIA + 3, P_MIX, P_COUNT = P_MIX + 12
};

/* acc (3,) in place: the vertical part floored, the horizontal part scaled to the tilt limit */
static void limitAcceleration(double *acc, double min_vertical, double tan_tilt, double gravity) {
  acc[2] = npMax(acc[2], min_vertical);
  const double horizontal = sqrt(acc[0] * acc[0] + acc[1] * acc[1]);
  const double max_horizontal = tan_tilt * (acc[2] + gravity);
  const double scale = horizontal > max_horizontal ? max_horizontal / npMax(horizontal, 1e-12) : 1.0;
  acc[0] *= scale;
  acc[1] *= scale;
}

/* force (3,), yaw -> rot (3, 3) body->world, columns x_b, y_b, z_b */
static void desiredRotation(const double *force, double yaw, double *rot) {
  const double den = npMax(norm3(force), 1e-9);
  const double z[3] = {force[0] / den, force[1] / den, force[2] / den};
  const double x_c[3] = {cos(yaw), sin(yaw), 0.0}, up[3] = {0.0, 0.0, 1.0};
  double y[3], x[3];
  cross3(z, x_c, y);
  if (!(norm3(y) > 1e-6)) cross3(z, up, y); /* thrust horizontal along the heading: any y_b will do */
  const double den_y = npMax(norm3(y), 1e-12);
  for (int a = 0; a < 3; a++) y[a] /= den_y;
  cross3(y, z, x);
  for (int a = 0; a < 3; a++) {
    rot[3 * a] = x[a];
    rot[3 * a + 1] = y[a];
    rot[3 * a + 2] = z[a];
  }
}

/* limitAcceleration of B accelerations (B, 3) in place */
void attLimit(int32_t n, double *acc, double min_vertical, double tan_tilt, double gravity) {
  for (int32_t i = 0; i < n; i++) limitAcceleration(acc + 3 * (size_t)i, min_vertical, tan_tilt, gravity);
}

/* desiredRotation of B forces (B, 3) and yaws (B,) -> rot (B, 3, 3) */
void attDesiredRotation(int32_t n, const double *force, const double *yaw, double *rot) {
  for (int32_t i = 0; i < n; i++) desiredRotation(force + 3 * (size_t)i, yaw[i], rot + 9 * (size_t)i);
}

/* B drones: acc (B, 3) desired world acceleration without gravity, yaw (B,), rot (B, 3, 3) body->world,
 * omega (B, 3) body, omega_des (B, 3) or NULL, vel (B, 3) or NULL (no drag feed-forward); p (P_COUNT,).
 * Out: collective (B,) N, torque (B, 3) N m; rot_des (B, 3, 3) when not NULL. */
void attWrench(int32_t n, const double *acc_des, const double *yaw, const double *rot, const double *omega,
               const double *omega_des, const double *vel, const double *p, double *collective, double *torque,
               double *rot_des) {
  for (int32_t i = 0; i < n; i++) {
    const size_t row = (size_t)i;
    const double *r = rot + 9 * row, *w = omega + 3 * row;
    double acc[3] = {acc_des[3 * row], acc_des[3 * row + 1], acc_des[3 * row + 2]};
    limitAcceleration(acc, p[P_MIN_VERTICAL], p[P_TAN_TILT], p[P_GRAVITY]);
    acc[2] += p[P_GRAVITY];
    double force[3];
    for (int a = 0; a < 3; a++) force[a] = p[P_MASS] * acc[a];
    if (vel != NULL)
      for (int a = 0; a < 3; a++) force[a] = force[a] + p[P_DRAG] * vel[3 * row + a];
    double rd[9];
    desiredRotation(force, yaw[row], rd);
    if (rot_des != NULL) memcpy(rot_des + 9 * row, rd, sizeof rd);
    collective[row] = npMax(force[0] * r[2] + force[1] * r[5] + force[2] * r[8], 0.0);
    double m[3][3]; /* R_des^T R */
    for (int a = 0; a < 3; a++)
      for (int c = 0; c < 3; c++) m[a][c] = rd[a] * r[c] + rd[3 + a] * r[3 + c] + rd[6 + a] * r[6 + c];
    const double e_rot[3] = {0.5 * (m[2][1] - m[1][2]), 0.5 * (m[0][2] - m[2][0]), 0.5 * (m[1][0] - m[0][1])};
    double e_omega[3] = {w[0], w[1], w[2]};
    if (omega_des != NULL) { /* the desired body rates in the body frame: R^T R_des w_des */
      const double *wd = omega_des + 3 * row;
      for (int a = 0; a < 3; a++) e_omega[a] = w[a] - (m[0][a] * wd[0] + m[1][a] * wd[1] + m[2][a] * wd[2]);
    }
    const double *inertia = p + P_INERTIA;
    const double iw[3] = {inertia[0] * w[0], inertia[1] * w[1], inertia[2] * w[2]};
    double gyro[3];
    cross3(w, iw, gyro);
    for (int a = 0; a < 3; a++)
      torque[3 * row + a] = -p[P_K_ROT + a] * e_rot[a] - p[P_K_OMEGA + a] * e_omega[a] + gyro[a];
  }
}

/* B wrenches -> (B, 4) normalised rotor thrusts: collective (B,), torque (B, 3), p (P_COUNT,) (the mixer's
 * torque columns as (3, 4) at P_MIX). The collective is shifted so the torque part fits in [0, f_max] where
 * the spread allows (centred where it does not), then each rotor is clipped. */
void attMix(int32_t n, const double *collective, const double *torque, const double *p, double *thrust) {
  const double f_max = p[P_F_MAX], *mix = p + P_MIX;
  for (int32_t i = 0; i < n; i++) {
    const size_t row = (size_t)i;
    const double *t = torque + 3 * row;
    const double base = npClip(collective[row], 0.0, 4.0 * f_max) / 4.0;
    double rotor[4], hi = -HUGE_VAL, lo = HUGE_VAL;
    for (int j = 0; j < 4; j++) {
      rotor[j] = base + fma(t[2], mix[8 + j], fma(t[1], mix[4 + j], t[0] * mix[j]));
      hi = maxD(hi, rotor[j]);
      lo = minD(lo, rotor[j]);
    }
    const double over = hi - f_max, under = -lo;
    double shift;
    if (over > 0.0 && under > 0.0) shift = 0.5 * (f_max - hi - lo); /* wider than the range: centred */
    else if (over > 0.0) shift = -npMin(over, -under);
    else if (under > 0.0) shift = npMin(under, -over);
    else shift = 0.0;
    for (int j = 0; j < 4; j++) thrust[4 * row + j] = npClip((rotor[j] + shift) / f_max, 0.0, 1.0);
  }
}

/* attWrench then attMix: (B, 4) thrusts */
void attThrusts(int32_t n, const double *acc_des, const double *yaw, const double *rot, const double *omega,
                const double *omega_des, const double *vel, const double *p, double *collective, double *torque,
                double *thrust) {
  attWrench(n, acc_des, yaw, rot, omega, omega_des, vel, p, collective, torque, NULL);
  attMix(n, collective, torque, p, thrust);
}
