"""Run the Cortex-M4F build of the C core on the host, instruction by instruction (unicorn).

`ArmCore` loads the ELF from `learn_hil.firmware.build.build_arm_elf` into a unicorn Cortex-M4
(flash at 0x08000000, the 128 KB main RAM at 0x20000000 with the stack at its top, a scratch
page for arguments), enables the FPU (CPACR cp10/cp11 full access, FPEXC.EN) and calls the
core's functions per the AAPCS hard-float ABI: integer and pointer arguments in r0-r3 then on
the stack, float arguments in s0-s15, the result in r0, the return through lr to a stop
address. It mirrors `CorePolicy`'s per-drone interface (one drone: the firmware's single static
context `learnMcuCtx`), so the parity code drives both the same way.

Counting: `count_instructions=True` adds a UC_HOOK_CODE hook that counts every executed
instruction of the call (exact; cycles are not modelled - estimate 1-2 per instruction).
Stack: the free RAM above .bss is painted with 0xA5 before calls; `stack_high_water()` scans
for the lowest byte that changed.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from learn_hil.errors import FirmwareError
from learn_hil.onboard import layout

FLASH_BASE, FLASH_SIZE = 0x08000000, 1024 * 1024
RAM_BASE, RAM_SIZE = 0x20000000, 128 * 1024
SCRATCH_BASE, SCRATCH_SIZE = 0x30000000, 64 * 1024
STOP_ADDR = 0x0A000000  # lr points here; a page of "bkpt" we never execute past
STACK_PAINT = 0xA5
MAX_INSTRUCTIONS = 5_000_000


@dataclass(frozen=True)
class ElfImage:
    segments: list[tuple[int, bytes, int]]  # (vaddr, file bytes, memsz)
    sections: dict[str, tuple[int, int]]  # name -> (addr, size)
    symbols: dict[str, int]  # name -> value (thumb bit as stored)


def read_elf(path: str | Path) -> ElfImage:
    """Minimal ELF32 little-endian reader: loadable segments, section sizes and the symbol table."""
    data = Path(path).read_bytes()
    if data[:4] != b"\x7fELF" or data[4] != 1 or data[5] != 1:
        raise FirmwareError(f"{path}: not a 32-bit little-endian ELF file")
    (e_phoff, e_shoff, _flags, _ehsize, e_phentsize, e_phnum, e_shentsize, e_shnum,
     e_shstrndx) = struct.unpack_from("<IIIHHHHHH", data, 28)
    segments = []
    for i in range(e_phnum):
        p_type, p_offset, p_vaddr, _p_paddr, p_filesz, p_memsz = struct.unpack_from("<IIIIII", data,
                                                                                    e_phoff + i * e_phentsize)
        if p_type == 1:  # PT_LOAD
            segments.append((p_vaddr, data[p_offset:p_offset + p_filesz], p_memsz))
    shdrs = [struct.unpack_from("<IIIIIIIIII", data, e_shoff + i * e_shentsize) for i in range(e_shnum)]
    shstr_off = shdrs[e_shstrndx][4]

    def name_at(table_off: int, idx: int) -> str:
        end = data.index(b"\0", table_off + idx)
        return data[table_off + idx:end].decode()

    sections: dict[str, tuple[int, int]] = {}
    symbols: dict[str, int] = {}
    for sh in shdrs:
        sh_name, sh_type, _f, sh_addr, sh_offset, sh_size, sh_link, _info, _align, sh_entsize = sh
        sections[name_at(shstr_off, sh_name)] = (sh_addr, sh_size)
        if sh_type == 2:  # SHT_SYMTAB
            str_off = shdrs[sh_link][4]
            for k in range(sh_size // sh_entsize):
                st_name, st_value, _size, _info2, _other, _shndx = struct.unpack_from(
                    "<IIIBBH", data, sh_offset + k * sh_entsize)
                if st_name:
                    symbols[name_at(str_off, st_name)] = st_value
    return ElfImage(segments, sections, symbols)


class ArmCore:
    """The Cortex-M4 ELF of the core under unicorn, with CorePolicy's per-drone interface (n_drones = 1)."""

    n_drones = 1

    def __init__(self, elf_path: str | Path, policy_hash: str | None = None, *, count_instructions: bool = False,
                 extra_hook=None):
        try:
            from unicorn import UC_ARCH_ARM, UC_HOOK_CODE, UC_MODE_MCLASS, UC_MODE_THUMB, Uc, UcError
            from unicorn import arm_const as arm
        except ImportError as exc:
            raise FirmwareError(f"the unicorn package is needed to emulate the Cortex-M4 build: {exc}") from None
        self._arm = arm
        self._UcError = UcError
        self.elf_path = Path(elf_path)
        self.image = read_elf(elf_path)
        uc = Uc(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS)
        try:
            uc.ctl_set_cpu_model(arm.UC_CPU_ARM_CORTEX_M4)
        except (AttributeError, UcError):
            pass
        uc.mem_map(FLASH_BASE, FLASH_SIZE)
        uc.mem_map(RAM_BASE, RAM_SIZE)
        uc.mem_map(SCRATCH_BASE, SCRATCH_SIZE)
        uc.mem_map(STOP_ADDR, 0x1000)
        uc.mem_write(STOP_ADDR, b"\x00\xbe" * 0x800)  # bkpt #0
        for vaddr, blob, _memsz in self.image.segments:
            uc.mem_write(vaddr, blob)
        # FPU on: CPACR cp10/cp11 full access (through the coprocessor register unicorn exposes) + FPEXC.EN
        for reg, value in ((getattr(arm, "UC_ARM_REG_C1_C0_2", None), 0xF << 20),
                           (getattr(arm, "UC_ARM_REG_FPEXC", None), 0x40000000)):
            if reg is not None:
                try:
                    uc.reg_write(reg, uc.reg_read(reg) | value)
                except UcError:
                    pass
        self.uc = uc
        bss_addr, bss_size = self.image.sections.get(".bss", (RAM_BASE, 0))
        data_addr, data_size = self.image.sections.get(".data", (RAM_BASE, 0))
        self.static_ram_end = max(bss_addr + bss_size, data_addr + data_size, RAM_BASE)
        self.static_ram_bytes = self.static_ram_end - RAM_BASE
        self.stack_top = RAM_BASE + RAM_SIZE
        self.instructions = 0
        self.counting = bool(count_instructions)
        if self.counting:  # installed once: unicorn translates the hook into the cached code blocks
            uc.hook_add(UC_HOOK_CODE, self._count)
        if extra_hook is not None:
            uc.hook_add(UC_HOOK_CODE, extra_hook)
        self._ctx = self.symbol("learnMcuCtx")
        self.call("learnMcuReset")
        self.policy_hash = f"{self.call('learnCorePolicyHash') & 0xFFFFFFFF:08x}"
        self._params = (0.0, 0, 1.0, 500)
        self.paint_stack()
        self.reset(0)

    @classmethod
    def for_policy(cls, source=None, *, count_instructions: bool = False) -> ArmCore:
        """Build (cached) the ELF for `source` (checkpoint path, LearnActor, arrays, None) and load it."""
        from learn_hil.firmware.build import build_arm_elf

        build = build_arm_elf(source)
        core = cls(build.path, build.policy_hash, count_instructions=count_instructions)
        if core.policy_hash != build.policy_hash:
            raise FirmwareError(f"{build.path}: reports policy hash {core.policy_hash}, expected {build.policy_hash}")
        return core

    # --- low level ------------------------------------------------------------------------
    def _count(self, _uc, _address, _size, _user) -> None:
        self.instructions += 1

    def symbol(self, name: str) -> int:
        try:
            return self.image.symbols[name]
        except KeyError:
            raise FirmwareError(f"{self.elf_path}: symbol {name} not found") from None

    def call(self, name: str, *args) -> int:
        """Call function `name` with int/pointer args (np.integer or int) and float args (float).

        AAPCS hard-float: ints in r0-r3 then the stack, floats in s0-s15. Returns r0 (uint32).
        With counting on, `self.instructions` is the number of instructions this call executed.
        """
        arm = self._arm
        uc = self.uc
        ints = [int(a) & 0xFFFFFFFF for a in args if not isinstance(a, float)]
        floats = [a for a in args if isinstance(a, float)]
        sp = self.stack_top - 4 * max(0, len(ints) - 4)
        sp &= ~7
        for k, value in enumerate(ints[4:]):
            uc.mem_write(sp + 4 * k, struct.pack("<I", value))
        for k, value in enumerate(ints[:4]):
            uc.reg_write(arm.UC_ARM_REG_R0 + k, value)
        for k, value in enumerate(floats):
            uc.reg_write(arm.UC_ARM_REG_S0 + k, struct.unpack("<I", struct.pack("<f", value))[0])
        uc.reg_write(arm.UC_ARM_REG_SP, sp)
        uc.reg_write(arm.UC_ARM_REG_LR, STOP_ADDR | 1)
        start = self.symbol(name) | 1
        self.instructions = 0
        try:
            uc.emu_start(start, STOP_ADDR, count=MAX_INSTRUCTIONS)
        except self._UcError as exc:
            pc = uc.reg_read(arm.UC_ARM_REG_PC)
            raise FirmwareError(f"{self.elf_path}: emulation of {name} failed at pc=0x{pc:08x}: {exc}") from None
        pc = uc.reg_read(arm.UC_ARM_REG_PC)
        if pc & ~1 != STOP_ADDR:
            raise FirmwareError(f"{name} did not return within {MAX_INSTRUCTIONS} instructions (pc=0x{pc:08x})")
        return uc.reg_read(arm.UC_ARM_REG_R0)

    def _scratch(self, *arrays: np.ndarray) -> list[int]:
        addrs = []
        off = 0
        for a in arrays:
            blob = np.ascontiguousarray(a).tobytes()
            self.uc.mem_write(SCRATCH_BASE + off, blob)
            addrs.append(SCRATCH_BASE + off)
            off += (len(blob) + 7) & ~7
        return addrs

    def _read_f32(self, addr: int, n: int) -> np.ndarray:
        return np.frombuffer(bytes(self.uc.mem_read(addr, 4 * n)), dtype="<f4").copy()

    def paint_stack(self) -> None:
        """Fill the RAM between the static data and the stack top with the paint byte."""
        self.uc.mem_write(self.static_ram_end, bytes([STACK_PAINT]) * (self.stack_top - self.static_ram_end))

    def stack_high_water(self) -> int:
        """Bytes of stack used since the last paint_stack() (deepest touched address)."""
        region = bytes(self.uc.mem_read(self.static_ram_end, self.stack_top - self.static_ram_end))
        for i, b in enumerate(region):
            if b != STACK_PAINT:
                return len(region) - i
        return 0

    # --- the CorePolicy interface (drone index must be 0) ---------------------------------
    def reset(self, drone: int = 0) -> None:
        self.call("learnCoreInit", self._ctx)
        self._params = (0.0, 0, 1.0, 500)
        self._configure()

    def _configure(self) -> None:
        off, ablate, alpha, stale = self._params
        self.call("learnCoreConfigure", self._ctx, float(off), int(ablate), float(alpha), int(stale))

    def set_params(self, drone: int, *, thrust_offset=None, ablate_neighbors=None, tof_alpha=None,
                   stale_ms=None) -> None:
        off, ablate, alpha, stale = self._params
        self._params = (off if thrust_offset is None else float(thrust_offset),
                        ablate if ablate_neighbors is None else int(bool(ablate_neighbors)),
                        alpha if tof_alpha is None else float(tof_alpha),
                        stale if stale_ms is None else int(stale_ms))
        self._configure()

    def set_self_id(self, drone: int, self_id: int) -> None:
        self.call("learnCoreSetSelfId", self._ctx, int(self_id))

    def set_tof_frame(self, drone: int, tof_mm, status=None) -> int:
        mm = np.asarray(tof_mm).astype("<i2").reshape(layout.TOF_DIM)
        if status is None:
            (a_mm,) = self._scratch(mm)
            a_st = 0
        else:
            a_mm, a_st = self._scratch(mm, np.asarray(status).astype(np.uint8).reshape(layout.TOF_DIM))
        self.call("learnCoreSetTofFrame", self._ctx, a_mm, a_st)
        return self.instructions

    def neighbor_update(self, drone: int, neighbor_id: int, pos_m, vel_mps, now_ms: int) -> None:
        a_p, a_v = self._scratch(np.asarray(pos_m, "<f4").reshape(3), np.asarray(vel_mps, "<f4").reshape(3))
        self.call("learnCoreNeighborUpdate", self._ctx, int(neighbor_id) & 0xFF, a_p, a_v, int(now_ms))

    def set_neighbor_obs(self, drone: int, neighbor_obs12) -> None:
        (a,) = self._scratch(np.asarray(neighbor_obs12, "<f4").reshape(layout.NEIGHBOR_DIM))
        self.call("learnCoreSetNeighborObs", self._ctx, a)

    def step(self, drone: int, state13, goal13, now_ms: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a_s, a_g, a_t, a_a, a_n = self._scratch(
            np.asarray(state13, "<f4").reshape(13), np.asarray(goal13, "<f4").reshape(13),
            np.zeros(4, "<f4"), np.zeros(9, "<f4"), np.zeros(12, "<f4"))
        self.last_mode = self.call("learnCoreStep", self._ctx, a_s, a_g, int(now_ms), a_t, a_a) & 0xFF
        self.last_instructions = self.instructions if self.counting else None
        thrust = self._read_f32(a_t, 4)
        attention = self._read_f32(a_a, 9)
        self.call("learnCoreNeighborObs", self._ctx, a_n)
        return thrust, attention, self._read_f32(a_n, 12)

    def observation(self, drone: int = 0) -> np.ndarray:
        (a,) = self._scratch(np.zeros(layout.OBS_DIM, "<f4"))
        self.call("learnCoreObservation", self._ctx, a)
        return self._read_f32(a, layout.OBS_DIM)


def emulated_step(source, state13, goal13, now_ms: int, tof_mm=None, neighbor_obs12=None) -> dict:
    """One step of a fresh emulated core for `source`: thrust, attention and instruction count."""
    core = ArmCore.for_policy(source, count_instructions=True)
    if tof_mm is not None:
        core.set_tof_frame(0, tof_mm)
    if neighbor_obs12 is not None:
        core.set_neighbor_obs(0, neighbor_obs12)
    thrust, attention, nbr = core.step(0, state13, goal13, now_ms)
    return {"thrust": thrust, "attention": attention, "neighbor_obs": nbr, "instructions": core.last_instructions}
