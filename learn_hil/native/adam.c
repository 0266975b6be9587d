/* adam.c - the DAgger fit's optimiser step over the actor's parameter tensors, float32, in place: the gradients
 * clipped to a global norm, then Adam (learn_hil/train/optimizer.py, ClippedAdam, documents it and calls this).
 *
 * Why not torch's: torch picks its CPU kernels by the machine's vector width (AVX2, AVX-512), and they round
 * Adam's step differently, so one recipe trained other weights on other machines. Here the one sum (the squared
 * norm) runs in one fixed order in double, and everything else is one IEEE operation per element at a time
 * (sqrtf and the division included; built with -ffp-contract=off, so no product is fused into a sum; the bias
 * corrections' powers by repeated squaring, not libm's pow, whose x86-64 build picks an FMA variant where the CPU has
 * one): the same bits on every machine, whatever the compiler vectorises.
 */
#include "common.h"

/* base^n for a whole n >= 0, by squaring: IEEE multiplications only */
static double powWhole(double base, uint64_t n) {
  double result = 1.0;
  while (n) {
    if (n & 1u) result *= base;
    base *= base;
    n >>= 1;
  }
  return result;
}

/* k tensors, tensor i of sizes[i] floats: params, grads (scaled by the clip in place), exp_avg and exp_avg_sq (the
 * moments, updated in place). steps[i] counts tensor i's steps, this one included (1 on its first). Returns the
 * gradients' norm before the clip. */
double adamStep(int32_t k, const int64_t *sizes, float *const *params, float *const *grads, float *const *exp_avg,
                float *const *exp_avg_sq, double lr, double beta1, double beta2, double eps, double weight_decay,
                const double *steps, double max_norm) {
  double squares = 0.0;
  for (int32_t i = 0; i < k; i++)
    for (int64_t j = 0; j < sizes[i]; j++) squares += (double)grads[i][j] * (double)grads[i][j];
  double norm = sqrt(squares);
  double coef = max_norm / (norm + 1e-6);
  const float clip = (float)(coef < 1.0 ? coef : 1.0);
  const float b1 = (float)beta1, one_b1 = (float)(1.0 - beta1), b2 = (float)beta2, one_b2 = (float)(1.0 - beta2);
  const float decay = (float)weight_decay, epsilon = (float)eps;
  for (int32_t i = 0; i < k; i++) {
    const uint64_t t = (uint64_t)steps[i];
    const float step_size = (float)(lr / (1.0 - powWhole(beta1, t)));
    const float root_correction = (float)sqrt(1.0 - powWhole(beta2, t));
    float *restrict p = params[i], *restrict g = grads[i], *restrict m = exp_avg[i], *restrict v = exp_avg_sq[i];
    for (int64_t j = 0; j < sizes[i]; j++) {
      g[j] = g[j] * clip;
      float grad = g[j] + decay * p[j];
      m[j] = b1 * m[j] + one_b1 * grad;
      v[j] = b2 * v[j] + one_b2 * (grad * grad);
      p[j] = p[j] - step_size * (m[j] / (sqrtf(v[j]) / root_correction + epsilon));
    }
  }
  return norm;
}
