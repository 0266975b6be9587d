/*
 * learn_tof_deck.c - ToF deck driver glue: ST's VL53L5CX ULD behind learn_tof_deck.h.
 *
 * The ULD (vl53l5cx_api.c/.h and its platform layer for the deck's I2C bus and expander) is not
 * part of crazyflie-firmware: add it to src/ and build with LEARN_TOF_DECK_ULD=1 (see README).
 * Without it this file compiles to a deck that is never found, and the policy stays in its
 * stale hold (hover) - never flies blind on ranges it does not have.
 */
#include "learn_tof_deck.h"

#ifndef LEARN_TOF_ROW
#define LEARN_TOF_ROW 3 /* the middle row used (0..7); must match the simulator's ray elevation 0 */
#endif
#ifndef LEARN_TOF_MIRROR_COLUMNS
#define LEARN_TOF_MIRROR_COLUMNS 1
#endif

#if defined(LEARN_TOF_DECK_ULD) && LEARN_TOF_DECK_ULD

#include "FreeRTOS.h"
#include "task.h"
#include "vl53l5cx_api.h"
#include "learn_tof_platform.h" /* learnTofPlatformSelect(physical sensor), deck-specific */

/* physical sensor (deck numbering: front, right, back, left = clockwise) for each core sensor
 * (front, left, back, right = counter-clockwise) */
static const uint8_t physicalSensor[LEARN_TOF_SENSORS] = {0, 3, 2, 1};
static VL53L5CX_Configuration devices[LEARN_TOF_SENSORS];
static VL53L5CX_ResultsData results;

bool learnTofDeckInit(void) {
  for (int s = 0; s < LEARN_TOF_SENSORS; s++) {
    VL53L5CX_Configuration *dev = &devices[s];
    if (!learnTofPlatformSelect(dev, physicalSensor[s])) {
      return false;
    }
    if (vl53l5cx_init(dev) || vl53l5cx_set_resolution(dev, VL53L5CX_RESOLUTION_8X8) ||
        vl53l5cx_set_ranging_frequency_hz(dev, LEARN_TOF_RATE_HZ) || vl53l5cx_start_ranging(dev)) {
      return false;
    }
  }
  return true;
}

bool learnTofDeckRead(int16_t mm[LEARN_TOF_DIM], uint8_t status[LEARN_TOF_DIM]) {
  for (int s = 0; s < LEARN_TOF_SENSORS; s++) {
    VL53L5CX_Configuration *dev = &devices[s];
    uint8_t ready = 0;
    for (int tries = 0; !ready; tries++) {
      if (tries > 20 || vl53l5cx_check_data_ready(dev, &ready)) {
        return false; /* > 100 ms without data */
      }
      if (!ready) {
        vTaskDelay(M2T(5));
      }
    }
    if (vl53l5cx_get_ranging_data(dev, &results)) {
      return false;
    }
    for (int j = 0; j < LEARN_TOF_ZONES; j++) {
      const int col = LEARN_TOF_MIRROR_COLUMNS ? (LEARN_TOF_ZONES - 1 - j) : j;
      const int zone = LEARN_TOF_ROW * 8 + col;
      mm[s * LEARN_TOF_ZONES + j] = results.distance_mm[zone];
      status[s * LEARN_TOF_ZONES + j] = results.target_status[zone];
    }
  }
  return true;
}

#else /* no ULD driver compiled in */

bool learnTofDeckInit(void) {
  return false;
}

bool learnTofDeckRead(int16_t mm[LEARN_TOF_DIM], uint8_t status[LEARN_TOF_DIM]) {
  (void)mm;
  (void)status;
  return false;
}

#endif
