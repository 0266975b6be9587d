"""`learn-hil policy info|export|parity|widen`: inspect a checkpoint, export it to C, check parity, widen it."""

from __future__ import annotations

from pathlib import Path

import typer

from learn_hil.cli._common import print_json, print_table

CKPT_HELP = "policy checkpoint (.pt); default: the shipped policy, or a freshly initialised one"


def policy_summary(checkpoint: Path | None, *, seed: int = 0, hidden: int = 32) -> dict:
    """What `policy info` prints, as a dict."""
    from learn_hil.policy.checkpoint import policy_hash, resolve_actor, weights_for_export
    from learn_hil.policy.model import parameter_count

    actor, meta, source = resolve_actor(checkpoint, seed=seed, hidden=hidden)
    arrays = weights_for_export(actor)
    n_params = parameter_count(actor)
    n_exported = int(sum(a.size for _, a in arrays))
    return {
        "source": source,
        "architecture": actor.architecture(),
        "parameters": n_params,
        "parameter_bytes_float32": 4 * n_params,
        "exported_floats": n_exported,
        "exported_bytes_float32": 4 * n_exported,
        "hash": policy_hash(actor),
        "arrays": [{"name": n, "shape": list(a.shape)} for n, a in arrays],
        "meta": meta,
    }


def register(app: typer.Typer, bench: typer.Typer) -> None:
    policy = typer.Typer(help="The LEARN policy: checkpoint info, export to C, Python-vs-C parity.",
                         no_args_is_help=True)
    app.add_typer(policy, name="policy")

    @bench.command("policy")
    def bench_cmd(n_worlds: int = typer.Option(50, help="worlds"), n_drones: int = typer.Option(8, help="drones per world"),
                  steps: int = typer.Option(50, help="control steps"),
                  json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Batched torch policy: asynchronous encoders (as onboard) vs full forward every step."""
        result = bench_policy(n_worlds, n_drones, steps)
        if json:
            print_json(result)
            return
        print_table(["variant", "drone-steps/s", "ratio vs full forward"],
                    [["full forward (baseline)", f"{result['sync_drone_steps_per_s']:.0f}", "1.00"],
                     ["async LearnController", f"{result['async_drone_steps_per_s']:.0f}",
                      f"{result['async_over_sync_speed']:.2f}"]])

    @policy.command("info")
    def info(checkpoint: Path | None = typer.Argument(None, help=CKPT_HELP),
             hidden: int = typer.Option(32, help="width of the fresh actor when no checkpoint exists"),
             seed: int = typer.Option(0, help="seed of the fresh actor when no checkpoint exists"),
             json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Architecture, parameter count, bytes as float32, hash and metadata of a policy."""
        summary = policy_summary(checkpoint, seed=seed, hidden=hidden)
        if json:
            print_json(summary)
            return
        arch = summary["architecture"]
        print(f"policy      {summary['source']}")
        print(f"class       {arch['class']}  hidden={arch['hidden']}  obs={arch['obs_dim']}  "
              f"actions={arch['action_dim']}  tokens={arch['tokens']}")
        print(f"parameters  {summary['parameters']}  ({summary['parameter_bytes_float32']} B as float32)")
        print(f"exported    {summary['exported_floats']} floats incl. normalisation "
              f"({summary['exported_bytes_float32']} B)")
        print(f"hash        {summary['hash']}")
        meta = {k: v for k, v in summary["meta"].items() if k != "hash"}
        if meta:
            print_table(["meta", "value"], [[k, _short(v)] for k, v in meta.items()])

    @policy.command("export")
    def export(checkpoint: Path | None = typer.Argument(None, help=CKPT_HELP),
               out: Path = typer.Option(Path("firmware_app/src/learn_weights.h"), "--out", "-o",
                                        help="header to write"),
               json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Write the generated C weights header of a policy (with its hash)."""
        from learn_hil.policy.checkpoint import resolve_actor
        from learn_hil.policy.export import export_header

        actor, _meta, source = resolve_actor(checkpoint)
        digest = export_header(actor, out)
        if json:
            print_json({"source": source, "header": str(out), "hash": digest})
        else:
            print(f"wrote {out} (policy {source}, hash {digest})")

    @policy.command("widen")
    def widen(checkpoint: Path = typer.Argument(..., help="policy checkpoint (.pt) to widen"),
              hidden: int = typer.Option(..., help="new width H', a multiple of the checkpoint's H"),
              out: Path = typer.Option(..., "--out", "-o", help="checkpoint to write"),
              seed: int = typer.Option(0, help="seed of the random split of each unit's outgoing weights"),
              json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Write a wider copy of a policy that computes the same thrusts (a warm start for training)."""
        from learn_hil.policy.checkpoint import load_checkpoint, save_checkpoint
        from learn_hil.policy.widen import widen_actor

        actor, meta = load_checkpoint(checkpoint)
        wide = widen_actor(actor, hidden, seed=seed)
        digest = save_checkpoint(out, wide, meta={"widened_from": meta["hash"], "widen_seed": seed,
                                                  "source": str(checkpoint)})
        if json:
            print_json({"source": str(checkpoint), "out": str(out), "hidden": hidden, "hash": digest})
        else:
            print(f"wrote {out} (H {actor.hidden} -> {hidden}, hash {digest}, from {meta['hash']})")

    @policy.command("parity")
    def parity(checkpoint: Path | None = typer.Argument(None, help=CKPT_HELP),
               n_random: int = typer.Option(10000, help="random observations to compare"),
               json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Compare the torch policy with the host-built C core on the same inputs."""
        from learn_hil.policy.parity import run_parity

        run_parity(checkpoint, n_random=n_random, json=json)


def bench_policy(n_worlds: int = 50, n_drones: int = 8, steps: int = 50, seed: int = 0) -> dict:
    """Time LearnController's asynchronous step against the full forward every step (baseline)."""
    import time

    import numpy as np
    import torch

    from learn_hil.onboard.observation import build_observation
    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.policy.torch_controller import LearnController

    rng = np.random.default_rng(seed)
    w, n = n_worlds, n_drones
    obs_seq = []
    for _ in range(steps):
        state = rng.normal(size=(w, n, 13))
        obs_seq.append({"estimate": state, "goal": rng.normal(size=(w, n, 13)),
                        "neighbor_obs": rng.normal(size=(w, n, 12)),
                        "tof_m": rng.uniform(0, 2, size=(w, n, 32)),
                        "tof_new": rng.random((w, n)) < 0.15, "neighbor_new": rng.random((w, n)) < 0.5})
    actor = fresh_actor(seed)
    ctrl = LearnController(actor=actor)

    def run_async(seq):
        for obs in seq:
            ctrl.act_on_observation(obs)

    def run_sync(seq):
        with torch.no_grad():
            for obs in seq:
                full = build_observation(obs["estimate"], obs["goal"], obs["neighbor_obs"], obs["tof_m"])
                raw, _ = actor(torch.from_numpy(full.reshape(-1, 62)))
                actor.thrust(raw).numpy()

    run_async(obs_seq[:3])  # warm-up both paths
    run_sync(obs_seq[:3])
    async_s = sync_s = 0.0
    half = len(obs_seq) // 2
    for part in (obs_seq[:half], obs_seq[half:]):  # interleave to share machine noise
        t0 = time.perf_counter()
        run_sync(part)
        sync_s += time.perf_counter() - t0
        t0 = time.perf_counter()
        run_async(part)
        async_s += time.perf_counter() - t0
    drone_steps = steps * w * n
    return {"drones": w * n, "steps": steps, "async_drone_steps_per_s": drone_steps / async_s,
            "sync_drone_steps_per_s": drone_steps / sync_s, "async_over_sync_speed": sync_s / async_s}


def _short(value, limit: int = 70) -> str:
    text = str(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
