"""Rollouts for training: scenario sampling, domain randomisation, and DAgger data collection.

`sample_batch` draws one rollout batch (the missions of W worlds, the quadrotor constants and the
radio model); `collect_dagger` flies it with the expert/student mixture and returns the student's
observations labelled with the expert's thrusts.

Domain randomisation: the `Simulator` takes ONE `QuadParams` and ONE `RadioConfig` per instance
(no per-world parameter arrays), so mass, thrust-to-weight, motor lag, sensor noise and the radio
rate/loss are drawn per rollout batch; scenarios, speeds, heights and obstacle fields per world.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from learn_hil.mission import Drone, Mission, TrajectorySettings, World
from learn_hil.onboard import layout
from learn_hil.sim.params import CF21, QuadParams
from learn_hil.sim.radio import RadioConfig
from learn_hil.train.config import RandomizationConfig, ScenarioConfig

TRAIN_SEED_LIMIT = 100_000  # training scenario seeds stay below; evaluation seeds start here


@dataclass
class RolloutBatch:
    """One batch of worlds to fly: missions (W,), constants, radio model, kind, and the sim seed."""

    missions: list[Mission]
    params: QuadParams
    radio: RadioConfig
    kind: str
    seed: int


def hover_mission(n_drones: int, rng: np.random.Generator, seed: int, *, speed_mps: float,
                  height_m: float, near_walls: bool = False) -> Mission:
    """Drones >= 2.4 m apart take small hops around their start: hover and short-range tracking.

    near_walls: each drone at a random yaw, in a room whose walls are 0.4-0.9 m from the outermost waypoints (at
    any angle to the drones' headings: the corners of a small lab)."""
    cols = 4
    rows = int(np.ceil(n_drones / cols))
    xs = (np.arange(cols) - (cols - 1) / 2) * 2.4
    ys = (np.arange(rows) - (rows - 1) / 2) * 2.4
    grid = np.array([(x, y) for y in ys for x in xs])[:n_drones]
    grid = grid + rng.uniform(-0.2, 0.2, size=grid.shape)
    fleet = []
    for i, (x, y) in enumerate(grid):
        n_wp = int(rng.integers(1, 4))
        wps = []
        for _ in range(n_wp):
            d = rng.uniform(-0.5, 0.5, size=2) * rng.choice([0.2, 1.0])
            z = float(np.clip(height_m + rng.uniform(-0.3, 0.3), 0.4, 1.3))
            wps.append((float(x + d[0]), float(y + d[1]), z))
        fleet.append(Drone(id=i, name=f"cf{i + 1:02d}", uri=None, start_m=(float(x), float(y), 0.0),
                           start_yaw_rad=0.0, waypoints_m=tuple(wps)))
    rows_m = 2.4 * rows + 1.0
    room = (10.4, max(rows_m, 6.0), 3.0)
    if near_walls:
        yaw = rng.uniform(-np.pi, np.pi, len(fleet))
        fleet = [dataclasses.replace(d, start_yaw_rad=float(y)) for d, y in zip(fleet, yaw, strict=True)]
        extent = np.abs([w[:2] for d in fleet for w in d.waypoints_m]).max(axis=0)
        room = (*(2 * (extent + rng.uniform(0.4, 0.9, 2))), 3.0)
    mission = Mission(name=f"hover-{seed}", fleet=tuple(fleet), world=World(room_size_m=room),
                      trajectory=TrajectorySettings(speed_mps=speed_mps, hover_before_s=0.0))
    return dataclasses.replace(mission, takeoff=dataclasses.replace(mission.takeoff, height_m=height_m))


def scenario_mission(name: str, n_drones: int, seed: int, rng: np.random.Generator, sc: ScenarioConfig) -> Mission:
    """One world of the paper's randomized design (or a hover world), drawn from `rng`."""
    from learn_hil.sim.world import make_scenario

    speed = float(np.clip(rng.normal(sc.speed_mean_mps, sc.speed_std_mps), *sc.speed_range_mps))
    height = float(rng.uniform(*sc.height_range_m))
    if name == "hover":
        return hover_mission(n_drones, rng, seed, speed_mps=min(speed, 0.5), height_m=height,
                             near_walls=sc.hover_near_walls)
    density = float(rng.uniform(*sc.density_range))
    mission = make_scenario(name, n_drones, seed=seed, height_m=height, speed_mps=speed, density=density)
    if sc.random_heading:
        from learn_hil.sim.world import rotate_mission

        mission = rotate_mission(mission, int(rng.integers(4)))
    return mission


def randomized_params(rng: np.random.Generator, dr: RandomizationConfig) -> QuadParams:
    noise = float(rng.uniform(*dr.sensor_noise_scale))
    return dataclasses.replace(
        CF21, mass_kg=CF21.mass_kg * float(rng.uniform(*dr.mass_scale)),
        thrust_to_weight=float(rng.uniform(*dr.thrust_to_weight)), motor_tau_s=float(rng.uniform(*dr.motor_tau_s)),
        pos_noise_m=CF21.pos_noise_m * noise, vel_noise_mps=CF21.vel_noise_mps * noise,
        gyro_noise_radps=CF21.gyro_noise_radps * noise)


def sample_batch(rng: np.random.Generator, n_worlds: int, n_drones: int, sc: ScenarioConfig,
                 dr: RandomizationConfig) -> RolloutBatch:
    """A rollout batch: either all hover worlds (neighbors often ablated: what a lone drone sees)
    or a mix of the paper's scenarios, with the batch's randomised constants and radio."""
    names = list(sc.weights)
    w = np.array([sc.weights[k] for k in names], float)
    kind = str(rng.choice(names, p=w / w.sum()))
    radio = RadioConfig(rate_hz=float(rng.uniform(*dr.radio_rate_hz)), loss=float(rng.uniform(*dr.radio_loss)))
    if kind == "hover":
        kinds = ["hover"] * n_worlds
        radio = dataclasses.replace(radio, ablate_neighbors=bool(rng.random() < 0.5))
    else:
        paper = [k for k in names if k != "hover"]
        pw = np.array([sc.weights[k] for k in paper], float)
        kinds = [str(k) for k in rng.choice(paper, size=n_worlds, p=pw / pw.sum())]
        kind = "paper"
    missions = [scenario_mission(k, n_drones, int(rng.integers(TRAIN_SEED_LIMIT)), rng, sc) for k in kinds]
    return RolloutBatch(missions, randomized_params(rng, dr), radio, kind, int(rng.integers(2**31)))


def nearest_ranges(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Raw observations (M, 62) -> (ToF minimum range (M,), nearest neighbor distance |dp| (M,))."""
    dp = obs[:, layout.NEIGHBOR_SLICE][:, 0:3]  # nearest neighbor first
    return obs[:, layout.TOF_SLICE].min(axis=1), np.linalg.norm(dp, axis=1)


def encounter_mask(obs: np.ndarray, tof_m: float, neighbor_m: float, ranges=None) -> np.ndarray:
    """(M,) bool: raw observations (M, 62) near an obstacle (ToF min < tof_m) or a neighbor (|dp| < neighbor_m);
    `ranges`: `nearest_ranges(obs)` when already computed."""
    tof_min, nbr_m = nearest_ranges(obs) if ranges is None else ranges
    return (tof_min < tof_m) | (nbr_m < neighbor_m)


class FastStudent:
    """The actor on `sim.observe()`, one full forward per control step.

    Equivalent to `LearnController` with its asynchronous encoder cache (and no ToF filter): the
    simulator holds `tof_m` between ToF frames and `neighbor_obs` between table changes, so
    re-encoding the held inputs gives the same embeddings. `last_observation` (W, N, 62).
    The forward is the compiled kernel's on the CPU (`fit_kernel.forward_outputs`: the same on every
    x86-64 vector width, where torch's is not, so a recipe's samples do not depend on the machine).
    """

    def __init__(self, actor, device: str = "cpu"):
        import torch

        from learn_hil.policy.fit_kernel import FrozenForward

        self.torch = torch
        self.actor = actor.to(device).eval()
        self.device = device
        self.forward = FrozenForward(self.actor)
        self.last_observation: np.ndarray | None = None

    def act(self, sim) -> np.ndarray:
        from learn_hil.onboard.observation import build_observation

        o = sim.observe()
        obs = build_observation(o["estimate"], o["goal"], o["neighbor_obs"], o["tof_m"])
        self.last_observation = obs
        raw = self.forward(self.torch.from_numpy(obs.reshape(-1, layout.OBS_DIM)).to(self.device))
        u = 0.5 * (np.clip(raw.cpu().numpy(), -1.0, 1.0) + 1.0)
        return u.reshape(obs.shape[:-1] + (4,))


@dataclass
class DaggerData:
    """Samples of one rollout: obs (M, 62) float32, target (M, 4) float32 = 2 u_expert - 1, and stats."""

    obs: np.ndarray
    target: np.ndarray
    stats: dict


@dataclass
class RolloutJob:
    """A rollout batch with everything random about its flight drawn: the worlds' trajectories, the number of
    control steps, the expert/student choice of each drone per mixing segment, and the action-noise offsets.
    Drawn in the main process in a fixed order (`plan_rollout`), so flying jobs in any process or order
    (`fly_rollout`) gives the same samples as flying them one after another."""

    batch: RolloutBatch
    trajectories: list[dict]
    n_steps: int
    beta: float
    mix_segment_steps: int
    use_expert: np.ndarray  # (segments, W, N) bool: segment k // mix_segment_steps
    noise_hold_steps: int
    noise: np.ndarray | None  # (holds, W, N, 4) thrust offsets, None: no action noise


def plan_rollout(batch: RolloutBatch, *, beta: float, rng: np.random.Generator, settle_s: float,
                 mix_segment_steps: int, max_steps: int | None = None, action_noise: float = 0.0,
                 action_noise_hold_s: float = 0.1) -> RolloutJob:
    """Draw the flight of `batch` from `rng`: the draws of a step-by-step flight (at step k the noise offsets
    when k % hold == 0, then the expert choice when k % mix_segment_steps == 0), in that order."""
    from learn_hil.sim.simulator import CONTROL_EVERY, fleet_duration_s, plan_worlds

    trajectories = plan_worlds(batch.missions)
    control_dt_s = layout.SIM_DT_S * CONTROL_EVERY
    n_steps = int(round((fleet_duration_s(batch.missions, trajectories) + settle_s) / control_dt_s))
    if max_steps is not None:
        n_steps = min(n_steps, int(max_steps))
    w, n = len(batch.missions), len(batch.missions[0].fleet)
    hold = max(1, int(round(action_noise_hold_s / control_dt_s)))
    masks, offsets = [], []
    for k in range(n_steps):
        if action_noise > 0 and k % hold == 0:
            offsets.append(rng.normal(0.0, action_noise, (w, n, 4)))
        if k % mix_segment_steps == 0:
            masks.append(rng.random((w, n)) < beta)
    return RolloutJob(batch, trajectories, n_steps, beta, mix_segment_steps, np.array(masks), hold,
                      np.array(offsets) if offsets else None)


def collect_dagger(actor, batch: RolloutBatch, *, beta: float, rng: np.random.Generator, settle_s: float,
                   mix_segment_steps: int, max_steps: int | None = None, action_noise: float = 0.0,
                   action_noise_hold_s: float = 0.1, **fly_kwargs) -> DaggerData:
    """Fly `batch` with the mixture: each drone follows the expert (SBC, privileged) with
    probability `beta` (re-drawn every `mix_segment_steps` control steps) else the student
    (the actor on onboard observations): `plan_rollout` draws the flight, `fly_rollout` (given `fly_kwargs`:
    sample_every, device, expert_config and the sampling rules) flies it."""
    job = plan_rollout(batch, beta=beta, rng=rng, settle_s=settle_s, mix_segment_steps=mix_segment_steps,
                       max_steps=max_steps, action_noise=action_noise, action_noise_hold_s=action_noise_hold_s)
    return fly_rollout(actor, job, **fly_kwargs)


def fly_rollout(actor, job: RolloutJob, *, sample_every: int, device: str = "cpu", expert_config=None,
                drop_after_collision_s: float = 0.0, dense_tof_m: float = 0.0,
                dense_neighbor_m: float = 0.0, drop_infeasible: bool = False,
                infeasible_repeat: int = 1) -> DaggerData:
    """Fly a drawn rollout. Every `sample_every`-th step the student's observation
    (exactly what the actor consumed) is stored with the expert's thrusts as the label.
    Samples of drones lying on the floor (crashed) are dropped, and those of a drone within
    `drop_after_collision_s` after its latest quad, obstacle or wall collision (0: none). `expert_config`
    (an SBCConfig, or None for the defaults) configures the expert. The job's action noise (a per-rotor
    thrust offset, held for its hold steps) is added to the flown thrusts, not the labels.
    Dense sampling near contact: between the `sample_every`-th steps, the samples of drones whose ToF minimum
    range is below `dense_tof_m` or whose nearest neighbor is closer than `dense_neighbor_m` are stored too
    (0 and 0: off; only while the student observes every step, beta < 1), so the rare last centimetres get every
    control step's state, not every third. `drop_infeasible`: samples whose label comes from an infeasible expert QP
    (solved with the neighbor rows relaxed, or the last safe acceleration held) are not stored;
    `infeasible_repeat` k > 1: they are stored k times (weighed k times in the fitting).
    """
    from learn_hil.control import SBCController
    from learn_hil.sim.simulator import Simulator

    t0 = time.perf_counter()
    batch, beta = job.batch, job.beta
    sim = Simulator(batch.missions, seed=batch.seed, params=batch.params, radio=batch.radio,
                    trajectories=job.trajectories)
    expert = SBCController(expert_config)
    expert.reset(sim)
    student = FastStudent(actor, device)
    w, n = sim.shape
    n_steps = job.n_steps
    obs_list, tgt_list = [], []
    drop_steps = drop_after_collision_s / sim.control_dt_s
    last_collision = np.full((w, n), -np.inf)  # control step of each drone's latest collision
    collisions = np.zeros((w, n), np.int64)
    expert_time = student_time = 0.0
    dense = dense_tof_m > 0 or dense_neighbor_m > 0
    dense_samples = infeasible_dropped = infeasible_repeated = 0
    for k in range(n_steps):
        use_expert = job.use_expert[k // job.mix_segment_steps]
        ts = time.perf_counter()
        u_student = student.act(sim) if beta < 1.0 or k % sample_every == 0 else None
        te = time.perf_counter()
        u_expert = expert.act(sim)
        expert_time += time.perf_counter() - te
        student_time += te - ts
        if drop_steps > 0:
            c = sim.contacts
            now = c.qq_collisions + c.qo_collisions + c.wall_collisions
            last_collision[now > collisions] = k
            collisions = now
        dense_step = dense and k % sample_every != 0 and u_student is not None
        if k % sample_every == 0 or dense_step:
            keep = ~sim.contacts.crashed.reshape(-1)
            if drop_steps > 0:
                keep &= (k - last_collision).reshape(-1) > drop_steps
            infeasible = ~expert.filter.last_feasible
            if drop_infeasible:
                infeasible_dropped += int((keep & infeasible).sum())
                keep &= ~infeasible
            if dense_step:
                keep &= encounter_mask(student.last_observation.reshape(-1, layout.OBS_DIM), dense_tof_m,
                                       dense_neighbor_m)
                dense_samples += int(keep.sum())
            rows = np.flatnonzero(keep)
            if infeasible_repeat > 1:
                hard = np.flatnonzero(keep & infeasible)
                rows = np.concatenate([rows] + [hard] * (infeasible_repeat - 1))
                infeasible_repeated += len(hard) * (infeasible_repeat - 1)
            obs_list.append(student.last_observation.reshape(-1, layout.OBS_DIM)[rows])
            tgt_list.append((2.0 * u_expert.reshape(-1, 4) - 1.0).astype(np.float32)[rows])
        u = u_expert if u_student is None else np.where(use_expert[..., None], u_expert, u_student)
        if job.noise is not None:
            u = np.clip(u + job.noise[k // job.noise_hold_steps], 0.0, 1.0)
        sim.step(u)
    obs = np.concatenate(obs_list).astype(np.float32)
    tgt = np.concatenate(tgt_list).astype(np.float32)
    wall = time.perf_counter() - t0
    stats = {"kind": batch.kind, "beta": beta, "steps": n_steps, "drone_steps": n_steps * w * n,
             "samples": len(obs), "dense_samples": dense_samples, "infeasible_dropped": infeasible_dropped,
             "infeasible_repeated": infeasible_repeated, "wall_s": wall, "drone_steps_per_s": n_steps * w * n / wall,
             "expert_s": expert_time, "student_s": student_time,
             "qq": float((sim.contacts.qq_collisions > 0).mean()), "qo": float((sim.contacts.qo_collisions > 0).mean()),
             "crashed": float(sim.contacts.crashed.mean()), "qp_infeasible": int(expert.infeasible_count),
             "qp_relaxed": int(expert.filter.relaxed_count), "qp_fallback": int(expert.filter.fallback_count)}
    return DaggerData(obs, tgt, stats)


def fly_rollouts(actor, jobs: list[RolloutJob], pool=None, *, device: str = "cpu", **fly_kwargs):
    """Yield the DaggerData of each job, in order: one after another here, or all at once in `pool` (a
    `concurrent.futures` process pool; the workers fly a copy of the actor on the CPU). The samples are the
    same either way: everything random was drawn into the jobs."""
    if pool is None:
        for job in jobs:
            yield fly_rollout(actor, job, device=device, **fly_kwargs)
        return
    state = {"hidden": actor.hidden, "state_dict": {k: v.detach().cpu() for k, v in actor.state_dict().items()}}
    futures = [pool.submit(_fly_in_worker, state, job, fly_kwargs) for job in jobs]
    for future in futures:
        yield future.result()


def _fly_in_worker(state: dict, job: RolloutJob, fly_kwargs: dict) -> DaggerData:
    import torch

    from learn_hil.policy.checkpoint import fresh_actor

    torch.set_num_threads(1)
    actor = fresh_actor(hidden=state["hidden"])
    actor.load_state_dict(state["state_dict"])
    return fly_rollout(actor, job, **fly_kwargs)


def rollout_pool(workers: int):
    """A process pool of `workers` for `fly_rollouts` (spawned: no forked torch state; the workers end with
    this process, `learn_hil.workers`), or None for <= 1."""
    if workers <= 1:
        return None
    from learn_hil.workers import spawn_executor

    return spawn_executor(workers)
