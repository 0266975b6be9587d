"""The C policy core's builds (host library, Cortex-M4F ELF), its emulation under unicorn and its cost."""

from learn_hil.firmware.build import CoreBuild, build_arm_elf, build_host_library

__all__ = ["CoreBuild", "build_arm_elf", "build_host_library", "emulated_step"]


def emulated_step(*args, **kwargs):
    """See `learn_hil.firmware.emulate.emulated_step` (imported lazily: it needs unicorn)."""
    from learn_hil.firmware.emulate import emulated_step as _step

    return _step(*args, **kwargs)
