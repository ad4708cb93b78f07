"""The paper recipe's end-to-end training speed on this machine: environment steps per second and the
hours 1M environment steps take, with the learner on two threads against one (the baseline, in the same
run), with --overlap (updates beside the collection), and for the crossq and droq recipes (always overlapped;
droq at its publication's 20 critic updates per environment step), against stable-baselines3's SAC stepping the
same environment in the same run (its own loop: one update per step, collection and updates in turn).

Each configuration trains a real paper-recipe run for three 2000-step epochs (updates from the
second), so the figures include collection with the stochastic policy, the test episodes, replay
sampling and the epoch loop's idle hand-overs. Early policies fall within ~10 steps, so collection
here resets far more often than a trained gait's 250-step episodes do. DroQ's epochs are 250 steps with
one test episode (its 20 updates per step make a 2000-step epoch take over ten minutes here): twice the test
load per step of the others'. Our configurations' rates are the epochs' collection and update time from the
run's log (the epoch loop's bookkeeping left out); stable-baselines3's is the wall clock of its learn call.
"""

from __future__ import annotations

import csv
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from training.recipes import recipe_config
from training.train import Trainer

EPOCH = 2000


def _rates(steps: int, seconds: float) -> dict[str, float]:
    return {
        "env_steps_per_s_end_to_end": round(steps / seconds, 1),
        "hours_to_1M_steps": round(1e6 / (steps / seconds) / 3600, 2),
        "hours_to_2_5M_steps": round(2.5e6 / (steps / seconds) / 3600, 2),
    }


def _measure(threads: int, overlap: bool = False, recipe: str = "paper", epoch: int = EPOCH) -> dict[str, float]:
    cfg = recipe_config(recipe, task="trot", states="full", seed=0, learner_threads=threads, epoch_overlap=overlap)
    cfg = replace(cfg, epoch_steps=epoch, start_steps=epoch, total_steps=3 * epoch, checkpoint_every=10**9)
    cfg = replace(cfg, test_episodes=max(1, 4 * epoch // EPOCH))  # 4 per 2000 steps for every recipe (DroQ's: 1)
    with tempfile.TemporaryDirectory() as folder:
        Trainer(cfg, Path(folder) / "run", "bench").run()
        with open(Path(folder) / "run" / "log.csv", newline="") as f:
            rows = list(csv.DictReader(f))
    learning = rows[1:]  # the first epoch only fills the buffer
    steps = sum(int(r["env_steps"]) - int(p["env_steps"]) for p, r in zip(rows, learning, strict=False))
    collect_s = sum(float(r["collect_s"]) for r in learning)  # with --overlap this includes the updates
    update_s = sum(float(r["update_s"]) for r in learning)
    return {"env_steps_per_s_collecting": round(steps / collect_s, 1), **_rates(steps, collect_s + update_s)}


def _sb3_end_to_end(threads: int = 2) -> dict[str, float]:
    """stable-baselines3's SAC on the paper recipe's trot environment, at the recipe's batch, width, rates and
    discount: an epoch of random steps to fill its buffer, then two epochs' steps with one update each, timed.
    Its rewards are unscaled and it runs no test episodes; neither changes what a step costs much."""
    import torch
    from stable_baselines3 import SAC as SB3SAC

    from training.env import make_env

    cfg = recipe_config("paper", task="trot", states="full", seed=0)
    torch.set_num_threads(threads)
    model = SB3SAC(
        "MlpPolicy", make_env(cfg, 0), learning_starts=EPOCH, batch_size=cfg.sac.batch_size, buffer_size=10 * EPOCH,
        learning_rate=cfg.sac.lr, tau=cfg.sac.tau, gamma=cfg.sac.discount, train_freq=1, gradient_steps=1,
        policy_kwargs={"net_arch": list(cfg.sac.hidden)}, device="cpu", seed=0, verbose=0,
    )  # fmt: skip
    model.learn(EPOCH)
    start = time.perf_counter()
    model.learn(2 * EPOCH, reset_num_timesteps=False)
    return _rates(2 * EPOCH, time.perf_counter() - start)


def paper_recipe() -> dict[str, object]:
    two, one, overlapped = _measure(2), _measure(1), _measure(1, overlap=True)
    crossq = _measure(1, overlap=True, recipe="crossq")
    droq = _measure(1, overlap=True, recipe="droq", epoch=EPOCH // 8)
    sb3 = _sb3_end_to_end(threads=2)
    return {
        "learner_2_threads": two,
        "learner_1_thread": one,
        "overlap_1_thread": overlapped,
        "crossq_overlap_1_thread": crossq,
        "droq_overlap_1_thread": droq,
        "sb3_sac_2_threads": sb3,
        "end_to_end_ratio_paper_2_threads_vs_sb3": round(
            two["env_steps_per_s_end_to_end"] / sb3["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_paper_overlap_vs_sb3": round(
            overlapped["env_steps_per_s_end_to_end"] / sb3["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_droq_vs_paper_overlap": round(
            droq["env_steps_per_s_end_to_end"] / overlapped["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_crossq_vs_paper_overlap": round(
            crossq["env_steps_per_s_end_to_end"] / overlapped["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_2_vs_1_threads": round(
            two["env_steps_per_s_end_to_end"] / one["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_overlap_vs_2_threads": round(
            overlapped["env_steps_per_s_end_to_end"] / two["env_steps_per_s_end_to_end"], 2
        ),
        "goal_env_steps_per_s": 140,
        "epoch_steps": EPOCH,
        "droq_epoch_steps": EPOCH // 8,
    }
