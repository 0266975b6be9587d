"""Onboard cost of the policy core on the Cortex-M4F, measured on the ELF under unicorn.

For each width H: executed instructions of one `learnCoreStep` (exact count, UC_HOOK_CODE) in
three cases - a new ToF frame and new neighbor data (worst case), a new ToF frame only (the
"full step" of the goal) and neither (most steps: only the self token, attention and head) - plus
the ToF frame intake (`learnCoreSetTofFrame`, runs in the ToF task); flash = .text + .rodata +
.data image; RAM = .data + .bss (the one static context included) + the stack high-water mark
of those calls (painted stack, scanned). Time at 168 MHz assumes 1-2 cycles per instruction
(unicorn does not model cycles). Numbers are for a freshly initialised actor of width H; the
weights' values barely change the count (only expf's branches depend on them).
"""

from __future__ import annotations

CPU_HZ = 168e6
GOAL_INSTRUCTIONS_H32 = 40_000
GOAL_RAM_BYTES_H32 = 16 * 1024


def measure(hidden: int, seed: int = 0) -> dict:
    """Cost numbers (dict) of the core with a fresh actor of width `hidden`."""
    from learn_hil.firmware.build import build_arm_elf
    from learn_hil.firmware.emulate import ArmCore
    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.policy.parity import random_inputs

    build = build_arm_elf(fresh_actor(seed=seed, hidden=hidden))
    core = ArmCore(build.path, build.policy_hash, count_instructions=True)
    sec = core.image.sections
    text, rodata, data, bss = (sec.get(name, (0, 0))[1] for name in (".text", ".rodata", ".data", ".bss"))
    inp = random_inputs(4, seed=seed)
    core.paint_stack()
    core.set_self_id(0, 0)
    state, goal = inp["state"], inp["goal"]
    core.set_tof_frame(0, inp["tof_mm"][0], inp["tof_status"][0])
    core.step(0, state[0], goal[0], 1000)  # first step: every token encoded
    for s in range(4):
        core.neighbor_update(0, s + 1, inp["nbr_pos"][0, s], inp["nbr_vel"][0, s], 1005)
    tof_intake = core.set_tof_frame(0, inp["tof_mm"][1], inp["tof_status"][1])
    core.step(0, state[1], goal[1], 1010)
    worst = core.last_instructions
    core.set_tof_frame(0, inp["tof_mm"][2], inp["tof_status"][2])
    core.step(0, state[2], goal[2], 1020)
    full = core.last_instructions
    core.step(0, state[3], goal[3], 1030)
    no_tof = core.last_instructions
    stack = core.stack_high_water()
    ctx_size = core.call("learnCoreContextSize")
    ram = data + bss + stack
    return {
        "hidden": hidden,
        "policy_hash": build.policy_hash,
        "instructions_step_tof_and_neighbors": worst,
        "instructions_step_full": full,
        "instructions_step_no_tof": no_tof,
        "instructions_tof_frame_intake": tof_intake,
        "time_us_full_at_168mhz": [round(full / CPU_HZ * 1e6, 1), round(2 * full / CPU_HZ * 1e6, 1)],
        "time_us_no_tof_at_168mhz": [round(no_tof / CPU_HZ * 1e6, 1), round(2 * no_tof / CPU_HZ * 1e6, 1)],
        "flash_text_bytes": text,
        "flash_rodata_bytes": rodata,
        "flash_bytes": text + rodata + data,
        "ram_data_bytes": data,
        "ram_bss_bytes": bss,
        "ram_context_bytes": ctx_size,
        "ram_stack_high_water_bytes": stack,
        "ram_bytes": ram,
        "elf": str(build.path),
    }


def measure_all(hidden_sizes=(16, 32, 64), seed: int = 0) -> dict:
    """`measure` for each width, plus whether H = 32 meets the goals (< 40,000 instructions, < 16 KB RAM)."""
    rows = [measure(h, seed=seed) for h in hidden_sizes]
    out: dict = {"cpu_hz": CPU_HZ, "cycles_per_instruction_assumed": [1, 2], "widths": rows}
    h32 = next((r for r in rows if r["hidden"] == 32), None)
    if h32 is not None:
        out["goal_h32"] = {
            "instructions_full_lt": GOAL_INSTRUCTIONS_H32,
            "ram_bytes_lt": GOAL_RAM_BYTES_H32,
            "instructions_met": bool(h32["instructions_step_full"] < GOAL_INSTRUCTIONS_H32),
            "ram_met": bool(h32["ram_bytes"] < GOAL_RAM_BYTES_H32),
        }
    return out
