/* tof.c - time-of-flight ray casting (see common.h). */
#include "common.h"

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

/* Ranges in metres (n,) -> int16 millimetres as the sensor reports them: clipped to [0, max],
 * rounded to nearest, ties to even. */
void tofQuantize(int32_t n, const double *range_m, double max_range_m, int16_t *mm) {
  for (int32_t k = 0; k < n; k++) {
    const double m = clampD(range_m[k], 0.0, max_range_m) * 1000.0;
    mm[k] = (int16_t)((m + 0x1p52) - 0x1p52); /* round to nearest even (exact for 0 <= m < 2^51) */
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
    if (noise != NULL) {
      for (int32_t k = 0; k < n_rays; k++) rng[k] += noise[(size_t)i * (size_t)n_rays + (size_t)k];
    }
    tofQuantize(n_rays, rng, max_range_m, tof_mm + (size_t)d * (size_t)n_rays);
  }
}
