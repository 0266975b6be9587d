"""Training configuration: nested dataclasses loaded from YAML (`yaml.safe_load`) with precise errors.

A config file is a mapping with the sections below (every key optional; defaults are the shipped
policy's recipe). Unknown keys, wrong types and out-of-range values raise `TrainConfigError`
naming the file and the dotted key::

    seed: 0
    device: cpu
    hidden: 32
    dagger: {iterations, worlds, drones, settle_s, sample_every, beta0, beta_decay, epochs,
             batch_size, lr, weight_decay, max_samples, loss, huber_delta, mirror, tilt_weight,
             proximity_weight, proximity_tof_m, proximity_neighbor_m, contact_weight, contact_tof_m,
             contact_neighbor_m, reservoir_samples, average_from, average_epochs, drop_after_collision_s,
             action_noise, action_noise_hold_s, dense_tof_m, dense_neighbor_m, drop_infeasible,
             infeasible_repeat}
    scenarios: {weights: {straight-line: .., swap-goal: .., hover: ..}, speed_mean_mps, speed_std_mps,
                speed_range_mps, height_range_m, density_range}
    randomization: {mass_scale, thrust_to_weight, motor_tau_s, sensor_noise_scale, radio_rate_hz,
                    radio_loss}
    init_checkpoint: PATH (warm start; relative to the config's folder), init_checkpoint_hash: HEX
    base: OTHER.yaml (relative to the config's folder): start from that recipe and apply this file on
          top, mappings merged key by key, everything else replaced (an experiment names only what it changes)
    expert: {SBCConfig field: value} (training-time expert overrides)
    evaluation: {every, worlds, drones, seed, scenarios}
    ppo: {enabled, iterations, worlds, drones, horizon_steps, epochs, minibatch, lr, gamma, lam, clip,
          entropy, init_log_std, sbc_stage_after, critic_hidden, bc_weight, bc_replay_samples,
          critic_warmup, reward_weights}
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from learn_hil.errors import LearnHilError


class TrainConfigError(LearnHilError):
    """A training config file is malformed: the message names the file and the dotted key."""


@dataclass
class DaggerConfig:
    iterations: int = 12  # DAgger iterations (iteration 0 is pure expert)
    worlds: int = 16  # worlds per rollout batch
    drones: int = 8  # drones per world
    batches_per_iteration: int = 1  # rollout batches per iteration
    settle_s: float = 3.0  # flown after the longest trajectory ends
    sample_every: int = 3  # keep every k-th control step as a training sample
    beta0: float = 1.0  # expert mixing probability at iteration 0
    beta_decay: float = 0.6  # beta_i = beta0 * decay**i for i >= 1
    beta_min: float = 0.0
    mix_segment_steps: int = 50  # expert/student choice is held for this many control steps
    epochs: int = 4  # passes over the aggregated data per iteration
    batch_size: int = 2048
    lr: float = 3e-3
    lr_final: float = 3e-4  # learning rate of the last iteration (log-linear schedule)
    weight_decay: float = 0.0
    max_samples: int = 2_000_000  # aggregated dataset cap (oldest dropped first)
    loss: str = "mse-clip"  # "mse" on raw a vs 2u-1, "mse-clip" (no penalty beyond a saturated target), "huber-clip"
    # each fitting sample is replaced by its left-right mirror image (y -> -y of world and body, rotors swapped) with
    # probability 1/2: an exact symmetry of the simulator and the expert (tests/test_mirror.py)
    mirror: bool = False
    huber_delta: float = 0.1  # "huber-clip": raw-output errors beyond this cost linearly (0.1 = 5 % of full thrust)
    # extra loss weight of "encounter" samples: weight = 1 + proximity_weight where the ToF min range
    # < proximity_tof_m or the nearest neighbor is closer than proximity_neighbor_m (0: unweighted)
    proximity_weight: float = 0.0
    proximity_tof_m: float = 0.8
    proximity_neighbor_m: float = 0.5
    # a second, closer tier: + contact_weight where the ToF min range < contact_tof_m or the nearest
    # neighbor is closer than contact_neighbor_m (the last centimetres, where the expert's barrier
    # pushes hardest and the states are rarest; 0: off)
    contact_weight: float = 0.0
    contact_tof_m: float = 0.12
    contact_neighbor_m: float = 0.15
    # samples evicted from the recent window (max_samples) survive in a uniform reservoir of this size
    reservoir_samples: int = 0
    # loss weight of the roll and pitch modes of the rotor error (the tilt that moves the drone
    # sideways) relative to the collective and yaw modes; 1: the plain per-rotor loss
    tilt_weight: float = 1.0
    # the weights of the iterations from this one to the last are averaged into out/average.pt (Polyak
    # averaging over DAgger iterations: single iterations swing by +-0.08 on held-out success; None: off).
    # From scratch, the observation normalisation is frozen from this iteration on (from 1 at the earliest, once
    # there is data), so that those share it
    average_from: int | None = None
    # true: average the weights after every fitting epoch of those iterations (out/epochs/), not only each
    # iteration's last (stochastic weight averaging over epochs x iterations)
    average_epochs: bool = False
    # samples of a drone in the first this-many seconds after its latest collision (quad, obstacle or wall) are
    # not stored: the bounce and spin-kick recovery, 0.5 % of the samples but ~15 % of the weighted loss, which a
    # collided drone's success no longer depends on (0: keep them)
    drop_after_collision_s: float = 0.0
    # DART-style action noise: a per-rotor thrust offset of this std (fraction of full thrust) is added to the flown
    # thrusts of every drone, redrawn every action_noise_hold_s; the labels stay the expert's clean thrusts at the
    # states so visited (more near misses, each labelled with the expert's recovery; 0: off)
    action_noise: float = 0.0
    action_noise_hold_s: float = 0.1
    # dense sampling near contact: the samples of drones whose ToF minimum range is below dense_tof_m or whose
    # nearest neighbor is closer than dense_neighbor_m are stored at every control step, not every sample_every-th
    # (the expert's labels there vary sharply and the states are rare: more of them, not only more weight; 0: off)
    dense_tof_m: float = 0.0
    dense_neighbor_m: float = 0.0
    # true: the samples whose label comes from an infeasible expert QP (neighbor rows relaxed, or the last safe
    # acceleration held) are not stored: 0.8 % of the samples, but 18 % of the student's squared error (30 % in the
    # contact tier), labels that are not the expert's safe action at that state
    drop_infeasible: bool = False
    # > 1: those samples are stored this many times instead (weighed that many times in the fitting; 1: once)
    infeasible_repeat: int = 1


@dataclass
class ScenarioConfig:
    weights: dict[str, float] = field(default_factory=lambda: {"straight-line": 0.4, "swap-goal": 0.4,
                                                               "hover": 0.2})
    speed_mean_mps: float = 0.5
    speed_std_mps: float = 0.1
    speed_range_mps: tuple[float, float] = (0.3, 0.7)
    height_range_m: tuple[float, float] = (0.5, 1.0)
    density_range: tuple[float, float] = (0.1, 1.0)
    # turn each paper-scenario world by a random multiple of 90 deg (sim.world.rotate_mission):
    # the paper's design always flies +x; turned worlds fly other headings at yaw 0 (in the heading
    # frame a drone then sees its goal off its nose, unlike a drone facing its line of travel)
    random_heading: bool = True
    # hover worlds in small rooms, each drone at a random yaw (train.rollout.hover_mission near_walls): goals near
    # walls at every angle to the heading, which the paper's design (8 m rooms, yaw 0) never has
    hover_near_walls: bool = False


@dataclass
class RandomizationConfig:
    """Ranges (uniform) drawn per rollout batch: the Simulator takes one QuadParams per instance."""

    mass_scale: tuple[float, float] = (0.9, 1.1)
    thrust_to_weight: tuple[float, float] = (1.75, 2.05)
    motor_tau_s: tuple[float, float] = (0.03, 0.045)
    sensor_noise_scale: tuple[float, float] = (0.5, 2.0)
    radio_rate_hz: tuple[float, float] = (5.0, 50.0)
    radio_loss: tuple[float, float] = (0.0, 0.1)


@dataclass
class EvaluationConfig:
    every: int = 1  # evaluate every k-th iteration (and the last)
    worlds: int = 4  # held-out trials per scenario during training
    drones: int = 8
    seed: int = 100_000  # held-out seeds start here (training seeds are < 100000)
    scenarios: tuple[str, ...] = ("straight-line", "swap-goal")
    # best.pt is chosen among checkpoints whose hover.yaml final error is <= this (the shipped
    # policy's limit is 0.1 m; a smaller value keeps a margin)
    hover_select_m: float = 0.1


@dataclass
class PPOConfig:
    enabled: bool = False
    iterations: int = 20
    worlds: int = 8
    drones: int = 8
    horizon_steps: int = 200
    epochs: int = 4
    minibatch: int = 4096
    lr: float = 3e-4
    gamma: float = 0.99
    lam: float = 0.95
    clip: float = 0.2
    entropy: float = 0.0
    init_log_std: float = -2.5
    sbc_stage_after: int = 5  # iterations of nominal reward before the SBC-guided terms
    critic_hidden: int = 64
    # imitation anchor: bc_weight x the stage-1 loss (dagger.loss, contact weights) between the actor's mean and
    # the training expert's thrusts on the rollout's own states (0: pure PPO)
    bc_weight: float = 0.0
    # > 0: the anchor's minibatches are drawn from a replay of the last bc_replay_samples labelled states of all
    # iterations so far (every dagger.sample_every-th step), like stage 1's aggregate; 0: this rollout's states only
    bc_replay_samples: int = 0
    critic_warmup: int = 0  # first iterations that fit only the critic (actor and log-std frozen)
    # reward weights overriding the paper's (ppo.WEIGHTS), e.g. {qo: 50.0}
    reward_weights: dict[str, float] = field(default_factory=dict)


@dataclass
class TrainConfig:
    seed: int = 0
    device: str = "cpu"
    hidden: int = 32
    dagger: DaggerConfig = field(default_factory=DaggerConfig)
    scenarios: ScenarioConfig = field(default_factory=ScenarioConfig)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    # warm start: the actor (weights + normalisation, kept frozen) of this checkpoint; a relative path is
    # taken relative to the config file's folder; init_checkpoint_hash (optional) must match its hash
    init_checkpoint: str | None = None
    init_checkpoint_hash: str | None = None
    # SBCConfig fields overridden for the EXPERT during training only (e.g. safety_distance_m: 0.2);
    # held-out evaluation always compares against the default SBC
    expert: dict[str, float | bool] = field(default_factory=dict)
    source_path: str | None = None

    def to_dict(self) -> dict:
        out = dataclasses.asdict(self)
        out.pop("source_path", None)
        return _plain(out)

    def to_yaml(self) -> str:
        """The resolved recipe (its `base:` chain merged in), as a run records it in out/config.yaml."""
        import yaml

        return yaml.safe_dump(self.to_dict(), sort_keys=False)


def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    return x


SCENARIO_NAMES = ("straight-line", "swap-goal", "circle-swap", "wall-swap", "hover")
LOSSES = ("mse", "mse-clip", "huber-clip")


def _convert(value: Any, tp: Any, where: str, err) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise err(where, f"expected a mapping, got {type(value).__name__}")
        return _build(tp, value, where, err)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise err(where, f"expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(v, args[0], f"{where}[{i}]", err) for i, v in enumerate(value))
        if len(value) != len(args):
            raise err(where, f"expected a list of {len(args)} values, got {value!r}")
        return tuple(_convert(v, a, f"{where}[{i}]", err) for i, (v, a) in enumerate(zip(value, args, strict=True)))
    if origin is dict:
        kt, vt = typing.get_args(tp)
        if not isinstance(value, dict):
            raise err(where, f"expected a mapping, got {value!r}")
        return {_convert(k, kt, where, err): _convert(v, vt, f"{where}.{k}", err) for k, v in value.items()}
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        if isinstance(value, bool) and bool in args:
            return value
        return _convert(value, args[0], where, err)
    if tp is bool:
        if not isinstance(value, bool):
            raise err(where, f"expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise err(where, f"expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise err(where, f"expected a number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise err(where, f"expected a string, got {value!r}")
        return value
    return value


def _build(cls, data: dict, prefix: str, err):
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls) if f.name != "source_path"}
    kwargs = {}
    for key, value in data.items():
        where = f"{prefix}.{key}" if prefix else str(key)
        if key not in names:
            raise err(where, f"unknown key; expected one of {', '.join(sorted(names))}")
        kwargs[key] = _convert(value, hints[key], where, err)
    return cls(**kwargs)


def with_seed(cfg: TrainConfig, seed: int | None = None, offset: int = 0, *, named: str) -> TrainConfig:
    """`cfg` drawn with `seed` (default its own) plus `offset` (`--seed`, `--seed-offset`); a seed below 0 raises
    TrainConfigError, its message starting with `named`."""
    base = cfg.seed if seed is None else int(seed)
    if base + offset < 0:
        raise TrainConfigError(f"{named}'s seed {base} would be {base + offset}; expected a seed >= 0")
    return cfg if base + offset == cfg.seed else dataclasses.replace(cfg, seed=base + offset)


def _validate(cfg: TrainConfig, err) -> None:
    d = cfg.dagger
    positive = {"dagger.iterations": d.iterations, "dagger.worlds": d.worlds, "dagger.drones": d.drones,
                "dagger.sample_every": d.sample_every, "dagger.epochs": d.epochs, "dagger.batch_size": d.batch_size,
                "dagger.mix_segment_steps": d.mix_segment_steps, "dagger.batches_per_iteration": d.batches_per_iteration,
                "dagger.max_samples": d.max_samples, "hidden": cfg.hidden, "evaluation.every": cfg.evaluation.every,
                "evaluation.worlds": cfg.evaluation.worlds, "evaluation.drones": cfg.evaluation.drones,
                "ppo.iterations": cfg.ppo.iterations, "ppo.worlds": cfg.ppo.worlds, "ppo.drones": cfg.ppo.drones,
                "ppo.horizon_steps": cfg.ppo.horizon_steps, "ppo.epochs": cfg.ppo.epochs,
                "ppo.minibatch": cfg.ppo.minibatch}
    for key, v in positive.items():
        if v < 1:
            raise err(key, f"must be >= 1, got {v}")
    if cfg.seed < 0:
        raise err("seed", f"must be >= 0 (it seeds numpy's generator), got {cfg.seed}")
    for key, v in {"dagger.beta0": d.beta0, "dagger.beta_decay": d.beta_decay, "dagger.beta_min": d.beta_min}.items():
        if not 0.0 <= v <= 1.0:
            raise err(key, f"must be in [0, 1], got {v}")
    if not d.lr > 0 or not d.lr_final > 0:
        raise err("dagger.lr", f"learning rates must be > 0, got {d.lr} and {d.lr_final}")
    if d.loss not in LOSSES:
        raise err("dagger.loss", f"expected one of {', '.join(LOSSES)}, got {d.loss!r}")
    if not d.huber_delta > 0:
        raise err("dagger.huber_delta", f"must be > 0, got {d.huber_delta}")
    if not d.tilt_weight > 0:
        raise err("dagger.tilt_weight", f"must be > 0, got {d.tilt_weight}")
    if d.proximity_weight < 0 or d.reservoir_samples < 0:
        raise err("dagger.proximity_weight", f"proximity_weight and reservoir_samples must be >= 0, got "
                  f"{d.proximity_weight} and {d.reservoir_samples}")
    if d.contact_weight < 0:
        raise err("dagger.contact_weight", f"must be >= 0, got {d.contact_weight}")
    if d.drop_after_collision_s < 0:
        raise err("dagger.drop_after_collision_s", f"must be >= 0 s, got {d.drop_after_collision_s}")
    if not 0 <= d.action_noise < 0.5:
        raise err("dagger.action_noise", f"expected a thrust-fraction std in [0, 0.5), got {d.action_noise}")
    if not d.action_noise_hold_s > 0:
        raise err("dagger.action_noise_hold_s", f"must be > 0 s, got {d.action_noise_hold_s}")
    if not 1 <= d.infeasible_repeat <= 100:
        raise err("dagger.infeasible_repeat", f"expected a count in [1, 100], got {d.infeasible_repeat}")
    if d.drop_infeasible and d.infeasible_repeat > 1:
        raise err("dagger.infeasible_repeat", f"{d.infeasible_repeat} repeats nothing with dagger.drop_infeasible "
                                               "true: expected 1, or drop_infeasible false")
    for key in ("dense_tof_m", "dense_neighbor_m"):
        if not 0 <= getattr(d, key) <= 2.0:
            raise err(f"dagger.{key}", f"expected a range in [0, 2] m (0: off), got {getattr(d, key)}")
    for key in ("bc_weight", "bc_replay_samples", "critic_warmup"):
        if getattr(cfg.ppo, key) < 0:
            raise err(f"ppo.{key}", f"must be >= 0, got {getattr(cfg.ppo, key)}")
    from learn_hil.train.ppo import WEIGHTS

    for key, v in cfg.ppo.reward_weights.items():
        if key not in WEIGHTS:
            raise err(f"ppo.reward_weights.{key}", f"unknown reward term; expected one of {', '.join(WEIGHTS)}")
        if v < 0:
            raise err(f"ppo.reward_weights.{key}", f"must be >= 0, got {v}")
    if d.average_epochs and d.average_from is None:
        raise err("dagger.average_epochs", "needs dagger.average_from (the first iteration averaged)")
    if d.average_from is not None and not 0 <= d.average_from < d.iterations:
        raise err("dagger.average_from", f"expected an iteration in [0, {d.iterations - 1}] "
                  f"(dagger.iterations is {d.iterations}), got {d.average_from}")
    if cfg.expert:
        import dataclasses as _dc

        from learn_hil.control.sbc import SBCConfig

        known = {f.name for f in _dc.fields(SBCConfig)}
        defaults = SBCConfig()
        for key, value in cfg.expert.items():
            if key not in known:
                raise err(f"expert.{key}", f"unknown SBCConfig field; expected one of {', '.join(sorted(known))}")
            if isinstance(getattr(defaults, key), bool) != isinstance(value, bool):
                want = "true or false" if isinstance(getattr(defaults, key), bool) else "a number"
                raise err(f"expert.{key}", f"expected {want}, got {value!r}")
    if cfg.device not in ("cpu", "cuda"):
        raise err("device", f"expected cpu or cuda, got {cfg.device!r}")
    w = cfg.scenarios.weights
    for name, v in w.items():
        if name not in SCENARIO_NAMES:
            raise err(f"scenarios.weights.{name}", f"unknown scenario; expected one of {', '.join(SCENARIO_NAMES)}")
        if v < 0:
            raise err(f"scenarios.weights.{name}", f"must be >= 0, got {v}")
    if not w or sum(w.values()) <= 0:
        raise err("scenarios.weights", "needs at least one scenario with a positive weight")
    for name in cfg.evaluation.scenarios:
        if name not in SCENARIO_NAMES:
            raise err("evaluation.scenarios", f"unknown scenario {name!r}; expected one of {', '.join(SCENARIO_NAMES)}")
    ranges = {f"scenarios.{k}": getattr(cfg.scenarios, k) for k in ("speed_range_mps", "height_range_m", "density_range")}
    ranges.update({f"randomization.{f.name}": getattr(cfg.randomization, f.name)
                   for f in dataclasses.fields(RandomizationConfig)})
    for key, (lo, hi) in ranges.items():
        if lo > hi:
            raise err(key, f"range low > high: [{lo}, {hi}]")
    if not (0 <= cfg.scenarios.density_range[0] and cfg.scenarios.density_range[1] <= 1):
        raise err("scenarios.density_range", f"must lie in [0, 1], got {cfg.scenarios.density_range}")
    if cfg.randomization.radio_rate_hz[0] <= 0:
        raise err("randomization.radio_rate_hz", "rates must be > 0")


def config_from_dict(data: dict | None, source: str = "<config>", origin: dict[str, Path] | None = None, *,
                     check_init: bool = True) -> TrainConfig:
    """Build and validate a `TrainConfig` from a plain mapping (as read from YAML); `origin` maps a dotted key
    to the base file that set it (`load_config`), which an error on that key then names too. `check_init`: the
    init_checkpoint must exist (a chain's later legs start from the previous leg instead)."""

    def err(key: str, problem: str) -> TrainConfigError:
        parts = key.split(".")
        prefixes = (".".join(parts[:i]) for i in range(len(parts), 0, -1))
        where = next((origin[k] for k in prefixes if origin and k in origin), None)
        if where is None or str(where) == str(Path(source).resolve()):
            return TrainConfigError(f"{source}: {key}: {problem}")
        return TrainConfigError(f"{source}: {key} (set in {where.name}): {problem}")

    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise TrainConfigError(f"{source}: expected a mapping at the top level, got {type(data).__name__}")
    cfg = _build(TrainConfig, data, "", err)
    _validate(cfg, err)
    cfg.source_path = source
    if check_init and cfg.init_checkpoint is not None and not resolve_init_checkpoint(cfg).is_file():
        raise err("init_checkpoint", f"checkpoint not found: {resolve_init_checkpoint(cfg)}")
    return cfg


def resolve_init_checkpoint(cfg: TrainConfig) -> Path:
    """The warm-start checkpoint path: absolute as given, else relative to the config file's folder
    (relative to the working directory when the config did not come from a file)."""
    path = Path(str(cfg.init_checkpoint))
    if path.is_absolute():
        return path
    src = Path(cfg.source_path) if cfg.source_path else None
    if src is not None and src.is_file():
        return src.parent / path
    return path


def expert_config(cfg: TrainConfig):
    """The SBCConfig of the training expert: the defaults with `cfg.expert` applied (types kept)."""
    import dataclasses as _dc

    from learn_hil.control.sbc import SBCConfig

    base = SBCConfig()
    over = {}
    for key, value in cfg.expert.items():
        cur = getattr(base, key)
        over[key] = type(cur)(value) if isinstance(cur, (bool, int, float)) else value
    return _dc.replace(base, **over)


def _read_recipe(path: Path, chain: tuple[Path, ...] = ()) -> tuple[Any, dict[str, Path]]:
    """The raw mapping of a config file with its `base:` chain merged in (the file's own keys win), and the
    file each dotted key came from."""
    import yaml

    if not path.is_file():
        if chain:
            raise TrainConfigError(f"{chain[-1]}: base: {path.name} not found in {path.parent}")
        raise TrainConfigError(f"{path}: training config not found")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        raise TrainConfigError(f"{path}{line}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    here = path.resolve()
    if not isinstance(data, dict):
        return data, {}
    origin = dict.fromkeys(_dotted_keys(data), here)
    if "base" not in data:
        return data, origin
    base = data.pop("base")
    if not isinstance(base, str) or not base:
        raise TrainConfigError(f"{path}: base: expected the file name of another recipe, got {base!r}")
    chain = (*chain, here)
    base_path = (path.parent / base).resolve()
    if base_path in chain:
        loop = " -> ".join(p.name for p in (*chain, base_path))
        raise TrainConfigError(f"{path}: base: {base} leads back to itself ({loop})")
    merged, base_origin = _read_recipe(base_path, chain)
    if merged is None:
        merged = {}
    if not isinstance(merged, dict):
        raise TrainConfigError(f"{base_path}: expected a mapping at the top level, got {type(merged).__name__}")
    return _merged(merged, data), {**base_origin, **origin}


def _dotted_keys(data: dict, prefix: str = "") -> list[str]:
    """Every key of a nested mapping, dotted: {"a": {"b": 1}} -> ["a", "a.b"]."""
    out = []
    for key, value in data.items():
        out.append(prefix + str(key))
        if isinstance(value, dict):
            out += _dotted_keys(value, prefix + str(key) + ".")
    return out


def _merged(base: dict, over: dict) -> dict:
    """`over` applied on `base`: mappings merged key by key, any other value replaced."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merged(out[key], value)
        else:
            out[key] = value
    return out


def load_config(path: str | Path, *, check_init: bool = True) -> TrainConfig:
    """Load a training config YAML file (and its `base:` chain); raises TrainConfigError naming the file and key."""
    path = Path(path)
    data, origin = _read_recipe(path)
    return config_from_dict(data, str(path), origin, check_init=check_init)
