"""The paper's training loop: epochs of whole-episode collection, as many updates, then test episodes.

Epoch e: worker 0 collects at least `epoch_steps` environment steps of whole episodes with the
stochastic actor of the end of epoch e-1 while worker 1 runs the deterministic test episodes of the
same weights (the best mean test return is exported to `best/`); then, once the replay buffer holds
`start_steps` transitions, the learner makes `updates_per_step` gradient steps per collected step (one but for DroQ), on
`learner_threads` threads (the workers wait meanwhile, so both cores serve the learner). Every request
is seeded by (run seed, epoch) and checkpoints fall on epoch boundaries, so a run that is stopped and
resumed repeats the uninterrupted one exactly.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import torch

from training.run_log import EPOCH_LOSSES

if TYPE_CHECKING:
    from multiprocessing.connection import Connection

    from training.train import Trainer


def epoch_seed(run_seed: int, epoch: int) -> int:
    """The seed of epoch `epoch`'s collection and tests: a function of the run's seed and the epoch only."""
    return int(np.random.SeedSequence([run_seed, epoch]).generate_state(1)[0])


def run_epochs(
    trainer: Trainer,
    pipes: list[Connection],
    write_row: Callable[[dict[str, object]], None],
    write_terms: Callable[[dict[str, object]], None],
    stop_requested: list[int],
    progress: Callable[[int, dict[str, str]], None],
) -> None:
    """Epochs until the run's total steps or a stop request (which lets the current epoch finish). Each epoch
    writes its log row, and each reward term's mean over its collected steps (the terms' learning curves)."""
    cfg = trainer.cfg
    torch.set_num_threads(cfg.learner_threads)
    next_checkpoint = (trainer.env_steps // cfg.checkpoint_every + 1) * cfg.checkpoint_every
    collector, tester = pipes[0], pipes[-1] if cfg.test_episodes else None
    while trainer.env_steps < cfg.total_steps and not stop_requested:
        started = time.perf_counter()
        seed = epoch_seed(cfg.seed, trainer.epochs)
        weights = {k: v.detach().numpy().copy() for k, v in trainer.sac.actor.state_dict().items()}
        # how far training had come when these weights were made: the numbers a best/ export of them states
        made_at = (trainer.env_steps, trainer.sac.updates, trainer.wall_s)
        collector.send({"kind": "episodes", "weights": weights, "steps": cfg.epoch_steps, "seed": seed})
        if tester is not None:
            tester.send({"kind": "test", "weights": weights, "episodes": cfg.test_episodes, "seed": seed})
        overlapped: dict[str, float] = {}
        if cfg.epoch_overlap and trainer.owed_updates:  # the last epoch's updates, while this one is collected
            overlapped = mean_update_losses(trainer, trainer.owed_updates)
            trainer.owed_updates = 0
        data, episodes, term_means = collector.recv()
        data["reward"] = data["reward"] * np.float32(cfg.reward_scale)
        trainer.buffer.add_many(**data)
        collected = len(data["reward"])
        trainer.recent.extend(episodes)
        trainer.episodes += len(episodes)
        trainer.env_steps += collected
        test = tester.recv() if tester is not None else []
        test_return = float(np.mean([r for r, _, _ in test])) if test else float("nan")
        if test and test_return > trainer.best_return:
            trainer.best_return = test_return
            tested = {k: torch.from_numpy(v) for k, v in weights.items()}  # (overlap: the actor has moved since)
            trainer.export_policy(
                trainer.run_dir / "best", actor_state=tested, made_at=made_at, test_epoch=trainer.epochs + 1
            )
        collect_s = time.perf_counter() - started
        losses: dict[str, float] = overlapped
        if trainer.buffer.size >= max(cfg.start_steps, cfg.sac.batch_size):
            count = round(cfg.updates_per_step * collected)  # the update-to-data ratio (1 but for DroQ)
            if cfg.epoch_overlap:
                trainer.owed_updates = count  # made while the next epoch is collected
            else:
                losses = mean_update_losses(trainer, count)
        trainer.epochs += 1
        elapsed = time.perf_counter() - started
        trainer.wall_s += elapsed
        mean_return, mean_length, mean_speed = trainer.recent_means()
        row: dict[str, object] = {
            "env_steps": trainer.env_steps,
            "updates": trainer.sac.updates,
            "episodes": trainer.episodes,
            "epoch": trainer.epochs,
            "return_mean": f"{mean_return:.4f}",
            "length_mean": f"{mean_length:.1f}",
            "env_steps_per_s": f"{collected / elapsed:.1f}",
            "collect_s": f"{collect_s:.2f}",
            "update_s": f"{elapsed - collect_s:.2f}",
            "wall_s": f"{trainer.wall_s:.1f}",
            "forward_velocity": f"{mean_speed:.4f}",
            "target_velocity": f"{trainer.target_velocity:.3f}",
            "test_return": f"{test_return:.4f}",
            "test_length": f"{np.mean([n for _, n, _ in test]) if test else float('nan'):.1f}",
            "test_velocity": f"{np.mean([v for _, _, v in test]) if test else float('nan'):.4f}",
        }
        for key in EPOCH_LOSSES:
            row[key] = f"{losses.get(key, float('nan')):.5g}"
        write_row(row)
        terms: dict[str, object] = {"env_steps": trainer.env_steps, "epoch": trainer.epochs}
        write_terms(terms | {k: f"{v:.5g}" for k, v in term_means.items()})
        progress(collected, {"ret": f"{mean_return:.1f}", "test": f"{test_return:.1f}", "v": f"{mean_speed:.2f}"})
        if trainer.env_steps >= next_checkpoint or trainer.env_steps >= cfg.total_steps or stop_requested:
            trainer.checkpoint()
            next_checkpoint = (trainer.env_steps // cfg.checkpoint_every + 1) * cfg.checkpoint_every


def mean_update_losses(trainer: Trainer, count: int) -> dict[str, float]:
    """`count` updates; the mean of each loss over the updates that reported it (CrossQ's actor loss
    comes with every `policy_delay`-th)."""
    sums: dict[str, float] = {}
    counts: dict[str, int] = {}
    for _ in range(count):
        for key, value in trainer.update().items():
            sums[key] = sums.get(key, 0.0) + float(value)
            counts[key] = counts.get(key, 0) + 1
    return {k: v / counts[k] for k, v in sums.items()}
