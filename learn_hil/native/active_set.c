/* active_set.c - the SBC's tiny QPs by the dual active-set method (see common.h). */
#include "common.h"

/* ---------------------------------------------------------------------------------------------
 * Dual active-set QP (control/active_set.py, module docstring: the method and its steps 1-3):
 *
 *     minimise |x - a_des|^2  subject to  n_j . x <= b_j  (the 6 box rows, then the active rows)
 *
 * for B problems of 3 variables, one after another. Rows of problem i: j < 6 the box faces
 * (+x, +y, +z, -x, -y, -z) <= box; j = 6 + r the row g[i, r] <= b[i, r] when active[i, r], else
 * absent (bound +inf: never violated). a_des (B, 3); g (B, M, 3); b (B, M); active (B, M) uint8.
 * Out: x (B, 3); status (B,) int8 (1 optimal, 2 infeasible, 3 unfinished); mult (B, M + 6)
 * multipliers (box rows first). Returns the largest iteration count of any problem.
 * ------------------------------------------------------------------------------------------- */

enum { QP_OPTIMAL = 1, QP_INFEASIBLE = 2, QP_UNFINISHED = 3 };
#define QP_DEPENDENT 1e-10 /* |z|^2 below this (unit normals): n_p is in the span of the active normals */

typedef struct {
  const double *g, *b;
  const uint8_t *active;
  double box;
} qp_rows_t;

/* row j of the problem: its normal n (3,) and bound (+inf when the row is absent) */
static double qpRow(const qp_rows_t *q, int32_t j, double *n) {
  n[0] = n[1] = n[2] = 0.0;
  if (j < 6) {
    n[j % 3] = j < 3 ? 1.0 : -1.0;
    return q->box;
  }
  if (!q->active[j - 6]) return HUGE_VAL;
  for (int a = 0; a < 3; a++) n[a] = q->g[3 * (j - 6) + a];
  return q->b[j - 6];
}

/* x (3,) <- the solution of the symmetric positive definite m (3, 3) system m x = rhs (Gaussian
 * elimination with partial pivoting; m and rhs are overwritten) */
static void solve3(double m[3][3], double *rhs, double *x) {
  for (int c = 0; c < 3; c++) {
    int piv = c;
    for (int r = c + 1; r < 3; r++)
      if (fabs(m[r][c]) > fabs(m[piv][c])) piv = r;
    if (piv != c) {
      for (int k = 0; k < 3; k++) {
        const double t = m[c][k];
        m[c][k] = m[piv][k];
        m[piv][k] = t;
      }
      const double t = rhs[c];
      rhs[c] = rhs[piv];
      rhs[piv] = t;
    }
    for (int r = c + 1; r < 3; r++) {
      const double f = m[r][c] / m[c][c];
      for (int k = c; k < 3; k++) m[r][k] -= f * m[c][k];
      rhs[r] -= f * rhs[c];
    }
  }
  for (int c = 2; c >= 0; c--) {
    double s = rhs[c];
    for (int k = c + 1; k < 3; k++) s -= m[c][k] * x[k];
    x[c] = s / m[c][c];
  }
}

/* one problem: x (3,) in/out (the start: a_des), mult (M + 6,) out; returns its iterations */
static int32_t qpSolveOne(const qp_rows_t *q, int32_t n_rows, const double *a_des, double tol, int32_t max_iter,
                          double *x, int8_t *status, double *mult) {
  int32_t act[3] = {-1, -1, -1}, k = 0; /* active rows, used slots first */
  double u[3] = {0.0, 0.0, 0.0};        /* their multipliers */
  const double box = q->box;
  /* dual-feasible start: the clipped box faces active, multipliers = the clipping distance */
  for (int a = 0; a < 3; a++) {
    x[a] = clampD(a_des[a], -box, box);
    if (a_des[a] > box || a_des[a] < -box) {
      act[k] = a_des[a] > box ? a : a + 3;
      u[k++] = fabs(a_des[a]) - box;
    }
  }
  int32_t p = -1, it = 0;
  double u_p = 0.0, n_p[3];
  *status = QP_UNFINISHED;
  while (it < max_iter) {
    it++;
    if (p < 0) { /* 1. the most violated row, or optimal */
      double worst = -HUGE_VAL;
      for (int32_t j = 0; j < n_rows; j++) {
        double n[3];
        const double bound = qpRow(q, j, n);
        const double viol = (n[0] * x[0] + n[1] * x[1] + n[2] * x[2]) - bound -
                            tol * (1.0 + (isfinite(bound) ? fabs(bound) : 0.0));
        if (viol > worst) {
          worst = viol;
          p = j;
        }
      }
      if (worst <= 0.0) {
        *status = QP_OPTIMAL;
        break;
      }
      u_p = 0.0;
    }
    const double bound_p = qpRow(q, p, n_p);
    double a_mat[3][3] = {{0.0}}, gram[3][3], rhs[3], r[3] = {0.0, 0.0, 0.0};
    for (int s = 0; s < k; s++) qpRow(q, act[s], a_mat[s]);
    for (int s = 0; s < 3; s++) {
      for (int t = 0; t < 3; t++)
        gram[s][t] = a_mat[s][0] * a_mat[t][0] + a_mat[s][1] * a_mat[t][1] + a_mat[s][2] * a_mat[t][2] +
                     (s == t && s >= k ? 1.0 : 0.0);
      rhs[s] = a_mat[s][0] * n_p[0] + a_mat[s][1] * n_p[1] + a_mat[s][2] * n_p[2];
    }
    solve3(gram, rhs, r);
    for (int s = k; s < 3; s++) r[s] = 0.0;
    double z[3], zz = 0.0;
    for (int a = 0; a < 3; a++) {
      z[a] = n_p[a] - (a_mat[0][a] * r[0] + a_mat[1][a] * r[1] + a_mat[2][a] * r[2]);
      zz += z[a] * z[a];
    }
    const int dependent = zz < QP_DEPENDENT || k >= 3;
    /* 2. partial step: the first active multiplier to reach zero */
    int k_drop = 0;
    double t1 = HUGE_VAL;
    for (int s = 0; s < k; s++)
      if (r[s] > 1e-12 && u[s] / r[s] < t1) {
        t1 = u[s] / r[s];
        k_drop = s;
      }
    /* 3. full step: until row p is met */
    const double v = n_p[0] * x[0] + n_p[1] * x[1] + n_p[2] * x[2] - bound_p;
    const double t2 = dependent ? HUGE_VAL : maxD(v, 0.0) / zz;
    if (dependent && !isfinite(t1)) {
      *status = QP_INFEASIBLE;
      break;
    }
    const double t = minD(t1, t2);
    if (!dependent)
      for (int a = 0; a < 3; a++) x[a] -= t * z[a];
    for (int s = 0; s < k; s++) u[s] = maxD(u[s] - t * r[s], 0.0);
    u_p += t;
    if (t2 <= t1) { /* add p */
      act[k] = p;
      u[k++] = u_p;
      p = -1;
    } else { /* drop slot k_drop: the last used slot moves into it */
      act[k_drop] = act[k - 1];
      u[k_drop] = u[k - 1];
      act[k - 1] = -1;
      u[k - 1] = 0.0;
      k--;
    }
  }
  for (int32_t j = 0; j < n_rows; j++) mult[j] = 0.0;
  for (int s = 0; s < k; s++) mult[act[s]] = u[s];
  return it;
}

int32_t qpActiveSet(int32_t n_prob, int32_t m, const double *a_des, const double *g, const double *b,
                    const uint8_t *active, double box, double tol, int32_t max_iter, double *x, int8_t *status,
                    double *mult) {
  int32_t most = 0;
  const int32_t n_rows = m + 6;
  for (int32_t i = 0; i < n_prob; i++) {
    const size_t row = (size_t)i;
    const qp_rows_t q = {g + row * (size_t)m * 3, b + row * (size_t)m, active + row * (size_t)m, box};
    const int32_t it = qpSolveOne(&q, n_rows, a_des + 3 * row, tol, max_iter, x + 3 * row, status + row,
                                  mult + row * (size_t)n_rows);
    if (it > most) most = it;
  }
  return most;
}
