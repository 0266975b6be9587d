"""Polyak averaging over training iterations: the mean of several checkpoints' weights.

The checkpoints must share the architecture and the observation normalisation (a warm-started
DAgger run keeps its normalisation frozen; one from scratch freezes it from `dagger.average_from`
on), so that averaging the weights is averaging the same function's parameters. The mean is taken
parameter by parameter in float32, in the order given.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from learn_hil.errors import PolicyError


def average_actor(paths: Sequence[str | Path]):
    """-> the actor whose every parameter is the mean over the checkpoints at `paths`."""
    import torch

    from learn_hil.policy.checkpoint import load_checkpoint

    if not paths:
        raise PolicyError("average_actor: no checkpoints given")
    actors = [load_checkpoint(p)[0] for p in paths]
    first = actors[0]
    for path, actor in zip(paths[1:], actors[1:], strict=True):
        if actor.architecture() != first.architecture():
            raise PolicyError(f"{path}: architecture {actor.architecture()} differs from {paths[0]}")
        if not (torch.equal(actor.obs_mean, first.obs_mean) and torch.equal(actor.obs_std, first.obs_std)):
            raise PolicyError(f"{path}: observation normalisation differs from {paths[0]}; "
                              "only checkpoints that share one normalisation can be averaged")
    states = [a.state_dict() for a in actors]
    first.load_state_dict({k: sum(s[k] for s in states) / len(states) for k in states[0]})
    return first
