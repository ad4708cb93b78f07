"""scripts.refresh_evaluation_fields adds what an evaluation has gained and never passes off a changed figure."""

from __future__ import annotations

import math

import pytest

from scripts.refresh_evaluation_fields import differences, with_new_fields

OLD = {
    "successes": 10,
    "mean_metrics": {"overall": 0.9690001, "s_v": 1.0},
    "cases": [{"success": True, "metrics": {"heading_error_deg": 5.5, "time_to_stand": math.nan}}],
}


def test_a_new_field_is_added_and_every_old_value_is_kept_as_it_was():
    new = {
        "successes": 10,
        "successes_heading_held": 0,
        "mean_metrics": {"overall": 0.9690001 + 1e-9, "s_v": 1.0},
        "cases": [
            {"success": True, "heading_held": False, "metrics": {"heading_error_deg": 5.5, "time_to_stand": math.nan}}
        ],
    }
    assert differences(OLD, new) == []  # NaN is NaN, and 1e-9 in 0.97 is another machine's last digits
    merged = with_new_fields(OLD, new)
    assert merged["successes_heading_held"] == 0 and merged["cases"][0]["heading_held"] is False
    assert merged["mean_metrics"]["overall"] == 0.9690001  # the committed figure, not the rerun's


def test_a_changed_figure_or_a_lost_field_is_a_difference():
    moved = {**OLD, "mean_metrics": {"overall": 0.90, "s_v": 1.0}}  # 7% off
    assert differences(OLD, moved) == [".mean_metrics.overall: 0.9690001 -> 0.9"]
    flipped = {**OLD, "cases": [{"success": False, "metrics": OLD["cases"][0]["metrics"]}]}
    assert differences(OLD, flipped) == [".cases[0].success: True -> False"]
    assert differences(OLD, {**OLD, "successes": 9}) == [".successes: 10 -> 9"]
    within = {**OLD, "mean_metrics": {"overall": 0.9690001 * 1.019, "s_v": 1.0}}  # 1.9%: another machine's rollout
    assert differences(OLD, within) == []
    fewer = {**OLD, "cases": []}
    assert differences(OLD, fewer) == [f".cases: {OLD['cases']} -> []"]
    lost = {k: v for k, v in OLD.items() if k != "successes"}
    assert len(differences(OLD, lost)) == 1


@pytest.mark.slow
def test_refresh_adds_the_new_fields_to_a_file_that_reproduces_and_leaves_one_that_does_not(tmp_path):
    import json
    import shutil
    from pathlib import Path

    from scripts.refresh_evaluation_fields import STAMP, refresh
    from training.evaluate import evaluate

    root = Path(__file__).resolve().parents[1]
    folder = tmp_path / "trot"
    source = root / "policies/scratch/trot_key_initial_full_critics_sigma05"
    folder.mkdir()
    for name in ("policy.json", "policy.safetensors"):
        shutil.copy2(source / name, folder / name)
    current = evaluate(folder, 1)
    old = json.loads(json.dumps(current))  # as written before session 28: without the heading fields
    del old["successes_heading_held"], old["cases"][0]["heading_held"], old["cases"][0]["metrics"]["max_yaw_drift_deg"]
    (folder / "eval.json").write_text(json.dumps(old))
    found = refresh(folder)
    assert found == {"written": True, "largest_gap": 0.0, "differences": []}
    refreshed = json.loads((folder / "eval.json").read_text())
    assert refreshed.pop(STAMP)["largest_gap"] == 0.0 and refreshed == json.loads(json.dumps(current))
    moved = {**old, "mean_metrics": {**old["mean_metrics"], "s_v": old["mean_metrics"]["s_v"] * 0.9}}
    (folder / "eval.json").write_text(json.dumps(moved))
    found = refresh(folder)
    assert not found["written"] and found["differences"][0].startswith(".mean_metrics.s_v")
    assert json.loads((folder / "eval.json").read_text()) == moved  # left as it was
    (folder / "eval.json").write_text(json.dumps({**old, "policy": str(source)}))  # names another folder
    assert refresh(folder)["differences"][0].startswith(".policy:")
