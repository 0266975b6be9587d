"""The DAgger fit's optimiser (learn_hil/train/optimizer.py, learn_hil/native/adam.c): torch's clip_grad_norm_ and
Adam, in one native step that gives the same bits whichever CPU kernels torch runs; and a whole short training run
the same bits whichever they are."""

from __future__ import annotations

import copy
import os
import subprocess
import sys

import pytest
import torch

from learn_hil.policy.checkpoint import fresh_actor
from learn_hil.train.optimizer import ClippedAdam


def _steps(actor, optimizer, n: int, gain: float, clip: float | None = None) -> list[float]:
    """n steps on seeded gradients of size ~gain; torch's clip first where `clip` is given; -> the norms seen."""
    gen = torch.Generator().manual_seed(4)
    norms = []
    for _ in range(n):
        for p in actor.parameters():
            p.grad = gain * torch.randn(p.shape, generator=gen).to(p.dtype)
        norms.append(float(torch.sqrt(sum((p.grad.double() ** 2).sum() for p in actor.parameters()))))
        if clip is not None:
            torch.nn.utils.clip_grad_norm_(actor.parameters(), clip)
        optimizer.step()
    return norms


@pytest.mark.parametrize("gain, weight_decay", [(0.001, 0.0), (0.1, 0.0), (0.1, 1e-3)])
def test_the_native_step_is_torchs_clip_and_adam(gain, weight_decay):
    """Small gradients (no clip) and large ones (clipped to norm 1), with and without weight decay: the weights
    after 30 steps and the moments agree with torch's to float32 rounding."""
    ours, theirs = fresh_actor(seed=0, hidden=16), fresh_actor(seed=0, hidden=16)
    opt = ClippedAdam(ours.parameters(), lr=1e-3, weight_decay=weight_decay, max_grad_norm=1.0)
    ref = torch.optim.Adam(theirs.parameters(), lr=1e-3, weight_decay=weight_decay)
    norms = _steps(ours, opt, 30, gain)
    _steps(theirs, ref, 30, gain, clip=1.0)
    assert (max(norms) > 1.0) == (gain == 0.1)
    start = fresh_actor(seed=0, hidden=16)
    for a, b, p0 in zip(ours.parameters(), theirs.parameters(), start.parameters(), strict=True):
        moved = (b - p0).abs().max().item()
        assert moved > 1e-3  # it trains
        assert (a - b).abs().max().item() <= 1e-4 * moved
        sa, sb = opt.state[a], ref.state[b]
        assert float(sa["step"]) == float(sb["step"]) == 30.0
        for key in ("exp_avg", "exp_avg_sq"):
            scale = sb[key].abs().max().item()
            assert scale > 0 and (sa[key] - sb[key]).abs().max().item() <= 1e-5 * scale
    # the gradients are left clipped, as clip_grad_norm_ leaves them
    last = torch.sqrt(sum((p.grad.double() ** 2).sum() for p in ours.parameters()))
    assert float(last) == pytest.approx(min(norms[-1], 1.0), rel=1e-5)


def test_a_torch_adam_state_loads_and_goes_on_as_torchs_would():
    """A chain carries the Adam state between legs (`carry_optimizer`), also from runs made with torch's Adam."""
    actor = fresh_actor(seed=1, hidden=8)
    torch_adam = torch.optim.Adam(actor.parameters(), lr=1e-3, fused=True)
    _steps(actor, torch_adam, 5, 0.001)
    ours, theirs = copy.deepcopy(actor), copy.deepcopy(actor)
    opt = ClippedAdam(ours.parameters(), lr=1e-3)
    opt.load_state_dict(copy.deepcopy(torch_adam.state_dict()))  # (a loaded state's tensors are not copied)
    ref = torch.optim.Adam(theirs.parameters(), lr=1e-3, fused=True)
    ref.load_state_dict(copy.deepcopy(torch_adam.state_dict()))
    _steps(ours, opt, 5, 0.001)
    _steps(theirs, ref, 5, 0.001)
    assert float(opt.state[next(ours.parameters())]["step"]) == 10.0
    for a, b, p0 in zip(ours.parameters(), theirs.parameters(), actor.parameters(), strict=True):
        assert (a - b).abs().max().item() <= 1e-4 * (b - p0).abs().max().item()
    assert set(opt.state_dict()["param_groups"][0]) == set(ref.state_dict()["param_groups"][0])


def test_off_the_cpu_or_in_float64_it_is_torchs_clip_and_adam_bit_for_bit():
    ours, theirs = fresh_actor(seed=0, hidden=8).double(), fresh_actor(seed=0, hidden=8).double()
    opt = ClippedAdam(ours.parameters(), lr=1e-3, max_grad_norm=1.0)
    ref = torch.optim.Adam(theirs.parameters(), lr=1e-3, fused=True)
    _steps(ours, opt, 5, 0.1)
    _steps(theirs, ref, 5, 0.1, clip=1.0)
    assert all(torch.equal(a, b) for a, b in zip(ours.parameters(), theirs.parameters(), strict=True))


def test_more_than_one_parameter_group_or_a_closure_is_refused():
    actor = fresh_actor(seed=0, hidden=8)
    params = list(actor.parameters())
    with pytest.raises(ValueError, match="one parameter group"):
        ClippedAdam([{"params": params[:2]}, {"params": params[2:]}], lr=1e-3)
    with pytest.raises(ValueError, match="closure"):
        ClippedAdam(params, lr=1e-3).step(lambda: 0.0)


_SHORT_RUN = """
import hashlib, sys, torch
from pathlib import Path
from learn_hil.policy.checkpoint import DEFAULT_RECIPE_FILE, load_checkpoint, policy_hash
from learn_hil.train.config import config_from_dict
from learn_hil.train.trainer import train
out = Path(sys.argv[1])
cfg = config_from_dict({"seed": 5, **({"init_checkpoint": sys.argv[2]} if sys.argv[2] else {}),
                        "dagger": {"iterations": 2, "worlds": 2, "drones": 4, "batches_per_iteration": 1,
                                   "sample_every": 2, "batch_size": 256, "beta0": 0.5, "epochs": 3,
                                   "mix_segment_steps": 10, "mirror": True},
                        "scenarios": {"weights": {"straight-line": 0.5, "swap-goal": 0.5}}}, "short")
with torch.no_grad():
    probe = torch.nn.Linear(62, 32)(torch.ones(64, 62))  # torch's own kernels: these bits may differ
summary = train(cfg, out, max_steps=80, evaluate=False)
print(hashlib.sha1(probe.numpy().tobytes()).hexdigest(), [r["samples_new"] for r in summary["dagger"]],
      *[policy_hash(load_checkpoint(out / f"dagger_{i:03d}.pt")[0]) for i in range(2)])
"""


def _run_words(script: str, args: list[str], variable: str, value: str | None) -> list[str]:
    """The words `script` prints in a fresh interpreter on one thread, with the environment variable `variable` set
    to `value` (None: unset)."""
    env = {k: v for k, v in os.environ.items() if k != variable}
    env["OMP_NUM_THREADS"] = "1"
    if value is not None:
        env[variable] = value
    out = subprocess.run([sys.executable, "-c", script, *args], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout.split()


@pytest.mark.parametrize("warm", [False, True], ids=["from-scratch", "warm-start"])
def test_a_short_training_run_gives_the_same_weights_whichever_cpu_kernels_torch_runs(tmp_path, warm):
    """Torch picks its CPU kernels (ATEN_CPU_CAPABILITY) by the machine's vector width, and they round differently;
    a training run's initialisation (numpy's draws), rollouts (the student's forward: the fit kernel's) and fit (the
    kernel, the native Adam step) do not depend on them. Here torch's baseline kernels against this CPU's best; the
    test needs them to differ (else it could not fail)."""
    from learn_hil.policy.checkpoint import default_checkpoint_path

    init = str(default_checkpoint_path()) if warm else ""
    runs = {name: _run_words(_SHORT_RUN, [str(tmp_path / name), init], "ATEN_CPU_CAPABILITY", value)
            for name, value in (("baseline", "default"), ("best", None))}
    if runs["baseline"][0] == runs["best"][0]:
        pytest.skip("torch's baseline kernels round as this CPU's do")
    assert runs["baseline"][1:] == runs["best"][1:]
    assert runs["best"][-1] != runs["best"][-2]  # and the run trains


_EXPERT_FLIGHT = """
import hashlib, sys, numpy
from learn_hil.control import SBCController
from learn_hil.policy.checkpoint import DEFAULT_RECIPE_FILE
from learn_hil.sim.simulator import Simulator, plan_worlds
from learn_hil.train.config import expert_config, load_config
from learn_hil.train.rollout import sample_batch
cfg = load_config(DEFAULT_RECIPE_FILE)
rng = numpy.random.default_rng(3)
batch = sample_batch(rng, 2, 8, cfg.scenarios, cfg.randomization)
sim = Simulator(batch.missions, seed=batch.seed, params=batch.params, radio=batch.radio,
                trajectories=plan_worlds(batch.missions))
expert = SBCController(expert_config(cfg))
expert.reset(sim)
digest = hashlib.sha1()
for _ in range(int(sys.argv[1])):
    u = expert.act(sim)
    digest.update(u.tobytes() + sim.goal.tobytes())
    sim.step(u)
x = numpy.linspace(0.01, 3.0, 4001)
probe = numpy.concatenate([x ** 7.3, numpy.arcsin(x / 3.0), numpy.arctan2(x, 1.0), numpy.exp(x)])
print(hashlib.sha1(probe.tobytes()).hexdigest(), digest.hexdigest(), hashlib.sha1(sim.pos.tobytes()).hexdigest())
"""


def test_the_experts_flight_is_the_same_with_or_without_numpys_avx512_functions():
    """numpy's AVX-512 builds of pow, exp, log, atan, asin and atan2 round otherwise than libm, which numpy calls on
    every other x86-64 CPU. A recipe's samples pass through those in the min-snap planning, the simulator's constants
    and the expert, which use libm's instead (`learn_hil.native.libm`, native/sbc.c), so the expert flies the same
    float64 states and thrusts on an AVX-512 machine as on an AVX2 one (and so a recipe draws the same samples and
    weights). Here numpy with its AVX-512 functions and without them (NPY_DISABLE_CPU_FEATURES), on a CPU that has
    them; the numpy probe checks that the switch took effect."""
    from numpy._core._multiarray_umath import __cpu_features__

    if not __cpu_features__.get("AVX512_SKX"):
        pytest.skip("no AVX-512 here: numpy runs its libm paths already")
    runs = {name: _run_words(_EXPERT_FLIGHT, ["150"], "NPY_DISABLE_CPU_FEATURES", value)
            for name, value in (("avx2", "AVX512_ICL AVX512_SPR X86_V4"), ("avx512", None))}
    assert runs["avx2"][0] != runs["avx512"][0], "numpy's AVX-512 functions were not switched off"
    assert runs["avx2"][1:] == runs["avx512"][1:]
