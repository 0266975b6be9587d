"""Crazyflie 2.1 (with the ToF deck) physical constants, motor layout and the mixer.

Every constant has its unit and its source. "facts" = `shared/docs/learn-reference-facts.md`
(numbers read from the paper and its reference simulator).

Motor layout (body frame: x forward, y left, z up; X configuration, arms on the diagonals)::

        front (+x)
      m4 (CW)   m1 (CCW)          m1 front-right (+d, -d)   spins counter-clockwise
            \\   /                 m2 back-right  (-d, -d)   spins clockwise
             \\ /                  m3 back-left   (-d, +d)   spins counter-clockwise
             / \\                  m4 front-left  (+d, +d)   spins clockwise
            /   \\
      m3 (CCW)  m2 (CW)           d = arm / sqrt(2), arm = 0.046 m (motor radius)

Spin directions are seen from above. A rotor's drag torque on the body is opposite to its
spin, so a clockwise rotor (m2, m4) pushes the body's yaw +z (counter-clockwise) and a
counter-clockwise rotor (m1, m3) pushes it -z. With rotor thrusts f_i (N, along body +z) the
body torques are (right-hand rule about the body axes)::

    tau_x = d * (-f1 - f2 + f3 + f4)          roll:  left motors up -> +tau_x (right side down)
    tau_y = d * (-f1 + f2 + f3 - f4)          pitch: back motors up -> +tau_y (nose down)
    tau_z = k * (-f1 + f2 - f3 + f4)          yaw:   k = TORQUE_TO_THRUST_M

`MIXER @ f = (collective N, tau_x, tau_y, tau_z N m)` and `MIXER_INV` is its inverse
(the matrix an attitude controller uses to turn a wrench into rotor thrusts). This matches the
Crazyflie firmware's quadrotor power distribution (roll/pitch/yaw signs per motor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

GRAVITY_MPS2 = 9.81  # m/s^2, standard value used by the reference simulator


@dataclass(frozen=True)
class QuadParams:
    """Physical constants of one quadrotor model (SI units)."""

    mass_kg: float
    inertia_kgm2: tuple[float, float, float]  # body principal moments (x, y, z)
    arm_m: float  # centre -> motor distance; also the collision radius
    thrust_to_weight: float  # total max thrust / weight
    torque_to_thrust_m: float  # rotor drag torque / rotor thrust
    motor_tau_s: float  # first-order lag time constant, acting on sqrt(thrust)
    thrust_noise_ratio: float  # OU thrust noise, stationary std as a fraction of the thrust
    thrust_noise_tau_s: float  # OU correlation time
    drag_coeff_kgps: float  # linear translational drag F = -c v
    max_body_rate_radps: float  # each body-rate component is clipped to +-this
    pos_noise_m: float  # estimator position noise (std)
    vel_noise_mps: float  # estimator velocity noise (std)
    gyro_noise_radps: float  # estimator body-rate noise (std)
    gravity_mps2: float = GRAVITY_MPS2
    motor_order: tuple[str, ...] = field(default=("front-right", "back-right", "back-left", "front-left"))

    @property
    def weight_n(self) -> float:
        return self.mass_kg * self.gravity_mps2

    @property
    def max_rotor_thrust_n(self) -> float:
        """Thrust of one rotor at normalised command 1.0 (N)."""
        return self.thrust_to_weight * self.weight_n / 4.0

    @property
    def arm_xy_m(self) -> float:
        """|x| = |y| of each motor in the body frame (m): arm / sqrt(2)."""
        return self.arm_m / math.sqrt(2.0)

    @property
    def collision_distance_m(self) -> float:
        """Quad-quad contact distance between centres: 2 x arm (m)."""
        return 2.0 * self.arm_m


CF21 = QuadParams(
    mass_kg=0.04875,  # kg, facts (reference sim; paper: 47 g with decks)
    inertia_kgm2=(2.6214e-5, 2.5611e-5, 4.4057e-5),  # kg m^2, facts (reference sim)
    arm_m=0.046,  # m, facts (paper r = 0.046 m)
    thrust_to_weight=1.9,  # -, facts -> 0.2272 N per rotor
    torque_to_thrust_m=0.005964552,  # m, facts (reference sim)
    motor_tau_s=0.0375,  # s, facts (lag on sqrt(thrust))
    thrust_noise_ratio=0.01,  # -, facts (OU, sigma ~ 0.01 x command)
    thrust_noise_tau_s=0.05,  # s, our choice (facts give only sigma); a few control periods
    drag_coeff_kgps=0.007,  # kg/s, our choice: Forster 2015 rotor drag ~9e-7 x sum(rotor rad/s) at hover
    max_body_rate_radps=35.0,  # rad/s, facts
    pos_noise_m=0.005,  # m, facts
    vel_noise_mps=0.01,  # m/s, facts
    gyro_noise_radps=0.000175,  # rad/s, facts
)

# ToF deck: range noise of one zone (m). VL53L5CX datasheet: ranging accuracy ~ +-15 mm in the
# dark up to 2 m (our choice of sigma; the reference sim's value is not in the facts).
TOF_NOISE_M = 0.01


def mixer_matrix(params: QuadParams = CF21) -> np.ndarray:
    """(4, 4): rotor thrusts f (N, m1..m4) -> (collective N, tau_x, tau_y, tau_z N m)."""
    d = params.arm_xy_m
    k = params.torque_to_thrust_m
    return np.array([
        [1.0, 1.0, 1.0, 1.0],
        [-d, -d, d, d],
        [-d, d, d, -d],
        [-k, k, -k, k],
    ])


MIXER = mixer_matrix(CF21)
MIXER_INV = np.linalg.inv(MIXER)


def wrench_to_thrusts(wrench: np.ndarray, params: QuadParams = CF21) -> np.ndarray:
    """(..., 4) (collective N, tau_x, tau_y, tau_z) -> (..., 4) rotor thrusts in N (unclipped)."""
    inv = MIXER_INV if params is CF21 else np.linalg.inv(mixer_matrix(params))
    return np.asarray(wrench) @ inv.T


def thrusts_to_normalized(thrusts_n: np.ndarray, params: QuadParams = CF21) -> np.ndarray:
    """(..., 4) rotor thrusts in N -> normalised commands in [0, 1] (clipped)."""
    return np.clip(np.asarray(thrusts_n) / params.max_rotor_thrust_n, 0.0, 1.0)


def hover_thrust_normalized(params: QuadParams = CF21) -> float:
    """Normalised rotor command that holds the weight: 1 / thrust_to_weight (~0.526)."""
    return params.weight_n / (4.0 * params.max_rotor_thrust_n)
