"""Stage 1: imitation of the SBC expert with DAgger.

Iteration i flies rollout batches with the mixture (expert with probability beta_i, beta_0 = 1:
pure expert; then beta_i = beta0 * decay**i), labels every visited student observation with the
expert's thrusts, aggregates everything into one dataset, re-fits the observation normalisation
(`RunningNormalizer`, stored in the actor) and trains the actor on the whole aggregate.

Loss ("mse-clip", default): the squared error between the raw output a (B, 4) and the target
t = 2 u_expert - 1, except where the target is saturated (t = +-1): there any a beyond the
bound gives the same flown thrust (u = 0.5 (clip(a) + 1)), so only a on the wrong side of the
bound is penalised. "mse" is the plain squared error on a. "huber-clip" is "mse-clip" with every error e
beyond `huber_delta` costed linearly, delta (2|e| - delta), not e**2 (the same slope at delta): the few labels
far from what the student can fit (an infeasible QP's held acceleration, a bang-bang push) pull on it less.

Encounter weighting (`dagger.proximity_weight` > 0): samples whose ToF minimum range is below
`proximity_tof_m` or whose nearest neighbor is closer than `proximity_neighbor_m` weigh
1 + proximity_weight in the loss (the rare states where imitation errors become collisions);
`contact_weight` adds a second, closer tier (`contact_tof_m`, `contact_neighbor_m`): the last
centimetres, where the expert's barrier pushes hardest.

Warm start (`init_checkpoint`): the actor starts from the checkpoint and its observation
normalisation is kept frozen (re-fitting it would shift every input of the trained network).
The dataset keeps the most recent `max_samples` samples plus, when `reservoir_samples` > 0, a
uniform reservoir of the evicted older ones.
"""

from __future__ import annotations

import gc
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from learn_hil.onboard import layout
from learn_hil.sim.params import MIXER
from learn_hil.train.config import TrainConfig
from learn_hil.train.rollout import encounter_mask, fly_rollouts, nearest_ranges, plan_rollout, sample_batch

SATURATION = 1.0 - 1e-6
# torch threads of the fitting loop: at batch 2048 two threads fit 1.24-1.6x faster than one on a 2-core machine (the
# rollout workers are idle meanwhile). A fixed count, not the machine's core count, so the weights do not depend on
# that (they still depend on the CPU: README, Reproducibility).
FIT_THREADS = 2


# Rotor error -> its collective, roll, pitch and yaw modes (orthonormal: the sign patterns of the
# X mixer's rows over 2), so tilt_weight 1 is the plain per-rotor loss.
ROTOR_MODES = 0.5 * np.sign(MIXER)


def imitation_loss(raw, target, kind: str = "mse-clip", weight=None, tilt_weight: float = 1.0,
                   huber_delta: float = 0.1):
    """Mean loss over (B, 4): see the module docstring. `weight` (B,) makes it a weighted mean over
    samples; `tilt_weight` weighs the roll and pitch modes of the error (`ROTOR_MODES`)."""
    import torch

    if kind == "mse":
        err = raw - target
    else:
        err = raw - target
        hi = target >= SATURATION
        lo = target <= -SATURATION
        err = torch.where(hi, torch.clamp(err, max=0.0), err)
        err = torch.where(lo, torch.clamp(err, min=0.0), err)
    if tilt_weight != 1.0:
        modes = torch.as_tensor(ROTOR_MODES, dtype=err.dtype, device=err.device)
        scale = torch.tensor([1.0, tilt_weight, tilt_weight, 1.0], dtype=err.dtype, device=err.device).sqrt()
        err = (err @ modes.T) * scale
    if kind == "huber-clip":
        size = torch.abs(err)
        cost = torch.where(size <= huber_delta, err**2, huber_delta * (2.0 * size - huber_delta))
    else:
        cost = err**2
    if weight is None:
        return torch.mean(cost)
    per_sample = torch.mean(cost, dim=-1)
    return torch.sum(per_sample * weight) / torch.clamp(torch.sum(weight), min=1e-12)


def sample_weights(obs: np.ndarray, d) -> np.ndarray | None:
    """(M,) float32 loss weights of the config `d` (DaggerConfig), or None when unweighted."""
    if d.proximity_weight <= 0 and d.contact_weight <= 0:
        return None
    ranges = nearest_ranges(obs)
    near = encounter_mask(obs, d.proximity_tof_m, d.proximity_neighbor_m, ranges)
    contact = encounter_mask(obs, d.contact_tof_m, d.contact_neighbor_m, ranges)
    return (1.0 + d.proximity_weight * near + d.contact_weight * contact).astype(np.float32)


def beta_schedule(iteration: int, beta0: float, decay: float, beta_min: float = 0.0) -> float:
    """Expert probability of iteration `iteration` (0: beta0, typically 1 = pure expert)."""
    if iteration == 0:
        return beta0
    return max(beta_min, beta0 * decay**iteration)


@dataclass
class Dataset:
    """Aggregated samples: the recent window is capped at `max_samples` (the oldest chunks evicted
    first); evicted samples enter a uniform reservoir of `reservoir` samples (0: dropped)."""

    max_samples: int
    reservoir: int = 0
    seed: int = 0
    obs: list[np.ndarray] = field(default_factory=list)
    target: list[np.ndarray] = field(default_factory=list)
    res_obs: np.ndarray | None = None
    res_target: np.ndarray | None = None
    seen_evicted: int = 0

    def add(self, obs: np.ndarray, target: np.ndarray) -> None:
        self.obs.append(obs)
        self.target.append(target)
        while self.recent > self.max_samples and len(self.obs) > 1:
            self._evict(self.obs.pop(0), self.target.pop(0))

    def _evict(self, obs: np.ndarray, target: np.ndarray) -> None:
        if self.reservoir <= 0:
            return
        rng = np.random.default_rng(self.seed + self.seen_evicted)
        if self.res_obs is None:
            self.res_obs = np.empty((0, obs.shape[1]), obs.dtype)
            self.res_target = np.empty((0, target.shape[1]), target.dtype)
        room = self.reservoir - len(self.res_obs)
        take = min(room, len(obs))
        if take > 0:  # fill first
            idx = rng.choice(len(obs), size=take, replace=False)
            self.res_obs = np.concatenate([self.res_obs, obs[idx]])
            self.res_target = np.concatenate([self.res_target, target[idx]])
        # reservoir sampling (vectorised): evicted sample j (global index n_j) replaces a random slot
        # with probability reservoir / (n_j + 1)
        n_j = self.seen_evicted + np.arange(len(obs))
        keep = rng.random(len(obs)) < self.reservoir / (n_j + 1.0)
        keep[:take] = False
        if take > 0:
            keep[idx] = False
        slots = rng.integers(0, self.reservoir, size=int(keep.sum()))
        self.res_obs[slots] = obs[keep]
        self.res_target[slots] = target[keep]
        self.seen_evicted += len(obs)

    def carried(self, max_samples: int, reservoir: int, seed: int) -> Dataset:
        """These samples under new caps and seed (a chain's next leg): the reservoir keeps its first `reservoir`
        samples, then the oldest recent chunks are evicted into it until the window fits `max_samples`."""
        out = Dataset(max_samples, reservoir, seed=seed, seen_evicted=self.seen_evicted)
        if self.res_obs is not None and reservoir > 0:
            out.res_obs, out.res_target = self.res_obs[:reservoir].copy(), self.res_target[:reservoir].copy()
        for obs, target in zip(self.obs, self.target, strict=True):
            out.add(obs, target)
        return out

    def save(self, path: str | Path, **meta) -> None:
        """Write every sample and the eviction state to the .npz at `path` (written whole, then renamed into place),
        with `meta` (ints and strings: what the samples belong to) for `load` to return."""
        path = Path(path)
        has_res = self.res_obs is not None
        empty = np.empty((0, 0), np.float32)
        tmp = path.with_name(path.name + ".part")
        with tmp.open("wb") as f:
            np.savez(f, obs=np.concatenate(self.obs) if self.obs else empty,
                     target=np.concatenate(self.target) if self.target else empty,
                     chunks=np.array([len(o) for o in self.obs], np.int64),
                     res_obs=self.res_obs if has_res else empty, res_target=self.res_target if has_res else empty,
                     has_res=has_res, caps=np.array([self.max_samples, self.reservoir, self.seed, self.seen_evicted]),
                     meta=np.array(json.dumps(meta)))
        tmp.replace(path)

    @classmethod
    def load(cls, path: str | Path) -> tuple[Dataset, dict]:
        """The dataset `save` wrote to `path`, and its `meta`."""
        with np.load(path, allow_pickle=False) as z:
            max_samples, reservoir, seed, seen = (int(v) for v in z["caps"])
            out = cls(max_samples, reservoir, seed=seed, seen_evicted=seen)
            if len(z["chunks"]):
                starts = np.cumsum(z["chunks"])[:-1]
                out.obs, out.target = np.split(z["obs"], starts), np.split(z["target"], starts)
            if bool(z["has_res"]):
                out.res_obs, out.res_target = z["res_obs"], z["res_target"]
            return out, json.loads(str(z["meta"]))

    @property
    def recent(self) -> int:
        return int(sum(len(o) for o in self.obs))

    def __len__(self) -> int:
        return self.recent + (0 if self.res_obs is None else len(self.res_obs))

    def _chunks(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        obs, tgt = list(self.obs), list(self.target)
        if self.res_obs is not None and len(self.res_obs):
            obs.append(self.res_obs)
            tgt.append(self.res_target)
        return obs, tgt

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """All samples, the recent chunks in order and then the reservoir."""
        obs, tgt = self._chunks()
        return np.concatenate(obs), np.concatenate(tgt)

    def take(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The samples at indices `idx` (M,) of `arrays()`, gathered without concatenating everything."""
        obs, tgt = self._chunks()
        starts = np.cumsum([0] + [len(o) for o in obs])
        chunk = np.searchsorted(starts, idx, side="right") - 1
        out_obs = np.empty((len(idx), obs[0].shape[1]), obs[0].dtype)
        out_tgt = np.empty((len(idx), tgt[0].shape[1]), tgt[0].dtype)
        for c in np.unique(chunk):
            sel = chunk == c
            out_obs[sel] = obs[c][idx[sel] - starts[c]]
            out_tgt[sel] = tgt[c][idx[sel] - starts[c]]
        return out_obs, out_tgt


def fit(actor, obs: np.ndarray, target: np.ndarray, *, epochs: int, batch_size: int, lr: float,
        weight_decay: float, loss_kind: str, rng: np.random.Generator, device: str = "cpu",
        optimizer=None, weight: np.ndarray | None = None, tilt_weight: float = 1.0, huber_delta: float = 0.1,
        mirror: bool = False, on_epoch: Callable[[int], None] | None = None,
        threads: int = FIT_THREADS) -> tuple[list[float], object]:
    """Train `actor` on (obs (M, 62), target (M, 4)), optional per-sample loss `weight` (M,);
    `on_epoch(epoch)` is called after each epoch; returns (mean loss per epoch, optimizer). `mirror`: each
    minibatch sample is replaced by its left-right mirror image with probability 1/2 (`learn_hil.train.mirror`).
    `threads`: the threads of the actor's forward and backward, the compiled kernel's where it applies
    (`learn_hil.policy.fit_kernel`; torch then runs the rest on one thread: its idle workers would spin on the
    kernel's cores), else torch's (`FIT_THREADS`; the caller's count is restored after)."""
    import torch

    from learn_hil.policy import fit_kernel

    kernel = fit_kernel.applies(actor, torch.from_numpy(obs[:1]).to(device))
    caller_threads = torch.get_num_threads()
    torch.set_num_threads(1 if kernel else threads)
    # the objects alive now (torch's, the dataset's) are left out of the collections that the steps' short-lived
    # objects trigger (a full one walks them all; about 5% of a step's time on one thread), and put back after
    gc.freeze()
    try:
        return _fit(actor, obs, target, epochs=epochs, batch_size=batch_size, lr=lr, weight_decay=weight_decay,
                    loss_kind=loss_kind, rng=rng, device=device, optimizer=optimizer, weight=weight,
                    tilt_weight=tilt_weight, huber_delta=huber_delta, mirror=mirror, on_epoch=on_epoch,
                    threads=threads)
    finally:
        gc.unfreeze()
        torch.set_num_threads(caller_threads)


def _fit(actor, obs, target, *, epochs, batch_size, lr, weight_decay, loss_kind, rng, device, optimizer, weight,
         tilt_weight, huber_delta, mirror, on_epoch, threads):
    """`fit`'s loop, on the torch threads `fit` has set."""
    import torch

    from learn_hil.policy.fit_kernel import fit_outputs
    from learn_hil.train.mirror import TorchMirror

    actor.train()
    if optimizer is None:
        optimizer = new_optimizer(actor, lr, weight_decay)
    for group in optimizer.param_groups:
        group["lr"] = lr
    x_all = torch.from_numpy(obs).to(device)
    y_all = torch.from_numpy(target).to(device)
    w_all = None if weight is None else torch.from_numpy(weight).to(device)
    m = len(obs)
    if mirror:  # every sample's mirror image once, at rows m.. (a minibatch then takes rows, not a mirror each;
        # twice the samples' memory, about 0.3 GB more at 1.1 M samples)
        mirror_map = TorchMirror(torch, device)
        both = torch.empty((2 * m, x_all.shape[1]), dtype=x_all.dtype, device=device)
        both[:m] = x_all
        mirror_map.observations(x_all, out=both[m:])
        x_all = both
        y_all = torch.cat((y_all, mirror_map.thrusts(y_all)))
    losses = []
    for _ in range(epochs):
        perm = torch.from_numpy(rng.permutation(m)).to(device)
        total, count = 0.0, 0
        for start in range(0, m, batch_size):
            idx = perm[start:start + batch_size]
            rows = idx
            if mirror:  # each sample replaced by its mirror image with probability 1/2
                rows = idx + m * torch.from_numpy(rng.random(len(idx)) < 0.5).to(device)
            # (index_select: the rows at a time, twice as fast as indexing, which goes element by element)
            x, y = torch.index_select(x_all, 0, rows), torch.index_select(y_all, 0, rows)
            raw = fit_outputs(actor, x, threads)
            loss = imitation_loss(raw, y, loss_kind, None if w_all is None else torch.index_select(w_all, 0, idx),
                                  tilt_weight, huber_delta)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()  # (the clip to MAX_GRAD_NORM, then Adam)
            total += loss.item() * len(idx)
            count += len(idx)
        losses.append(total / max(count, 1))
        if on_epoch is not None:
            on_epoch(len(losses) - 1)
    actor.eval()
    return losses, optimizer


def eval_loss(actor, obs: np.ndarray, target: np.ndarray, loss_kind: str, device: str = "cpu",
              tilt_weight: float = 1.0, huber_delta: float = 0.1, threads: int = FIT_THREADS) -> float:
    """The mean loss of `actor` on (obs (M, 62), target (M, 4)), no gradient: its forward through the kernel on
    `threads` threads where that computes (`fit_kernel.forward_outputs`; torch's module took 1.9 s on one thread for
    an iteration's 280,000 new samples)."""
    import torch

    from learn_hil.policy.fit_kernel import forward_outputs

    with torch.no_grad():
        raw = forward_outputs(actor, torch.from_numpy(obs).to(device), threads)
        return float(imitation_loss(raw, torch.from_numpy(target).to(device), loss_kind, tilt_weight=tilt_weight,
                                    huber_delta=huber_delta))


def rollout_kwargs(cfg: TrainConfig) -> tuple[dict, dict]:
    """The recipe's rollout rules: the keywords of `rollout.plan_rollout` (but the batch, beta, rng and max_steps)
    and of `rollout.fly_rollout` (but the device), so every caller flies a recipe's rollouts the same way."""
    from learn_hil.train.config import expert_config

    d = cfg.dagger
    plan = {"settle_s": d.settle_s, "mix_segment_steps": d.mix_segment_steps, "action_noise": d.action_noise,
            "action_noise_hold_s": d.action_noise_hold_s}
    fly = {"sample_every": d.sample_every, "expert_config": expert_config(cfg),
           "drop_after_collision_s": d.drop_after_collision_s, "dense_tof_m": d.dense_tof_m,
           "dense_neighbor_m": d.dense_neighbor_m, "drop_infeasible": d.drop_infeasible,
           "infeasible_repeat": d.infeasible_repeat}
    return plan, fly


def run_dagger(cfg: TrainConfig, actor, *, device: str = "cpu", on_iteration: Callable[[dict], None] | None = None,
               on_batch: Callable[[dict], None] | None = None, max_steps: int | None = None,
               warm: bool = False, on_epoch: Callable[[int, int], None] | None = None, pool=None,
               fit_threads: int = FIT_THREADS, dataset: Dataset | None = None,
               optimizer_state: dict | None = None) -> dict:
    """Stage 1. `on_iteration(record)` is called after each iteration (checkpointing, evaluation,
    curves), `on_epoch(iteration, epoch)` after each fitting epoch; `max_steps` caps the control steps
    of each rollout (tests). `warm`: the actor is a warm start whose normalisation stays frozen; from
    scratch it follows the data until iteration `dagger.average_from` (when set), then stays. `pool`
    (`rollout.rollout_pool`): the iteration's rollout batches fly there in parallel, with the same samples.
    `fit_threads`: torch threads of the fitting step. `dataset`: start with those samples (`Dataset.carried`).
    `optimizer_state`: start the Adam optimiser from this state (a chain's `carry_optimizer`: the moments the leg
    before ended with) instead of afresh; the recipe's learning rate and weight decay still apply.
    Returns a summary (with the aggregate `dataset`, `carried_samples`: how many of `dataset`'s samples it
    started with, under this recipe's caps, and `optimizer_state`: the optimiser's state at the end)."""
    from learn_hil.policy.normalization import RunningNormalizer
    d = cfg.dagger
    rng = np.random.default_rng(cfg.seed)
    if dataset is None:
        data = Dataset(d.max_samples, d.reservoir_samples, seed=cfg.seed)
    else:
        data = dataset.carried(d.max_samples, d.reservoir_samples, seed=cfg.seed)
    carried_samples = len(data)
    normalizer = RunningNormalizer(layout.OBS_DIM)
    plan_kw, fly_kw = rollout_kwargs(cfg)
    optimizer = None if optimizer_state is None else carried_optimizer(actor, optimizer_state, d)
    history = []
    t_start = time.perf_counter()
    for it in range(d.iterations):
        beta = beta_schedule(it, d.beta0, d.beta_decay, d.beta_min)
        # from scratch, the normalisation stops moving where averaging starts (but not before the first
        # iteration's data is in), so the averaged iterations share it
        frozen = d.average_from is not None and it >= max(d.average_from, 1)
        t_it = time.perf_counter()
        roll_stats = []
        fresh_obs, fresh_tgt = [], []
        jobs = [plan_rollout(sample_batch(rng, d.worlds, d.drones, cfg.scenarios, cfg.randomization), beta=beta,
                             rng=rng, max_steps=max_steps, **plan_kw)
                for _ in range(d.batches_per_iteration)]
        for got in fly_rollouts(actor, jobs, pool, device=device, **fly_kw):
            data.add(got.obs, got.target)
            if not warm and not frozen:
                normalizer.update(got.obs)
            fresh_obs.append(got.obs)
            fresh_tgt.append(got.target)
            roll_stats.append(got.stats)
            if on_batch is not None:
                on_batch(got.stats)
        # loss of the current policy on the states it (and the mixture) just visited: DAgger's on-policy error
        if not warm:
            normalizer.apply_to(actor)
        new_obs, new_tgt = np.concatenate(fresh_obs), np.concatenate(fresh_tgt)
        loss_before = eval_loss(actor, new_obs, new_tgt, d.loss, device, d.tilt_weight, d.huber_delta, fit_threads)
        frac = it / max(d.iterations - 1, 1)
        lr = math.exp(math.log(d.lr) + frac * (math.log(d.lr_final) - math.log(d.lr)))
        obs, tgt = data.arrays()
        weight = sample_weights(obs, d)
        t_fit = time.perf_counter()
        losses, optimizer = fit(actor, obs, tgt, epochs=d.epochs, batch_size=d.batch_size, lr=lr,
                                weight_decay=d.weight_decay, loss_kind=d.loss, rng=rng, device=device,
                                optimizer=optimizer, weight=weight, tilt_weight=d.tilt_weight,
                                huber_delta=d.huber_delta, mirror=d.mirror, threads=fit_threads,
                                on_epoch=None if on_epoch is None else (lambda e, it=it: on_epoch(it, e)))
        fit_s = time.perf_counter() - t_fit
        roll_s = sum(s["wall_s"] for s in roll_stats)
        drone_steps = sum(s["drone_steps"] for s in roll_stats)
        record = {
            "stage": "dagger", "iteration": it, "beta": beta, "lr": lr, "samples_new": len(new_obs),
            "dataset": len(obs), "encounter_frac": float(encounter_mask(new_obs, d.proximity_tof_m,
                                                                         d.proximity_neighbor_m).mean()),
            "loss_new_before": loss_before, "loss_first_epoch": losses[0],
            "loss": losses[-1], "rollout_s": roll_s, "fit_s": fit_s, "iteration_s": time.perf_counter() - t_it,
            "elapsed_s": time.perf_counter() - t_start, "drone_steps_per_s": drone_steps / max(roll_s, 1e-9),
            "samples_per_s": len(new_obs) / max(roll_s, 1e-9),
            "rollout_qq": float(np.mean([s["qq"] for s in roll_stats])),
            "rollout_qo": float(np.mean([s["qo"] for s in roll_stats])),
            "rollout_crashed": float(np.mean([s["crashed"] for s in roll_stats])),
            "kinds": "+".join(s["kind"] for s in roll_stats),
        }
        history.append(record)
        if on_iteration is not None:
            on_iteration(record)
    return {"history": history, "normalizer": normalizer.state_dict(), "samples": len(data), "dataset": data,
            "carried_samples": carried_samples,
            "optimizer_state": None if optimizer is None else optimizer.state_dict()}


MAX_GRAD_NORM = 1.0  # the fitting step's gradient clip (the norm over all the actor's gradients)


def new_optimizer(actor, lr: float, weight_decay: float):
    """The fitting step's optimiser over `actor`'s parameters, fresh: `optimizer.ClippedAdam` (the clip to
    MAX_GRAD_NORM and Adam in one native call on the CPU, the same bits on every machine)."""
    from learn_hil.train.optimizer import ClippedAdam

    return ClippedAdam(actor.parameters(), lr=lr, weight_decay=weight_decay, max_grad_norm=MAX_GRAD_NORM)


def carried_optimizer(actor, state: dict, d):
    """`new_optimizer` over `actor`'s parameters holding `state` (another run's `optimizer.state_dict()` over the
    same architecture), with this recipe's (`d`: the dagger section) weight decay; `fit` sets the learning rate."""
    optimizer = new_optimizer(actor, d.lr, d.weight_decay)
    optimizer.load_state_dict(state)
    for group in optimizer.param_groups:  # (the state's own options replace new_optimizer's, fused included)
        group["weight_decay"] = d.weight_decay
        group["fused"], group["foreach"] = True, None
    return optimizer
