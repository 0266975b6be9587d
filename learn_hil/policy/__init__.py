"""The LEARN policy: torch actor and critic, normalisation, checkpoints, torch controller.

Import the submodules directly (`learn_hil.policy.model`, `.checkpoint`, ...); this package
file stays light so that importing `learn_hil.policy` does not load torch.
"""
