"""How each trot turns away from its start heading: a steady turn the policy cannot see, or a start transient?

  python -m scripts.heading_drift --out docs/trot_heading

Rolls every listed trot out from its task's 10 held-out test starts (the starts eval.json reports) and records
the base yaw relative to the start, once a second. A policy whose inputs carry no yaw feedback (no base angular
velocity, no world position) cannot tell that it turns, so a gait that is a little asymmetric walks a circle:
the figures say whether the heading error the trot criterion reads comes from such a steady turn, from every
start alike, or from the first second. It also measures how asymmetric each policy is where it walks: at every
step, how far its joint targets lie from the mirror image of what it does for the mirrored observation
(a1_core/mirror.py; 0 for a policy that is its own mirror image). Writes `summary.json`, `yaw.png` and the README
table, rendered from the summary alone (`render`, which a test holds the committed README to; a test also rolls one
case again).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import numpy as np
from a1_core import convention as cv
from a1_core.controller import PolicyController
from a1_core.mirror import observation_mirror
from a1_core.rotations import yaw_of
from a1_core.tasks import get_task
from a1_sim.rollout import RolloutRecord

from scripts.generated_table import page_folder, save_figure, write_page
from training.evaluate import run_case
from training.rewards import PAPER_SCALE, phi

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs/trot_heading"
POLICIES = (
    "policies/scratch/trot_full_sigma05",
    "policies/scratch/trot_key_sigma05",
    "policies/scratch/trot_key_full_critics_sigma05",
    "policies/scratch/trot_key_mirror_sigma05",
    "policies/scratch/trot_key_symmetry1_sigma05",
    "policies/scratch/trot_key_initial_sigma05",
    "policies/scratch/trot_key_initial_full_critics_sigma05",
    "policies/scratch/trot_key_initial_full_critics_sigma05_s1",
    "policies/scratch/trot_full_initial_sigma05",
    "policies/scratch/trot_irrelevant",
    "policies/crossq/trot_full_sigma05",
    "policies/seeded/trot_full",
    "policies/seeded/trot_key",
)
# inputs from which a policy can tell that it turns: the yaw rate, or its world position drifting sideways
YAW_FEEDBACK = ("base_angular_velocity", "base_position")
STEADY_FROM = 4.0  # s: the later turn rate is fitted from here to the end; the earlier one is from 1 s to here
SHOWN_AT = (1, 2, 4, 10)  # s: the yaw columns of the table
TEST_STARTS = 10


def yaw_track(controller: PolicyController, index: int) -> tuple[np.ndarray, dict, float]:
    """Yaw relative to the start (deg, unwrapped) at every control step of test start `index`, its case, and the
    policy's mirror asymmetry along the way (rad, `mirror_asymmetry`)."""
    case, record = run_case(controller, index)
    yaw = np.degrees(np.unwrap([yaw_of(t.base_orientation) for t in record.truths]))
    return yaw - yaw[0], case, mirror_asymmetry(controller, record)


def mirror_asymmetry(controller: PolicyController, record: RolloutRecord) -> float:
    """The mean over the episode's steps of the RMS over joints (rad) of the policy's joint targets minus the mirror
    of its targets for the mirrored observation: how far the policy is from its own mirror image where it walks."""
    matrix = observation_mirror(controller.layout, get_task(controller.metadata.task))
    gaps = [
        targets - cv.mirror_joints(controller.act(matrix @ obs).joint_targets)  # the rollout's own targets
        for obs, targets in zip(record.observations, record.joint_targets, strict=True)
    ]
    return float(np.mean(np.sqrt(np.mean(np.square(gaps), axis=1))))


def summarize_policy(policy: str) -> dict:
    meta = json.loads((ROOT / policy / "policy.json").read_text())
    rate_hz = meta["estimator"]["control_rate_hz"]
    controller = PolicyController.load(ROOT / policy)
    tracks, cases, asymmetries = zip(*(yaw_track(controller, i) for i in range(TEST_STARTS)), strict=True)
    seconds = range(1, int((len(tracks[0]) - 1) / rate_hz) + 1)
    steady = int(STEADY_FROM * rate_hz)
    turn_rates = [float(np.polyfit(np.arange(steady, len(t)) / rate_hz, t[steady:], 1)[0]) for t in tracks]
    # the mean rate over the first seconds, from 1 s to STEADY_FROM
    early_rates = [(t[steady] - t[int(rate_hz)]) / (STEADY_FROM - 1.0) for t in tracks]
    states = meta["layout"]["states"]
    return {
        "states": states,
        "yaw_feedback": [s for s in YAW_FEEDBACK if s in states],
        "yaw_deg_each_second": [[round(float(t[int(s * rate_hz)]), 2) for s in seconds] for t in tracks],
        "turn_rate_deg_s": [round(r, 2) for r in turn_rates],
        "turning_right": sum(r < 0 for r in turn_rates),
        "early_turn_rate_deg_s": [round(float(r), 2) for r in early_rates],
        # what the reward's yaw-rate term pays at the median of each rate: how little a steady turn costs it
        "yaw_rate_term_at_median": {
            "early": round(phi(np.radians(float(np.median(early_rates))), PAPER_SCALE["yaw_rate"]), 3),
            "steady": round(phi(np.radians(float(np.median(turn_rates))), PAPER_SCALE["yaw_rate"]), 3),
        },
        "heading_error_deg": [round(c["metrics"]["heading_error_deg"], 1) for c in cases],
        "mean_forward_velocity": [round(c["metrics"]["mean_forward_velocity"], 3) for c in cases],
        "successes": sum(c["success"] for c in cases),
        "max_yaw_drift_deg": [round(c["metrics"]["max_yaw_drift_deg"], 1) for c in cases],
        "heading_held": sum(c["heading_held"] for c in cases),
        "mirror_asymmetry_rad": [round(a, 4) for a in asymmetries],
    }


def summarize() -> dict:
    policies = {}
    for policy in POLICIES:
        print(f"rolling {policy} out from {TEST_STARTS} test starts", flush=True)
        policies[policy] = summarize_policy(policy)
    return {"steady_from_s": STEADY_FROM, "policies": policies}


def render(summary: dict) -> str:
    yaw_heads = " | ".join(f"yaw at {t} s" for t in SHOWN_AT)
    rows = [
        f"| policy | yaw feedback among its inputs | {yaw_heads} | turn rate after {summary['steady_from_s']:g} s, "
        "deg/s (min to max) | turning right | rate from 1 s to that, deg/s | yaw-rate term at the two rates "
        "(before; after) | heading error, deg | criterion | largest yaw from the start, deg | criterion and yaw "
        "within 15 deg throughout | mirror asymmetry, rad |",
        "| --- | --- | " + "--- | " * len(SHOWN_AT) + "--- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for policy, r in summary["policies"].items():
        rates = r["turn_rate_deg_s"]
        tracks = np.array(r["yaw_deg_each_second"])
        term = r["yaw_rate_term_at_median"]
        yaws = " | ".join(f"{np.median(tracks[:, t - 1]):.1f}" for t in SHOWN_AT)
        rows.append(
            f"| `{policy}` | {', '.join(r['yaw_feedback']) or 'none'} | {yaws} | {np.median(rates):.1f} "
            f"({min(rates):.1f} to {max(rates):.1f}) | {r['turning_right']}/{len(rates)} | "
            f"{np.median(r['early_turn_rate_deg_s']):.1f} | {term['early']:.2f}; {term['steady']:.2f} | "
            f"{np.median(r['heading_error_deg']):.1f} | {r['successes']}/{len(rates)} | "
            f"{np.median(r['max_yaw_drift_deg']):.1f} | {r['heading_held']}/{len(rates)} | "
            f"{np.median(r['mirror_asymmetry_rad']):.3f} |"
        )
    return "\n".join(rows) + "\n"


def plot(summary: dict, out: Path) -> None:
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for n, (policy, r) in enumerate(summary["policies"].items()):
        tracks = np.array(r["yaw_deg_each_second"])
        seconds = np.arange(0, tracks.shape[1] + 1)
        tracks = np.hstack([np.zeros((len(tracks), 1)), tracks])
        colour = f"C{n}"
        ax.plot(seconds, np.median(tracks, 0), color=colour, label=policy.removeprefix("policies/"))
        ax.fill_between(seconds, tracks.min(0), tracks.max(0), color=colour, alpha=0.15)
    ax.axhspan(-15, 15, color="grey", alpha=0.1, label="within 15 deg of the start heading")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("yaw from the start heading (deg)")
    ax.legend(fontsize=7)
    save_figure(fig, out)


def main() -> None:
    out = page_folder(__doc__, DOCS)
    summary = summarize()
    write_page(out, summary, render(summary), lambda path: plot(summary, path), "yaw.png")


if __name__ == "__main__":
    main()
