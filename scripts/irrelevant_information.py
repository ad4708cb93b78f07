"""How much of the key states the "irrelevant" states carry: can a trot's joint angles, gravity vector and base
velocity be read off the irrelevant-state layout's inputs?

  python -m scripts.irrelevant_information --out docs/irrelevant_information

The irrelevant-state trot is the paper's control: its layout (foot position, base position, foot contact, joint
torque, joint velocity, and the phase) has none of the trot's key states. Here foot position is each foot's
offset from the base in the heading frame (a1_core/states.py): forward kinematics of the leg's joint angles,
turned by the base's roll and pitch. So it is a function of the joint position and gravity vector, and joint
velocity with the feet's contacts is what leg odometry turns into a base velocity. This page measures that
overlap on a walking trot: it rolls the from-scratch full-state trot out (whose inputs hold every state) from its
task's validation starts, fits regressions from sets of irrelevant states to each key state, and scores them on
the held-out test starts' episodes (R^2, 1 is exact, 0 is no better than the mean). A ridge regression says what
a linear read-out gets; a small network what a learned one can. Writes `summary.json`, `r2.png` and the README
table, rendered from the summary alone (`render`, which a test holds the committed README to).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from a1_core.controller import PolicyController

from scripts.generated_table import page_folder, save_figure, write_page
from training.evaluate import run_case

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs/irrelevant_information"
POLICY = "policies/scratch/trot_full_sigma05"
KEY_STATES = ("joint_position", "gravity_vector", "base_linear_velocity")  # the trot's, in the paper
IRRELEVANT = ("foot_position", "base_position", "foot_contact", "joint_torque", "joint_velocity")
# the inputs each regression reads: the irrelevant layout's states, with and without its phase, and parts of them
INPUT_SETS = {
    "irrelevant states + phase": (*IRRELEVANT, "phase"),
    "irrelevant states": IRRELEVANT,
    "foot position": ("foot_position",),
    "joint velocity + foot contact": ("joint_velocity", "foot_contact"),
    "phase": ("phase",),
}
FIT_EPISODES = 20  # validation starts
SCORE_EPISODES = 10  # test starts (the held-out ones eval.json reports)
RIDGE = 1e-3  # on standardised inputs
HIDDEN, STEPS, LR, NET_SEED = 256, 3000, 1e-3, 0  # the network read-out: width, full-batch Adam steps


def episodes(controller: PolicyController, split: str, count: int) -> list[np.ndarray]:
    return [np.asarray(run_case(controller, i, split=split)[1].observations) for i in range(count)]


def columns(controller: PolicyController, states: tuple[str, ...]) -> np.ndarray:
    spans = {e.label: (e.start, e.stop) for e in controller.layout.entries}
    return np.concatenate([np.arange(*spans[s]) for s in states])


def r2(predicted: np.ndarray, actual: np.ndarray, mean: np.ndarray) -> float:
    """Over all of a state's components together: 1 - residual / variance about the fitting data's mean."""
    return float(1.0 - np.sum((actual - predicted) ** 2) / np.sum((actual - mean) ** 2))


def ridge(x: np.ndarray, y: np.ndarray, x_new: np.ndarray) -> np.ndarray:
    mu, sd = x.mean(0), x.std(0) + 1e-9
    a = np.hstack([(x - mu) / sd, np.ones((len(x), 1))])
    w = np.linalg.solve(a.T @ a + RIDGE * len(x) * np.eye(a.shape[1]), a.T @ y)
    return np.hstack([(x_new - mu) / sd, np.ones((len(x_new), 1))]) @ w


def network(x: np.ndarray, y: np.ndarray, x_new: np.ndarray) -> np.ndarray:
    """A 2-layer ReLU network on standardised inputs and outputs, full-batch Adam."""
    torch.manual_seed(NET_SEED)
    mu, sd = x.mean(0), x.std(0) + 1e-9
    ymu, ysd = y.mean(0), y.std(0) + 1e-9
    xs = torch.as_tensor((x - mu) / sd, dtype=torch.float32)
    ys = torch.as_tensor((y - ymu) / ysd, dtype=torch.float32)
    h = HIDDEN
    layers = [torch.nn.Linear(x.shape[1], h), torch.nn.ReLU(), torch.nn.Linear(h, h), torch.nn.ReLU()]
    net = torch.nn.Sequential(*layers, torch.nn.Linear(h, y.shape[1]))
    opt = torch.optim.Adam(net.parameters(), lr=LR)
    for _ in range(STEPS):
        opt.zero_grad()
        loss = torch.mean((net(xs) - ys) ** 2)
        loss.backward()
        opt.step()
    with torch.no_grad():
        out = net(torch.as_tensor((x_new - mu) / sd, dtype=torch.float32)).numpy()
    return out * ysd + ymu


def summarize() -> dict:
    controller = PolicyController.load(ROOT / POLICY)
    print(f"rolling {POLICY} out from {FIT_EPISODES} validation and {SCORE_EPISODES} test starts", flush=True)
    fit = np.concatenate(episodes(controller, "validation", FIT_EPISODES))
    score = np.concatenate(episodes(controller, "test", SCORE_EPISODES))
    results: dict[str, dict] = {}
    for name, inputs in INPUT_SETS.items():
        x_cols = columns(controller, inputs)
        results[name] = {"inputs": list(inputs), "ridge": {}, "network": {}}
        for key in KEY_STATES:
            y_cols = columns(controller, (key,))
            x, y = fit[:, x_cols], fit[:, y_cols]
            actual, mean = score[:, y_cols], y.mean(0)
            results[name]["ridge"][key] = round(r2(ridge(x, y, score[:, x_cols]), actual, mean), 3)
            results[name]["network"][key] = round(r2(network(x, y, score[:, x_cols]), actual, mean), 3)
            print(f"  {name} -> {key}: {results[name]['ridge'][key]} / {results[name]['network'][key]}", flush=True)
    return {
        "policy": POLICY,
        "fit_samples": len(fit),
        "score_samples": len(score),
        "key_states": list(KEY_STATES),
        "ridge_penalty": RIDGE,
        "network": {"hidden": HIDDEN, "steps": STEPS, "lr": LR, "seed": NET_SEED},
        "inputs": results,
    }


def beyond_phase(summary: dict, inputs: str, key: str) -> float:
    """The part of the variance that the phase alone leaves unexplained which `inputs` explain (network fits):
    the gait's periodicity makes every state partly predictable from the phase."""
    phase, with_inputs = summary["inputs"]["phase"]["network"][key], summary["inputs"][inputs]["network"][key]
    return (with_inputs - phase) / (1.0 - phase)


def render(summary: dict) -> str:
    keys = summary["key_states"]
    rows = [
        "| inputs | " + " | ".join(f"{k}: ridge; network" for k in keys) + " |",
        "| --- | " + " | ".join("---" for _ in keys) + " |",
    ]
    for name, r in summary["inputs"].items():
        cells = " | ".join(f"{r['ridge'][k]:.3f}; {r['network'][k]:.3f}" for k in keys)
        rows.append(f"| {name} | {cells} |")
    return "\n".join(rows) + "\n"


def plot(summary: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names, keys = list(summary["inputs"]), summary["key_states"]
    fig, ax = plt.subplots(figsize=(8, 4))
    width = 0.8 / len(keys)
    for k, key in enumerate(keys):
        values = [max(summary["inputs"][n]["network"][key], 0.0) for n in names]
        ax.bar(np.arange(len(names)) + k * width, values, width, label=key)
    ax.set_xticks(np.arange(len(names)) + width * (len(keys) - 1) / 2, names, rotation=15, fontsize=8)
    ax.set_ylabel("R^2 on the test starts (network)")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    save_figure(fig, out)


def main() -> None:
    torch.set_num_threads(1)  # small fits: extra threads only take the cores a training run uses
    out = page_folder(__doc__, DOCS)
    summary = summarize()
    write_page(out, summary, render(summary), lambda path: plot(summary, path), "r2.png")


if __name__ == "__main__":
    main()
