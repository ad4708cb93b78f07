"""Can a policy that sees only the key states stand up? Distil the full-state recovery into a key-state network.

  python -m scripts.recovery_key_distill --out docs/recovery_key_feedback/distilled

The full-state recovery from scratch (`policies/scratch/recovery_full`) stands up; the same recipe on the key
states (joint position, gravity vector) has not, in 1.2M steps. Its saliency says the full-state policy draws
87% of its attribution from those two states anyway. This asks the question directly. DAgger (Ross, Gordon and
Bagnell, 2011) fits a key-state network to the full-state policy's actions. Each round rolls episodes out from
random drops: the teacher acts in the first round, the student after that. Every state visited is labelled with
the teacher's action, computed from the full observation of the same sensor samples. The student is then fitted
to all labels so far. The result is evaluated as every recovery is: the three test poses and 20 random drops.

If the student stands, the key states can carry the skill, and what holds the key-state run back is learning on
them: its critics see only those states too. The student is a diagnostic and is never shipped. It is cloned
from a learned policy, so it says whether the inputs suffice, not whether RL finds the skill on them.
Writes `policy/` (the student), `eval.json`, `rounds.csv` (per round: episodes, labels, fit loss, and how often
the student stood on its own starts) and `config.json`.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from dataclasses import asdict, dataclass, replace
from functools import partial
from pathlib import Path

import numpy as np
import torch
from a1_core.checkpoint import load_policy, save_policy
from a1_core.controller import PolicyController
from a1_core.estimator import FeedbackEstimator
from a1_core.network import GaussianActor
from a1_core.tasks import fallen, get_task
from a1_sim.config import SimConfig
from a1_sim.simulator import A1Simulator

from training.evaluate import evaluate

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Args:
    teacher: str = "policies/scratch/recovery_full"
    student_like: str = "policies/scratch/recovery_key"  # the student's layout, estimator and action bounds
    out: Path = ROOT / "docs/recovery_key_feedback/distilled"
    rounds: int = 8
    episodes_per_round: int = 80
    episode_s: float = 5.0
    start_seed: int = 5000  # round r draws its drops from seed start_seed + r (the evaluation's 20 from seed 1000)
    fit_epochs: int = 20
    batch: int = 256
    lr: float = 1e-3
    seed: int = 0


def rollout_labelled(
    teacher: PolicyController, student: PolicyController, pose, seconds: float, student_acts: bool
) -> tuple[np.ndarray, np.ndarray, bool]:
    """One episode from `pose`: the student's observations, the teacher's actions at them, and whether the robot
    ended standing. Both estimators read the same sensor samples, so the two observations are of one state."""
    sim = A1Simulator(SimConfig(seed=0))
    try:
        sim.reset(pose)
        sensors = sim.read_sensors()
        t_est = FeedbackEstimator(teacher.metadata.estimator, teacher.layout)
        s_est = FeedbackEstimator(student.metadata.estimator, student.layout)
        t_obs, s_obs = t_est.reset(sensors), s_est.reset(sensors)
        observations, labels = [], []
        for _ in range(int(round(seconds * teacher.metadata.estimator.control_rate_hz))):
            label = teacher.act(t_obs)
            observations.append(s_obs)
            labels.append(label.action)
            targets = student.act(s_obs).joint_targets if student_acts else label.joint_targets
            samples = sim.step_sampled(targets, t_est.config.samples_per_control)
            t_obs, s_obs = t_est.update(samples), s_est.update(samples)
        truth = sim.ground_truth()
        return np.array(observations), np.array(labels), bool(not fallen(truth) and truth.base_position[2] >= 0.22)
    finally:
        sim.close()


def fit(actor: GaussianActor, obs: np.ndarray, labels: np.ndarray, args: Args, rng: torch.Generator) -> float:
    """Fit tanh(mean) to the teacher's actions (mean squared error over the 12 joints); the last epoch's loss."""
    x, y = torch.as_tensor(obs, dtype=torch.float32), torch.as_tensor(labels, dtype=torch.float32)
    optimiser = torch.optim.Adam(actor.parameters(), lr=args.lr)
    loss_sum = 0.0
    for _ in range(args.fit_epochs):
        order = torch.randperm(len(x), generator=rng)
        loss_sum = 0.0
        for start in range(0, len(x), args.batch):
            idx = order[start : start + args.batch]
            loss = (actor.deterministic(x[idx]) - y[idx]).square().mean()
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            loss_sum += loss.item() * len(idx)
    return loss_sum / len(x)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for name, value in asdict(Args()).items():
        parser.add_argument(f"--{name.replace('_', '-')}", type=type(value), default=value)
    args = Args(**vars(parser.parse_args()))
    torch.manual_seed(args.seed)
    rng = torch.Generator().manual_seed(args.seed)
    teacher = PolicyController.load(ROOT / args.teacher)
    like_actor, like_meta = load_policy(ROOT / args.student_like)
    settings = {k: str(v) if isinstance(v, Path) else v for k, v in asdict(args).items()}
    meta = replace(like_meta, produced_by={"command": "python -m scripts.recovery_key_distill", **settings})
    actor = GaussianActor(like_actor.obs_dim, like_actor.hidden)
    task = get_task(teacher.metadata.task)
    checker = A1Simulator(SimConfig(seed=0))
    observations: list[np.ndarray] = []
    labels: list[np.ndarray] = []
    rows = []
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.time()
    for round_ in range(args.rounds):
        student = PolicyController(actor, meta)
        pose_rng = np.random.default_rng(args.start_seed + round_)
        stood = 0
        for _ in range(args.episodes_per_round):
            pose = checker.draw_clear_pose(partial(task.random_pose, pose_rng))
            obs, act, up = rollout_labelled(teacher, student, pose, args.episode_s, student_acts=round_ > 0)
            observations.append(obs)
            labels.append(act)
            stood += up
        loss = fit(actor, np.concatenate(observations), np.concatenate(labels), args, rng)
        rows.append(
            {
                "round": round_,
                "acting": "student" if round_ > 0 else "teacher",
                "episodes": args.episodes_per_round,
                "stood_at_end": stood,
                "labels": sum(len(o) for o in observations),
                "fit_loss": round(loss, 5),
                "wall_s": round(time.time() - started, 1),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    checker.close()
    save_policy(args.out / "policy", actor, meta)
    with open(args.out / "rounds.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    (args.out / "config.json").write_text(json.dumps(settings, indent=1) + "\n")
    result = evaluate(args.out / "policy", drops=20)
    (args.out / "eval.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"test poses {result['successes']}/{result['episodes']}, drops {result['random_drops']['successes']}/20")


if __name__ == "__main__":
    main()
