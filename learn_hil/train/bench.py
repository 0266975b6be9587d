"""`learn-hil bench rollouts`: one DAgger iteration's rollout batches flown one after another vs in parallel processes;
and with the student's forward through the compiled actor kernel vs torch's module (`fit_kernel.forward_outputs`);
`learn-hil bench fit`: the fitting step on one thread vs on `dagger.FIT_THREADS`, and with the compiled actor kernel vs
torch's autograd of the module (`learn_hil.policy.fit_kernel`).

The batches are the shipped recipe's (its scenario mix, randomisation and expert), flown by the shipped policy at
beta 0.05; both ways fly the same drawn jobs, and the bench checks they give the same samples.
"""

from __future__ import annotations

import contextlib
import time

import numpy as np


def run_rollout_bench(*, batches: int = 2, workers: int = 2, seed: int = 0, max_steps: int | None = None) -> dict:
    import torch

    from learn_hil.policy.checkpoint import DEFAULT_RECIPE_FILE, default_checkpoint_path, load_checkpoint
    from learn_hil.policy.fit_kernel import torch_only
    from learn_hil.train.config import load_config
    from learn_hil.train.dagger import rollout_kwargs
    from learn_hil.train.rollout import fly_rollouts, plan_rollout, rollout_pool, sample_batch

    torch.set_num_threads(1)
    cfg = load_config(DEFAULT_RECIPE_FILE)
    d = cfg.dagger
    actor, _ = load_checkpoint(default_checkpoint_path())
    rng = np.random.default_rng(seed)
    plan_kw, kw = rollout_kwargs(cfg)
    jobs = [plan_rollout(sample_batch(rng, d.worlds, d.drones, cfg.scenarios, cfg.randomization), beta=0.05, rng=rng,
                         max_steps=max_steps, **plan_kw)
            for _ in range(batches)]
    t0 = time.perf_counter()
    one = list(fly_rollouts(actor, jobs, None, **kw))
    seq_s = time.perf_counter() - t0
    pool = rollout_pool(workers)
    try:
        if pool is not None:  # start the workers (imports) outside the timing, as a training run does once
            list(fly_rollouts(actor, [plan_rollout(jobs[0].batch, beta=0.05, rng=np.random.default_rng(0),
                                                   max_steps=1, **plan_kw)] * workers, pool, **kw))
        t0 = time.perf_counter()
        par = list(fly_rollouts(actor, jobs, pool, **kw))
        par_s = time.perf_counter() - t0
    finally:
        if pool is not None:
            pool.shutdown()
    same = all(np.array_equal(a.obs, b.obs) and np.array_equal(a.target, b.target) for a, b in zip(one, par, strict=True))
    drone_steps = sum(g.stats["drone_steps"] for g in one)
    with torch_only():  # the baseline student: torch's module (other rounding, so other samples)
        t0 = time.perf_counter()
        torch_student = list(fly_rollouts(actor, jobs, None, **kw))
        torch_s = time.perf_counter() - t0
    student = {"kernel_s": seq_s, "kernel_student_s": sum(g.stats["student_s"] for g in one), "torch_s": torch_s,
               "torch_student_s": sum(g.stats["student_s"] for g in torch_student)}
    student["speedup"] = torch_s / seq_s
    student["student_speedup"] = student["torch_student_s"] / student["kernel_student_s"]
    return {"batches": batches, "workers": workers, "drone_steps": drone_steps,
            "samples": sum(len(g.obs) for g in one), "sequential_s": seq_s, "parallel_s": par_s,
            "speedup": seq_s / par_s, "same_samples": same, "student": student}


MINIBATCH_FACTORS = (2, 4)  # `bench fit`'s larger minibatches, in multiples of the recipe's
KERNEL_ROUNDS = 5  # `bench fit`'s alternations of torch's fit and the kernel's (medians: the machine varies)


def run_fit_bench(*, steps: int = 40, seed: int = 0, rounds: int = KERNEL_ROUNDS) -> dict:
    """`learn-hil bench fit`: the shipped recipe's fitting step (its batch, loss, weights and mirror) on the shipped
    policy, `steps` minibatches of fresh rollout samples, with one torch thread (the baseline) and with `FIT_THREADS`.
    Both start from the same weights and optimizer state and see the same minibatches. `us_per_sample`: the same
    samples fitted once in the recipe's minibatch and in `MINIBATCH_FACTORS` times it (where that fits in them).
    `kernel[threads]`: the fit with torch's autograd of the actor (the baseline) and with the kernel, on one thread
    and on `FIT_THREADS`, the median of `rounds` alternations of each."""
    from learn_hil.policy.checkpoint import DEFAULT_RECIPE_FILE, default_checkpoint_path, load_checkpoint
    from learn_hil.train.config import load_config
    from learn_hil.train.dagger import FIT_THREADS, rollout_kwargs, sample_weights
    from learn_hil.train.rollout import fly_rollouts, plan_rollout, sample_batch

    cfg = load_config(DEFAULT_RECIPE_FILE)
    d = cfg.dagger
    actor, _ = load_checkpoint(default_checkpoint_path())
    rng = np.random.default_rng(seed)
    plan_kw, kw = rollout_kwargs(cfg)
    job = plan_rollout(sample_batch(rng, d.worlds, d.drones, cfg.scenarios, cfg.randomization), beta=0.05, rng=rng,
                       max_steps=400, **plan_kw)
    got = next(iter(fly_rollouts(actor, [job], None, **kw)))
    pick = rng.integers(0, len(got.obs), size=steps * d.batch_size)
    obs, target = got.obs[pick], got.target[pick]
    weight = sample_weights(obs, d)
    out = {"steps": steps, "batch_size": d.batch_size, "fit_threads": FIT_THREADS}
    args = dict(epochs=1, batch_size=d.batch_size, lr=d.lr, weight_decay=d.weight_decay, loss_kind=d.loss,
                weight=weight, tilt_weight=d.tilt_weight, huber_delta=d.huber_delta, mirror=d.mirror)
    warm = 2 * d.batch_size
    _timed_fit(actor, obs[:warm], target[:warm], seed,
               {**args, "weight": None if weight is None else weight[:warm]})  # warm-up, untimed
    for name, threads in (("one_thread", 1), ("fit_threads", FIT_THREADS)):
        seconds, out[f"{name}_loss"] = _timed_fit(actor, obs, target, seed, {**args, "threads": threads})
        out[f"{name}_ms_per_step"] = seconds / steps * 1e3
    out["speedup"] = out["one_thread_ms_per_step"] / out["fit_threads_ms_per_step"]
    # the same samples in larger minibatches (fewer steps) on FIT_THREADS: the cost of an epoch per sample
    out["us_per_sample"] = {d.batch_size: out["fit_threads_ms_per_step"] / d.batch_size * 1e3}
    for factor in MINIBATCH_FACTORS:
        batch = factor * d.batch_size
        if batch > len(obs):
            continue
        seconds, _ = _timed_fit(actor, obs, target, seed, {**args, "batch_size": batch})
        out["us_per_sample"][batch] = seconds / len(obs) * 1e6
    out["kernel"] = {threads: _kernel_ab(actor, obs, target, seed, {**args, "threads": threads}, rounds, steps)
                     for threads in sorted({1, FIT_THREADS})}
    return out


def _timed_fit(actor, obs, target, seed: int, args: dict) -> tuple[float, float]:
    """One `fit` of a copy of `actor` (the same weights and minibatch draws every call) -> (seconds, first loss)."""
    import copy

    from learn_hil.train.dagger import fit

    t0 = time.perf_counter()
    losses, _ = fit(copy.deepcopy(actor), obs, target, rng=np.random.default_rng(seed), **args)
    return time.perf_counter() - t0, losses[0]


def _kernel_ab(actor, obs, target, seed: int, args: dict, rounds: int, steps: int) -> dict:
    """The same fit (weights, minibatches) with torch's autograd and with the kernel, alternated `rounds` times."""
    from learn_hil.policy.fit_kernel import torch_only

    times = {"reference": [], "kernel": []}
    losses = {}
    for _ in range(rounds):
        for name in times:
            with torch_only() if name == "reference" else contextlib.nullcontext():
                seconds, losses[name] = _timed_fit(actor, obs, target, seed, args)
            times[name].append(seconds / steps * 1e3)
    ms = {name: float(np.median(t)) for name, t in times.items()}
    return {"reference_ms_per_step": ms["reference"], "kernel_ms_per_step": ms["kernel"],
            "speedup": ms["reference"] / ms["kernel"], "reference_loss": losses["reference"],
            "kernel_loss": losses["kernel"], "rounds": rounds}
