"""Stage 2: PPO with the asymmetric critic and the paper's two-stage reward.

Policy: a Gaussian on the actor's raw outputs a (B, 4), mean = LearnActor(obs) (onboard
observations only), a learnable log-std (4,); the flown thrust is u = 0.5 (clip(a, -1, 1) + 1).
Critic: `LearnCritic` on privileged observations (B, 39) = true self part (18) + the true
2 nearest neighbors' [dp, dv] (12) + a 3 x 3 signed-distance grid (9) around the drone.

Reward per drone and control step (facts, Reward): r = -dt * sum of weighted costs
    position |p - p_goal| (w 1), effort |u| (0.05), yaw 1 - cos(yaw error) (0.5),
    body rate |omega| (0.2), crash (1), low altitude z < 0.2 m (1), new quad collision (5),
    new obstacle collision (5), obstacle proximity 0.05 / max(d, 0.01) when d < 0.05 m, smoothness
    |u_t - u_{t-1}| (4).
`ppo.reward_weights` overrides these weights by name.
Stage 2 (from iteration `sbc_stage_after`) adds the SBC-guided terms, computed by the privileged
SBC on the same state: thrust disagreement |u - u_sbc| scaled by exp(-h_min / 0.5) (h_min the
smallest active barrier value, floored at 0: close to the boundary counts more) (w 1), boundary proximity
exp(-h_min / 0.1) (w 0.5), no QP solution (w 1); while the filter is active (its safe
acceleration differs from the tracking acceleration) effort and smoothness are masked out.

Imitation anchor (`ppo.bc_weight` > 0): the actor's loss adds bc_weight x the stage-1 loss between its
mean and the training expert's thrusts (the SBC of `expert`, the same one DAgger imitates) on the states
the rollout visited, with stage 1's encounter weights; drones on the floor weigh 0. On these student
states this is DAgger carried on inside PPO: the policy gradient may move the actor only where it pays
more than the imitation it gives up. With `ppo.bc_replay_samples` > 0 the anchor's minibatches come
from a replay of the labelled states of all iterations so far (stage 1's `Dataset` window, starting
from stage 1's own aggregate), so it holds the actor to the expert everywhere, not only on the last
two seconds flown. `ppo.critic_warmup` iterations first fit the fresh critic to the warm-started
actor's returns with the actor and its log-std frozen.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from learn_hil.onboard import layout
from learn_hil.train.config import TrainConfig

SDF_OFFSETS_M = np.array([(dx, dy) for dy in (0.5, 0.0, -0.5) for dx in (-0.5, 0.0, 0.5)])  # (9, 2) row-major
SDF_CLIP_M = 2.0
WEIGHTS = {"position": 1.0, "effort": 0.05, "yaw": 0.5, "rate": 0.2, "crash": 1.0, "low": 1.0, "qq": 5.0,
           "qo": 5.0, "proximity": 1.0, "smooth": 4.0, "sbc_disagree": 1.0, "sbc_boundary": 0.5, "sbc_nosol": 1.0}


def sdf_grid(sim) -> np.ndarray:
    """(W, N, 9) signed horizontal distance (m) from 9 grid points around each drone to the nearest
    obstacle surface or wall (negative inside an obstacle), clipped to +-2 m."""
    w, n = sim.shape
    pts = sim.pos[:, :, None, :2] + SDF_OFFSETS_M[None, None]  # (W, N, 9, 2)
    half = sim.room_size_m[:, None, None, :2] / 2
    d = np.min(half - np.abs(pts), axis=-1)  # walls
    xy, r, mask = sim.obstacles["xy"], sim.obstacles["r"], sim.obstacles["mask"]
    if xy.shape[1]:
        diff = pts[:, :, :, None, :] - xy[:, None, None, :, :]  # (W, N, 9, O, 2)
        dist = np.linalg.norm(diff, axis=-1) - r[:, None, None, :]
        dist = np.where(mask[:, None, None, :], dist, np.inf)
        d = np.minimum(d, dist.min(axis=-1))
    return np.clip(d, -SDF_CLIP_M, SDF_CLIP_M)


def true_neighbors(sim) -> np.ndarray:
    """(W, N, 12) the 2 nearest neighbors' [dp, dv] from true state (placeholder when missing)."""
    w, n = sim.shape
    out = np.tile(np.array(layout.NEIGHBOR_PLACEHOLDER_DP_M + (0.0, 0.0, 0.0), float), (w, n, 2))
    if n < 2:
        return out
    dp = sim.pos[:, None, :, :] - sim.pos[:, :, None, :]  # (W, N, N, 3) neighbor - self
    dv = sim.vel[:, None, :, :] - sim.vel[:, :, None, :]
    dist = np.linalg.norm(dp, axis=-1) + np.eye(n)[None] * 1e9
    order = np.argsort(dist, axis=-1)[..., :2]
    for k in range(min(2, n - 1)):
        idx = order[..., k][..., None, None]
        out[..., 6 * k:6 * k + 3] = np.take_along_axis(dp, np.broadcast_to(idx, (w, n, 1, 3)), axis=2)[:, :, 0]
        out[..., 6 * k + 3:6 * k + 6] = np.take_along_axis(dv, np.broadcast_to(idx, (w, n, 1, 3)), axis=2)[:, :, 0]
    return out


def critic_observation(sim) -> np.ndarray:
    """(W, N, 39) float32 privileged critic input."""
    from learn_hil.onboard.observation import self_observation
    from learn_hil.sim.dynamics import rotation_to_quat_xyzw

    w, n = sim.shape
    state = np.concatenate([sim.pos, sim.vel, rotation_to_quat_xyzw(sim.rot.reshape(-1, 3, 3)).reshape(w, n, 4),
                            sim.omega], axis=-1)
    return np.concatenate([self_observation(state, sim.goal), true_neighbors(sim), sdf_grid(sim)],
                          axis=-1).astype(np.float32)


class SBCProbe:
    """The training expert (an SBC with privileged state) evaluated on the current state, keeping what
    the reward needs from the QP it just solved: thrusts u_sbc (W, N, 4), smallest active barrier value
    h_min (W, N), filter active (W, N), QP feasible (W, N)."""

    def __init__(self, config=None):
        from learn_hil.control import SBCController

        self.sbc = SBCController(config)

    def reset(self, sim) -> None:
        self.sbc.reset(sim)

    def __call__(self, sim) -> dict:
        w, n = sim.shape
        u = self.sbc.act(sim)
        f = self.sbc.filter
        amax = self.sbc.config.alpha_max_mps2
        filt_active = np.linalg.norm(f.last_safe - np.clip(f.last_a_des, -amax, amax), axis=1) > 1e-3
        return {"u": u, "h_min": np.clip(f.last_h_min, 0.0, 10.0).reshape(w, n), "active": filt_active.reshape(w, n),
                "feasible": f.last_feasible.reshape(w, n).copy()}


def step_reward(sim, u: np.ndarray, u_prev: np.ndarray, prev_qq: np.ndarray, prev_qo: np.ndarray,
                sbc: dict | None, weights: dict[str, float] = WEIGHTS) -> tuple[np.ndarray, dict]:
    """Reward (W, N) of the control step just taken (see the module docstring) and its terms."""
    from learn_hil.sim.dynamics import yaw_of

    w, n = sim.shape
    dt = sim.control_dt_s
    pos_err = np.linalg.norm(sim.pos - sim.goal[..., 0:3], axis=-1)
    yaw = yaw_of(sim.rot.reshape(-1, 3, 3)).reshape(w, n)
    terms = {
        "position": pos_err,
        "effort": np.linalg.norm(u, axis=-1),
        "yaw": 1.0 - np.cos(yaw - sim.goal[..., 12]),
        "rate": np.linalg.norm(sim.omega, axis=-1),
        "crash": sim.contacts.crashed.astype(float),
        "low": (sim.pos[..., 2] < 0.2).astype(float),
        "qq": (sim.contacts.qq_collisions > prev_qq).astype(float),
        "qo": (sim.contacts.qo_collisions > prev_qo).astype(float),
        "smooth": np.linalg.norm(u - u_prev, axis=-1),
    }
    sdf_here = sdf_grid(sim)[..., 4] - sim.params.arm_m
    terms["proximity"] = np.where(sdf_here < 0.05, 0.05 / np.maximum(sdf_here, 0.01), 0.0)
    if sbc is not None:
        terms["sbc_disagree"] = np.linalg.norm(u - sbc["u"], axis=-1) * np.exp(-sbc["h_min"] / 0.5)
        terms["sbc_boundary"] = np.exp(-sbc["h_min"] / 0.1)
        terms["sbc_nosol"] = (~sbc["feasible"]).astype(float)
        for k in ("effort", "smooth"):
            terms[k] = np.where(sbc["active"], 0.0, terms[k])
    cost = sum(weights[k] * v for k, v in terms.items())
    return -dt * cost, {k: float(np.mean(v)) for k, v in terms.items()}


def gae(rewards: np.ndarray, values: np.ndarray, last_value: np.ndarray, gamma: float, lam: float):
    """rewards, values (T, B); last_value (B,) -> advantages, returns (T, B)."""
    t_len = len(rewards)
    adv = np.zeros_like(rewards)
    last = np.zeros_like(last_value)
    for t in reversed(range(t_len)):
        nxt = last_value if t == t_len - 1 else values[t + 1]
        delta = rewards[t] + gamma * nxt - values[t]
        last = delta + gamma * lam * last
        adv[t] = last
    return adv, adv + values


def run_ppo(cfg: TrainConfig, actor, *, device: str = "cpu", on_iteration: Callable[[dict], None] | None = None,
            max_steps: int | None = None, stage1_data=None) -> dict:
    """Stage 2 fine-tuning of `actor` (in place). `stage1_data`: stage 1's aggregate (a dagger `Dataset`),
    the anchor's replay starts from it. Returns {"history": [...], "critic": critic}."""
    import torch

    from learn_hil.onboard.observation import build_observation
    from learn_hil.policy.fit_kernel import fit_outputs
    from learn_hil.policy.model import LearnCritic
    from learn_hil.sim.simulator import Simulator
    from learn_hil.train.config import expert_config
    from learn_hil.train.dagger import Dataset, imitation_loss, sample_weights
    from learn_hil.train.rollout import sample_batch

    p = cfg.ppo
    rng = np.random.default_rng(cfg.seed + 1)
    torch.manual_seed(cfg.seed + 1)
    critic = LearnCritic(hidden=p.critic_hidden).to(device)
    log_std = torch.nn.Parameter(torch.full((4,), p.init_log_std, device=device))
    actor.to(device).train()
    opt = torch.optim.Adam([*actor.parameters(), log_std, *critic.parameters()], lr=p.lr)
    horizon = p.horizon_steps if max_steps is None else min(p.horizon_steps, max_steps)
    probe = SBCProbe(expert_config(cfg))
    weights = {**WEIGHTS, **p.reward_weights}
    replay = None
    if p.bc_weight > 0 and p.bc_replay_samples > 0:
        replay = Dataset(p.bc_replay_samples, seed=cfg.seed + 2) if stage1_data is None else stage1_data
        replay.max_samples = p.bc_replay_samples
    sim = None
    history = []
    sc = cfg.scenarios
    paper_only = type(sc)(**{**sc.__dict__, "weights": {k: v for k, v in sc.weights.items() if k != "hover"}
                             or sc.weights})

    def new_sim():
        batch = sample_batch(rng, p.worlds, p.drones, paper_only, cfg.randomization)
        s = Simulator(batch.missions, seed=batch.seed, params=batch.params, radio=batch.radio)
        probe.reset(s)
        return s

    for it in range(p.iterations):
        t0 = time.perf_counter()
        use_sbc = it >= p.sbc_stage_after
        warmup = it < p.critic_warmup
        if sim is None or sim.t_s + horizon * sim.control_dt_s > sim.trajectory_duration_s + cfg.dagger.settle_s:
            sim = new_sim()
            u_prev = np.asarray(sim.last_command, float).copy()
        w, n = sim.shape
        b = w * n
        obs_buf = np.zeros((horizon, b, layout.OBS_DIM), np.float32)
        cobs_buf = np.zeros((horizon, b, 39), np.float32)
        act_buf = np.zeros((horizon, b, 4), np.float32)
        logp_buf = np.zeros((horizon, b), np.float32)
        val_buf = np.zeros((horizon, b), np.float32)
        rew_buf = np.zeros((horizon, b), np.float32)
        tgt_buf = np.zeros((horizon, b, 4), np.float32)  # 2 u_expert - 1 (with bc_weight > 0)
        up_buf = np.ones((horizon, b), bool)  # drone not on the floor
        term_means: dict[str, float] = {}
        for t in range(horizon):
            o = sim.observe()
            obs = build_observation(o["estimate"], o["goal"], o["neighbor_obs"], o["tof_m"]).reshape(b, -1)
            cobs = critic_observation(sim).reshape(b, -1)
            probed = probe(sim) if use_sbc or p.bc_weight > 0 else None
            sbc = probed if use_sbc else None
            if probed is not None:
                tgt_buf[t] = 2.0 * probed["u"].reshape(b, 4) - 1.0
            up_buf[t] = ~sim.contacts.crashed.reshape(b)
            with torch.no_grad():
                mean, _ = actor(torch.from_numpy(obs).to(device))
                dist = torch.distributions.Normal(mean, log_std.exp())
                a = dist.sample()
                logp = dist.log_prob(a).sum(-1)
                v, _ = critic(torch.from_numpy(cobs).to(device))
            a_np = a.cpu().numpy()
            u = (0.5 * (np.clip(a_np, -1.0, 1.0) + 1.0)).reshape(w, n, 4)
            prev_qq, prev_qo = sim.contacts.qq_collisions.copy(), sim.contacts.qo_collisions.copy()
            sim.step(u)
            r, terms = step_reward(sim, u, u_prev, prev_qq, prev_qo, sbc, weights)
            u_prev = u
            obs_buf[t], cobs_buf[t], act_buf[t] = obs, cobs, a_np
            logp_buf[t], val_buf[t], rew_buf[t] = logp.cpu().numpy(), v.cpu().numpy(), r.reshape(b)
            for k, val in terms.items():
                term_means[k] = term_means.get(k, 0.0) + val / horizon
        with torch.no_grad():
            last_v, _ = critic(torch.from_numpy(critic_observation(sim).reshape(b, -1)).to(device))
        adv, ret = gae(rew_buf, val_buf, last_v.cpu().numpy(), p.gamma, p.lam)
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        m = horizon * b
        bc_w = np.zeros(m, np.float32)
        if p.bc_weight > 0:
            enc = sample_weights(obs_buf.reshape(m, -1), cfg.dagger)
            bc_w = (np.ones(m, np.float32) if enc is None else enc) * up_buf.reshape(m)
        tensors = [torch.from_numpy(x.reshape(m, *x.shape[2:])).to(device)
                   for x in (obs_buf, cobs_buf, act_buf, logp_buf, adv.astype(np.float32), ret.astype(np.float32),
                             tgt_buf, bc_w)]
        if replay is not None:
            every = slice(None, None, cfg.dagger.sample_every)
            keep = up_buf[every].reshape(-1)
            replay.add(obs_buf[every].reshape(-1, layout.OBS_DIM)[keep], tgt_buf[every].reshape(-1, 4)[keep])
        actor.train()
        log_std.requires_grad_(not warmup)
        pl = vl = bl = 0.0
        n_upd = 0
        for _ in range(p.epochs):
            perm = torch.from_numpy(rng.permutation(m)).to(device)
            for s in range(0, m, p.minibatch):
                idx = perm[s:s + p.minibatch]
                o_, co_, a_, lp_, ad_, rt_, tg_, bw_ = (x[idx] for x in tensors)
                v, _ = critic(co_)
                v_loss = torch.mean((v - rt_) ** 2)
                loss = 0.5 * v_loss
                if not warmup:
                    mean = fit_outputs(actor, o_, torch.get_num_threads())
                    dist = torch.distributions.Normal(mean, log_std.exp())
                    ratio = torch.exp(dist.log_prob(a_).sum(-1) - lp_)
                    pg = -torch.min(ratio * ad_, torch.clamp(ratio, 1 - p.clip, 1 + p.clip) * ad_).mean()
                    loss = loss + pg - p.entropy * dist.entropy().sum(-1).mean()
                    pl += pg.item()
                    if p.bc_weight > 0:
                        bc_mean, bc_tgt, bc_wt = mean, tg_, bw_  # this rollout's minibatch
                        if replay is not None:  # or a minibatch of the replay
                            r_obs, r_tgt = replay.take(rng.integers(0, len(replay), len(idx)))
                            r_w = sample_weights(r_obs, cfg.dagger)
                            bc_mean = fit_outputs(actor, torch.from_numpy(r_obs).to(device), torch.get_num_threads())
                            bc_tgt = torch.from_numpy(r_tgt).to(device)
                            bc_wt = None if r_w is None else torch.from_numpy(r_w).to(device)
                        bc = imitation_loss(bc_mean, bc_tgt, cfg.dagger.loss, weight=bc_wt,
                                            tilt_weight=cfg.dagger.tilt_weight,
                                            huber_delta=cfg.dagger.huber_delta)
                        loss = loss + p.bc_weight * bc
                        bl += bc.item()
                opt.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_([*actor.parameters(), *critic.parameters()], 0.5)
                opt.step()
                vl += v_loss.item()
                n_upd += 1
        actor.eval()
        record = {"stage": "ppo", "iteration": it, "reward_stage": 2 if use_sbc else 1, "critic_warmup": warmup,
                  "reward": float(rew_buf.sum(0).mean()), "policy_loss": pl / max(n_upd, 1),
                  "bc_loss": bl / max(n_upd, 1), "bc_replay": 0 if replay is None else len(replay),
                  "value_loss": vl / max(n_upd, 1), "log_std": log_std.mean().item(), "samples_new": m,
                  "rollout_s": time.perf_counter() - t0, "updates": n_upd}
        record.update({f"cost_{k}": v for k, v in term_means.items()})
        history.append(record)
        if on_iteration is not None:
            on_iteration(record)
    return {"history": history, "critic": critic}
