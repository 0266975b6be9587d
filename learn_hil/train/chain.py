"""A chain recipe: training legs run one after another, each warm-started from the previous leg's average.

    # scratchchain_train.yaml
    chain: [scratchmirror_train.yaml, scratchmirrorleg2_train.yaml, scratchsoftleg3_train.yaml]

The legs are ordinary recipes (relative to the chain file). The first leg starts as its recipe says (from scratch,
or from its init_checkpoint). Every later leg starts from `out/leg<k-1>/average.pt` instead of the init_checkpoint
its recipe names; the hash that recipe names is compared with the one the chain made, so a chain that rebuilds its
legs bit for bit says so (`same_as_recipe`). The last leg's average is copied to `out/average.pt`, and
`out/chain.json` records each leg's file, warm start, hash and minutes.

With `carry_dataset: true` every later leg also starts with the DAgger dataset the leg before it ended with (its
recent window and reservoir, labelled by the same expert), under its own `max_samples` and `reservoir_samples`: its
first iterations then fit the earlier legs' samples too, not only their own. Such a leg cannot be rebuilt alone;
the chain writes those samples to `out/leg<k>/dataset.npz` after every leg, keeping only the latest leg's (about
290 MB at 1.1 M samples). `carry_dataset: [2, 3, 4, 5]` carries only into the legs named (numbered from 1, each
after the first): the others start with a fresh dataset, so a chain can carry its early legs and end with a leg that
fits only its own samples (carryfullchain_train.yaml).

With `carry_optimizer: true` every later leg also starts its Adam optimiser from the state (the moment estimates and
step count) the leg before ended with, instead of afresh, under its own learning rate schedule and weight decay. The
chain writes that state to `out/leg<k>/optimizer.pt` (about 100 KB) after every leg.

`out/chain.json` is written after every leg. `learn-hil train CHAIN --out DIR --resume` keeps the legs it records
as finished from the same resolved recipes (and the same carry_dataset and carry_optimizer), and trains the rest: a
stopped chain goes on where it ended, and a chain given more legs trains only the new ones, bit for bit as in one go.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from learn_hil.train.config import TrainConfig, TrainConfigError, load_config, with_seed


@dataclass(frozen=True)
class ChainRecipe:
    legs: list[Path]  # the leg recipe files, in order
    carry_dataset: bool | tuple[int, ...] = False  # true: every later leg starts with the previous leg's DAgger
    # dataset; a tuple: only the legs it names (numbered from 1)
    carry_optimizer: bool = False  # every later leg starts with the previous leg's Adam state

    def carries_dataset(self, leg: int) -> bool:
        """Whether leg `leg` (numbered from 1) starts with the DAgger dataset the leg before it ended with."""
        return carries_dataset(self.carry_dataset, leg)


def carries_dataset(carry: bool | tuple[int, ...] | list[int], leg: int) -> bool:
    """Under `carry_dataset: carry` (a recipe's, or the list chain.json records), whether leg `leg` (numbered from 1)
    starts with the DAgger dataset the leg before it ended with."""
    if isinstance(carry, (tuple, list)):
        return leg in carry
    return carry and leg > 1


CARRY_KEYS = ("carry_dataset", "carry_optimizer")  # a chain recipe's switches, besides `chain:`


def recipe_mapping(path: str | Path, key: str) -> dict | None:
    """The YAML mapping at `path` when it holds `key` (a chain's `chain:`, a soup's `soup:`), else None: a missing
    file, a syntax error or an ordinary recipe is left to `load_config`, which names the problem."""
    import yaml

    path = Path(path)
    if not path.is_file():
        return None
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError:
        return None
    return data if isinstance(data, dict) and key in data else None


def read_chain(path: str | Path) -> ChainRecipe | None:
    """The chain recipe at `path`, or None when `path` is an ordinary recipe. Raises TrainConfigError."""
    path = Path(path)
    data = recipe_mapping(path, "chain")
    if data is None:
        return None
    extra = sorted(set(data) - {"chain", *CARRY_KEYS})
    if extra:
        raise TrainConfigError(f"{path}: {extra[0]}: a chain recipe holds only `chain:` (a list of leg recipes), "
                               "`carry_dataset:` and `carry_optimizer:`; set the key in a leg's recipe")
    if not isinstance(data.get("carry_optimizer", False), bool):
        raise TrainConfigError(f"{path}: carry_optimizer: expected true or false, got {data['carry_optimizer']!r}")
    legs = data["chain"]
    if not isinstance(legs, list) or not legs or not all(isinstance(x, str) and x for x in legs):
        raise TrainConfigError(f"{path}: chain: expected a non-empty list of leg recipe files, got {legs!r}")
    carry = data.get("carry_dataset", False)
    if isinstance(carry, list):
        later = range(2, len(legs) + 1)
        if not carry or not all(type(k) is int and k in later for k in carry) or len(set(carry)) < len(carry):
            raise TrainConfigError(f"{path}: carry_dataset: expected true, false or a list of the legs that start "
                                   f"with the leg before's samples, each once, from 2 to {len(legs)} (the chain's "
                                   f"legs are numbered from 1), got {carry!r}")
        carry = tuple(sorted(carry))
    elif not isinstance(carry, bool):
        raise TrainConfigError(f"{path}: carry_dataset: expected true, false or a list of leg numbers, got {carry!r}")
    return ChainRecipe([path.parent / leg for leg in legs], carry_dataset=carry,
                       carry_optimizer=data.get("carry_optimizer", False))


def load_chain(path: str | Path, seed_offset: int = 0) -> list[TrainConfig]:
    """Every leg's resolved recipe, its seed plus `seed_offset` (another draw of the same chain); every leg but the
    last must write an average (`dagger.average_from`)."""
    recipe = read_chain(path)
    if recipe is None:
        raise TrainConfigError(f"{path}: not a chain recipe (expected a `chain:` list)")
    files = recipe.legs
    legs = []
    for k, file in enumerate(files):
        if not file.is_file():
            raise TrainConfigError(f"{path}: chain: leg {k + 1} {file.name} not found in {file.parent}")
        cfg = load_config(file, check_init=k == 0)  # a later leg starts from the leg before it
        if k < len(files) - 1 and cfg.dagger.average_from is None:
            raise TrainConfigError(f"{file}: dagger.average_from: leg {k + 1} of {path} must write average.pt "
                                   "for the next leg to start from (expected an iteration)")
        legs.append(with_seed(cfg, offset=seed_offset, named=f"--seed-offset {seed_offset}: leg {k + 1} {file.name}"))
    return legs


DATASET_FILE = "dataset.npz"  # with carry_dataset, out/leg<k>/dataset.npz: the samples the latest leg ended with
OPTIMIZER_FILE = "optimizer.pt"  # with carry_optimizer, out/leg<k>/optimizer.pt: the Adam state leg k ended with


def recipe_digest(cfg: TrainConfig) -> str:
    """What a finished leg is checked against on `resume`: the crc32 of its resolved recipe."""
    return f"{zlib.crc32(cfg.to_yaml().encode()):08x}"


def _kept_legs(out: Path, legs: list[TrainConfig], recipe: ChainRecipe) -> list[dict]:
    """`resume`: the records of out/chain.json's finished legs that are this chain's first legs (the same resolved
    recipes, each started with the leg before's samples exactly where this chain's carry_dataset says, the same
    carry_optimizer), each average still on disk with its recorded hash. Raises TrainConfigError."""
    from learn_hil.policy.checkpoint import read_checkpoint

    path = out / "chain.json"
    if not path.is_file():
        return []
    done = json.loads(path.read_text())
    if done.get("carry_optimizer", False) != recipe.carry_optimizer:
        raise TrainConfigError(f"--resume: {path}: carry_optimizer is {done.get('carry_optimizer', False)}, this "
                               f"chain's is {recipe.carry_optimizer}; train it into another --out")
    carry = done.get("carry_dataset", False)
    kept = []
    for record, cfg in zip(done["legs"], legs, strict=False):
        k = record["leg"]
        if carries_dataset(carry, k) != recipe.carries_dataset(k):
            did = "started" if carries_dataset(carry, k) else "did not start"
            raise TrainConfigError(f"--resume: {path}: leg {k} {did} with leg {k - 1}'s samples (carry_dataset "
                                   f"{carry}), this chain's carry_dataset {recipe.carry_dataset!r} says otherwise; "
                                   "train it into another --out")
        if "recipe_digest" not in record:
            raise TrainConfigError(f"--resume: {path}: leg {record['leg']} has no recipe_digest (written before "
                                   "--resume existed), so it cannot be checked; train this chain into another --out")
        if record["recipe_digest"] != recipe_digest(cfg):
            raise TrainConfigError(f"--resume: {path}: leg {record['leg']} was trained from another recipe than "
                                   f"{cfg.source_path}; train this chain into another --out")
        average = out / f"leg{record['leg']}" / "average.pt"
        if record.get("hash") is None or not average.is_file() or read_checkpoint(average)["hash"] != record["hash"]:
            raise TrainConfigError(f"--resume: {path}: leg {record['leg']}'s average {average} is missing or no "
                                   f"longer hashes to {record['hash']}")
        kept.append(record | {"path": str(average.resolve())})  # where it is now (DIR may have moved)
    return kept


def _carried(out: Path, leg: dict, name: str, what: str, load: Callable[[Path], tuple[object, dict]]):
    """`resume`: what the kept leg `leg` ended with, from out/leg<k>/`name` (`load` returns it and the meta it was
    saved with); `what` names it in the errors. Raises TrainConfigError."""
    path = out / f"leg{leg['leg']}" / name
    if not path.is_file():
        raise TrainConfigError(f"--resume: {path}: not found; leg {leg['leg'] + 1} carries leg {leg['leg']}'s {what}")
    value, meta = load(path)
    if meta != {"leg": leg["leg"], "hash": leg["hash"]}:
        raise TrainConfigError(f"--resume: {path}: holds the {what} of leg {meta.get('leg')} ({meta.get('hash')}), "
                               f"expected leg {leg['leg']}'s ({leg['hash']})")
    return value


def _save_optimizer(path: Path, state: dict, **meta) -> None:
    """`state` (an optimiser's state_dict) to `path` with `meta` (the leg and average it belongs to), for
    `_load_optimizer`; written whole or not at all."""
    import torch

    part = path.with_name(path.name + ".part")
    torch.save({**meta, "state": state}, part)
    part.replace(path)


def _load_optimizer(path: Path) -> tuple[dict, dict]:
    """The optimiser state `_save_optimizer` wrote to `path`, and its meta."""
    import torch

    saved = torch.load(path, map_location="cpu", weights_only=True)
    return saved.pop("state", None), saved


def train_chain(path: str | Path, out_dir: str | Path, *, device: str | None = None,
                progress: Callable[[int, str, dict], None] | None = None, evaluate: bool = True,
                workers: int = 1, max_steps: int | None = None, fit_threads: int | None = None,
                resume: bool = False, seed_offset: int = 0) -> dict:
    """Train every leg of the chain recipe at `path` into out/leg<k>/; returns (and writes to out/chain.json, after
    every leg) the chain's summary. progress(leg, event, record) wraps `train`'s progress with the leg number, and
    says `("kept", record)` of a leg `resume` keeps. `resume`: the legs out/chain.json records as finished from the
    same recipes are kept, not trained again (with carry_dataset, the next leg starts with the last kept leg's
    dataset.npz, and with carry_optimizer its optimizer.pt), so a stopped chain, or one given more legs, goes on where
    it ended, bit for bit. `seed_offset` is added to every leg's seed: another draw of the same chain (its legs then
    rebuild no committed checkpoint; resume keeps only legs trained with the same offset, by their recipe digests)."""
    from learn_hil.train.dagger import Dataset
    from learn_hil.train.trainer import train

    legs = load_chain(path, seed_offset)
    recipe = read_chain(path)
    carry, carry_opt = recipe.carry_dataset, recipe.carry_optimizer
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    records: list[dict] = _kept_legs(out, legs, recipe) if resume else []
    if not resume:
        (out / "chain.json").unlink(missing_ok=True)  # an earlier run's: its legs are trained again
    for record in records:
        if progress is not None:
            progress(record["leg"], "kept", record)
    t0 = time.perf_counter()
    kept_minutes = sum(record["minutes"] for record in records)
    previous: dict | None = records[-1] if records else None
    # with carry_dataset: the DAgger dataset the previous leg ended with
    more = previous is not None and len(records) < len(legs)
    carry_next = more and recipe.carries_dataset(len(records) + 1)
    dataset = _carried(out, previous, DATASET_FILE, "samples", Dataset.load) if carry_next else None
    # with carry_optimizer: the Adam state the previous leg ended with
    optimizer_state = (_carried(out, previous, OPTIMIZER_FILE, "optimiser state", _load_optimizer)
                       if carry_opt and more else None)

    def summary() -> dict:
        return {"chain": str(path), "carry_dataset": list(carry) if isinstance(carry, tuple) else carry,
                "carry_optimizer": carry_opt, "seed_offset": seed_offset, "legs": records,
                "minutes": kept_minutes + (time.perf_counter() - t0) / 60.0}

    for k, cfg in enumerate(legs[len(records):], start=len(records) + 1):
        named_hash = cfg.init_checkpoint_hash
        digest = recipe_digest(cfg)
        if previous is not None:
            cfg = dataclasses.replace(cfg, init_checkpoint=str(Path(previous["path"]).resolve()),
                                      init_checkpoint_hash=None)
        adam_carried = optimizer_state is not None
        t_leg = time.perf_counter()
        leg_progress = None if progress is None else (lambda event, record, k=k: progress(k, event, record))
        leg_summary = train(cfg, out / f"leg{k}", device=device, progress=leg_progress, evaluate=evaluate,
                            workers=workers, max_steps=max_steps, fit_threads=fit_threads, dataset=dataset,
                            optimizer_state=optimizer_state)
        ended_with = leg_summary.pop("dataset")
        dataset = ended_with if recipe.carries_dataset(k + 1) else None  # for the next leg (or one added later)
        optimizer_state = leg_summary.pop("optimizer_state") if carry_opt else None
        average = leg_summary.get("average")
        if previous is not None:
            start = previous["hash"]
        else:
            start = "scratch" if cfg.init_checkpoint is None else str(cfg.init_checkpoint)
        record = {"leg": k, "recipe": str(cfg.source_path), "recipe_digest": digest, "seed": cfg.seed,
                  "start": start, "recipe_start_hash": named_hash, "carried_samples": leg_summary["carried_samples"],
                  "carried_optimizer": adam_carried,
                  "hash": None if average is None else average["hash"],
                  "path": None if average is None else str(Path(average["path"]).resolve()),
                  "minutes": (time.perf_counter() - t_leg) / 60.0}
        if previous is not None and named_hash is not None:
            record["same_as_recipe"] = previous["hash"] == named_hash
        if dataset is not None and record["hash"] is not None:  # for a resumed chain (or one given more legs)
            dataset.save(out / f"leg{k}" / DATASET_FILE, leg=k, hash=record["hash"])
        if optimizer_state is not None and record["hash"] is not None:
            _save_optimizer(out / f"leg{k}" / OPTIMIZER_FILE, optimizer_state, leg=k, hash=record["hash"])
        records.append(record)
        (out / "chain.json").write_text(json.dumps(summary(), indent=1))
        if previous is not None:  # only the latest leg's samples are kept (about 290 MB at 1.1 M samples)
            (out / f"leg{previous['leg']}" / DATASET_FILE).unlink(missing_ok=True)
        previous = record
    result = summary()
    if previous is not None and previous["path"] is not None:
        shutil.copyfile(previous["path"], out / "average.pt")
        result.update(average=str(out / "average.pt"), hash=previous["hash"])
    (out / "chain.json").write_text(json.dumps(result, indent=1))
    return result
