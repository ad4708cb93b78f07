"""Task kinds (a1_core.tasks.TASK_KINDS): every layer that treats kinds differently keeps one table keyed by
kind, each names every kind, and a kind missing from a table is one clear error, never another kind's behaviour."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest
from a1_core.tasks import TASK_KINDS, TASKS, for_kind

ROOT = Path(__file__).resolve().parents[1]


def _tables() -> dict[str, dict]:
    from a1_saliency.metrics import METRICS_BY_KIND

    from experiments.comparison import SCRIPT_WORDS
    from scripts.refresh_seeded_evaluations import THEN
    from training.demos import SCRIPTS_BY_KIND
    from training.evaluate import STRICTER_BY_KIND, SUCCESS_BY_KIND
    from training.recipes import PAPER_SMOOTHING
    from training.rewards import REWARDS_BY_KIND

    return {
        "THEN": THEN,
        "METRICS_BY_KIND": METRICS_BY_KIND,
        "SCRIPTS_BY_KIND": SCRIPTS_BY_KIND,
        "SUCCESS_BY_KIND": SUCCESS_BY_KIND,
        "STRICTER_BY_KIND": STRICTER_BY_KIND,
        "PAPER_SMOOTHING": PAPER_SMOOTHING,
        "REWARDS_BY_KIND": REWARDS_BY_KIND,
        "SCRIPT_WORDS": SCRIPT_WORDS,
    }


def test_every_per_kind_table_names_every_task_kind():
    for name, table in _tables().items():
        assert set(table) == set(TASK_KINDS), name


def test_the_tables_checked_are_every_table_looked_up_by_kind():
    """Every `for_kind(TABLE, ...)` in the code is one of the tables above, so none escapes the check."""
    sources = [*ROOT.glob("training/*.py"), *ROOT.glob("experiments/*.py"), *ROOT.glob("scripts/*.py")]
    sources += list(ROOT.glob("ros_ws/src/*/*/*.py"))
    looked_up = {m for path in sources for m in re.findall(r"for_kind\(\s*([A-Z_]+)", path.read_text())}
    assert looked_up == set(_tables())


def test_every_task_names_a_registered_kind_and_gaits_have_a_schedule():
    assert {task.kind for task in TASKS.values()} == set(TASK_KINDS)
    with pytest.raises(ValueError, match="add it to TASK_KINDS"):
        dataclasses.replace(TASKS["trot"], name="hop", kind="hop")
    with pytest.raises(ValueError, match="a recovery task has no contact schedule and gait name"):
        dataclasses.replace(TASKS["recovery"], contact_schedule=TASKS["trot"].contact_schedule)
    with pytest.raises(ValueError, match="a gait task needs contact schedule and gait name"):
        dataclasses.replace(TASKS["trot"], contact_schedule=None)
    with pytest.raises(ValueError, match="a gait task needs contact schedule and gait name"):
        dataclasses.replace(TASKS["trot"], gait=None)


def test_a_kind_missing_from_a_table_is_one_clear_error():
    with pytest.raises(ValueError, match="task kind 'gait' \\(task 'trot'\\) has no entry in SOME_TABLE; add one"):
        for_kind({"recovery": 1}, TASKS["trot"], "SOME_TABLE")
