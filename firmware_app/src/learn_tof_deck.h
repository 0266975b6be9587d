/*
 * learn_tof_deck.h - the four VL53L5CX of the ToF deck, as the policy sees them.
 *
 * learnTofDeckRead() returns one frame of 32 ranges in the core's order (learn_layout.h):
 * flat index 8 * sensor + zone, sensors counter-clockwise from the front (front, left, back,
 * right), zone 0 on the sensor's right-hand side; one middle row (LEARN_TOF_ROW) of each 8x8
 * image, columns mirrored when LEARN_TOF_MIRROR_COLUMNS (the lens flips the image).
 */
#ifndef LEARN_TOF_DECK_H
#define LEARN_TOF_DECK_H

#include <stdbool.h>
#include <stdint.h>

#include "learn_layout.h"

bool learnTofDeckInit(void);
/* Blocks until every sensor has a new frame (15 Hz in 8x8 mode); false on an I2C error. */
bool learnTofDeckRead(int16_t mm[LEARN_TOF_DIM], uint8_t status[LEARN_TOF_DIM]);

#endif /* LEARN_TOF_DECK_H */
