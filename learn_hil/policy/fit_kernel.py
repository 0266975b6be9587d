"""The fitting loop's LearnActor, forward and backward, as one compiled kernel (`learn_hil/native/actor_fit.c`).

`fit_outputs(actor, obs, threads)` is `actor(obs)[0]`, the raw outputs (B, 4), differentiable in the actor's
parameters, for the DAgger and PPO fits: where it applies (`applies`: a LearnActor on the CPU in float32 and a gradient
wanted) it runs the kernel, one call forward and one backward over the minibatch on `threads` threads; everywhere
else the module itself. `forward_outputs(actor, obs)` is the forward alone, no gradient, for the DAgger rollouts'
student (`learn_hil.train.rollout.FastStudent`) and the DAgger loss on an iteration's new samples: torch picks its
kernels by the CPU's vector width (AVX2 and AVX-512 round differently), so with torch's forward a recipe's rollouts,
and so its samples and weights, differed between machines; with this one they do not. Other inference (experiments,
replays, the fleet's Python policy) flies torch's expressions as before.

The kernel and torch compute the same equations (`learn_hil.policy.model`) in float32, summed in other orders and
with the kernel's own tanh and exp (within 2.1e-7 and 0.9 ulp): they agree to about 1e-6, gradients included
(tests/test_policy_fit_kernel.py). Unlike torch's, the kernel's results do not depend on the CPU's vector width.

Why: at the fit's 2,048-sample minibatches of 32-wide layers torch's time goes to per-operation costs (about 60
operations a step, each a pass over memory); the kernel makes one pass over a tile of 32 samples in cache
(`learn-hil bench fit` times the two).
"""

from __future__ import annotations

import numpy as np
import torch

from learn_hil.onboard import layout
from learn_hil.policy.model import LearnActor

_DIMS = np.array([layout.OBS_DIM, layout.SELF_SLICE.start, layout.SELF_DIM, layout.NEIGHBOR_SLICE.start,
                  layout.NEIGHBOR_DIM, layout.TOF_SLICE.start, layout.TOF_DIM], np.int32)
_KERNEL = {"on": True}  # off only inside `torch_only` (the bench's baseline)


def _tensors(actor: LearnActor) -> list[torch.Tensor]:
    """The 16 parameters in the kernel's order (`actor.parameters()`'s), then the normalisation buffers."""
    return [*actor.parameters(), actor.obs_mean, actor.obs_std]


def _computes(actor, obs: torch.Tensor) -> bool:
    """A LearnActor (not a subclass) on the CPU in float32, obs (B, 62) float32 on the CPU."""
    return _actor_computes(actor) and _obs_computes(obs)


def _actor_computes(actor) -> bool:
    return (_KERNEL["on"] and type(actor) is LearnActor
            and all(t.device.type == "cpu" and t.dtype == torch.float32 for t in _tensors(actor)))


def _obs_computes(obs: torch.Tensor) -> bool:
    return (obs.dim() == 2 and obs.shape[1] == layout.OBS_DIM and obs.dtype == torch.float32
            and obs.device.type == "cpu")


def applies(actor, obs: torch.Tensor) -> bool:
    """A LearnActor (not a subclass) on the CPU in float32, a gradient wanted of it, obs (B, 62)."""
    return (_computes(actor, obs) and torch.is_grad_enabled()
            and any(p.requires_grad for p in actor.parameters()))


def fit_outputs(actor, obs: torch.Tensor, threads: int) -> torch.Tensor:
    """obs (B, 62) -> the raw outputs (B, 4) of `actor`: through the kernel on `threads` threads where it `applies`,
    else the module on torch's threads."""
    if applies(actor, obs):
        return _ActorFit.apply(obs, actor.hidden, threads, *_tensors(actor))
    return actor(obs)[0]


FORWARD_ROWS = 8192  # `forward_outputs` runs the kernel on this many samples at a time (a cache of about 26 MB)


def forward_outputs(actor, obs: torch.Tensor, threads: int = 1) -> torch.Tensor:
    """obs (B, 62) -> the raw outputs (B, 4) of `actor`, no gradient: the kernel's forward on `threads` threads where
    it computes (a LearnActor on the CPU in float32), FORWARD_ROWS samples at a time, else the module under
    torch.no_grad."""
    return FrozenForward(actor, threads)(obs)


class FrozenForward:
    """`forward_outputs` of an actor whose weights do not change while this is used (a rollout's student, called
    every control step): the parameters are checked and gathered once."""

    def __init__(self, actor, threads: int = 1) -> None:
        self.actor, self.threads = actor, threads
        self.tensors = [t.detach().contiguous() for t in _tensors(actor)] if _actor_computes(actor) else None

    def __call__(self, obs: torch.Tensor) -> torch.Tensor:
        if self.tensors is None or not _KERNEL["on"] or not _obs_computes(obs):
            with torch.no_grad():
                return self.actor(obs)[0]
        parts = []
        for start in range(0, max(obs.shape[0], 1), FORWARD_ROWS):
            raw, cache = _forward(obs[start:start + FORWARD_ROWS], self.actor.hidden, self.threads, self.tensors)
            _give(cache)  # (no backward to keep it for)
            parts.append(raw)
        return parts[0] if len(parts) == 1 else torch.cat(parts)


_POOL: dict[int, list[torch.Tensor]] = {}  # spare caches by size: a fresh 7 MB a step costs its page faults


def _take(size: int) -> torch.Tensor:
    spare = _POOL.get(size)
    return spare.pop() if spare else torch.empty(size, dtype=torch.float32)


def _give(cache: torch.Tensor) -> None:
    spare = _POOL.setdefault(cache.numel(), [])
    if len(spare) < 2:
        spare.append(cache)


class torch_only:
    """Within the block `fit_outputs` takes the module itself (`learn-hil bench fit`'s baseline)."""

    def __enter__(self):
        _KERNEL["on"] = False

    def __exit__(self, *exc):
        _KERNEL["on"] = True


def _forward(obs: torch.Tensor, hidden: int, threads: int, tensors: list[torch.Tensor]):
    """The kernel's forward of obs (B, 62) with `tensors` (`_tensors`' order, contiguous) -> (raw (B, 4), the cache
    the backward reads, from `_take`)."""
    from learn_hil.native import kernels, ptr, tensor_pointers

    lib = kernels()
    obs = obs.contiguous()
    n = obs.shape[0]
    cache = _take(lib.actorFitCacheFloats(n, layout.OBS_DIM, hidden))
    raw = obs.new_empty((n, layout.ACTION_DIM))
    status = lib.actorFitForward(n, hidden, threads, ptr(_DIMS), tensor_pointers(tensors), obs.data_ptr(),
                                 cache.data_ptr(), raw.data_ptr())
    if status != 0:
        _give(cache)
        raise MemoryError("actor_fit.c: out of memory for the forward pass")
    return raw, cache


class _ActorFit(torch.autograd.Function):
    @staticmethod
    def forward(ctx, obs, hidden, threads, *tensors):
        tensors = [t.detach().contiguous() for t in tensors]
        raw, cache = _forward(obs, hidden, threads, tensors)
        ctx.hidden, ctx.threads, ctx.tensors, ctx.cache = hidden, threads, tensors, cache
        return raw

    @staticmethod
    def backward(ctx, d_raw):
        from learn_hil.native import kernels, ptr, tensor_pointers

        params = ctx.tensors[:-2]
        grads = [torch.empty_like(p) for p in params]
        d_raw = d_raw.contiguous()
        status = kernels().actorFitBackward(d_raw.shape[0], ctx.hidden, ctx.threads, ptr(_DIMS),
                                            tensor_pointers(ctx.tensors), ctx.cache.data_ptr(), d_raw.data_ptr(),
                                            tensor_pointers(grads))
        if status != 0:
            raise MemoryError("actor_fit.c: out of memory for the backward pass")
        _give(ctx.cache)
        ctx.cache = None
        return (None, None, None, *grads, None, None)  # obs, hidden, threads, the parameters, mean, std
