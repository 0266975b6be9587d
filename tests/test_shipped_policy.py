"""The shipped LEARN policy: present, the one compiled into the firmware header, used by default,
and trained (a fresh network cannot hover)."""

import re
from pathlib import Path

import numpy as np
import pytest

from learn_hil.policy.checkpoint import DEFAULT_RECIPE_FILE

ROOT = Path(__file__).resolve().parents[1]
HEADER = ROOT / "firmware_app" / "src" / "learn_weights.h"


def _shipped():
    from learn_hil.policy.checkpoint import default_checkpoint_path, load_checkpoint, policy_hash

    path = default_checkpoint_path()
    assert path is not None and Path(path).is_file(), "no shipped policy in learn_hil/policies/default.pt"
    actor, meta = load_checkpoint(path)
    return path, actor, meta, policy_hash(actor)


def test_shipped_checkpoint_hash_matches_the_generated_c_header():
    _, _, _, h = _shipped()
    m = re.search(r"#define\s+LEARN_POLICY_HASH\s+0x([0-9a-fA-F]{8})u", HEADER.read_text())
    assert m, f"{HEADER} has no LEARN_POLICY_HASH"
    assert m.group(1).lower() == h, f"header {m.group(1)} != checkpoint {h}: run `learn-hil policy export`"


def test_the_host_c_core_reports_the_shipped_hash_by_default():
    from learn_hil.onboard.ccore import CorePolicy

    _, _, _, h = _shipped()
    assert CorePolicy(1).policy_hash == h


def test_the_readme_and_the_evaluation_notes_name_the_shipped_hash():
    """The README's tables and default_eval.md's first section are about the checkpoint that ships."""
    _, _, _, h = _shipped()
    assert f"`learn_hil/policies/default.pt` (hash `{h}`" in (ROOT / "README.md").read_text()
    notes = (ROOT / "learn_hil" / "policies" / "default_eval.md").read_text()
    assert notes.startswith(f"## Evaluation of the shipped policy (learn_hil/policies/default.pt, hash {h})")


def test_shipped_checkpoint_records_its_training_config_and_is_small():
    path, _, meta, _ = _shipped()
    assert Path(path).stat().st_size < 200_000
    assert meta, "checkpoint carries no training metadata"
    assert DEFAULT_RECIPE_FILE.is_file()


def test_the_shipped_checkpoint_was_trained_by_its_recipe():
    """DEFAULT_RECIPE_FILE is the exact recipe of default.pt: every key the checkpoint recorded at training time
    has the recipe's resolved value (keys added to the config since then are absent from older records), with
    the same seed and the same warm start by hash."""
    from learn_hil.train.config import _merged, load_config

    _, _, meta, _ = _shipped()
    recipe = load_config(DEFAULT_RECIPE_FILE)
    recorded, resolved = dict(meta["config"]), recipe.to_dict()
    for config in (recorded, resolved):
        config.pop("init_checkpoint")  # paths; the hash below pins the file
    assert _merged(resolved, recorded) == resolved  # the recorded values laid over the recipe change nothing
    assert meta["seed"] == recipe.seed and meta["init_hash"] == recipe.init_checkpoint_hash


@pytest.mark.parametrize("config", sorted((ROOT / "learn_hil" / "policies").glob("*_train.yaml")), ids=lambda p: p.name)
def test_every_committed_training_config_loads_and_its_warm_start_is_committed(config):
    """Each recipe in learn_hil/policies/ rebuilds from committed inputs: it loads, and its init_checkpoint
    is a committed file whose hash is the pinned init_checkpoint_hash (replacing default.pt breaks the
    recipes that start from it, which this names)."""
    from learn_hil.policy.checkpoint import load_checkpoint
    from learn_hil.train.chain import load_chain, read_chain
    from learn_hil.train.config import load_config, resolve_init_checkpoint
    from learn_hil.train.soup import load_soup, read_soup

    recipe = read_chain(config)
    if recipe is not None:  # a chain recipe: its legs are committed recipes, each checked here by itself
        legs = recipe.legs
        assert all(leg.is_file() and leg.parent == config.parent for leg in legs), f"{config.name}: {legs}"
        load_chain(config)
        return
    members = read_soup(config)
    if members is not None:  # a soup recipe: likewise its members
        assert all(m.recipe.is_file() and m.recipe.parent == config.parent for m in members), f"{config.name}"
        load_soup(config)
        return
    cfg = load_config(config)
    if cfg.init_checkpoint is None:
        return
    path = Path(resolve_init_checkpoint(cfg))
    assert path.is_file() and path.parent == config.parent, f"{config.name}: {path} is not in learn_hil/policies/"
    assert cfg.init_checkpoint_hash is not None, f"{config.name}: pin init_checkpoint_hash"
    assert load_checkpoint(path)[1]["hash"] == cfg.init_checkpoint_hash, f"{config.name}: {path.name} hash changed"


@pytest.mark.parametrize("which", ["shipped", "fresh"])
def test_shipped_policy_hovers_in_hover_yaml_within_10_cm_and_a_fresh_one_does_not(which):
    from learn_hil.mission import load_mission
    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.policy.torch_controller import LearnController
    from learn_hil.sim.runner import run_closed_loop

    actor = _shipped()[1] if which == "shipped" else fresh_actor(seed=0, hidden=32)
    res = run_closed_loop(load_mission(ROOT / "missions" / "hover.yaml"), LearnController(actor=actor), seed=1,
                          with_traversability=False)
    err = np.linalg.norm(res.pos - res.goal_final[:, :, None, :], axis=-1)
    last_3s = int(round(3.0 / float(res.t_s[1] - res.t_s[0])))
    worst = float(err[..., -last_3s:].max())
    if which == "shipped":
        assert worst < 0.1, f"shipped policy hovers {worst:.3f} m from its goal"
    else:
        assert worst > 0.1, "an untrained network hovered: this test could not tell trained from untrained"


def test_shipped_policy_flies_the_bilateral_swap_head_on_through_the_gap():
    """Four drones swap along the diagonals, head-on through a 0.5 m gap: headings the paper's +x benchmarks never
    fly. Each drone faces its line of travel and sees the world in its heading frame; the policy that learned
    head-on traffic (circle-swap worlds) gets most of them through (the +x-only policy before it: 0 of 120)."""
    from learn_hil.policy.torch_controller import LearnController
    from learn_hil.sim.runner import run_closed_loop
    from learn_hil.sim.world import make_scenario

    mission = make_scenario("bilateral-swap")
    assert {round(float(np.degrees(d.start_yaw_rad))) for d in mission.fleet} == {45, -135, -45, 135}
    res = run_closed_loop([mission] * 6, LearnController(actor=_shipped()[1]), seed=2, with_traversability=False)
    success = float(res.metrics["quad_success"])  # over the 6 worlds' 24 drones
    assert success >= 0.75, f"bilateral swap quad success {success:.3f}"
