/*
 * learn_mcu_main.c - the standalone Cortex-M4F image of the policy core, for emulation.
 *
 * Not part of the Crazyflie app: learn_hil/firmware/emulate.py loads this ELF into unicorn,
 * calls the core's functions on the single static context below (as the firmware holds one),
 * and measures instructions, flash, RAM and the stack high-water mark.
 */
#include "learn_core.h"

learn_ctx_t learnMcuCtx;

/* Entry point of the image: reset the context (the emulator calls the API functions directly). */
void learnMcuReset(void) {
  learnCoreInit(&learnMcuCtx);
}
