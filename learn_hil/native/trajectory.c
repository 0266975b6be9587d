/* trajectory.c - trajectory batches and differential flatness (see common.h). */
#include "common.h"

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
