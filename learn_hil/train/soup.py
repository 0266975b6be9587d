"""A soup recipe: several training runs whose averages are averaged once more, weight by weight (a "model soup",
Wortsman et al., 2022).

    # soup4_train.yaml
    soup:
      - headon_train.yaml
      - {recipe: headonleg2_train.yaml, from: 1}
      - {recipe: headon2_train.yaml, from: 1}

Each member is an ordinary recipe, trained into out/member<k>/ as it says, except that a member with `from: j`
starts from member j's average instead of the init_checkpoint its recipe names (whose hash is compared, as a chain
compares it: `same_as_recipe`), so a soup rebuilds from its own members, not from committed copies of them. Every
member must write an average (`dagger.average_from`) and the members must share the observation normalisation
(runs warm-started from one checkpoint do); out/average.pt is the mean of their averages' weights, in the members'
order (`averaging.average_actor`). out/soup.json, written after every member, records each member's recipe, start,
hash and minutes, and at the end the soup's hash. `--resume` keeps the members it records as finished from the same
resolved recipes and trains the rest; `--seed-offset K` adds K to every member's seed (another draw of the soup).
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from learn_hil.train.chain import recipe_digest, recipe_mapping
from learn_hil.train.config import TrainConfig, TrainConfigError, load_config, with_seed


@dataclass(frozen=True)
class Member:
    recipe: Path  # the member's recipe file
    start: int | None = None  # from this earlier member's average (numbered from 1); None: as its recipe says


def read_soup(path: str | Path) -> list[Member] | None:
    """The members of the soup recipe at `path`, or None when `path` is not one. Raises TrainConfigError."""
    path = Path(path)
    data = recipe_mapping(path, "soup")
    if data is None:
        return None
    extra = sorted(set(data) - {"soup"})
    if extra:
        raise TrainConfigError(f"{path}: {extra[0]}: a soup recipe holds only `soup:` (a list of member recipes); "
                               "set the key in a member's recipe")
    entries = data["soup"]
    if not isinstance(entries, list) or len(entries) < 2:
        raise TrainConfigError(f"{path}: soup: expected a list of at least two member recipes, got {entries!r}")
    members = []
    for k, entry in enumerate(entries, start=1):
        if isinstance(entry, str) and entry:
            members.append(Member(path.parent / entry))
            continue
        if not (isinstance(entry, dict) and isinstance(entry.get("recipe"), str) and entry["recipe"]
                and set(entry) <= {"recipe", "from"}):
            raise TrainConfigError(f"{path}: soup: member {k}: expected a recipe file or {{recipe: FILE, from: J}}, "
                                   f"got {entry!r}")
        start = entry.get("from")
        if start is not None and not (type(start) is int and 1 <= start < k):
            raise TrainConfigError(f"{path}: soup: member {k}: from: expected an earlier member's number (1 to "
                                   f"{k - 1}), got {start!r}")
        members.append(Member(path.parent / entry["recipe"], start))
    return members


def load_soup(path: str | Path, seed_offset: int = 0) -> tuple[list[Member], list[TrainConfig]]:
    """The members of the soup at `path` and their resolved recipes, each seed plus `seed_offset`."""
    members = read_soup(path)
    if members is None:
        raise TrainConfigError(f"{path}: not a soup recipe (expected a `soup:` list)")
    configs = []
    for k, member in enumerate(members, start=1):
        if not member.recipe.is_file():
            raise TrainConfigError(f"{path}: soup: member {k} {member.recipe.name} not found in {member.recipe.parent}")
        cfg = load_config(member.recipe, check_init=member.start is None)  # a `from:` member starts elsewhere
        if cfg.dagger.average_from is None:
            raise TrainConfigError(f"{member.recipe}: dagger.average_from: member {k} of {path} must write "
                                   "average.pt to go into the soup (expected an iteration)")
        configs.append(with_seed(cfg, offset=seed_offset,
                                 named=f"--seed-offset {seed_offset}: member {k} {member.recipe.name}"))
    return members, configs


def _kept(out: Path, configs: list[TrainConfig]) -> list[dict]:
    """`resume`: the records of out/soup.json's finished members that are this soup's first members (the same
    resolved recipes), each average still on disk with its recorded hash. Raises TrainConfigError."""
    from learn_hil.policy.checkpoint import read_checkpoint

    path = out / "soup.json"
    if not path.is_file():
        return []
    kept = []
    for record, cfg in zip(json.loads(path.read_text())["members"], configs, strict=False):
        if record["recipe_digest"] != recipe_digest(cfg):
            raise TrainConfigError(f"--resume: {path}: member {record['member']} was trained from another recipe "
                                   f"than {cfg.source_path}; train this soup into another --out")
        average = out / f"member{record['member']}" / "average.pt"
        if not average.is_file() or read_checkpoint(average)["hash"] != record["hash"]:
            raise TrainConfigError(f"--resume: {path}: member {record['member']}'s average {average} is missing or "
                                   f"no longer hashes to {record['hash']}")
        kept.append(record | {"path": str(average.resolve())})
    return kept


def train_soup(path: str | Path, out_dir: str | Path, *, device: str | None = None,
               progress: Callable[[int, str, dict], None] | None = None, evaluate: bool = True, workers: int = 1,
               max_steps: int | None = None, fit_threads: int | None = None, resume: bool = False,
               seed_offset: int = 0) -> dict:
    """Train every member of the soup recipe at `path` into out/member<k>/ and average their averages into
    out/average.pt; returns (and writes to out/soup.json) the soup's summary. progress(member, event, record) wraps
    `train`'s progress with the member's number, and says `("kept", record)` of a member `resume` keeps."""
    from learn_hil.policy.checkpoint import save_checkpoint
    from learn_hil.train.averaging import average_actor
    from learn_hil.train.trainer import train

    members, configs = load_soup(path, seed_offset)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    records = _kept(out, configs) if resume else []
    if not resume:
        (out / "soup.json").unlink(missing_ok=True)  # an earlier run's: its members are trained again
    for record in records:
        if progress is not None:
            progress(record["member"], "kept", record)
    t0 = time.perf_counter()
    kept_minutes = sum(record["minutes"] for record in records)

    def summary() -> dict:
        return {"soup": str(path), "seed_offset": seed_offset, "members": records,
                "minutes": kept_minutes + (time.perf_counter() - t0) / 60.0}

    for k, (member, cfg) in enumerate(zip(members[len(records):], configs[len(records):], strict=True),
                                      start=len(records) + 1):
        named_hash = cfg.init_checkpoint_hash
        digest = recipe_digest(cfg)
        start = None if member.start is None else records[member.start - 1]
        if start is not None:
            cfg = dataclasses.replace(cfg, init_checkpoint=start["path"], init_checkpoint_hash=None)
        t_member = time.perf_counter()
        member_progress = None if progress is None else (lambda event, record, k=k: progress(k, event, record))
        result = train(cfg, out / f"member{k}", device=device, progress=member_progress, evaluate=evaluate,
                       workers=workers, max_steps=max_steps, fit_threads=fit_threads)
        average = result["average"]
        record = {"member": k, "recipe": str(cfg.source_path), "recipe_digest": digest, "seed": cfg.seed,
                  "start": (start["hash"] if start is not None
                            else "scratch" if cfg.init_checkpoint is None else str(cfg.init_checkpoint)),
                  "recipe_start_hash": named_hash, "hash": average["hash"],
                  "path": str(Path(average["path"]).resolve()), "minutes": (time.perf_counter() - t_member) / 60.0}
        if start is not None and named_hash is not None:
            record["same_as_recipe"] = start["hash"] == named_hash
        records.append(record)
        (out / "soup.json").write_text(json.dumps(summary(), indent=1))
    soup = average_actor([record["path"] for record in records])
    digest = save_checkpoint(out / "average.pt", soup, {"soup": str(path), "members": [r["hash"] for r in records]})
    result = summary() | {"average": str(out / "average.pt"), "hash": digest}
    (out / "soup.json").write_text(json.dumps(result, indent=1))
    return result
