"""The actor's attention core: the compiled kernel (CPU float32) against the torch reference, forward and backward."""

from __future__ import annotations

import pytest
import torch

from learn_hil.policy import attention
from learn_hil.policy.attention import attend, attend_reference


def _inputs(n: int, h: int, dtype=torch.float32, seed: int = 0):
    gen = torch.Generator().manual_seed(seed)
    # scaled so the softmax rows are far from uniform (the gradient through A is then not small)
    return [(3.0 * torch.randn(n, 3, h, generator=gen, dtype=dtype)).requires_grad_() for _ in range(3)]


def _grads(fn, q, k, v, probe_o, probe_a):
    out, att = fn(q, k, v)
    loss = (out * probe_o).sum() + (att * probe_a).sum()
    return out.detach(), att.detach(), torch.autograd.grad(loss, (q, k, v))


@pytest.mark.parametrize("hidden", [16, 32, 64, 5])
def test_the_kernel_matches_the_reference_forward_and_backward(hidden):
    q, k, v = _inputs(257, hidden)
    gen = torch.Generator().manual_seed(1)
    probe_o, probe_a = torch.randn(257, 3, hidden, generator=gen), torch.randn(257, 3, 3, generator=gen)
    assert attention._uses_kernel(q, k, v)
    out, att, grads = _grads(attend, q, k, v, probe_o, probe_a)
    ref_out, ref_att, ref_grads = _grads(attend_reference, q, k, v, probe_o, probe_a)
    torch.testing.assert_close(att, ref_att, rtol=0, atol=2e-6)
    torch.testing.assert_close(out, ref_out, rtol=0, atol=2e-5)
    assert float(att.sum(-1).sub(1).abs().max()) < 1e-6
    for got, want in zip(grads, ref_grads, strict=True):
        assert float(want.abs().max()) > 0.1  # a gradient that means something
        torch.testing.assert_close(got, want, rtol=1e-4, atol=1e-4)


def test_the_kernel_gradient_through_the_output_alone():
    """A loss that uses only A V (the actor's fit) gets the reference's gradient, with no gradient for A passed."""
    q, k, v = _inputs(64, 32, seed=2)
    grads = torch.autograd.grad(attend(q, k, v)[0].square().sum(), (q, k, v))
    want = torch.autograd.grad(attend_reference(q, k, v)[0].square().sum(), (q, k, v))
    for got, ref in zip(grads, want, strict=True):
        torch.testing.assert_close(got, ref, rtol=1e-4, atol=1e-4)


def test_the_kernel_gradient_through_the_attention_alone():
    q, k, v = _inputs(64, 32, seed=3)
    probe = torch.randn(64, 3, 3, generator=torch.Generator().manual_seed(4))
    grads = torch.autograd.grad((attend(q, k, v)[1] * probe).sum(), (q, k, v), allow_unused=True)
    want = torch.autograd.grad((attend_reference(q, k, v)[1] * probe).sum(), (q, k, v), allow_unused=True)
    torch.testing.assert_close(grads[0], want[0], rtol=1e-4, atol=1e-4)
    torch.testing.assert_close(grads[1], want[1], rtol=1e-4, atol=1e-4)
    assert want[2] is None and float(grads[2].abs().max()) == 0.0  # V does not reach A


def test_inference_dtypes_and_shapes_take_the_reference():
    """Without a gradient wanted (rollouts, experiments) the reference runs, bit for bit the torch expressions."""
    q, k, v = _inputs(8, 32)
    with torch.no_grad():
        assert not attention._uses_kernel(q, k, v)
        assert torch.equal(attend(q, k, v)[0], torch.softmax(q @ k.transpose(-1, -2) / 32 ** 0.5, -1) @ v)
    assert not attention._uses_kernel(*(t.detach() for t in (q, k, v)))
    q, k, v = _inputs(8, 32, dtype=torch.float64)
    assert not attention._uses_kernel(q, k, v)
    out, att = attend(q, k, v)
    ref_out, ref_att = attend_reference(q, k, v)
    assert torch.equal(out, ref_out) and torch.equal(att, ref_att)
    assert not attention._uses_kernel(*(torch.zeros(2, 4, 8, requires_grad=True) for _ in range(3)))  # four tokens


def test_a_non_contiguous_input_is_read_right():
    q, k, v = _inputs(32, 32, seed=5)
    q_t = q.detach().transpose(0, 1).contiguous().transpose(0, 1).requires_grad_()  # another memory layout
    assert not q_t.is_contiguous() and attention._uses_kernel(q_t, k, v)
    torch.testing.assert_close(attend(q_t, k, v)[0], attend_reference(q_t, k, v)[0], rtol=0, atol=2e-5)


def test_reference_only_switches_the_kernel_off_and_back_on():
    q, k, v = _inputs(16, 32, seed=6)
    with attention.reference_only():
        assert not attention._uses_kernel(q, k, v)
        out = attend(q, k, v)[0]
    assert torch.equal(out, attend_reference(q, k, v)[0])
    assert attention._uses_kernel(q, k, v)
