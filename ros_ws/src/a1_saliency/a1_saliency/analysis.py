"""Saliency analysis of recorded episodes: per bag and across bags."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from a1_core.controller import PolicyController
from a1_core.states import PHASE
from tqdm import tqdm

from a1_saliency import saliency as sal
from a1_saliency.attribution import actor_saliency_g
from a1_saliency.bagdata import Episode

DTYPES = {name: getattr(torch, name) for name in sal.DTYPE_NAMES}  # integrated gradients' precision, by name


@dataclass
class BagAnalysis:
    name: str
    groups: sal.Groups
    g: np.ndarray  # [T, D]
    s: np.ndarray  # [T, D]
    relative: dict[str, float]
    relative_max: dict[str, float]
    relative_with_phase: dict[str, float]
    phase_share_all_dims_floor: float | None  # the phase share with the floor and scale over every dimension
    dimension: np.ndarray  # [D]
    over_time_names: list[str]
    over_time: np.ndarray  # [T, states]
    history: dict[int, float]
    correlation: np.ndarray
    correlation_states: np.ndarray
    sensing: np.ndarray  # [D] M_sensor
    key_states: list[str]

    def summary(self) -> dict:
        return {
            "bag": self.name,
            "steps": int(self.s.shape[0]),
            "epsilon": float(self.g[:, self.groups.feedback_columns()].mean()),  # the floor S was cut at
            "relative_importance": self.relative,
            "relative_importance_max": self.relative_max,
            "relative_importance_with_phase": self.relative_with_phase,
            "phase_share": self.relative_with_phase.get(PHASE),
            "phase_share_all_dims_floor": self.phase_share_all_dims_floor,
            "history_shares": {str(k): v for k, v in self.history.items()},
            "key_states": self.key_states,
            "key_share": float(sum(self.relative[n] for n in self.key_states)),
            "saliency_with_sensing_accuracy": {
                n: float((self.s[:, c] * self.sensing[c]).sum(0).mean()) for n, c in self.groups.columns.items()
            },
        }


def analyze_episode(
    episode: Episode,
    controller: PolicyController,
    threshold: float = sal.KEY_SHARE,
    n_steps: int = sal.PATH_POINTS,
    dtype: torch.dtype = DTYPES[sal.DEFAULT_DTYPE],
    chunk_size: int = 32,
    method: str = "auto",
) -> BagAnalysis:
    groups = sal.Groups.from_entries(episode.entries)
    inputs = torch.as_tensor(episode.observations, dtype=dtype)
    actor = controller.actor.to(dtype)
    parts = []
    for start in tqdm(
        range(0, len(inputs), chunk_size), desc=f"saliency {episode.path.name}", leave=False, unit="chunk"
    ):
        parts.append(actor_saliency_g(actor, inputs[start : start + chunk_size], n_steps, chunk_size, method))
    g = torch.cat(parts).detach().cpu().numpy().astype(np.float64)
    controller.actor.to(torch.float32)
    return analyze_g(episode_name(episode), g, groups, episode.observations, threshold)


def analyze_g(name: str, g: np.ndarray, groups: sal.Groups, observations: np.ndarray, threshold: float) -> BagAnalysis:
    """Everything derived from an episode's G: the saliency map (floor and scale over the feedback
    dimensions), the importance ranking without the phase, its share with either floor, the rest."""
    s = sal.saliency_map(g, groups.feedback_columns())
    relative = sal.importance(s, groups)
    names, over_time = sal.importance_over_time(s, groups)
    corr, blocks = sal.correlation(observations, groups)
    all_dims = sal.importance(sal.saliency_map(g), groups, include_phase=True).get(PHASE)
    return BagAnalysis(
        name=name,
        groups=groups,
        g=g,
        s=s,
        relative=relative,
        relative_max=sal.importance(s, groups, variant="max"),
        relative_with_phase=sal.importance(s, groups, include_phase=True),
        phase_share_all_dims_floor=all_dims,
        dimension=sal.dimension_importance(s),
        over_time_names=names,
        over_time=over_time,
        history=sal.history_shares(s, groups),
        correlation=corr,
        correlation_states=blocks,
        sensing=sal.sensing_accuracy(observations, groups),
        key_states=sal.key_states(relative, threshold),
    )


def aggregate(analyses: list[BagAnalysis], threshold: float = sal.KEY_SHARE) -> dict:
    """Across bags: mean, spread and key states of the relative importance."""
    names = list(analyses[0].relative)
    table = np.array([[a.relative[n] for n in names] for a in analyses])
    mean = dict(zip(names, table.mean(0).tolist(), strict=True))
    return {
        "bags": [a.name for a in analyses],
        "states": names,
        "relative_importance_mean": mean,
        "relative_importance_std": dict(zip(names, table.std(0).tolist(), strict=True)),
        "key_states": sal.key_states(mean, threshold),
        "key_share": float(sum(mean[n] for n in sal.key_states(mean, threshold))),
        "threshold": threshold,
    }


def episode_name(episode: Episode) -> str:
    """The bag's name, with the episode's number when its bag holds several."""
    return episode.path.name if episode.episodes_in_bag == 1 else f"{episode.path.name}_episode{episode.index + 1}"
