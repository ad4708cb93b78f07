"""The left-right mirror of a policy's inputs and outputs: what the robot reflected through its x-z plane observes
and does.

A gait that turns one way from every start is asymmetric: the mirrored robot, doing the mirror of what the policy
does, would turn the other way. Training on mirrored samples as well as real ones (training/mirror.py) gives the
learner the robot's symmetry it otherwise has to find alone. Each feedback state says how it mirrors
(`FeedbackState.mirror`); the phase input moves by the part of a cycle that maps the gait's contact schedule onto
its mirror image (half a cycle for trot and pace, where the diagonal or lateral pairs trade places; none for the
bound, whose front and rear pairs are their own mirror images). A schedule without such a shift (the gallop's
lead leg) has no mirror, and a mapping of actions that is not symmetric cannot be mirrored either: both are
refused.
"""

from __future__ import annotations

import numpy as np

from a1_core import convention as cv
from a1_core.actions import ActionBounds
from a1_core.layouts import Layout
from a1_core.states import PHASE, STATES
from a1_core.tasks import Schedule, TaskSpec

_PROBES = (np.arange(2000) + 0.5) / 2000  # phases at which two schedules are compared (breakpoints are 0.05 apart)


def _stance(schedule: Schedule, phi: float) -> frozenset[int]:
    phi %= 1.0
    return next(frozenset(legs) for start, stop, legs in schedule if start <= phi < stop)


def phase_shift(schedule: Schedule) -> float | None:
    """The part of a cycle (in [0, 1)) by which the mirrored robot runs ahead: the mirror of the stance at phase
    phi is the schedule's stance at phi + shift, for every phi. None when no shift does that."""
    starts = [start for start, _, _ in schedule]
    for shift in sorted({round((a - b) % 1.0, 9) for a in starts for b in starts}):  # boundaries map onto boundaries
        mirrored = all(
            frozenset(cv.LEG_MIRROR[leg] for leg in _stance(schedule, phi)) == _stance(schedule, phi + shift)
            for phi in _PROBES
        )
        if mirrored:
            return float(shift)
    return None


def observation_mirror(layout: Layout, task: TaskSpec) -> np.ndarray:
    """The [size, size] matrix M that turns an observation of `layout` into the mirrored robot's: obs @ M.T.

    Every state's values are a signed permutation of its own (history samples each alike); the phase's (sin, cos)
    is rotated by the task's phase shift. A ValueError when the task's gait has no mirror image.

    A half-cycle shift lands on a phase the robot observes only when a cycle has an even number of control steps
    (the default 0.48 s at 25 Hz has 12); otherwise the mirrored samples sit between the observed phases."""
    matrix = np.zeros((layout.size, layout.size))
    for entry in layout.entries:
        start = entry.start
        if entry.name == PHASE:
            shift = task_phase_shift(task)
            c, s = np.cos(2.0 * np.pi * shift), np.sin(2.0 * np.pi * shift)
            # (sin(a + d), cos(a + d)) = (sin a cos d + cos a sin d, cos a cos d - sin a sin d)
            matrix[start : start + 2, start : start + 2] = [[c, s], [-s, c]]
            continue
        mirror = STATES[entry.name].mirror
        for i, (source, sign) in enumerate(zip(mirror.index, mirror.signs, strict=True)):
            matrix[start + i, start + source] = sign
    return matrix


def task_phase_shift(task: TaskSpec) -> float:
    """The task's phase shift under the mirror (0 without a contact schedule); a ValueError when its gait has no
    mirror image. Asked whether or not the phase is observed: the reward reads the schedule either way."""
    if task.contact_schedule is None:
        return 0.0  # a phase input that no contact schedule (and no reward term) reads: the mirror keeps it
    shift = phase_shift(task.contact_schedule)
    if shift is None:
        raise ValueError(
            f"task '{task.name}': no phase shift maps its contact schedule onto its mirror image (the lead leg "
            "changes), so its samples cannot be mirrored; drop --mirror-fraction and --mirror-loss for this task"
        )
    return shift


def check_action_mirror(bounds: ActionBounds) -> None:
    """A ValueError unless the mirrored joint targets of an action are the targets of the mirrored action: the
    map and its clip must treat left and right legs alike, and each hip roll range must be centred on zero."""
    for what, lo, hi in (("action bounds", bounds.lo, bounds.hi), ("action clip", bounds.target_lo, bounds.target_hi)):
        mirrored_lo = np.where(cv.JOINT_MIRROR_SIGN > 0, lo, -hi)[cv.JOINT_MIRROR_INDEX]
        mirrored_hi = np.where(cv.JOINT_MIRROR_SIGN > 0, hi, -lo)[cv.JOINT_MIRROR_INDEX]
        if not (np.allclose(mirrored_lo, lo, atol=1e-9) and np.allclose(mirrored_hi, hi, atol=1e-9)):
            raise ValueError(
                f"the {what} are not left-right symmetric (lower {np.round(lo, 4).tolist()}, upper "
                f"{np.round(hi, 4).tolist()}), so actions cannot be mirrored; drop --mirror-fraction and --mirror-loss"
            )
