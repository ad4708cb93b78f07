"""The paper's saliency, importance and related quantities, from G = integrated gradients.

Definitions (T time steps, D input dimensions, one observation layout):
- eps = mean of G over the feedback dimensions (the phase vector's excluded) and t (the noise floor);
- S_d = G - eps where G > eps, else 0; S = S_d / max(S_d) over the feedback dimensions (the saliency map; the
  phase columns are scaled alike and may exceed 1);
- I_i = sum_t S(x_i,t) (per-dimension importance); I_o = mean of I_i over state o's dimensions;
- r_o = I_o / sum_o I_o (relative importance); the maximum variant uses I_o = max over t and dims;
- per-step shares r_o(t) = mean_o S(t) / sum_o mean_o S(t) (relative importance over time);
- M_sensor = sigma_sensor / (s_max - s_min) per state; M = S o M_sensor (saliency with sensing accuracy);
- |Pearson| correlation between all dimensions, averaged over blocks between states;
- key states: the fewest top-ranked states whose combined r_o reaches a threshold (default 0.8).
The phase vector is excluded from the ranking by default, and from the floor and the scale, so that a large
phase attribution cannot hide the feedback states; `include_phase` reports its share (feed-forward versus
feedback). The paper does not say which dimensions set the floor: the phase share is reported both with the
floor over the feedback dimensions and with the floor over all dimensions (`saliency_map(g)` without columns).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from a1_core.layouts import LayoutEntry
from a1_core.states import PHASE, SENSOR_SIGMA

PATH_POINTS = 25  # integrated gradients' path points p: every caller's default
KEY_SHARE = 0.8  # the combined importance share r_o that makes the key states: every caller's default
# how G is computed: the exact ReLU-MLP shortcut where it applies, autograd always, or the shortcut or refuse
IG_METHODS = ("auto", "generic", "relu_mlp")
DTYPE_NAMES = ("float64", "float32")  # the precision integrated gradients run in (torch dtypes by name)
DEFAULT_DTYPE = "float64"


def saliency_map(g: np.ndarray, columns: np.ndarray | None = None) -> np.ndarray:
    """S from G: subtract the mean, keep what is above it, scale to a maximum of 1; the mean and the maximum
    taken over `columns` (default: every dimension)."""
    basis = g if columns is None else g[:, columns]
    eps = basis.mean()
    s_d = np.where(g > eps, g - eps, 0.0)
    peak = (s_d if columns is None else s_d[:, columns]).max()
    return s_d / peak if peak > 0 else s_d


@dataclass
class Groups:
    """Which columns of the observation belong to which state (history samples grouped per state)."""

    names: list[str]
    columns: dict[str, np.ndarray]
    history: dict[int, np.ndarray] = field(default_factory=dict)  # history index -> columns

    @classmethod
    def from_entries(cls, entries: list[LayoutEntry]) -> Groups:
        names: list[str] = []
        columns: dict[str, list[int]] = {}
        history: dict[int, list[int]] = {}
        for e in entries:
            if e.name not in columns:
                names.append(e.name)
                columns[e.name] = []
            columns[e.name].extend(range(e.start, e.stop))
            history.setdefault(e.history_index, []).extend(range(e.start, e.stop))
        return cls(names, {k: np.array(v) for k, v in columns.items()}, {k: np.array(v) for k, v in history.items()})

    def ranked_names(self, include_phase: bool) -> list[str]:
        return [n for n in self.names if include_phase or n != PHASE]

    def feedback_columns(self) -> np.ndarray:
        """Every column but the phase vector's, in order."""
        return np.sort(np.concatenate([self.columns[n] for n in self.ranked_names(include_phase=False)]))


def importance(s: np.ndarray, groups: Groups, include_phase: bool = False, variant: str = "sum") -> dict[str, float]:
    """Relative importance r_o per state (sums to 1 over the states ranked)."""
    names = groups.ranked_names(include_phase)
    if variant == "sum":
        per_dim = s.sum(0)
        raw = {n: float(per_dim[groups.columns[n]].mean()) for n in names}
    elif variant == "max":
        raw = {n: float(s[:, groups.columns[n]].max()) for n in names}
    else:
        raise ValueError(f"importance variant '{variant}' must be 'sum' or 'max'")
    total = sum(raw.values())
    return {n: (v / total if total > 0 else 0.0) for n, v in raw.items()}


def dimension_importance(s: np.ndarray) -> np.ndarray:
    """I_i = sum over time of S, per input dimension."""
    return s.sum(0)


def importance_over_time(s: np.ndarray, groups: Groups, include_phase: bool = False) -> tuple[list[str], np.ndarray]:
    """Per-step shares [T, states] of the states' mean saliency (rows with no saliency are 0)."""
    names = groups.ranked_names(include_phase)
    per_state = np.stack([s[:, groups.columns[n]].mean(1) for n in names], axis=1)
    total = per_state.sum(1, keepdims=True)
    shares = np.divide(per_state, total, out=np.zeros_like(per_state), where=total > 0)
    return names, shares


def history_shares(s: np.ndarray, groups: Groups) -> dict[int, float]:
    """Share of saliency carried by the current sample (0) and each past sample (1, 2, ...)."""
    raw = {h: float(s[:, cols].sum(0).mean()) for h, cols in groups.history.items()}
    total = sum(raw.values())
    return {h: (v / total if total > 0 else 0.0) for h, v in raw.items()}


def key_states(relative: dict[str, float], threshold: float = KEY_SHARE) -> list[str]:
    ranked = sorted(relative, key=relative.__getitem__, reverse=True)
    out, total = [], 0.0
    for name in ranked:
        out.append(name)
        total += relative[name]
        if total >= threshold - 1e-12:
            break
    return out


def sensing_accuracy(observations: np.ndarray, groups: Groups, sigma: dict[str, float] | None = None) -> np.ndarray:
    """M_sensor per dimension: sigma_sensor / (s_max - s_min) of its state (0 where sigma is unknown)."""
    sigma = SENSOR_SIGMA if sigma is None else sigma
    out = np.zeros(observations.shape[1])
    for name, cols in groups.columns.items():
        values = observations[:, cols]
        span = float(values.max() - values.min())
        out[cols] = sigma.get(name, 0.0) / span if span > 0 else 0.0
    return out


def correlation(observations: np.ndarray, groups: Groups) -> tuple[np.ndarray, np.ndarray]:
    """|Pearson| between all dimensions [D, D] (constant dimensions give 0) and its state-block means."""
    x = observations - observations.mean(0)
    std = x.std(0)
    safe = np.where(std > 0, std, 1.0)
    z = x / safe
    corr = np.abs(z.T @ z / len(observations))
    corr[std == 0, :] = 0.0
    corr[:, std == 0] = 0.0
    names = groups.names
    blocks = np.zeros((len(names), len(names)))
    for a, na in enumerate(names):
        for b, nb in enumerate(names):
            blocks[a, b] = corr[np.ix_(groups.columns[na], groups.columns[nb])].mean()
    return corr, blocks


def phase_share_by_contact(s: np.ndarray, observations: np.ndarray, groups: Groups, gait: str) -> dict[str, float]:
    """Share of the phase vector in the per-step saliency while each leg's reference is swing vs stance.

    The gait phase phi of each step is read back from the observation's own phase vector
    (sin 2 pi phi, cos 2 pi phi), so it is exact whatever the episode's start; shares are averaged
    over the four legs and over the steps with any saliency.
    """
    from a1_core.tasks import reference_contact

    if PHASE not in groups.columns:
        raise ValueError("the layout has no phase vector")
    names, shares = importance_over_time(s, groups, include_phase=True)
    phase_share = shares[:, names.index(PHASE)]
    sin, cos = observations[:, groups.columns[PHASE][0]], observations[:, groups.columns[PHASE][1]]
    phi = (np.arctan2(sin, cos) / (2 * np.pi)) % 1.0
    stance = np.array([reference_contact(gait, p) for p in phi])  # [T, 4]
    active = s.sum(1) > 0
    out = {}
    for label, mask in (("stance", stance), ("swing", ~stance)):
        per_leg = [phase_share[mask[:, leg] & active].mean() for leg in range(4) if np.any(mask[:, leg] & active)]
        out[label] = float(np.mean(per_leg)) if per_leg else float("nan")
    return out
