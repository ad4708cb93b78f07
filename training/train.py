"""The learner: SAC updates in this process, environment stepping in worker processes.

Round r: the workers collect `collect_chunk` steps with the actor weights of round r while the
learner makes the updates owed for the data of round r-1. Given a seed, every run is the same.
State (networks, optimisers, replay, counters) is checkpointed so a later session resumes.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import json
import multiprocessing as mp
import os
import signal
import subprocess
import time
from collections import deque
from pathlib import Path

import numpy as np
import torch
from a1_core.checkpoint import PolicyMetadata, save_policy
from a1_core.estimator import EstimatorConfig
from a1_core.tasks import get_task
from tqdm import tqdm

from training.agents import make_agent
from training.collect import validation_starts_digest
from training.config import RunConfig
from training.continuation import check_continuation, describe_run, load_networks, read_state, state_config
from training.epochs import mean_update_losses, run_epochs
from training.mirror import BatchMirror, SampleMirror
from training.plots import plot_learning_curve, plot_reward_terms
from training.replay import Batch, ReplayBuffer
from training.rewards import relabel_velocity
from training.run_log import (
    EPOCH_LOG_COLUMNS,
    LOG_COLUMNS,
    LOG_FILE,
    STEP_LOSSES,
    TERMS_FILE,
    TermsLog,
    log_columns,
    recent_rows,
    truncate_log,
)
from training.run_state import STATE_FILE, Counters, FullState, LightState, buffer_state, load_buffer
from training.worker import worker_main

RECENT_EPISODES = 20


def git_commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            cwd=Path(__file__).parent,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


class Trainer:
    def __init__(
        self,
        cfg: RunConfig,
        run_dir: Path,
        command: str,
        resume_from: Path | None = None,
        reset_best: bool = False,
    ) -> None:
        self.cfg, self.run_dir, self.command = cfg, run_dir, command
        self.resume_from = resume_from
        self.refill_until = 0
        self.actor_hold_until = 0  # env steps before which updates train the critics only (light continuation)
        self.layout = cfg.layout
        self.task = get_task(cfg.task)
        self.bounds = cfg.action_bounds
        sac_cfg = cfg.sac  # its discount is the task's (RunConfig resolves it)
        torch.manual_seed(cfg.seed)
        observed = cfg.env_layout.size  # the critics' inputs, which the buffers hold (the actor's are among them)
        # the mirror of the stored observations, for the actor's symmetry loss (the loss's own setting, sac.mirror_loss)
        loss_mirror = SampleMirror(cfg.env_layout, self.task, self.bounds) if sac_cfg.mirror_loss else None
        self.sac = make_agent(
            observed,
            torch.as_tensor(self.bounds.lo),
            torch.as_tensor(self.bounds.hi),
            sac_cfg,
            cfg.actor_positions,
            loss_mirror,
        )
        self.buffer = ReplayBuffer(cfg.replay_capacity, observed, seed=cfg.seed)
        use_demos = cfg.demo_fraction > 0.0 and cfg.demo_steps > 0
        self.demo_buffer = ReplayBuffer(cfg.demo_steps, observed, seed=cfg.seed + 1) if use_demos else None
        self.demo_batch_size = round(cfg.sac.batch_size * cfg.demo_fraction) if use_demos else 0
        self.mirror = (
            BatchMirror(cfg.env_layout, self.task, self.bounds, cfg.mirror_fraction) if cfg.mirror_fraction else None
        )
        self.env_steps = 0
        self.episodes = 0
        self.epochs = 0  # completed epochs of the paper's loop
        self.owed_updates = 0  # the epoch loop with overlap: updates owed for the last epoch's data
        self.checkpointed_steps = -1  # env_steps at the last checkpoint written by this process
        self.wall_s = 0.0
        self.resumes = 0
        self.recent: deque[tuple[float, int, float]] = deque(maxlen=RECENT_EPISODES)  # return, length, speed
        self.best_return = -np.inf
        self.reset_best = reset_best  # choose best/ afresh on continuing from a light state (--reset-best)
        self.validation_starts = validation_starts_digest(self.task, cfg.test_episodes)
        self.curriculum = cfg.velocity_curriculum_start > 0.0 and self.task.desired_velocity > 0.0
        self.target_velocity = cfg.velocity_curriculum_start if self.curriculum else self.task.desired_velocity
        self.episodes_at_target = 0

    def recent_means(self) -> tuple[float, float, float]:
        """Mean return, length and forward speed of the last 20 episodes (NaN before the first)."""
        if not self.recent:
            return float("nan"), float("nan"), float("nan")
        mean_return, mean_length, mean_speed = np.mean(np.array(self.recent, dtype=np.float64), axis=0)
        return float(mean_return), float(mean_length), float(mean_speed)

    # ---------------------------------------------------------------- curriculum
    def curriculum_state(self) -> torch.Tensor:
        return torch.tensor([self.target_velocity, self.episodes_at_target], dtype=torch.float64)

    def load_curriculum(self, state: dict) -> None:
        if self.curriculum and "curriculum" in state:
            self.target_velocity, episodes = state["curriculum"].tolist()
            self.episodes_at_target = int(episodes)

    def sample_batch(self, buffer: ReplayBuffer | None = None, size: int | None = None) -> Batch:
        """A replay batch, its rewards relabelled for the curriculum's current desired speed, a share of it
        mirrored (`mirror_fraction`)."""
        source = buffer or self.buffer
        batch = source.sample(size or self.cfg.sac.batch_size)
        if self.curriculum and self.target_velocity < self.task.desired_velocity:
            reward = relabel_velocity(self.task, batch.reward.numpy(), batch.velocity.numpy(), self.target_velocity)
            batch.reward = torch.from_numpy(reward.astype(np.float32))
        return batch if self.mirror is None else self.mirror.apply(batch, source.rng)

    def update(self) -> dict[str, torch.Tensor]:
        """One SAC update; with demonstrations kept apart, a fixed share of the batch comes from them."""
        actor = self.env_steps >= self.actor_hold_until  # critics only while a light continuation refills
        if self.demo_buffer is None or self.demo_buffer.size == 0:
            return self.sac.update(self.sample_batch(), actor=actor)
        policy = self.sample_batch(size=self.cfg.sac.batch_size - self.demo_batch_size)
        return self.sac.update(policy, actor=actor, demo=self.sample_batch(self.demo_buffer, self.demo_batch_size))

    def advance_curriculum(self, new_episodes: int) -> None:
        """Raise the desired speed once the last 20 episodes (all at this speed) come close to it."""
        self.episodes_at_target += new_episodes
        if not self.curriculum or self.target_velocity >= self.task.desired_velocity:
            return
        if self.episodes_at_target < RECENT_EPISODES:
            return
        if self.recent_means()[2] >= self.cfg.velocity_curriculum_ratio * self.target_velocity:
            raised = self.target_velocity + self.cfg.velocity_curriculum_increment
            self.target_velocity = min(round(raised, 6), self.task.desired_velocity)
            self.episodes_at_target = 0
            tqdm.write(f"a1-train: desired forward speed now {self.target_velocity:.2f} m/s at {self.env_steps} steps")

    # ---------------------------------------------------------------- persistence
    def light_state(self) -> LightState:
        """Networks, optimisers and counters without the replay buffer (small enough to commit)."""
        return {
            "config": json.dumps(self.cfg.to_dict()),
            "sac": self.sac.state_dict(),
            "counters": self.counters().to_tensor(),
            "wall_s": torch.tensor(self.wall_s, dtype=torch.float64),
            "best_return": torch.tensor(float(self.best_return), dtype=torch.float64),
            "validation_starts": self.validation_starts,
            "curriculum": self.curriculum_state(),
        }

    def counters(self) -> Counters:
        return Counters(
            self.env_steps, self.episodes, self.resumes, self.epochs, self.owed_updates, self.actor_hold_until
        )

    def load_light(self, path: Path) -> None:
        """Continue from a light state: same networks and counters, an empty replay refilled by the policy."""
        state = read_state(path)
        saved = state_config(state, path)
        check_continuation(saved, json.loads(state["config"]), self.cfg, path)
        load_networks(self.sac, state, path)
        self._load_counters(state["counters"])
        self.owed_updates = 0  # they were owed for data this fresh buffer does not hold
        self.resumes += 1
        self.wall_s = float(state["wall_s"])
        self._load_best(state)
        self.load_curriculum(state)
        self.cfg.start_steps = min(self.cfg.start_steps, self.env_steps)  # the policy refills the buffer
        self.refill_until = self.env_steps + self.cfg.sac.batch_size * 20
        # A buffer refilled only by the current policy is narrow: trained on it at once, the critics extrapolate and
        # the actor follows them (measured: a trot's test return fell from 1779 to 259 within 9 epochs,
        # docs/light_resume/). The actor and temperature wait while the critics learn from the refilled data.
        self.actor_hold_until = self.env_steps + self.cfg.light_resume_critic_steps

    def _load_best(self, state: dict, exact: bool = False) -> None:
        """The saved best test return, unless the starts it was measured on are not this run's (a state saved
        before they were recorded keeps it) or, continuing from a light state, --reset-best asks to choose again
        (an exact resume ignores the flag, so the command that began a continuation resumes it unchanged)."""
        self.best_return = float(state["best_return"])
        saved = state.get("validation_starts")
        moved = saved is not None and saved != self.validation_starts
        asked = self.reset_best and not exact
        if asked or moved:
            why = "--reset-best" if asked else "its validation starts differ from this version's"
            print(f"a1-train: best/ (test return {self.best_return:.1f}) is chosen afresh from here: {why}")
            self.best_return = -np.inf

    def _load_counters(self, values: torch.Tensor) -> None:
        c = Counters.from_tensor(values)
        self.env_steps, self.episodes, self.resumes, self.epochs = c.env_steps, c.episodes, c.resumes, c.epochs
        self.owed_updates, self.actor_hold_until = c.owed_updates, c.actor_hold_until

    def checkpoint(self) -> None:
        """Save everything and redraw the learning curve."""
        self.save()
        self.checkpointed_steps = self.env_steps
        plot_learning_curve(self.run_dir / LOG_FILE, self.run_dir / "learning_curve.png")
        plot_reward_terms(self.run_dir / TERMS_FILE, self.run_dir / "reward_terms.png")

    def save(self) -> None:
        light = self.light_state()
        light_tmp = self.run_dir / "state_light.pt.tmp"  # whole or not at all: a continuation reads it
        torch.save(light, light_tmp)
        os.replace(light_tmp, self.run_dir / "state_light.pt")
        state: FullState = {
            **light,
            "torch_rng": torch.get_rng_state(),
            "recent": torch.tensor(list(self.recent), dtype=torch.float64).reshape(-1, 3),
        }
        state["buffer"], state["buffer_rng"] = buffer_state(self.buffer)
        if self.demo_buffer is not None:
            state["demo_buffer"], state["demo_buffer_rng"] = buffer_state(self.demo_buffer)
        tmp = self.run_dir / (STATE_FILE + ".tmp")
        torch.save(state, tmp)
        os.replace(tmp, self.run_dir / STATE_FILE)
        self.export_policy(self.run_dir / "policy")
        self.export_policy(self.run_dir / "snapshots" / f"{self.env_steps:08d}")  # for choosing by evaluation

    def load(self) -> None:
        state = read_state(self.run_dir / STATE_FILE)
        saved = state_config(state, self.run_dir / STATE_FILE)
        if saved.layout != self.layout or saved.env_layout != self.cfg.env_layout or saved.task != self.cfg.task:
            raise SystemExit(
                f"a1-train: {self.run_dir} holds a {describe_run(saved)} run, not a {describe_run(self.cfg)} one; "
                "use another --out"
            )
        self.sac.load_state_dict(state["sac"])
        load_buffer(state, "buffer", self.buffer)
        if self.curriculum and not self.buffer.has_velocity:
            raise SystemExit(
                f"a1-train: {self.run_dir} was saved without replayed velocities, which the velocity curriculum "
                "relabels; start a new --out with --resume-from RUN/state_light.pt"
            )
        if self.demo_buffer is not None and "demo_buffer" in state:
            load_buffer(state, "demo_buffer", self.demo_buffer)
        torch.set_rng_state(state["torch_rng"])
        self._load_counters(state["counters"])
        self.resumes += 1
        self.wall_s = float(state["wall_s"])
        self.recent.extend((float(r), int(n), float(v)) for r, n, v in recent_rows(state["recent"]))
        self._load_best(state, exact=True)
        self.load_curriculum(state)

    def export_policy(
        self,
        folder: Path,
        actor_state: dict | None = None,
        made_at: tuple[int, int, float] | None = None,
        test_epoch: int | None = None,
    ) -> None:
        """The actor (or the weights `actor_state`, e.g. those a test episode ran) as a policy folder; `made_at`:
        the environment steps, updates and wall time at which those weights were made (default: now). A test
        episode runs the weights of the epoch's start, which the epoch's collection (and, overlapped, its updates)
        has since moved past; `test_epoch` is the log row (epoch) whose test return chose them."""
        env_steps, updates, wall_s = made_at or (self.env_steps, self.sac.updates, self.wall_s)
        metadata = PolicyMetadata(
            task=self.cfg.task,
            layout=self.layout,
            action_bounds=self.bounds,
            estimator=EstimatorConfig(contact_mode=self.cfg.contact_mode, gait_period=self.cfg.gait_period),
            hidden=self.cfg.sac.hidden,
            produced_by={
                "command": self.command,
                "recipe": self.cfg.recipe,
                "algorithm": self.cfg.sac.algorithm,
                "env_steps": env_steps,
                "updates": updates,
                "wall_time_s": round(wall_s, 1),
                "seed": self.cfg.seed,
                "git_commit": git_commit(),
                "run_config": self.cfg.to_dict(),
                "desired_velocity": self.target_velocity,
                "validation_starts": self.validation_starts,  # what chose a best/ export (training.collect)
                **({} if test_epoch is None else {"test_epoch": test_epoch}),
            },
        )
        actor = self.sac.actor
        if actor_state is not None:
            actor = copy.deepcopy(actor)
            actor.load_state_dict(actor_state)
        save_policy(folder, actor, metadata)

    # ---------------------------------------------------------------- demonstrations
    def seed_with_demonstrations(self) -> None:
        """Scripted-controller transitions into the replay buffer, behaviour cloning, then critic-only updates."""
        from training.demos import behaviour_clone, collect_demonstrations, demonstration_script
        from training.env import make_env

        cfg = self.cfg
        started = time.perf_counter()
        env = make_env(cfg, cfg.seed + 7)
        steps_per_cycle = int(round(cfg.gait_period * env.sim_config.control_rate_hz))
        script = demonstration_script(
            self.task, steps_per_cycle, cfg.demo_stride, cfg.demo_lift, pitch_gain=cfg.demo_pitch_gain
        )
        data, episodes = collect_demonstrations(env, script, cfg.demo_steps, cfg.demo_noise, seed=cfg.seed + 7)
        env.close()
        clean = data.pop("clean_action")
        self.buffer.add_many(**data)
        if self.demo_buffer is not None:
            self.demo_buffer.add_many(**data)
        self.env_steps += len(data["reward"])
        self.episodes += len(episodes)  # not in `recent`: those returns are the script's, not the policy's
        # the cloned exploration noise is the Gaussian whose entropy is SAC's target (tanh ignored), so
        # the temperature need not first shrink a wider one (0.09 rad-units at -12, 0.03 at -24)
        log_std = cfg.sac.target_entropy / 12 - 0.5 * np.log(2 * np.pi * np.e)
        mse = behaviour_clone(self.sac.actor, data["obs"], clean, cfg.bc_updates, log_std=log_std, seed=cfg.seed)
        critic_loss = float("nan")
        for _ in tqdm(range(cfg.critic_warmup), desc="critic warm-up", unit="update", leave=False):
            critic_loss = float(self.sac.update(self.sample_batch(), actor=False)["critic_loss"])
        cfg.start_steps = min(cfg.start_steps, self.env_steps)  # the cloned actor acts from here on
        self.wall_s += time.perf_counter() - started
        returns = [r for r, _, _ in episodes]
        speeds = [v for _, _, v in episodes]
        print(
            f"a1-train: {self.env_steps} demonstration steps ({len(episodes)} episodes, mean return "
            f"{np.mean(returns):.1f}, mean speed {np.mean(speeds):.2f} m/s); behaviour-cloning MSE {mse:.4f}; "
            f"critic loss after warm-up {critic_loss:.4f}",
            flush=True,
        )

    # ---------------------------------------------------------------- loop
    def run(self) -> None:
        cfg = self.cfg
        self.run_dir.mkdir(parents=True, exist_ok=True)
        if not (self.run_dir / STATE_FILE).exists():
            (self.run_dir / "config.json").write_text(json.dumps(cfg.to_dict(), indent=2) + "\n")
        if (self.run_dir / STATE_FILE).exists():
            self.load()
            print(f"a1-train: resumed {self.run_dir} at {self.env_steps} steps")
        elif self.resume_from is not None:
            self.load_light(self.resume_from)
            print(f"a1-train: continued from {self.resume_from} at {self.env_steps} steps (replay buffer refilled)")
        elif cfg.demo_steps > 0:
            self.seed_with_demonstrations()
        # rows an earlier attempt wrote past where this one starts are written again (a fresh start keeps none):
        # a run killed before its first checkpoint has no state.pt, and its rows would otherwise stay
        continued = (self.run_dir / STATE_FILE).exists() or self.resume_from is not None
        for name in (LOG_FILE, TERMS_FILE):
            truncate_log(self.run_dir / name, self.env_steps if continued else -1)
        epochs = cfg.epoch_steps > 0
        fresh_columns = EPOCH_LOG_COLUMNS if epochs else LOG_COLUMNS
        columns = log_columns(self.run_dir / LOG_FILE, fresh_columns)
        log_file = open(self.run_dir / LOG_FILE, "a", newline="")  # noqa: SIM115 - kept open for the run
        log = csv.DictWriter(log_file, columns, extrasaction="ignore")
        if columns is fresh_columns:
            log.writeheader()
        ctx = mp.get_context("spawn")
        pipes, procs = [], []
        # the epoch loop seeds every request itself, so its workers need no per-resume seeds
        worker_count = (2 if cfg.test_episodes else 1) if epochs else cfg.workers
        for w in range(worker_count):
            parent, child = ctx.Pipe()
            seed = cfg.seed * 1000 + w + (0 if epochs else 100_003 * self.resumes)
            proc = ctx.Process(target=worker_main, args=(child, cfg.to_dict(), seed), daemon=True)
            proc.start()
            pipes.append(parent)
            procs.append(proc)
        stop_requested = []

        def request_stop(signum, frame):  # SIGTERM or SIGINT: finish the round, save, exit
            stop_requested.append(signum)

        previous = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGTERM, signal.SIGINT)}
        owed_updates = 0.0
        losses: dict[str, float] = {}
        next_checkpoint = (self.env_steps // cfg.checkpoint_every + 1) * cfg.checkpoint_every
        bar = tqdm(
            total=cfg.total_steps,
            initial=self.env_steps,
            unit="step",
            dynamic_ncols=True,
            desc=describe_run(cfg),
        )
        try:
            if epochs:

                def write_row(row: dict[str, object]) -> None:
                    log.writerow(row)
                    log_file.flush()

                def progress(collected: int, postfix: dict[str, str]) -> None:
                    bar.update(collected)
                    bar.set_postfix(postfix)

                run_epochs(self, pipes, write_row, TermsLog(self.run_dir / TERMS_FILE).write, stop_requested, progress)
            while not epochs and self.env_steps < cfg.total_steps and not stop_requested:
                started = time.perf_counter()
                random_actions = self.env_steps < cfg.start_steps
                weights = (
                    None
                    if random_actions
                    else {k: v.detach().numpy().copy() for k, v in self.sac.actor.state_dict().items()}
                )
                for pipe in pipes:
                    request = {"kind": "steps", "weights": weights, "steps": cfg.collect_chunk}
                    pipe.send(request | {"random_actions": random_actions})
                learning = self.env_steps >= cfg.start_steps and self.env_steps >= self.refill_until
                if learning and self.buffer.size >= cfg.sac.batch_size:
                    n = int(owed_updates)
                    owed_updates -= n
                    if n:
                        losses = mean_update_losses(self, n)
                collected, new_episodes = 0, 0
                for pipe in pipes:
                    data, episodes = pipe.recv()
                    self.buffer.add_many(**data)
                    collected += len(data["reward"])
                    self.recent.extend(episodes)
                    self.episodes += len(episodes)
                    new_episodes += len(episodes)
                self.env_steps += collected
                if not random_actions:
                    self.advance_curriculum(new_episodes)
                if self.env_steps > cfg.start_steps and self.env_steps > self.refill_until:
                    owed_updates += cfg.updates_per_step * collected
                elapsed = time.perf_counter() - started
                self.wall_s += elapsed
                mean_return, mean_length, mean_speed = self.recent_means()
                row = {
                    "env_steps": self.env_steps,
                    "updates": self.sac.updates,
                    "episodes": self.episodes,
                    "return_mean": f"{mean_return:.4f}",
                    "length_mean": f"{mean_length:.1f}",
                    "env_steps_per_s": f"{collected / elapsed:.1f}",
                    "wall_s": f"{self.wall_s:.1f}",
                    "forward_velocity": f"{mean_speed:.4f}",
                    "target_velocity": f"{self.target_velocity:.3f}",
                }
                for key in STEP_LOSSES:
                    row[key] = f"{losses.get(key, float('nan')):.5g}"
                log.writerow(row)
                log_file.flush()
                bar.update(collected)
                bar.set_postfix(
                    ret=f"{mean_return:.1f}",
                    len=f"{mean_length:.0f}",
                    v=f"{mean_speed:.2f}",
                    sps=f"{collected / elapsed:.0f}",
                )
                if self.recent and mean_return > self.best_return and not random_actions:
                    self.best_return = mean_return
                    self.export_policy(self.run_dir / "best")
                if self.env_steps >= next_checkpoint or self.env_steps >= cfg.total_steps:
                    self.save()
                    plot_learning_curve(self.run_dir / LOG_FILE, self.run_dir / "learning_curve.png")
                    next_checkpoint += cfg.checkpoint_every
            if stop_requested:
                if not epochs or self.checkpointed_steps != self.env_steps:  # (a stop between two epochs)
                    self.checkpoint()
                print(f"a1-train: stopped at {self.env_steps} steps; checkpoint saved, run again to resume")
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            bar.close()
            log_file.close()
            for pipe in pipes:
                with contextlib.suppress(BrokenPipeError, OSError):
                    pipe.send(None)
            for proc in procs:
                proc.join(timeout=10)
                if proc.is_alive():
                    proc.terminate()
