"""The DAgger fit's optimiser: the gradients clipped to a global norm, then Adam.

`ClippedAdam` is torch's Adam (the same options, state and `state_dict`, so an earlier run's carried Adam state loads
into it) whose `step()` first scales every gradient by min(1, max_grad_norm / (norm + 1e-6)), the norm over all the
parameters' gradients together. On the CPU in float32 (the fit's case) the whole step is one call to
`learn_hil/native/adam.c`: torch's CPU kernels are chosen by the machine's vector width and round Adam's step
differently on AVX2 and AVX-512 machines, so with torch's step the same recipe trained other weights on other
machines; the native step gives the same bits on all of them (tests/test_train_optimizer.py). Elsewhere (a GPU) it is
torch's `clip_grad_norm_` and Adam.

The equations (torch's Adam without amsgrad, L2 weight decay on the gradient), per element, at step t:
g = clip * grad + weight_decay * p; m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
p = p - lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
"""

from __future__ import annotations

import ctypes

import torch

from learn_hil.native import kernels, tensor_pointers


class ClippedAdam(torch.optim.Adam):
    """Adam over one group of parameters whose `step()` clips their gradients to `max_grad_norm` first."""

    def __init__(self, params, *, lr: float, weight_decay: float = 0.0, max_grad_norm: float = 1.0):
        super().__init__(params, lr=lr, weight_decay=weight_decay, fused=True)
        if len(self.param_groups) != 1:
            raise ValueError("ClippedAdam: one parameter group (the clip's norm is over all of them)")
        self.max_grad_norm = float(max_grad_norm)  # (not in the group: a torch Adam state loads as it is)

    @torch.no_grad()
    def step(self, closure=None):
        if closure is not None:
            raise ValueError("ClippedAdam.step: no closure (the fit computes its loss before the step)")
        group = self.param_groups[0]
        params = [p for p in group["params"] if p.grad is not None]
        if all(_native(p) for p in params):
            _native_step(self, group, params)
            return None
        torch.nn.utils.clip_grad_norm_(params, self.max_grad_norm)
        return super().step()


def _native(p: torch.Tensor) -> bool:
    return (p.device.type == "cpu" and p.dtype == torch.float32 and p.is_contiguous() and p.grad.is_contiguous()
            and p.grad.dtype == torch.float32 and not p.grad.is_sparse)


def _native_step(optimizer: ClippedAdam, group: dict, params: list[torch.Tensor]) -> None:
    """The clip and Adam step through adam.c; the state as torch's Adam holds it."""
    if group["amsgrad"] or group["maximize"]:
        raise ValueError("ClippedAdam: amsgrad and maximize are not in the native step")
    if not params:
        return
    states = [optimizer.state[p] for p in params]
    for p, state in zip(params, states, strict=True):
        if not state:
            state["step"] = torch.tensor(0.0, dtype=torch.float32)
            state["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)
            state["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format)
    torch._foreach_add_([state["step"] for state in states], 1.0)
    steps = (ctypes.c_double * len(params))(*[float(state["step"]) for state in states])
    beta1, beta2 = group["betas"]
    sizes = (ctypes.c_int64 * len(params))(*[p.numel() for p in params])
    kernels().adamStep(len(params), sizes, tensor_pointers(params), tensor_pointers([p.grad for p in params]),
                       tensor_pointers([s["exp_avg"] for s in states]),
                       tensor_pointers([s["exp_avg_sq"] for s in states]), float(group["lr"]), float(beta1),
                       float(beta2), float(group["eps"]), float(group["weight_decay"]), steps, optimizer.max_grad_norm)
