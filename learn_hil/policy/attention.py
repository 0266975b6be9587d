"""The actor's attention core, A = softmax(Q K^T / sqrt(H)) row-wise and O = A V, over three tokens.

`attend(q, k, v)` takes q, k, v (B, 3, H) and returns (O (B, 3, H), A (B, 3, 3)), differentiable in q, k and v
(through O and through A). Where a gradient is wanted of CPU float32 tensors (the DAgger and PPO fits) it runs the
compiled kernel `learn_hil/native/attention.c` (one call forward, one backward); everywhere else `attend_reference`,
the same equations in torch: inference (rollouts, experiments, replays, the fleet's Python policy) then flies
exactly as before the kernel, to the last digit of every table, and so do CUDA and float64. The two are float32 sums
in different orders: they agree to about 1e-6.

Why a kernel: torch computes the 3 x 3 scores and their mix as batched matmuls of 3 x H matrices, about 0.9 ms a
call on the fitting step's 2,048-sample minibatches on one thread; the six of a forward and backward were about a
third of the step (torch's profiler; `learn-hil bench fit` times the two).
"""

from __future__ import annotations

import contextlib
import math

import torch

_KERNEL = {"on": True}  # off only inside `reference_only` (the bench's baseline)


def attend_reference(q: torch.Tensor, k: torch.Tensor, v: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """q, k, v (..., T, H) -> (A V (..., T, H), A (..., T, T)) with A = softmax(Q K^T / sqrt(H)), in torch."""
    attention = torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(q.shape[-1]), dim=-1)
    return attention @ v, attention


@contextlib.contextmanager
def reference_only():
    """Within the block `attend` takes `attend_reference` on every device (`learn-hil bench fit`'s baseline)."""
    _KERNEL["on"] = False
    try:
        yield
    finally:
        _KERNEL["on"] = True


def _uses_kernel(q: torch.Tensor, k: torch.Tensor, v: torch.Tensor) -> bool:
    """A gradient is wanted (autograd on, an input that requires it) of three-token CPU float32 inputs."""
    wanted = torch.is_grad_enabled() and any(t.requires_grad for t in (q, k, v))
    return (_KERNEL["on"] and wanted and q.dim() == 3 and q.shape[1] == 3 and q.shape == k.shape == v.shape
            and all(t.device.type == "cpu" and t.dtype == torch.float32 for t in (q, k, v)))


def attend(q: torch.Tensor, k: torch.Tensor, v: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """q, k, v (B, 3, H) -> (A V (B, 3, H), A (B, 3, 3)): the kernel where it applies (module docstring), else
    `attend_reference`."""
    if _uses_kernel(q, k, v):
        return _KernelAttention.apply(q, k, v)
    return attend_reference(q, k, v)


class _KernelAttention(torch.autograd.Function):
    @staticmethod
    def forward(ctx, q, k, v):
        from learn_hil.native import kernels

        q, k, v = q.contiguous(), k.contiguous(), v.contiguous()
        n, _, h = q.shape
        scale = 1.0 / math.sqrt(h)
        out = torch.empty_like(q)
        attention = q.new_empty((n, 3, 3))
        kernels().attnForward(n, h, q.data_ptr(), k.data_ptr(), v.data_ptr(), scale, attention.data_ptr(),
                              out.data_ptr())
        ctx.save_for_backward(q, k, v, attention)
        ctx.set_materialize_grads(False)  # an unused output (A, mostly) comes back as None, not zeros
        ctx.scale = scale
        return out, attention

    @staticmethod
    def backward(ctx, d_out, d_attention):
        from learn_hil.native import kernels

        q, k, v, attention = ctx.saved_tensors
        n, _, h = q.shape
        d_out = torch.zeros_like(q) if d_out is None else d_out.contiguous()
        d_att = None if d_attention is None else d_attention.contiguous()
        dq, dk, dv = torch.empty_like(q), torch.empty_like(k), torch.empty_like(v)
        kernels().attnBackward(n, h, q.data_ptr(), k.data_ptr(), v.data_ptr(), attention.data_ptr(), ctx.scale,
                               d_out.data_ptr(), None if d_att is None else d_att.data_ptr(), dq.data_ptr(),
                               dk.data_ptr(), dv.data_ptr())
        return dq, dk, dv
