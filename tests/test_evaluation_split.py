"""Evaluation is not tuned on its own test: the starts that choose a policy (validation) and those eval.json
reports (test) are disjoint, and the test starts vary more than joint noise around the stand."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from a1_core.tasks import GAITS, get_task

from training import select
from training.evaluate import evaluate


def _key(pose) -> tuple:
    return (round(pose.height, 9), round(pose.roll, 9), round(pose.pitch, 9), *np.round(pose.joints, 9))


@pytest.mark.parametrize("gait", GAITS)
def test_gait_validation_and_test_starts_are_disjoint_and_the_test_starts_include_key_poses(gait):
    task = get_task(gait)
    validation = {_key(task.evaluation_case(i, "validation")[1]) for i in range(200)}
    test_cases = [task.evaluation_case(i, "test") for i in range(200)]
    assert not validation & {_key(pose) for _, pose in test_cases}
    assert len({_key(pose) for _, pose in test_cases}) == 200  # each test start its own
    for i, key_pose in enumerate(task.key_poses):  # each key pose is a base of the test starts, perturbed
        name, pose = test_cases[1 + i]
        assert name.endswith(f"key_pose_{i}") and 0 < np.abs(pose.joints - key_pose.joints).max() <= 0.05
        assert (pose.height, pose.roll, pose.pitch) == (key_pose.height, key_pose.roll, key_pose.pitch)


def test_recovery_reports_on_its_three_poses_and_chooses_on_other_starts():
    task = get_task("recovery")
    test_cases = [task.evaluation_case(i, "test") for i in range(3)]
    assert [name for name, _ in test_cases] == ["back", "left_side", "right_side"]
    validation = [task.evaluation_case(i, "validation") for i in range(30)]
    assert [name for name, _ in validation[:3]] == [
        "validation_0_back",
        "validation_1_left_side",
        "validation_2_right_side",
    ]
    assert not {_key(pose) for _, pose in validation} & {_key(pose) for _, pose in test_cases}
    assert len({_key(pose) for _, pose in validation}) == 30
    for (name, pose), (_, lying) in zip(validation, test_cases * 10, strict=True):  # the same way of lying, moved
        assert 0 < abs(pose.roll - lying.roll) <= 0.25 and 0 < abs(pose.pitch - lying.pitch) <= 0.25, name
        assert 0 < np.abs(pose.joints - lying.joints).max() <= 0.1 and pose.height == pytest.approx(lying.height + 0.1)
    with pytest.raises(ValueError, match="split 'train'"):
        task.evaluation_case(0, "train")


def test_eval_json_records_its_split_and_how_many_distinct_starts_it_holds():
    result = evaluate(Path(__file__).resolve().parents[1] / "policies/stand_full", episodes=3, duration=0.2)
    assert (result["split"], result["episodes"], result["distinct_starts"]) == ("test", 3, 3)
    names = [c["case"] for c in result["cases"]]
    assert names == ["test_0_stand", "test_1_key_pose_0", "test_2_key_pose_1"]
    json.dumps(result)  # written as eval.json


def test_snapshot_selection_evaluates_on_the_validation_starts(tmp_path, monkeypatch):
    run = tmp_path / "run"
    for name in ("policy", "best"):
        (run / name).mkdir(parents=True)
        (run / name / "policy.json").write_text(json.dumps({"produced_by": {"env_steps": 1}}))
    splits = []

    def fake_evaluate(folder, episodes, duration=10.0, split="test"):
        splits.append((split, duration))
        return {"successes": 0, "episodes": episodes, "mean_metrics": {"overall": 0.5}}

    monkeypatch.setattr(select, "evaluate", fake_evaluate)
    select.select(run, episodes=2, duration=3.0)
    assert splits == [("validation", 3.0), ("validation", 3.0)]


def test_ship_policy_chooses_on_the_validation_starts_and_reports_on_the_test_starts(tmp_path, monkeypatch):
    import shutil

    from scripts import ship_policy

    source = Path(__file__).resolve().parents[1] / "policies/scratch/trot_full_sigma05"
    run = tmp_path / "run"
    for name in ("best", "policy"):
        shutil.copytree(source, run / name)
    shutil.copy(source / "training_state.pt", run / "state_light.pt")
    calls = []

    def fake_evaluate(folder, episodes=10, duration=10.0, drops=0, split="test"):
        calls.append((Path(folder).name, split))
        overall = 0.9 if Path(folder).name == "policy" else 0.5  # the latest is the better on validation
        return {
            "successes": 0,
            "episodes": 1,
            "split": split,
            "distinct_starts": 1,
            "mean_metrics": {"overall": overall},
        }

    monkeypatch.setattr(ship_policy, "evaluate", fake_evaluate)
    monkeypatch.setattr(ship_policy, "ROOT", tmp_path)
    ship_policy.main(str(run), "shipped")
    assert calls == [("best", "validation"), ("policy", "validation"), ("shipped", "test")]
    shipped = tmp_path / "policies/shipped"
    assert "The `policy/` policy of that run" in (shipped / "README.md").read_text()
    assert json.loads((shipped / "eval.json").read_text())["split"] == "test"


def test_a_recovery_evaluation_has_no_falls_a_gait_evaluation_does():
    """A recovery episode starts fallen, so "fell" would mean nothing there; a gait's episode records it."""
    root = Path(__file__).resolve().parents[1]
    recovery = evaluate(root / "policies/scratch/recovery_full", duration=0.2)
    trot = evaluate(root / "policies/stand_full", episodes=1, duration=0.2)
    assert recovery["cases"] and not any("fell" in case for case in recovery["cases"])
    assert all("fell" in case for case in trot["cases"])
