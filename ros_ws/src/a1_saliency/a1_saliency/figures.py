"""Figures like the paper's: saliency map, doughnut, box plots, importance over time, correlation, metrics."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any, cast

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from a1_core.states import DISPLAY_NAMES, dimension_labels  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

PRETTY = DISPLAY_NAMES  # the states' display names, from their registry (a1_core.states)
# tab10's ten colours (every figure so far), then tab20's ten lighter shades: twenty distinct state colours
_RGB = list[tuple[float, float, float]]
_TAB10, _TAB20 = (cast(_RGB, list(cast(Any, cast(ListedColormap, plt.get_cmap(n)).colors))) for n in ("tab10", "tab20"))
_PALETTE = _TAB10 + _TAB20[1::2]
if len(PRETTY) > len(_PALETTE):
    raise RuntimeError(f"{len(PRETTY)} feedback states but {len(_PALETTE)} figure colours: extend _PALETTE")
COLORS = dict(zip(PRETTY, _PALETTE, strict=False))


def pretty(name: str) -> str:
    return PRETTY.get(name, name)


def _colors(names: Iterable[str]) -> list[Any]:
    """The states' colours in `COLORS`, None for a name without one (matplotlib's stubs allow no None in a
    list of colours, hence Any)."""
    return [COLORS.get(n) for n in names]


def save(fig, out: Path, stem: str) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{stem}.png", out / f"{stem}.svg"]
    fig.savefig(paths[0], dpi=130, bbox_inches="tight")
    fig.savefig(paths[1], bbox_inches="tight")
    plt.close(fig)
    return paths


def saliency_map(s: np.ndarray, groups, dt: float, out: Path, stem: str, title: str) -> list[Path]:
    fig, ax = plt.subplots(figsize=(11, 6))
    order = np.concatenate([groups.columns[n] for n in groups.names])
    image = ax.imshow(
        s[:, order].T,
        aspect="auto",
        cmap="magma",
        interpolation="nearest",
        extent=(0, s.shape[0] * dt, len(order), 0),
        vmin=0,
        vmax=1,
    )
    row = 0
    ticks, labels = [], []
    for name in groups.names:
        n = len(groups.columns[name])
        ticks.append(row + n / 2)
        labels.append(pretty(name))
        row += n
        ax.axhline(row, color="white", lw=0.6)
    ax.set_yticks(ticks, labels)
    ax.set_xlabel("time (s)")
    ax.set_title(title)
    fig.colorbar(image, ax=ax, label="saliency S", fraction=0.03)
    return save(fig, out, stem)


def doughnut(relative: dict[str, float], out: Path, stem: str, title: str) -> list[Path]:
    fig, ax = plt.subplots(figsize=(6, 6))
    names = [n for n in relative if relative[n] > 0]
    values = [relative[n] for n in names]
    if not values:  # a policy whose output ignores its inputs
        ax.text(0.5, 0.5, "no saliency: the output\ndoes not depend on the inputs", ha="center", va="center")
        ax.set_axis_off()
        ax.set_title(title)
        return save(fig, out, stem)
    wedges, _ = ax.pie(
        values,
        colors=_colors(names),
        startangle=90,
        counterclock=False,
        wedgeprops={"width": 0.38, "edgecolor": "white"},
    )
    ax.legend(
        wedges,
        [f"{pretty(n)}  {100 * v:.1f}%" for n, v in zip(names, values, strict=True)],
        loc="center left",
        bbox_to_anchor=(1.0, 0.5),
        frameon=False,
    )
    ax.set_title(title)
    return save(fig, out, stem)


def box_states(tables: dict[str, list[float]], out: Path, stem: str, title: str) -> list[Path]:
    """One box per state over several bags or policies."""
    fig, ax = plt.subplots(figsize=(10, 4))
    names = list(tables)
    ax.boxplot([tables[n] for n in names], showfliers=True)
    ax.set_xticks(range(1, len(names) + 1), [pretty(n) for n in names], rotation=30, ha="right")
    ax.set_ylabel("relative importance")
    ax.set_title(title)
    ax.grid(axis="y", alpha=0.3)
    return save(fig, out, stem)


def box_dimensions(per_bag: list[np.ndarray], groups, out: Path, stem: str, title: str) -> list[Path]:
    """One box per input dimension: its importance share within each bag."""
    shares = np.array([d / d.sum() if d.sum() > 0 else d for d in per_bag])
    order = np.concatenate([groups.columns[n] for n in groups.names])
    labels = []
    for name in groups.names:
        dims = dimension_labels(name)
        cols = groups.columns[name]
        labels += [f"{pretty(name)}:{dims[i % len(dims)]}" for i in range(len(cols))]
    fig, ax = plt.subplots(figsize=(max(10, len(order) * 0.18), 4.5))
    ax.boxplot(shares[:, order], showfliers=False)
    ax.set_xticks(range(1, len(order) + 1), labels, rotation=90, fontsize=6)
    ax.set_ylabel("share of importance")
    ax.set_title(title)
    ax.grid(axis="y", alpha=0.3)
    return save(fig, out, stem)


def over_time(names: list[str], shares: np.ndarray, dt: float, out: Path, stem: str, title: str) -> list[Path]:
    fig, ax = plt.subplots(figsize=(11, 3.8))
    t = np.arange(len(shares)) * dt
    ax.stackplot(t, shares.T, labels=[pretty(n) for n in names], colors=_colors(names))
    ax.set_xlim(t[0], t[-1] if len(t) > 1 else 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("share of saliency")
    ax.set_title(title)
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False, fontsize=8)
    return save(fig, out, stem)


def episode_animation(
    trajectory, names: list[str], shares: np.ndarray, dt: float, out: Path, stem: str, fps: float = 5.0
) -> Path | None:
    """An animated GIF of the episode at real speed: the robot drawn from the recorded base pose and joint
    angles (forward kinematics, no renderer), beside the saliency shares over time with a cursor at the
    frame's instant. None when the bag holds no joint states for the steps."""
    import matplotlib.animation as animation
    from a1_core.kinematics import leg_points_base
    from a1_core.rotations import quat_to_matrix

    if trajectory is None or trajectory.joint_position is None:
        return None
    steps = min(len(trajectory.base_position), len(shares))
    stride = max(1, round(1.0 / (fps * dt)))
    frames = list(range(0, steps, stride))
    points = leg_points_base(trajectory.joint_position[:steps])  # [N, leg, point, xyz] in the base frame
    fig = plt.figure(figsize=(9, 3.4), dpi=80)
    robot = fig.add_subplot(1, 2, 1, projection="3d")
    timeline = fig.add_subplot(1, 2, 2)
    t = np.arange(len(shares)) * dt
    timeline.stackplot(t, shares.T, labels=[pretty(n) for n in names], colors=_colors(names))
    timeline.set_xlim(0, t[-1] if len(t) > 1 else 1)
    timeline.set_ylim(0, 1)
    timeline.set_xlabel("time (s)")
    timeline.set_ylabel("share of saliency")
    timeline.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False, fontsize=6)
    cursor = timeline.axvline(0.0, color="k", lw=1.5)
    fig.subplots_adjust(bottom=0.17, right=0.84, wspace=0.25)
    legs = [robot.plot([], [], [], "-o", lw=2, ms=2, color="tab:blue")[0] for _ in range(4)]
    trunk = robot.plot([], [], [], "-", lw=3, color="tab:gray")[0]
    robot.set_box_aspect((1, 1, 0.6))
    robot.set_xlabel("x (m)", fontsize=7)
    robot.set_ylabel("y (m)", fontsize=7)
    robot.tick_params(labelsize=6)

    def draw(i: int) -> None:
        rotation = quat_to_matrix(trajectory.base_orientation[i])
        base = trajectory.base_position[i]
        world = points[i] @ rotation.T + base  # [leg, point, xyz]
        for leg, line in enumerate(legs):
            line.set_data_3d(world[leg, :, 0], world[leg, :, 1], world[leg, :, 2])
        hips = world[[0, 1, 3, 2, 0], 0, :]  # FL, FR, RR, RL, FL: the trunk outline
        trunk.set_data_3d(hips[:, 0], hips[:, 1], hips[:, 2])
        robot.set_xlim(base[0] - 0.4, base[0] + 0.4)
        robot.set_ylim(base[1] - 0.4, base[1] + 0.4)
        robot.set_zlim(0.0, 0.5)
        robot.set_title(f"t = {i * dt:.1f} s", fontsize=8)
        cursor.set_xdata([i * dt, i * dt])

    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{stem}.gif"
    # PillowWriter takes a float fps (its frame duration is int(1000 / fps) ms); the stub says int
    animation.FuncAnimation(fig, draw, frames=frames).save(
        path,
        writer=animation.PillowWriter(fps=fps),  # type: ignore[arg-type]
    )
    plt.close(fig)
    return path


def correlation(blocks: np.ndarray, names: list[str], out: Path, stem: str, title: str) -> list[Path]:
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    image = ax.imshow(blocks, cmap="viridis", vmin=0, vmax=1)
    ax.set_xticks(range(len(names)), [pretty(n) for n in names], rotation=45, ha="right")
    ax.set_yticks(range(len(names)), [pretty(n) for n in names])
    for i in range(len(names)):
        for j in range(len(names)):
            ax.text(
                j,
                i,
                f"{blocks[i, j]:.2f}",
                ha="center",
                va="center",
                fontsize=7,
                color="white" if blocks[i, j] < 0.6 else "black",
            )
    fig.colorbar(image, ax=ax, label="mean |Pearson r|", fraction=0.046)
    ax.set_title(title)
    return save(fig, out, stem)


def metric_bars(
    results: dict[str, dict[str, float]], metric_names: list[str], out: Path, stem: str, title: str
) -> list[Path]:
    """Grouped bars: one group per metric, one bar per policy/bag."""
    fig, ax = plt.subplots(figsize=(9, 3.8))
    labels = list(results)
    width = 0.8 / max(len(labels), 1)
    x = np.arange(len(metric_names))
    for i, label in enumerate(labels):
        ax.bar(x + i * width, [results[label].get(m, np.nan) for m in metric_names], width, label=label)
    ax.set_xticks(x + width * (len(labels) - 1) / 2, metric_names)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("score")
    ax.set_title(title)
    ax.legend(frameon=False, fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    return save(fig, out, stem)
