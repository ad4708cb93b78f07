"""Input layouts: which feedback states a policy sees, in what order, with phase and history.

A layout is what a checkpoint stores, so the node graph and the offline tools rebuild exactly the
observation the policy was trained on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from a1_core.states import PHASE, PHASE_DIM, STATE_DIMS, STATE_NAMES
from a1_core.tasks import TASKS

KEY_STATES: dict[str, tuple[str, ...]] = {name: task.key_states for name, task in TASKS.items()}  # from the tasks
IRRELEVANT_STATES: tuple[str, ...] = tuple(n for n in STATE_NAMES if n not in KEY_STATES["bound"])
# the state sets a layout may be named by besides a task's key set: one entry makes a new one (a name here and in
# KEY_STATES must not clash)
NAMED_STATE_SETS: dict[str, tuple[str, ...]] = {"full": STATE_NAMES, "irrelevant": IRRELEVANT_STATES}
if set(NAMED_STATE_SETS) & set(KEY_STATES):
    raise ImportError(f"layout names {sorted(set(NAMED_STATE_SETS) & set(KEY_STATES))} are also task names")


@dataclass(frozen=True)
class LayoutEntry:
    """One block of the observation vector: a state at a history offset (0 = now), or the phase."""

    name: str
    history_index: int
    start: int
    stop: int

    @property
    def label(self) -> str:
        return self.name if self.history_index == 0 else f"{self.name}[-{self.history_index}]"

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


@dataclass(frozen=True)
class Layout:
    """Ordered feedback states (canonical order), optional phase, optional history.

    History: `history_length` past samples, `history_spacing` control steps apart, after the
    current sample. The vector is [now: states..., past 1: states..., ..., phase].
    """

    states: tuple[str, ...]
    phase: bool = False
    history_length: int = 0
    history_spacing: int = 1

    def __post_init__(self) -> None:
        unknown = [n for n in self.states if n not in STATE_DIMS]
        if unknown:
            raise ValueError(f"unknown feedback states {unknown}; known: {', '.join(STATE_NAMES)}")
        if len(set(self.states)) != len(self.states):
            raise ValueError(f"feedback states listed twice in {list(self.states)}")
        if not self.states:
            raise ValueError("a layout needs at least one feedback state")
        canonical = tuple(n for n in STATE_NAMES if n in self.states)
        object.__setattr__(self, "states", canonical)
        if self.history_length < 0 or self.history_spacing < 1:
            raise ValueError("history_length must be >= 0 and history_spacing >= 1")

    @classmethod
    def named(cls, name: str, phase: bool = False, history_length: int = 0, history_spacing: int = 1) -> Layout:
        """A named state set (NAMED_STATE_SETS: `full`, `irrelevant`) or a task's key set (`trot`, `recovery`, ...)."""
        sets = {**NAMED_STATE_SETS, **KEY_STATES}
        if name not in sets:
            raise ValueError(f"unknown layout '{name}'; use {', '.join(sets)} or a list of states")
        return cls(tuple(sets[name]), phase, history_length, history_spacing)

    @property
    def entries(self) -> tuple[LayoutEntry, ...]:
        out: list[LayoutEntry] = []
        start = 0
        for h in range(self.history_length + 1):
            for name in self.states:
                out.append(LayoutEntry(name, h, start, start + STATE_DIMS[name]))
                start += STATE_DIMS[name]
        if self.phase:
            out.append(LayoutEntry(PHASE, 0, start, start + PHASE_DIM))
        return tuple(out)

    @property
    def size(self) -> int:
        return sum(STATE_DIMS[n] for n in self.states) * (self.history_length + 1) + (PHASE_DIM if self.phase else 0)

    @property
    def history_offsets(self) -> tuple[int, ...]:
        """Control steps back of each history sample: (0, s, 2s, ...)."""
        return tuple(h * self.history_spacing for h in range(self.history_length + 1))

    def slice_of(self, name: str, history_index: int = 0) -> slice:
        for entry in self.entries:
            if entry.name == name and entry.history_index == history_index:
                return entry.slice
        raise KeyError(f"layout has no '{name}' at history index {history_index}")

    def positions_in(self, wider: Layout) -> tuple[int, ...]:
        """Where each value of this layout's vector sits in `wider`'s, in this layout's order: an actor that
        sees fewer states than its critics reads its inputs out of the critics' vector (each state's values do
        not depend on the layout around them). A ValueError when `wider` lacks an entry of this one."""
        positions: list[int] = []
        for entry in self.entries:
            try:
                where = wider.slice_of(entry.name, entry.history_index)
            except KeyError:
                raise ValueError(f"layout {[e.label for e in wider.entries]} has no {entry.label}") from None
            positions.extend(range(where.start, where.stop))
        return tuple(positions)

    def to_dict(self) -> dict[str, Any]:
        return {
            "states": list(self.states),
            "phase": self.phase,
            "history_length": self.history_length,
            "history_spacing": self.history_spacing,
            "size": self.size,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Layout:
        layout = cls(
            tuple(data["states"]),
            bool(data.get("phase", False)),
            int(data.get("history_length", 0)),
            int(data.get("history_spacing", 1)),
        )
        if "size" in data and int(data["size"]) != layout.size:
            raise ValueError(f"layout size {data['size']} does not match its states (size {layout.size})")
        return layout
