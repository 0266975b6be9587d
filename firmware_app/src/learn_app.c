/*
 * learn_app.c - Crazyflie firmware glue of the LEARN policy (out-of-tree app + controller).
 *
 * Thin on purpose: everything the policy computes lives in the pure-C core (learn_core.c, tested
 * on the host and on the emulated Cortex-M4). This file only moves data between the firmware and
 * the core:
 *   - controllerOutOfTree(): at learn.ctrlHz (RATE_DO_EXECUTE on the 1 kHz stabilizer tick) feeds
 *     the estimator state and the high-level commander's setpoint to learnCoreStep() and sets
 *     control->controlMode = controlModeForce with the four normalised rotor thrusts; motors only
 *     when supervisorAreMotorsAllowedToRun(). learn.enable = 0 flies the stock PID controller.
 *   - a ToF task reading the four VL53L5CX at 15 Hz (learn_tof_deck.c) into a double buffer;
 *   - P2P: own position/velocity broadcast at learn.nbrHz ({uint8 id; float x,y,z,vx,vy,vz},
 *     learn_hil.wire.P2P_NEIGHBOR) and a receive callback that only queues packets;
 *   - log groups and params exactly as learn_hil/wire.py (tests/test_firmware_glue.py checks).
 * The core is touched only from the stabilizer task: the ToF task and the radio callback hand
 * their data over through single-producer/single-consumer buffers.
 * Safe behaviour: a ToF frame older than learn.staleMs puts the core in its stale hold (hover at
 * the position where the data went stale, mode 3); neighbors not heard for 0.5 s are dropped
 * (placeholder); with no ToF deck detected the mode stays stale, i.e. the drone only hovers.
 */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "FreeRTOS.h"
#include "task.h"

#include "app.h"
#include "configblock.h"
#include "controller.h"
#include "controller_pid.h"
#include "debug.h"
#include "log.h"
#include "param.h"
#include "radiolink.h"
#include "stabilizer_types.h"
#include "static_mem.h"
#include "supervisor.h"
#include "usec_time.h"

#include "learn_core.h"
#include "learn_tof_deck.h"

#define DEBUG_MODULE "LEARN"
#define DEG2RAD_F 0.017453292519943295f
#define LEARN_P2P_QUEUE 16 /* power of two */
#define LEARN_TOF_TASK_STACK (2 * configMINIMAL_STACK_SIZE)
#define LEARN_TOF_TASK_PRI 1

/* --- params (group learn, learn_hil.wire.APP_PARAMS) --- */
static uint8_t paramEnable = 1;
static float paramThrustOff = 0.0f;
static uint8_t paramAblateNbr = 0;
static uint16_t paramCtrlHz = LEARN_CONTROL_RATE_HZ;
static uint16_t paramNbrHz = LEARN_NEIGHBOR_BROADCAST_HZ;
static float paramTofAlpha = 1.0f;
static uint16_t paramStaleMs = LEARN_DEFAULT_STALE_MS;
static uint32_t paramHash = LEARN_POLICY_HASH;

/* --- the one core context (normal RAM, not CCM) --- */
static learn_ctx_t learnCtx;
static uint8_t ownId;

/* --- ToF double buffer (ToF task -> stabilizer) --- */
static int16_t tofBufMm[2][LEARN_TOF_DIM];
static uint8_t tofBufStatus[2][LEARN_TOF_DIM];
static volatile uint8_t tofReady = 0;   /* 1: tofBuf[tofLatest] holds an unread frame */
static volatile uint8_t tofLatest = 0;

/* --- P2P receive queue (radio callback -> stabilizer) --- */
typedef struct {
  uint8_t id;
  float pos[3];
  float vel[3];
  uint32_t ms;
} learn_p2p_t;
static learn_p2p_t p2pQueue[LEARN_P2P_QUEUE];
static volatile uint32_t p2pHead = 0; /* written by the callback */
static volatile uint32_t p2pTail = 0; /* written by the stabilizer */

/* --- own state for the broadcast (stabilizer -> app task) --- */
static float ownPos[3];
static float ownVel[3];

/* --- log snapshot, taken right after each policy step --- */
static float logState[LEARN_STATE_DIM];
static float logGoal[LEARN_GOAL_DIM];
static float logNbr[LEARN_NEIGHBOR_DIM];
static int16_t logTof[LEARN_TOF_DIM];
static float logThrust[LEARN_ACTION_DIM];
static float logAttention[LEARN_ATTENTION_DIM];
static uint32_t logStep;
static uint32_t logHash = LEARN_POLICY_HASH;
static uint16_t logTofAge;
static uint8_t logNbrCount;
static uint8_t logMode = LEARN_MODE_IDLE;

static uint32_t nowMs(void) {
  return (uint32_t)(usecTimestamp() / 1000);
}

/* ------------------------------------------------------------------------------------------ */
static void p2pReceive(P2PPacket *pk) {
  /* runs in the radio dispatch: copy out and return */
  if (pk->port != 0 || pk->size < 25) {
    return;
  }
  const uint32_t head = p2pHead;
  if (head - p2pTail >= LEARN_P2P_QUEUE) {
    return; /* full: drop, the next broadcast comes in 20 ms */
  }
  learn_p2p_t *e = &p2pQueue[head & (LEARN_P2P_QUEUE - 1)];
  e->id = pk->data[0];
  memcpy(e->pos, &pk->data[1], sizeof(e->pos));
  memcpy(e->vel, &pk->data[13], sizeof(e->vel));
  e->ms = nowMs();
  p2pHead = head + 1;
}

static void broadcastOwnState(void) {
  P2PPacket pk;
  pk.port = 0;
  pk.size = 25;
  pk.data[0] = ownId;
  float pos[3], vel[3];
  taskENTER_CRITICAL();
  memcpy(pos, ownPos, sizeof(pos));
  memcpy(vel, ownVel, sizeof(vel));
  taskEXIT_CRITICAL();
  memcpy(&pk.data[1], pos, sizeof(pos));
  memcpy(&pk.data[13], vel, sizeof(vel));
  radiolinkSendP2PPacketBroadcast(&pk);
}

/* ------------------------------------------------------------------------------------------ */
STATIC_MEM_TASK_ALLOC(learnTofTask, LEARN_TOF_TASK_STACK);

static void learnTofTask(void *arg) {
  (void)arg;
  if (!learnTofDeckInit()) {
    DEBUG_PRINT("ToF deck not found: policy stays in stale hold\n");
    vTaskSuspend(NULL);
  }
  for (;;) {
    const uint8_t slot = (uint8_t)(tofLatest ^ 1u);
    if (learnTofDeckRead(tofBufMm[slot], tofBufStatus[slot])) { /* blocks ~66 ms (15 Hz) */
      tofLatest = slot;
      tofReady = 1;
    } else {
      vTaskDelay(M2T(10));
    }
  }
}

void appMain(void) {
  ownId = (uint8_t)(configblockGetRadioAddress() & 0xFF);
  p2pRegisterCB(p2pReceive);
  STATIC_MEM_TASK_CREATE(learnTofTask, learnTofTask, "LEARNTOF", NULL, LEARN_TOF_TASK_PRI);
  for (;;) {
    const uint16_t hz = paramNbrHz > 0 ? paramNbrHz : 1;
    vTaskDelay(M2T(1000 / hz));
    if (paramNbrHz > 0) {
      broadcastOwnState();
    }
  }
}

/* ------------------------------------------------------------------------------------------ */
void controllerOutOfTreeInit(void) {
  controllerPidInit();
  learnCoreInit(&learnCtx);
  learnCoreSetSelfId(&learnCtx, (int32_t)(configblockGetRadioAddress() & 0xFF));
}

bool controllerOutOfTreeTest(void) {
  return controllerPidTest();
}

void controllerOutOfTree(control_t *control, const setpoint_t *setpoint, const sensorData_t *sensors,
                         const state_t *state, const stabilizerStep_t stabilizerStep) {
  ownPos[0] = state->position.x;
  ownPos[1] = state->position.y;
  ownPos[2] = state->position.z;
  ownVel[0] = state->velocity.x;
  ownVel[1] = state->velocity.y;
  ownVel[2] = state->velocity.z;
  if (!paramEnable) {
    logMode = LEARN_MODE_CLASSIC;
    controllerPid(control, setpoint, sensors, state, stabilizerStep);
    return;
  }
  const uint16_t hz = paramCtrlHz > 0 ? paramCtrlHz : LEARN_CONTROL_RATE_HZ;
  if (!RATE_DO_EXECUTE(hz, stabilizerStep)) {
    return; /* the stabilizer keeps the last control output between policy steps */
  }
  const uint32_t now = nowMs();

  /* inputs handed over by the ToF task and the radio callback */
  while (p2pTail != p2pHead) {
    const learn_p2p_t *e = &p2pQueue[p2pTail & (LEARN_P2P_QUEUE - 1)];
    learnCoreNeighborUpdate(&learnCtx, e->id, e->pos, e->vel, e->ms);
    p2pTail = p2pTail + 1;
  }
  if (tofReady) {
    tofReady = 0;
    const uint8_t slot = tofLatest;
    learnCoreSetTofFrame(&learnCtx, tofBufMm[slot], tofBufStatus[slot]);
    memcpy(logTof, tofBufMm[slot], sizeof(logTof));
  }
  learnCoreConfigure(&learnCtx, paramThrustOff, paramAblateNbr, paramTofAlpha, paramStaleMs);

  /* estimator state (p, v, quaternion xyzw, body rates rad/s) and goal (p, v, a, omega, yaw) */
  float st[LEARN_STATE_DIM] = {
      state->position.x, state->position.y, state->position.z,
      state->velocity.x, state->velocity.y, state->velocity.z,
      state->attitudeQuaternion.x, state->attitudeQuaternion.y, state->attitudeQuaternion.z,
      state->attitudeQuaternion.w,
      sensors->gyro.x * DEG2RAD_F, sensors->gyro.y * DEG2RAD_F, sensors->gyro.z * DEG2RAD_F,
  };
  float goal[LEARN_GOAL_DIM] = {
      setpoint->position.x, setpoint->position.y, setpoint->position.z,
      setpoint->velocity.x, setpoint->velocity.y, setpoint->velocity.z,
      setpoint->acceleration.x, setpoint->acceleration.y, setpoint->acceleration.z,
      setpoint->attitudeRate.roll * DEG2RAD_F, setpoint->attitudeRate.pitch * DEG2RAD_F,
      setpoint->attitudeRate.yaw * DEG2RAD_F, setpoint->attitude.yaw * DEG2RAD_F,
  };
  float thrust[LEARN_ACTION_DIM];
  const uint8_t mode = learnCoreStep(&learnCtx, st, goal, now, thrust, logAttention);

  control->controlMode = controlModeForce;
  const bool motors = supervisorAreMotorsAllowedToRun();
  for (int k = 0; k < LEARN_ACTION_DIM; k++) {
    control->normalizedForces[k] = motors ? thrust[k] : 0.0f;
    logThrust[k] = thrust[k];
  }

  /* log snapshot of what this step consumed */
  memcpy(logState, st, sizeof(logState));
  memcpy(logGoal, goal, sizeof(logGoal));
  learnCoreNeighborObs(&learnCtx, logNbr);
  logStep = learnCtx.steps;
  const uint32_t age = learnCoreTofAgeMs(&learnCtx, now);
  logTofAge = (uint16_t)(age > 65535u ? 65535u : age);
  logNbrCount = learnCoreNeighborCount(&learnCtx);
  logMode = motors ? mode : LEARN_MODE_IDLE;
}

/* ------------------------------------------------------------------------------------------ */
PARAM_GROUP_START(learn)
PARAM_ADD(PARAM_UINT8, enable, &paramEnable)
PARAM_ADD(PARAM_FLOAT, thrustOff, &paramThrustOff)
PARAM_ADD(PARAM_UINT8, ablateNbr, &paramAblateNbr)
PARAM_ADD(PARAM_UINT16, ctrlHz, &paramCtrlHz)
PARAM_ADD(PARAM_UINT16, nbrHz, &paramNbrHz)
PARAM_ADD(PARAM_FLOAT, tofAlpha, &paramTofAlpha)
PARAM_ADD(PARAM_UINT16, staleMs, &paramStaleMs)
PARAM_ADD(PARAM_UINT32 | PARAM_RONLY, hash, &paramHash)
PARAM_GROUP_STOP(learn)

LOG_GROUP_START(learnSt)
LOG_ADD(LOG_FLOAT, px, &logState[0])
LOG_ADD(LOG_FLOAT, py, &logState[1])
LOG_ADD(LOG_FLOAT, pz, &logState[2])
LOG_ADD(LOG_FLOAT, vx, &logState[3])
LOG_ADD(LOG_FLOAT, vy, &logState[4])
LOG_ADD(LOG_FLOAT, vz, &logState[5])
LOG_ADD(LOG_FLOAT, qx, &logState[6])
LOG_ADD(LOG_FLOAT, qy, &logState[7])
LOG_ADD(LOG_FLOAT, qz, &logState[8])
LOG_ADD(LOG_FLOAT, qw, &logState[9])
LOG_ADD(LOG_FLOAT, wx, &logState[10])
LOG_ADD(LOG_FLOAT, wy, &logState[11])
LOG_ADD(LOG_FLOAT, wz, &logState[12])
LOG_GROUP_STOP(learnSt)

LOG_GROUP_START(learnGoal)
LOG_ADD(LOG_FLOAT, px, &logGoal[0])
LOG_ADD(LOG_FLOAT, py, &logGoal[1])
LOG_ADD(LOG_FLOAT, pz, &logGoal[2])
LOG_ADD(LOG_FLOAT, vx, &logGoal[3])
LOG_ADD(LOG_FLOAT, vy, &logGoal[4])
LOG_ADD(LOG_FLOAT, vz, &logGoal[5])
LOG_ADD(LOG_FLOAT, ax, &logGoal[6])
LOG_ADD(LOG_FLOAT, ay, &logGoal[7])
LOG_ADD(LOG_FLOAT, az, &logGoal[8])
LOG_ADD(LOG_FLOAT, wx, &logGoal[9])
LOG_ADD(LOG_FLOAT, wy, &logGoal[10])
LOG_ADD(LOG_FLOAT, wz, &logGoal[11])
LOG_ADD(LOG_FLOAT, yaw, &logGoal[12])
LOG_GROUP_STOP(learnGoal)

LOG_GROUP_START(learnNbr)
LOG_ADD(LOG_FLOAT, dx0, &logNbr[0])
LOG_ADD(LOG_FLOAT, dy0, &logNbr[1])
LOG_ADD(LOG_FLOAT, dz0, &logNbr[2])
LOG_ADD(LOG_FLOAT, vx0, &logNbr[3])
LOG_ADD(LOG_FLOAT, vy0, &logNbr[4])
LOG_ADD(LOG_FLOAT, vz0, &logNbr[5])
LOG_ADD(LOG_FLOAT, dx1, &logNbr[6])
LOG_ADD(LOG_FLOAT, dy1, &logNbr[7])
LOG_ADD(LOG_FLOAT, dz1, &logNbr[8])
LOG_ADD(LOG_FLOAT, vx1, &logNbr[9])
LOG_ADD(LOG_FLOAT, vy1, &logNbr[10])
LOG_ADD(LOG_FLOAT, vz1, &logNbr[11])
LOG_GROUP_STOP(learnNbr)

LOG_GROUP_START(learnTof)
LOG_ADD(LOG_INT16, r0, &logTof[0])
LOG_ADD(LOG_INT16, r1, &logTof[1])
LOG_ADD(LOG_INT16, r2, &logTof[2])
LOG_ADD(LOG_INT16, r3, &logTof[3])
LOG_ADD(LOG_INT16, r4, &logTof[4])
LOG_ADD(LOG_INT16, r5, &logTof[5])
LOG_ADD(LOG_INT16, r6, &logTof[6])
LOG_ADD(LOG_INT16, r7, &logTof[7])
LOG_ADD(LOG_INT16, r8, &logTof[8])
LOG_ADD(LOG_INT16, r9, &logTof[9])
LOG_ADD(LOG_INT16, r10, &logTof[10])
LOG_ADD(LOG_INT16, r11, &logTof[11])
LOG_ADD(LOG_INT16, r12, &logTof[12])
LOG_ADD(LOG_INT16, r13, &logTof[13])
LOG_ADD(LOG_INT16, r14, &logTof[14])
LOG_ADD(LOG_INT16, r15, &logTof[15])
LOG_ADD(LOG_INT16, r16, &logTof[16])
LOG_ADD(LOG_INT16, r17, &logTof[17])
LOG_ADD(LOG_INT16, r18, &logTof[18])
LOG_ADD(LOG_INT16, r19, &logTof[19])
LOG_ADD(LOG_INT16, r20, &logTof[20])
LOG_ADD(LOG_INT16, r21, &logTof[21])
LOG_ADD(LOG_INT16, r22, &logTof[22])
LOG_ADD(LOG_INT16, r23, &logTof[23])
LOG_ADD(LOG_INT16, r24, &logTof[24])
LOG_ADD(LOG_INT16, r25, &logTof[25])
LOG_ADD(LOG_INT16, r26, &logTof[26])
LOG_ADD(LOG_INT16, r27, &logTof[27])
LOG_ADD(LOG_INT16, r28, &logTof[28])
LOG_ADD(LOG_INT16, r29, &logTof[29])
LOG_ADD(LOG_INT16, r30, &logTof[30])
LOG_ADD(LOG_INT16, r31, &logTof[31])
LOG_GROUP_STOP(learnTof)

LOG_GROUP_START(learnOut)
LOG_ADD(LOG_FLOAT, m1, &logThrust[0])
LOG_ADD(LOG_FLOAT, m2, &logThrust[1])
LOG_ADD(LOG_FLOAT, m3, &logThrust[2])
LOG_ADD(LOG_FLOAT, m4, &logThrust[3])
LOG_ADD(LOG_FLOAT, a00, &logAttention[0])
LOG_ADD(LOG_FLOAT, a01, &logAttention[1])
LOG_ADD(LOG_FLOAT, a02, &logAttention[2])
LOG_ADD(LOG_FLOAT, a10, &logAttention[3])
LOG_ADD(LOG_FLOAT, a11, &logAttention[4])
LOG_ADD(LOG_FLOAT, a12, &logAttention[5])
LOG_ADD(LOG_FLOAT, a20, &logAttention[6])
LOG_ADD(LOG_FLOAT, a21, &logAttention[7])
LOG_ADD(LOG_FLOAT, a22, &logAttention[8])
LOG_GROUP_STOP(learnOut)

LOG_GROUP_START(learnInfo)
LOG_ADD(LOG_UINT32, step, &logStep)
LOG_ADD(LOG_UINT32, hash, &logHash)
LOG_ADD(LOG_UINT16, tofAge, &logTofAge)
LOG_ADD(LOG_UINT8, nbrCount, &logNbrCount)
LOG_ADD(LOG_UINT8, mode, &logMode)
LOG_GROUP_STOP(learnInfo)
