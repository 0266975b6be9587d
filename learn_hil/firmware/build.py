"""Builds of the C policy core: the host shared library and the standalone Cortex-M4F ELF.

Every build compiles `firmware_app/src/learn_core.c` together with a `learn_weights.h` generated
for the requested policy (`learn_hil.policy.export`) in its own cache folder

    $LEARN_HIL_CACHE_DIR (default ~/.cache/learn-hil)/firmware/<kind>-<hash>-h<H>-<key>/

where <key> covers the header, the C sources, the flags and the compiler, so a build is reused
until one of them changes. Builds write to a temporary name and rename, so concurrent processes
(tests, the virtual fleet, replay) never load a half-written file.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from learn_hil.errors import FirmwareError

REPO_ROOT = Path(__file__).resolve().parents[2]
FIRMWARE_APP = REPO_ROOT / "firmware_app"
SRC_DIR = FIRMWARE_APP / "src"
MCU_DIR = FIRMWARE_APP / "mcu"
CORE_SOURCES = ("learn_core.c", "learn_core.h", "learn_layout.h")
MCU_SOURCES = ("learn_mcu_main.c", "learn_mcu.ld")

WARNING_FLAGS = ["-Wall", "-Wextra", "-Wdouble-promotion", "-Werror"]
HOST_CC = os.environ.get("LEARN_HIL_HOST_CC", "gcc")
ARM_CC = os.environ.get("LEARN_HIL_ARM_CC", "arm-none-eabi-gcc")
HOST_CFLAGS = ["-std=c11", "-O2", "-fPIC", "-ffp-contract=off", *WARNING_FLAGS]
ARM_CPU_FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"]
# The firmware's own flags (-Os -std=gnu11, which lets GCC contract a*b+c into vfma).
ARM_CFLAGS = ["-std=gnu11", *ARM_CPU_FLAGS, "-Os", "-ffunction-sections", "-fdata-sections", *WARNING_FLAGS]
# Functions the emulator calls: kept through --gc-sections.
ARM_ENTRY_POINTS = (
    "learnMcuReset", "learnCoreInit", "learnCoreConfigure", "learnCoreSetTofFrame", "learnCoreSetTofMeters",
    "learnCoreNeighborUpdate", "learnCoreSetNeighborObs", "learnCoreSetSelfId", "learnCoreStep",
    "learnCoreNeighborObs", "learnCoreObservation", "learnCorePolicyHash", "learnCoreContextSize",
)


@dataclass(frozen=True)
class CoreBuild:
    """One built artefact: `path` (the .so or .elf), the policy hash and width it was built for."""

    path: Path
    policy_hash: str
    hidden: int
    build_dir: Path


def cache_root() -> Path:
    base = os.environ.get("LEARN_HIL_CACHE_DIR")
    root = Path(base) if base else Path.home() / ".cache" / "learn-hil"
    return root / "firmware"


def find_compiler(name: str, purpose: str) -> str:
    """Path of compiler `name`, or a FirmwareError saying how to install it."""
    path = shutil.which(name)
    if path is None:
        hint = ("apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi" if "arm" in name
                else "apt-get install gcc (or set LEARN_HIL_HOST_CC)")
        raise FirmwareError(f"{name} not found on PATH; it is needed for the {purpose}: {hint}")
    return path


def host_arch_flags() -> list[str]:
    """-mfma on x86-64 CPUs that have it: the dot products then round like the Cortex-M4's vfma."""
    if platform.machine() not in ("x86_64", "AMD64"):
        return []
    try:
        cpuinfo = Path("/proc/cpuinfo").read_text()
    except OSError:
        return []
    return ["-mfma"] if " fma " in cpuinfo or " fma\n" in cpuinfo else []


def compiler_id(cc: str) -> str:
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30, check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise FirmwareError(f"{cc} --version failed: {exc}") from None
    return out.stdout.splitlines()[0] if out.stdout else cc


def run_compiler(cmd: list[str], cwd: Path, what: str) -> None:
    try:
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=300, check=False)
    except subprocess.TimeoutExpired:
        raise FirmwareError(f"{what}: compiler timed out after 300 s: {' '.join(cmd)}") from None
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-12:]
        raise FirmwareError(f"{what} failed (exit {proc.returncode}): {' '.join(cmd)}\n" + "\n".join(tail))


def _prepare(kind: str, source, extra: tuple[str, ...], flags: list[str], cc: str) -> tuple[Path, str, int]:
    """Cache folder with the sources and the generated header for `source`."""
    from learn_hil.policy.export import canonical_weights, header_text

    if not (SRC_DIR / "learn_core.c").is_file():
        raise FirmwareError(f"{SRC_DIR}: C sources of the core not found (is this a source checkout?)")
    arrays, policy_hash = canonical_weights(source)
    hidden = int(dict(arrays)["self_b"].shape[0])
    header = header_text(arrays, policy_hash)
    files = {name: (SRC_DIR / name).read_text() for name in CORE_SOURCES}
    files.update({name: (MCU_DIR / name).read_text() for name in extra})
    files["learn_weights.h"] = header
    digest = hashlib.sha256()
    for name in sorted(files):
        digest.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    digest.update(" ".join(flags).encode() + compiler_id(cc).encode())
    build_dir = cache_root() / f"{kind}-{policy_hash}-h{hidden}-{digest.hexdigest()[:12]}"
    build_dir.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        target = build_dir / name
        if not target.is_file() or target.read_text() != text:
            tmp = build_dir / f".{name}.{os.getpid()}.tmp"
            tmp.write_text(text)
            tmp.replace(target)
    return build_dir, policy_hash, hidden


def build_host_library(checkpoint=None) -> CoreBuild:
    """Host shared library of the core for `checkpoint` (path, LearnActor, canonical arrays, or
    None = the shipped policy or a fresh H = 32 one); cached by policy hash and sources."""
    cc = find_compiler(HOST_CC, "host build of the C policy core")
    flags = HOST_CFLAGS + host_arch_flags()
    build_dir, policy_hash, hidden = _prepare("host", checkpoint, (), flags, cc)
    lib = build_dir / "liblearncore.so"
    if not lib.is_file():
        tmp = build_dir / f".liblearncore.{os.getpid()}.so"
        run_compiler([cc, *flags, "-shared", "-o", str(tmp), "learn_core.c", "-lm"], build_dir, "host build")
        tmp.replace(lib)
    return CoreBuild(lib, policy_hash, hidden, build_dir)


def build_arm_elf(checkpoint=None) -> CoreBuild:
    """Standalone Cortex-M4F ELF of the core (+ the tiny harness in firmware_app/mcu) for unicorn."""
    cc = find_compiler(ARM_CC, "Cortex-M4 build of the C policy core")
    build_dir, policy_hash, hidden = _prepare("arm", checkpoint, MCU_SOURCES, ARM_CFLAGS, cc)
    elf = build_dir / "learn_core.elf"
    if not elf.is_file():
        tmp = build_dir / f".learn_core.{os.getpid()}.elf"
        keep = [f"-Wl,--undefined={name}" for name in ARM_ENTRY_POINTS]
        cmd = [cc, *ARM_CFLAGS, "-nostartfiles", "-Wl,--gc-sections", "-T", "learn_mcu.ld", *keep,
               "-o", str(tmp), "learn_mcu_main.c", "learn_core.c", "-lm", "-lc", "-lgcc"]
        run_compiler(cmd, build_dir, "Cortex-M4 build")
        tmp.replace(elf)
    return CoreBuild(elf, policy_hash, hidden, build_dir)


def strict_compile(cc: str, flags: list[str], sources: list[Path], include_dirs: list[Path],
                   out_dir: Path) -> None:
    """Compile `sources` to objects with `flags` (used by the strict-warnings tests and the CLI)."""
    cc = find_compiler(cc, "strict build check")
    for src in sources:
        obj = out_dir / (src.stem + ".o")
        run_compiler([cc, *flags, *[f"-I{d}" for d in include_dirs], "-c", str(src), "-o", str(obj)], out_dir,
             f"strict build of {src.name}")
