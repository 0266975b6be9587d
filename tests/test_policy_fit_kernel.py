"""The fitting loop's compiled actor (learn_hil/native/actor_fit.c via learn_hil.policy.fit_kernel) against torch's
autograd of LearnActor: the raw outputs and every parameter's gradient."""

from __future__ import annotations

import copy

import pytest
import torch

from learn_hil.policy import fit_kernel
from learn_hil.policy.fit_kernel import applies, fit_outputs, torch_only
from learn_hil.policy.model import LearnActor


def _actor(hidden: int, seed: int, gain: float = 1.0) -> LearnActor:
    torch.manual_seed(seed)
    actor = LearnActor(hidden)
    actor.set_normalization(torch.randn(62) * 0.3, torch.rand(62) + 0.5)
    if gain != 1.0:
        with torch.no_grad():
            for p in actor.parameters():
                p.mul_(gain)
    return actor


def _outputs_and_grads(actor, obs, probe, threads, kernel: bool):
    actor.zero_grad(set_to_none=True)
    if kernel:
        raw = fit_outputs(actor, obs, threads)
    else:
        with torch_only():
            raw = fit_outputs(actor, obs, threads)
    (raw * probe).sum().backward()
    return raw.detach(), [p.grad.clone() for p in actor.parameters()]


@pytest.mark.parametrize("hidden", [16, 32, 64, 5])
@pytest.mark.parametrize("n", [1, 37, 300])
def test_kernel_outputs_and_gradients_match_torch(hidden, n):
    actor = _actor(hidden, seed=hidden + n)
    obs = torch.randn(n, 62) * 2.0
    probe = torch.randn(n, 4)
    want_raw, want = _outputs_and_grads(actor, obs, probe, 1, kernel=False)
    for threads in (1, 2):
        raw, got = _outputs_and_grads(actor, obs, probe, threads, kernel=True)
        torch.testing.assert_close(raw, want_raw, rtol=0, atol=2e-6)
        for (name, _), g, w in zip(actor.named_parameters(), got, want, strict=True):
            scale = w.abs().max().item()
            assert (g - w).abs().max().item() <= 1e-5 * max(scale, 1.0), name


def test_saturated_tanh_and_peaked_attention_are_as_close_to_float64_as_torch_is():
    """Weights 40 times the initial ones: most tanh beyond 9 (exactly +-1), attention scores spread by hundreds
    (exp underflows), LayerNorm on large sums. Such a net amplifies float32 rounding, torch's too: the kernel is held
    to within 5 times torch's float32 error against the float64 module."""
    actor = _actor(32, seed=3, gain=40.0)
    obs = torch.randn(200, 62) * 3.0
    probe = torch.randn(200, 4)
    torch_raw, torch_grads = _outputs_and_grads(actor, obs, probe, 1, kernel=False)
    raw, grads = _outputs_and_grads(actor, obs, probe, 2, kernel=True)
    exact = copy.deepcopy(actor).double()
    exact_raw = exact(obs.double())[0]
    (exact_raw * probe.double()).sum().backward()

    def error(x, want):
        return (x.double() - want).abs().max().item()

    assert torch.isfinite(raw).all() and all(torch.isfinite(g).all() for g in grads)
    assert error(raw, exact_raw) <= 5 * error(torch_raw, exact_raw.detach())
    for (name, p), g, t in zip(exact.named_parameters(), grads, torch_grads, strict=True):
        assert error(g, p.grad) <= 5 * error(t, p.grad) + 1e-6 * p.grad.abs().max().item(), name


def test_forward_is_bit_for_bit_the_same_on_any_thread_count():
    """A sample's outputs never depend on how the tiles were shared; the gradient sums only in their rounding."""
    actor = _actor(32, seed=5)
    obs = torch.randn(1000, 62)
    probe = torch.randn(1000, 4)
    raw1, g1 = _outputs_and_grads(actor, obs, probe, 1, kernel=True)
    raw3, g3 = _outputs_and_grads(actor, obs, probe, 3, kernel=True)
    assert torch.equal(raw1, raw3)
    for a, b in zip(g1, g3, strict=True):
        assert (a - b).abs().max().item() <= 1e-5 * max(b.abs().max().item(), 1.0)
    raw1b, g1b = _outputs_and_grads(actor, obs, probe, 1, kernel=True)
    assert torch.equal(raw1, raw1b) and all(torch.equal(a, b) for a, b in zip(g1, g1b, strict=True))


def test_the_kernel_applies_only_where_a_gradient_of_a_cpu_float32_learn_actor_is_wanted():
    actor = _actor(16, seed=0)
    obs = torch.randn(4, 62)
    assert applies(actor, obs)
    with torch.no_grad():
        assert not applies(actor, obs)
    assert not applies(actor, obs.double())
    assert not applies(copy.deepcopy(actor).double(), obs.double())
    frozen = _actor(16, seed=0).requires_grad_(False)
    assert not applies(frozen, obs)

    class Wider(LearnActor):
        pass

    assert not applies(Wider(16), obs)
    with torch_only():
        assert not applies(actor, obs)
    assert applies(actor, obs)
    # where it does not apply, fit_outputs is the module itself, bit for bit
    with torch.no_grad():
        assert torch.equal(fit_outputs(actor, obs, 2), actor(obs)[0])


def test_the_cache_is_reused_not_leaked():
    actor = _actor(16, seed=1)
    obs = torch.randn(64, 62)
    fit_kernel._POOL.clear()
    for _ in range(5):
        fit_outputs(actor, obs, 2).sum().backward()
    assert sum(len(v) for v in fit_kernel._POOL.values()) == 1


def _one_target_library(tmp_path, target: str, lanes: int | None = None, cols: int | None = None):
    """actor_fit.c built for one target only (FIT_ONE_TARGET; `lanes`: FIT_LANES, floats a vector; `cols`: FIT_COLS,
    vectors side by side in a linear layer's block of sums), loaded with the kernels' signatures."""
    import ctypes
    import platform

    from learn_hil.firmware.build import HOST_CC, find_compiler, run_compiler
    from learn_hil.native import _SIGNATURES, CFLAGS, NATIVE_DIR

    if platform.machine() != "x86_64":
        pytest.skip("the clones are x86-64 targets")
    lib = tmp_path / f"libfit-{target.replace('=', '-')}-{lanes}-{cols}.so"
    width = ([] if lanes is None else [f"-DFIT_LANES={lanes}"]) + ([] if cols is None else [f"-DFIT_COLS={cols}"])
    run_compiler([find_compiler(HOST_CC, "the test"), *CFLAGS, f'-DFIT_ONE_TARGET="{target}"', *width, "-shared",
                  "-o", str(lib), str(NATIVE_DIR / "actor_fit.c"), "-lm"], tmp_path, "actor_fit.c one-target build")
    loaded = ctypes.CDLL(str(lib))
    for name in ("actorFitCacheFloats", "actorFitForward", "actorFitBackward"):
        fn = getattr(loaded, name)
        fn.restype, fn.argtypes = _SIGNATURES[name]
    return loaded


def _run_library(lib, actor, obs, d_raw):
    from learn_hil.native import ptr, tensor_pointers

    tensors = [t.detach().contiguous() for t in fit_kernel._tensors(actor)]
    n = obs.shape[0]
    cache = torch.empty(lib.actorFitCacheFloats(n, 62, actor.hidden))
    raw = torch.empty(n, 4)
    grads = [torch.empty_like(p) for p in tensors[:-2]]
    assert lib.actorFitForward(n, actor.hidden, 2, ptr(fit_kernel._DIMS), tensor_pointers(tensors),
                               obs.data_ptr(), cache.data_ptr(), raw.data_ptr()) == 0
    assert lib.actorFitBackward(n, actor.hidden, 2, ptr(fit_kernel._DIMS), tensor_pointers(tensors),
                                cache.data_ptr(), d_raw.data_ptr(), tensor_pointers(grads)) == 0
    return raw, grads


def test_avx2_and_avx512_builds_give_the_same_bits(tmp_path):
    """No sum is left to the vectoriser (actor_fit.c): the x86-64-v3 and -v4 targets, 8 and 16 floats a register,
    compute the same outputs and gradients to the last bit."""
    flags = open("/proc/cpuinfo").read()
    if " avx512f " not in flags or " avx2 " not in flags:
        pytest.skip("this CPU runs only one of the two targets")
    actor = _actor(32, seed=7)
    obs = torch.randn(500, 62)
    d_raw = torch.randn(500, 4)
    v3 = _run_library(_one_target_library(tmp_path, "arch=x86-64-v3"), actor, obs, d_raw)
    v4 = _run_library(_one_target_library(tmp_path, "arch=x86-64-v4"), actor, obs, d_raw)
    assert torch.equal(v3[0], v4[0])
    assert all(torch.equal(a, b) for a, b in zip(v3[1], v4[1], strict=True))
    # and the library the fit loads computes them too (its clone for this CPU, v4)
    raw, grads = _outputs_and_grads(actor, obs, d_raw, 2, kernel=True)
    assert torch.equal(raw, v4[0]) and all(torch.equal(a, b) for a, b in zip(grads, v4[1], strict=True))


def test_vectors_of_8_and_16_floats_give_the_same_bits(tmp_path):
    """The vector width is a speed choice only (8 floats: with 16 GCC kept the AVX2 build's sums in memory, 3x
    slower): the AVX2 target with FIT_LANES 8 and 16 computes the same outputs and gradients to the last bit at the
    hidden sizes of the committed policies, 32 and 64 (whole 16-float vectors; at 40 the 16-float build's scalar
    tails round some gradients differently, about 1e-6)."""
    flags = open("/proc/cpuinfo").read()
    if " avx2 " not in flags or " fma " not in flags:
        pytest.skip("this CPU cannot run the x86-64-v3 target")
    obs = torch.randn(300, 62)
    d_raw = torch.randn(300, 4)
    eight = _one_target_library(tmp_path, "arch=x86-64-v3", lanes=8)
    sixteen = _one_target_library(tmp_path, "arch=x86-64-v3", lanes=16)
    for hidden in (32, 64):
        actor = _actor(hidden, seed=11)
        a, b = _run_library(eight, actor, obs, d_raw), _run_library(sixteen, actor, obs, d_raw)
        assert torch.equal(a[0], b[0])
        assert all(torch.equal(x, y) for x, y in zip(a[1], b[1], strict=True))
        raw, grads = _outputs_and_grads(actor, obs, d_raw, 2, kernel=True)  # and the library the fit loads
        assert torch.equal(raw, a[0]) and all(torch.equal(x, y) for x, y in zip(grads, a[1], strict=True))


def test_blocks_of_one_and_two_vectors_give_the_same_bits(tmp_path):
    """A linear layer's block of sums (FIT_COLS vectors side by side, for speed) leaves each sum in its order: the
    AVX2 target with blocks of 1 and 2 vectors computes the same outputs and gradients to the last bit, at widths
    with no whole block (1, 12), a block and a vector left (24, 40), a scalar tail (20) and whole blocks (32, 64)."""
    flags = open("/proc/cpuinfo").read()
    if " avx2 " not in flags or " fma " not in flags:
        pytest.skip("this CPU cannot run the x86-64-v3 target")
    obs = torch.randn(203, 62)  # (not whole tiles of 32 or row groups of 4)
    d_raw = torch.randn(203, 4)
    one = _one_target_library(tmp_path, "arch=x86-64-v3", cols=1)
    two = _one_target_library(tmp_path, "arch=x86-64-v3", cols=2)
    for hidden in (1, 12, 20, 24, 32, 40, 64):
        actor = _actor(hidden, seed=hidden)
        a, b = _run_library(one, actor, obs, d_raw), _run_library(two, actor, obs, d_raw)
        assert torch.equal(a[0], b[0]), hidden
        assert all(torch.equal(x, y) for x, y in zip(a[1], b[1], strict=True)), hidden


def test_forward_outputs_are_the_kernels_forward_and_the_module_elsewhere():
    actor = _actor(32, seed=3)
    obs = torch.randn(128, 62)
    raw = fit_kernel.forward_outputs(actor, obs)
    with torch.no_grad():
        ref = actor(obs)[0]
    assert not raw.requires_grad
    assert (raw - ref).abs().max().item() < 5e-6
    assert not torch.equal(raw, ref)  # the kernel's own tanh and sums, not torch's
    raw_fit = fit_outputs(actor, obs, 1).detach()  # the fit's forward: the same kernel, the same bits
    assert torch.equal(raw, raw_fit)
    double = copy.deepcopy(actor).double()
    with torch.no_grad():
        assert torch.equal(fit_kernel.forward_outputs(double, obs.double()), double(obs.double())[0])
    with torch_only():
        assert torch.equal(fit_kernel.forward_outputs(actor, obs), ref)


def test_forward_outputs_in_pieces_and_on_threads_are_the_same_bits(monkeypatch):
    """`forward_outputs` runs FORWARD_ROWS samples at a time (its cache stays small on a DAgger iteration's
    samples); neither the pieces nor the thread count change a bit, and no samples give no outputs."""
    actor = _actor(32, seed=5)
    obs = torch.randn(301, 62)
    whole = fit_kernel.forward_outputs(actor, obs)
    monkeypatch.setattr(fit_kernel, "FORWARD_ROWS", 64)  # 4 whole pieces and one of 45
    assert torch.equal(fit_kernel.forward_outputs(actor, obs), whole)
    assert torch.equal(fit_kernel.forward_outputs(actor, obs, threads=3), whole)
    assert fit_kernel.forward_outputs(actor, obs[:0]).shape == (0, 4)

