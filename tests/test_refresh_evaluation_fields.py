"""scripts.refresh_evaluation_fields adds what an evaluation has gained and never passes off a changed figure."""

from __future__ import annotations

import math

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
