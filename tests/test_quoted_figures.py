"""Figures quoted in prose agree with the committed files they come from (a README never drifts from its data)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from a1_core.nested import flatten  # nested figures as dotted names, which pytest.approx compares

ROOT = Path(__file__).resolve().parents[1]


def test_training_readme_quotes_the_reward_comparison_as_generated():
    summary = json.loads((ROOT / "docs/reward_comparison/summary.json").read_text())["policies"]
    walking, standing = summary["policies/seeded/trot_full"], summary["policies/stand_full"]
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"walking earns {walking['paper']['reward_per_step']:.2f} per step" in text
    assert f"against {standing['paper']['reward_per_step']:.2f} standing" in text
    assert f"the seeded {walking['paper']['forward_velocity']:.2f} m/s trot" in text
    order = sorted(summary, key=lambda k: -summary[k]["paper"]["reward_per_step"])
    assert order == ["policies/seeded/trot_full", "policies/scratch/trot_full", "policies/stand_full"]


@pytest.mark.slow
def test_the_velocity_term_study_rolls_the_same_from_the_current_code():
    """The study's committed summary is what the current simulator and policy give: it had gone stale (0.207 m/s
    quoted, 0.201 rolled) after a physics change, with nothing to notice since the README test reads the summary."""
    from scripts.velocity_term_study import study

    folder = "policies/scratch/trot_full"
    committed = json.loads((ROOT / "docs/velocity_term/summary.json").read_text())
    again = study(folder, committed["episodes"])
    expected = {k: v for k, v in committed["policies"][folder].items() if k != "what"}
    assert flatten(again) == pytest.approx(flatten(expected), rel=1e-6), "rerun python -m scripts.velocity_term_study"


@pytest.mark.slow
def test_the_reward_comparison_scores_the_same_from_the_current_code():
    """The recipe's reward of the first scratch trot, scored again: its summary went stale with the velocity study."""
    from scripts.reward_comparison import score

    folder = "policies/scratch/trot_full"
    committed = json.loads((ROOT / "docs/reward_comparison/summary.json").read_text())
    again = score(folder, "paper", committed["episodes"])
    assert flatten(again) == pytest.approx(flatten(committed["policies"][folder]["paper"]), rel=1e-6), (
        "rerun python -m scripts.reward_comparison"
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "folder", ["policies/seeded/trot_full", "policies/scratch/trot_full_sigma05", "policies/scratch/recovery_full"]
)
def test_a_committed_evaluation_is_what_the_current_code_gives(folder):
    """eval.json's first test case, evaluated again: a change to the simulator, the estimator or the metrics that
    moves a policy's committed figures fails here, not silently in every README that quotes them."""
    from a1_core.controller import PolicyController

    from training.evaluate import run_case

    committed = json.loads((ROOT / folder / "eval.json").read_text())
    again, _ = run_case(PolicyController.load(ROOT / folder), 0, split=committed["split"])
    first = committed["cases"][0]
    assert again["case"] == first["case"] and again["success"] == first["success"]
    # 1e-4: below any digit a README quotes; the seeded trot's file, from an older build, differs by 3e-6
    assert again["metrics"] == pytest.approx(first["metrics"], rel=1e-4, abs=1e-9), f"re-evaluate {folder}"


def test_the_staged_from_scratch_run_readme_matches_its_log():
    folder = ROOT / "policies/scratch/trot_full"
    with open(folder / "log.csv", newline="") as f:
        last = list(csv.DictReader(f))[-1]
    text = (folder / "README.md").read_text()
    assert f"Progress when staged: {int(last['env_steps'])} of" in text
    assert f"forward speed {float(last['test_velocity']):.3f} m/s" in text


def test_training_readme_quotes_the_recorded_paper_recipe_throughput():
    bench = json.loads((ROOT / "bench/recorded/paper_recipe_throughput.json").read_text())
    text = " ".join((ROOT / "training/README.md").read_text().split())
    two, one, overlap = bench["learner_2_threads"], bench["learner_1_thread"], bench["overlap_1_thread"]
    assert f"runs {two['env_steps_per_s_end_to_end']:.1f} environment steps/s end to end" in text
    assert f"({one['env_steps_per_s_end_to_end']:.1f} with one)" in text
    assert f"`--overlap` {overlap['env_steps_per_s_end_to_end']:.1f} steps/s" in text
    assert f"{bench['end_to_end_ratio_overlap_vs_2_threads']:.2f}x the alternation" in text
    assert f"{overlap['hours_to_1M_steps']:.1f} h per 1M steps" in text
    assert f"{overlap['hours_to_2_5M_steps']:.2f} h for 2.5M" in text
    assert overlap["env_steps_per_s_end_to_end"] >= bench["goal_env_steps_per_s"]  # "meets the goal" stays true


def test_training_readme_quotes_the_velocity_term_study_as_generated():
    summary = json.loads((ROOT / "docs/velocity_term/summary.json").read_text())["policies"]
    seeded, scratch = summary["policies/seeded/trot_full"], summary["policies/scratch/trot_full"]
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"v_x mean {scratch['mean_velocity']:.3f} m/s, standard deviation {scratch['std_velocity']:.3f}" in text
    assert f"steadily ({seeded['mean_velocity']:.3f} m/s, deviation {seeded['std_velocity']:.3f})" in text
    inst, avg = "term_instantaneous", "term_gait_period_mean"
    assert f"mean term is {scratch[inst]['0.25']:.3f} against the steady trot's {seeded[inst]['0.25']:.3f}" in text
    assert f"score {scratch[avg]['0.25']:.3f} and {seeded[avg]['0.25']:.3f}" in text
    assert f"velocity, {scratch[inst]['0.5']:.3f} and {seeded[inst]['0.5']:.3f}" in text
    # the finding itself: per step at sigma 0.25, surging scores at least as well as steady walking
    assert scratch[inst]["0.25"] >= seeded[inst]["0.25"] and scratch[avg]["0.25"] < seeded[avg]["0.25"]


def _policy_folders() -> list[Path]:
    found = [*(ROOT / "policies").glob("*/eval.json"), *(ROOT / "policies").glob("*/*/eval.json")]
    return sorted(p.parent for p in found)


def test_every_policy_readme_quotes_its_own_eval_json():
    import re

    from scripts.ship_policy import evaluation_line

    checked = quoted_times = 0
    for folder in _policy_folders():
        result = json.loads((folder / "eval.json").read_text())
        text = (folder / "README.md").read_text()
        name = folder.relative_to(ROOT / "policies").as_posix()
        assert evaluation_line(name, result) in text, folder.name
        drops = result.get("random_drops")
        for quoted in re.findall(r"stood within 3 s(?:, and stayed standing,)? in \*{0,2}(\d+)/20", text):
            assert drops is not None and int(quoted) == drops["successes"], folder.name
        times = re.search(
            r"Stand times from the test poses(?: \([^)]*\))?: "
            r"back ([\d.]+) s, left side ([\d.]+) s, right side ([\d.]+)",
            text,
        )
        if times:
            quoted_times += 1
            expected = [c["metrics"]["time_to_stand"] for c in result["cases"]]
            assert [float(v) for v in times.groups()] == [round(v, 2) for v in expected], folder.name
        checked += 1
    assert checked >= 20 and quoted_times >= 2


def test_readme_quotes_the_recovery_evaluations():
    text = " ".join((ROOT / "README.md").read_text().split())
    drops = {
        n: json.loads((ROOT / f"policies/seeded/{n}/eval.json").read_text())
        for n in ("recovery_full", "recovery_full_s1", "recovery_full_s2", "recovery_key", "recovery_irrelevant")
    }
    s = {n: d["random_drops"]["successes"] for n, d in drops.items()}
    assert (
        f"in {s['recovery_full']}, {s['recovery_full_s1']}, {s['recovery_full_s2']} (full seeds 0-2) and "
        f"{s['recovery_key']} (key) of 20" in text
    )
    assert f"from {s['recovery_irrelevant']} of 20 drops" in text
    tests = {n: f"{d['successes']}/3" for n, d in drops.items()}
    assert f"within 3 s ({tests['recovery_full']})" in text and tests["recovery_full"] == tests["recovery_full_s1"]
    assert f"seed 2 from none ({tests['recovery_full_s2']}" in text and f"from two ({tests['recovery_key']})" in text
    assert f"stands {tests['recovery_irrelevant']} and" in text
    training = (ROOT / "training/README.md").read_text()
    assert f"`policies/seeded/recovery_full` (41.5k steps) | {s['recovery_full']}/20 |" in training
    assert f"`policies/seeded/recovery_key` (40.25k steps) | {s['recovery_key']}/20 |" in training
    assert f"(test poses: recovery_full {tests['recovery_full']}, recovery_key {tests['recovery_key']})" in (
        " ".join(training.split())
    )


def test_training_readme_quotes_the_from_scratch_recovery_evaluation():
    result = json.loads((ROOT / "policies/scratch/recovery_full/eval.json").read_text())
    text = " ".join((ROOT / "training/README.md").read_text().split())
    drops = result["random_drops"]
    assert f"both sides ({result['successes']}/{result['episodes']}) and from {drops['successes']} of" in text
    assert f"{drops['episodes']} random drops after 500k" in text
    seeded = [
        json.loads((ROOT / f"policies/seeded/{n}/eval.json").read_text())["random_drops"]["successes"]
        for n in ("recovery_full", "recovery_full_s1", "recovery_full_s2", "recovery_key", "recovery_irrelevant")
    ]
    assert drops["successes"] > max(seeded)  # "more drops than any demonstration-seeded recovery policy"


def test_bench_results_and_the_crossq_recipe_quote_the_recorded_learner_speeds():
    bench = json.loads((ROOT / "bench/recorded/crossq_vs_sac.json").read_text())
    u = bench["updates_per_s"]
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    assert f"our SAC {u['sac_batch_128']} at batch 128 and {u['sac_batch_256']} at 256" in text
    assert f"{u['crossq_critic_256']} with 256-wide critics, {u['crossq_critic_512']} at 512" in text
    assert f"CrossQ-256 / sb3 {bench['crossq_256_vs_sb3_256']}, DroQ / sb3 {bench['droq_256_vs_sb3_256']}" in text
    recipes = " ".join((ROOT / "training/recipes.py").read_text().split())
    assert f"already costs {1 / bench['crossq_1024_vs_256']:.1f}x one at 256" in recipes


def test_bench_results_quote_the_live_saliency_measurement():
    bench = json.loads((ROOT / "bench/recorded/graph_realtime_under_training_load.json").read_text())
    c, s, cost = bench["composed"], bench["composed_with_live_saliency"], bench["live_saliency_ms_per_step"]
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    assert f"{c['latency_ms']['median']} ms without live saliency and {s['latency_ms']['median']} ms with it" in text
    assert f"(p99 {c['latency_ms']['p99']} and {s['latency_ms']['p99']} ms), no missed answer" in text
    assert c["steady_state_missed"] == 0 and s["steady_state_missed"] == 0
    assert f"median {cost['median']} ms, p99 {cost['p99']} ms" in text


def test_training_readme_quotes_the_two_from_scratch_trots():
    a = json.loads((ROOT / "policies/scratch/trot_full_sigma05/eval.json").read_text())
    b = json.loads((ROOT / "policies/scratch/trot_full/eval.json").read_text())
    made = json.loads((ROOT / "policies/scratch/trot_full_sigma05/policy.json").read_text())["produced_by"]
    va = [c["metrics"]["mean_forward_velocity"] for c in a["cases"]]
    drift = ", ".join(f"{c['metrics']['heading_error_deg']:.1f}" for c in a["cases"] if not c["success"])
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert (
        f"{b['mean_metrics']['mean_forward_velocity']:.3f} m/s over its 10 test episodes, {b['successes']}/10" in text
    )
    speed = f"{a['mean_metrics']['mean_forward_velocity']:.3f} m/s ({min(va):.2f}-{max(va):.2f})"
    assert f"{speed} after {made['env_steps'] // 1000}k steps ({made['wall_time_s'] / 3600:.2f} h of wall time)" in text
    assert f"overall {a['mean_metrics']['overall']:.3f} against {b['mean_metrics']['overall']:.3f}" in text
    worst = max(c["metrics"]["heading_error_deg"] for c in a["cases"])
    assert f"criterion on {a['successes']}/10 of the held-out test starts" in text
    assert f"the largest heading error {worst:.1f} deg" in text and not drift  # every start met it
    assert made["wall_time_s"] < 2 * 3600  # "in under 2 h"
    assert a["split"] == b["split"] == "test"
    assert a["mean_metrics"]["mean_forward_velocity"] > 2 * b["mean_metrics"]["mean_forward_velocity"]


def test_bench_results_quote_the_idle_live_saliency_measurement():
    bench = json.loads((ROOT / "bench/recorded/graph_realtime_idle.json").read_text())
    c, s, cost = bench["composed"], bench["composed_with_live_saliency"], bench["live_saliency_ms_per_step"]
    sep = bench["separate"]
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    assert f"{c['latency_ms']['median']} ms without live saliency and {s['latency_ms']['median']} ms with it" in text
    assert f"(p99 {c['latency_ms']['p99']} and {s['latency_ms']['p99']} ms), no missed answer in either" in text
    assert c["steady_state_missed"] == 0 and s["steady_state_missed"] == 0
    assert f"work per step median {cost['median']} ms, p99 {cost['p99']} ms" in text
    assert f"separate processes median {sep['latency_ms']['median']} ms, p99 {sep['latency_ms']['p99']} ms" in text
    assert f"jitter p99 ({c['period_jitter_ms']['p99']} ms composed)" in text
    # "not met" stays true only while the figure is above the goal
    assert c["latency_ms"]["median"] > bench["goal"]["latency_median_ms"]


def test_quoted_second_throughput_run_and_crossq_rate():
    bench = json.loads((ROOT / "bench/recorded/paper_recipe_throughput_with_crossq.json").read_text())
    overlap, two, crossq = bench["overlap_1_thread"], bench["learner_2_threads"], bench["crossq_overlap_1_thread"]
    ratio = bench["end_to_end_ratio_crossq_vs_paper_overlap"]
    for doc in ("bench/RESULTS.md", "training/README.md"):
        text = " ".join((ROOT / doc).read_text().split())
        assert f"{overlap['env_steps_per_s_end_to_end']:.1f} steps/s" in text
        assert f"{two['env_steps_per_s_end_to_end']:.1f}" in text
        assert f"{crossq['env_steps_per_s_end_to_end']:.1f} steps/s end to end" in text
        assert f"{ratio:.2f}x the paper recipe" in text


def test_the_light_resume_collapse_is_quoted_from_its_log():
    with open(ROOT / "docs/light_resume/trot_sigma05_light_resume_log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    tests = [round(float(r["test_return"])) for r in rows]
    lengths = [float(r["test_length"]) for r in rows]
    losses = [float(r["critic_loss"]) for r in rows if r["critic_loss"] != "nan"]
    doc = " ".join((ROOT / "docs/light_resume/README.md").read_text().split())
    assert f"({rows[0]['epoch']} to {rows[-1]['epoch']}): " + ", ".join(str(t) for t in tests) + ";" in doc
    assert f"from {lengths[0]:.0f} steps to {lengths[-1]:.0f} (falls)" in doc
    assert f"critic loss rose from {losses[0]:.3f} to {losses[-1]:.3f}" in doc
    readme = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"fell from a test return of {tests[0]} to {min(tests)} within {tests.index(min(tests))} epochs" in readme
    assert min(tests) < 0.2 * tests[0]  # "collapsed" stays true


def test_training_readme_quotes_the_training_method_study():
    summary = json.loads((ROOT / "docs/training_method/summary.json").read_text())
    seeded, scratch = summary["importance"]["seeded_full"], summary["importance"]["scratch_full_sigma05"]
    moved = {name: summary["shifted_starts"][name] for name in ("seeded_full", "scratch_full_sigma05")}
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"Phase share: {seeded['phase_share']:.3f} for the seeded trot" in text
    assert f"{scratch['phase_share']:.3f} for the sigma-0.5 trot" in text
    assert seeded["key_states"] == ["joint_position", "gravity_vector", "foot_contact", "base_angular_velocity"]
    names = {"joint_position": "joint position", "gravity_vector": "gravity vector", "foot_contact": "foot contact"}
    names |= {"base_linear_velocity": "base linear velocity", "base_position": "base position"}
    rel = scratch["relative_importance"]
    first, *rest = scratch["key_states"]
    assert f"ranks {names[first]} first ({rel[first]:.3f}), then " in text
    listed = ", ".join(names[n] for n in rest[:-1]) + f" and {names[rest[-1]]} ({rel[rest[-1]]:.3f};"
    assert listed in text and f"{len(scratch['key_states'])} states to reach 80%" in text.replace("five", "5")
    falls = [
        sum(e["fell"] for e in summary["shifted_starts"][n]["5"])
        for n in ("scratch_full_sigma05", "scratch_full_sigma025")
    ]
    assert f"fall from {falls[0]}/4 and {falls[1]}/4 of the starts" in text and min(falls) >= 3
    assert not any(e["fell"] for e in moved["seeded_full"]["5"]) and all(e["fell"] for e in moved["seeded_full"]["-5"])
    assert not any(e["fell"] for e in moved["scratch_full_sigma05"]["0"])
    crossq = summary["importance"]["crossq_full_sigma05"]
    *others, last = [names[n] for n in crossq["key_states"]]
    assert f"relies on {', '.join(others)} and {last} ({len(crossq['key_states'])} states to reach 80%)" in text
    foot = (crossq["relative_importance"]["foot_contact"], rel["foot_contact"])
    assert f"({foot[0]:.3f} against {foot[1]:.3f})" in text
    assert f"phase share is {crossq['phase_share']:.3f} against SAC's {scratch['phase_share']:.3f}" in text
    falls = sum(e["fell"] for e in summary["shifted_starts"]["crossq_full_sigma05"]["5"])
    assert f"Moved 5 m along x it falls from {falls}/4 of the starts" in text


def test_readme_opening_describes_the_from_scratch_trot_as_its_evaluation_says():
    result = json.loads((ROOT / "policies/scratch/trot_full_sigma05/eval.json").read_text())
    made = json.loads((ROOT / "policies/scratch/trot_full_sigma05/policy.json").read_text())["produced_by"]
    slow = json.loads((ROOT / "policies/scratch/trot_full/eval.json").read_text())
    text = " ".join((ROOT / "README.md").read_text().split())
    assert f"criterion on {result['successes']}/{result['episodes']} held-out starts after" in text
    assert f"after {made['wall_time_s'] / 3600:.2f} h" in text and result["split"] == "test"
    speed, slow_made = slow["mean_metrics"]["mean_forward_velocity"], f"{slow['successes']}/{slow['episodes']}"
    assert f"velocity scale, 0.25 m/s: it walks at {speed:.2f} m/s, {slow_made})" in text


def test_the_key_init_trot_note_quotes_its_log():
    with open(ROOT / "docs/trot_key_init/key_init_log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    late = [r for r in rows if int(r["env_steps"]) >= 60_000]
    train = [float(r["length_mean"]) for r in late]
    test = [float(r["test_length"]) for r in late]
    text = " ".join((ROOT / "docs/trot_key_init/README.md").read_text().split())
    assert f"Stopped at {rows[-1]['env_steps']} steps" in text
    assert (
        f"lasted {min(train):.1f}-{max(train):.1f} steps" in text and f"stand {min(test):.1f}-{max(test):.1f}," in text
    )
    assert max(train) < 25  # "falls within a second" (25 control steps per second)


def test_readme_quotes_the_held_out_re_evaluation_of_the_seeded_trots():
    after = {
        k: v["after"] for k, v in json.loads((ROOT / "docs/heldout_reevaluation/summary.json").read_text()).items()
    }
    scratch = json.loads((ROOT / "policies/scratch/trot_full_sigma05/eval.json").read_text())
    s = {name: after[f"seeded/{name}"]["successes"] for name in ("trot_full", "trot_full_s1", "trot_full_s2")}
    s |= {name: after[f"seeded/{name}"]["successes"] for name in ("trot_key", "trot_irrelevant")}
    text = " ".join((ROOT / "README.md").read_text().split())
    assert (
        f"meet the criterion in {s['trot_full']}, {s['trot_full_s1']} and {s['trot_full_s2']} (trot_full seeds 0-2), "
        f"{s['trot_key']} (trot_key) and {s['trot_irrelevant']} (trot_irrelevant) of 10 episodes" in text
    )
    assert f"`policies/scratch/trot_full_sigma05` in {scratch['successes']}." in text


def test_training_readme_quotes_the_key_state_trot_from_scratch():
    from a1_saliency.metrics import key_ratio

    key = json.loads((ROOT / "policies/scratch/trot_key_sigma05/eval.json").read_text())
    full = json.loads((ROOT / "policies/scratch/trot_full_sigma05/eval.json").read_text())
    made = json.loads((ROOT / "policies/scratch/trot_key_sigma05/policy.json").read_text())["produced_by"]
    heading = [c["metrics"]["heading_error_deg"] for c in key["cases"]]
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"its best/ ({made['env_steps'] // 1000}k steps," in text
    assert f"meets the criterion on {key['successes']}/10 held-out test starts" in text
    assert f"(s_v {key['mean_metrics']['s_v']:.3f}) and turns {min(heading):.0f}-{max(heading):.0f} deg" in text
    assert f"({key['mean_metrics']['mean_forward_velocity']:.3f} m/s along it)" in text
    assert (
        f"s_key against the full-state trot: {key_ratio(key['mean_metrics'], full['mean_metrics'], 'trot'):.3f}" in text
    )


def test_training_readme_quotes_the_key_state_control_of_the_moved_starts():
    summary = json.loads((ROOT / "docs/training_method/summary.json").read_text())
    key, moved = summary["importance"]["scratch_key_sigma05"], summary["shifted_starts"]["scratch_key_sigma05"]
    speeds = {f"{sum(e['forward_velocity'] for e in eps) / len(eps):.3f}" for eps in moved.values()}
    rel = key["relative_importance"]
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert len(speeds) == 1 and f"({speeds.pop()} m/s from each shift, no fall)" in text
    assert not any(e["fell"] for eps in moved.values() for e in eps)
    assert f"joint position ({rel['joint_position']:.3f}) and gravity vector ({rel['gravity_vector']:.3f})" in text
    assert f"carries {rel['base_linear_velocity']:.3f}, and its phase share is {key['phase_share']:.3f}" in text


def test_bench_results_quote_the_recorded_codec_speeds():
    bench = json.loads((ROOT / "bench/recorded/codec_vs_rclpy_under_training_load.json").read_text())
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    e, d = bench["encode"], bench["decode"]
    assert (
        f"a sensor sample {e['sensor_sample']['speedup']}x faster, a feedback state {e['feedback_state']['speedup']}x"
        in text
    )
    assert f"joint targets {e['joint_targets']['speedup']}x" in text
    assert f"joint states {d['joint_states']['speedup']}x ({d['joint_states']['codec_us']} us;" in text
    assert f"IMU {d['imu']['speedup']}x, foot contacts {d['foot_contacts']['speedup']}x" in text
    assert f"feedback state {d['feedback_state']['speedup']}x." in text


def _gait_figures(name: str) -> dict:
    """What the README's status list quotes of a seeded gait policy's eval.json."""
    result = json.loads((ROOT / f"policies/seeded/{name}/eval.json").read_text())
    cases = result["cases"]
    speeds = [c["metrics"]["mean_forward_velocity"] for c in cases]
    return {
        "successes": f"{result['successes']}/{result['episodes']}",
        "speeds": f"{min(speeds):.2f}-{max(speeds):.2f} m/s",
        "heading": f"{max(c['metrics']['heading_error_deg'] for c in cases):.1f} deg",
        "falls": sum(bool(c["fell"]) for c in cases),
        "overall": f"overall {result['mean_metrics']['overall']:.3f}",
        "split": result["split"],
    }


def test_readme_status_quotes_the_seeded_gaits_held_out_evaluations():
    text = " ".join((ROOT / "README.md").read_text().split())
    f = {n: _gait_figures(n) for n in ("trot_full", "trot_key", "pace_key", "gallop_key", "bound_irrelevant")}
    assert all(x["split"] == "test" for x in f.values())
    full, key = f["trot_full"], f["trot_key"]
    assert f"**{full['successes']}** on the test starts ({full['speeds']}, no fall;" in text and full["falls"] == 0
    assert f"heading error up to {full['heading']}; {full['overall']})" in text
    assert f"**{key['successes']}** ({key['speeds']}, heading error at most {key['heading']}; {key['overall']})" in text
    assert f"paces without falling in 10/10 test episodes, but at {f['pace_key']['speeds']}" in text
    assert f["pace_key"]["falls"] == 0
    gallop = f["gallop_key"]
    assert f"falls in {gallop['falls']} of 10 and moves at {gallop['speeds']}" in text
    assert f"bounds on the phase alone at {f['bound_irrelevant']['speeds']}" in text
    bounds = {n: _gait_figures(n) for n in ("bound_key", "bound_full", "bound_full_s1", "bound_full_s2")}
    low = min(b["speeds"].split("-")[0] for b in bounds.values())
    high = max(b["speeds"].split("-")[1].split()[0] for b in bounds.values())
    assert f"they shuffle at {low}-{high} m/s" in text
    assert f"bound_key falls from {bounds['bound_key']['falls']} of its 10 test starts" in text
    assert all(bounds[n]["falls"] == 0 for n in ("bound_full", "bound_full_s1", "bound_full_s2"))
    hist, norm = (_gait_figures(n)["successes"] for n in ("trot_full_hist", "trot_full_normcontact"))
    assert f"`trot_full_hist` ({hist}), `trot_full_normcontact` ({norm})" in text
    assert all(_gait_figures(n)["successes"] == "0/10" for n in ("trot_full_rough", "trot_full_1hz", "trot_full_5hz"))
    seeds = [_gait_figures(n)["successes"] for n in ("trot_full_s1", "trot_full_s2")]
    assert f"seeds 1 and 2 of the trot_full recipe ({seeds[0]} and {seeds[1]})" in text


def test_training_readme_quotes_when_the_from_scratch_trot_first_met_the_criterion():
    report = json.loads((ROOT / "policies/scratch/trot_full_sigma05/first_success.json").read_text())
    first = report["first_success"]
    assert report["split"] == "test" and first["successes"] == first["episodes"] == 10
    assert all(r["successes"] < r["episodes"] for r in report["evaluated"][:-1])  # none earlier
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"at {first['env_steps']} steps, {first['wall_time_h']:.2f} h of wall time" in text
    best = max(report["evaluated"][:-1], key=lambda r: r["successes"])
    assert f"{best['successes']}/10 at {best['env_steps']} steps" in text


def test_the_key_init_recovery_note_quotes_its_log_and_evaluation():
    import csv

    folder = ROOT / "docs/recovery_key_init"
    with open(folder / "key_init_log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with open(ROOT / "policies/scratch/recovery_full/log.csv", newline="") as f:
        full = {int(r["env_steps"]): float(r["test_return"]) for r in csv.DictReader(f)}
    last = int(rows[-1]["env_steps"])
    best = max(float(r["test_return"]) for r in rows)
    text = " ".join((folder / "README.md").read_text().split())
    assert f"Stopped at {last} steps" in text and f"best test return over the run was {best:.1f}" in text
    assert f"against {full[last]:.1f} for the full-state run at the same step" in text
    result = json.loads((folder / "best_eval.json").read_text())
    assert result["successes"] == 0 and f"0/3, s_r {result['mean_metrics']['s_r']:.3f}" in text


def test_training_readme_quotes_that_no_key_trot_snapshot_met_the_criterion():
    report = json.loads((ROOT / "policies/scratch/trot_key_sigma05/first_success.json").read_text())
    assert report["first_success"] is None and report["from_steps"] == 0
    best = max(report["evaluated"], key=lambda r: r["successes"])
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"None of its {len(report['evaluated'])} snapshots meets the criterion" in text
    assert f"best {best['successes']}/10 at {best['env_steps']} steps" in text


def test_readme_opening_quotes_when_the_from_scratch_trot_first_met_the_criterion():
    first = json.loads((ROOT / "policies/scratch/trot_full_sigma05/first_success.json").read_text())["first_success"]
    text = " ".join((ROOT / "README.md").read_text().split())
    assert f"a snapshot first did at {first['wall_time_h']:.2f} h" in text


def _recorded(name: str) -> dict:
    return json.loads((ROOT / "bench/recorded" / name).read_text())


def _round_medians(d: dict, side: str, config: str) -> list[float]:
    return [d[r]["graph_realtime"][config]["latency_ms"]["median"] for r in d if r.startswith(f"{side}_")]


def test_bench_results_quote_the_session_12_idle_graph_figures():
    import statistics

    final = _recorded("graph_session12_realtime.json")
    latched = _recorded("graph_session12_realtime_lazy_latched.json")
    always = _recorded("graph_session12_realtime_per_state_always_written.json")
    results = " ".join((ROOT / "bench/RESULTS.md").read_text().split())

    def median_of_rounds(d: dict, side: str, config: str = "separate") -> float:
        return round(statistics.median(_round_medians(d, side, config)), 3)

    sep = (median_of_rounds(final, "after"), median_of_rounds(final, "before"))
    sep_latched = (median_of_rounds(latched, "after"), median_of_rounds(latched, "before"))
    com = (median_of_rounds(final, "after", "composed"), median_of_rounds(final, "before", "composed"))
    assert f"composed, {com[0]} ms against {com[1]} ms (medians" in results
    assert f"{sep[0]} ms against {sep[1]} ms before in the final code" in results
    assert f"{sep_latched[0]} ms against {sep_latched[1]} ms in an earlier run" in results
    assert max(_round_medians(latched, "after", "separate")) < min(_round_medians(latched, "before", "separate"))
    always_after, always_before = median_of_rounds(always, "after"), median_of_rounds(always, "before")
    assert (
        f"the gain was gone: {always_after} ms against {always_before} ms" in results and always_after > always_before
    )
    assert sep[0] < sep[1] and sep[0] > 2.0  # an improvement, and the 2 ms goal missed, as both texts say
    composed = [
        m for d in (final, latched, always) for side in ("after", "before") for m in _round_medians(d, side, "composed")
    ]
    assert f"medians {min(composed)}-{max(composed)} ms across this session's composed rounds" in results
    rounds = {k: v["graph_realtime"] for k, v in final.items() if k.startswith("after_")}
    jitter = {c: [r[c]["period_jitter_ms"]["p99"] for r in rounds.values()] for c in ("separate", "composed")}
    assert f"p99 is {min(jitter['separate']):.1f}-{max(jitter['separate']):.1f} ms separate" in results
    assert f"and {min(jitter['composed']):.1f}-{max(jitter['composed']):.1f} ms composed in the final rounds" in results
    hop = _recorded("dds_round_trip_idle.json")
    one, ten = hop["topics_1"]["median_ms"], hop["topics_10"]["median_ms"]
    assert f"{one[0]} and {one[1]} ms over one topic, {ten[0]} and {ten[1]} ms over ten" in results
    assert 1.2 < 1.5 * statistics.median(one) < 1.6  # "three hops alone are about 1.3 ms" (a hop is half a round trip)
    lockstep = _recorded("graph_session12_lockstep.json")
    calm, before = lockstep["after_2"]["graph_lockstep"], lockstep["before_1"]["graph_lockstep"]
    sep_rtf, com_rtf = calm["filter_500hz"]["rtf"], calm["filter_500hz_composed"]["rtf"]
    quoted = (
        f"separate {sep_rtf}x after in the least disturbed round, {before['filter_500hz']['rtf']}x before;"
        f" composed {com_rtf}x and {before['filter_500hz_composed']['rtf']}x"
    )
    assert quoted in results
    physics = [
        r["graph_lockstep"][c]["per_step_ms"]["physics"]
        for k, r in lockstep.items()
        if k[-2] == "_"
        for c in ("filter_500hz", "filter_500hz_composed")
    ]
    assert f"physics {min(physics)}-{max(physics)} ms per control step" in results
    answer = (
        calm["filter_500hz"]["per_step_ms"]["graph_answer"],
        before["filter_500hz"]["per_step_ms"]["graph_answer"],
    )
    assert f"{answer[0]} ms separate after against {answer[1]} ms before" in results


def test_bench_results_quote_the_session_11_idle_graph_figures():
    d = json.loads((ROOT / "bench/recorded/graph_session11_idle_before_after.json").read_text())
    a1, before, a2 = d["after_1"], d["before_5e245e7"], d["after_2"]

    def lockstep(r, k):
        return r["graph_lockstep"][k]["rtf"]

    def realtime(r, k, m):
        return r["graph_realtime"][k][m]

    results = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    assert (
        f"composed: {lockstep(a1, 'filter_500hz_composed')}x and {lockstep(a2, 'filter_500hz_composed')}x real time"
        f" after, {lockstep(before, 'filter_500hz_composed')}x before" in results
    )
    assert f"{lockstep(before, 'filter_500hz')}x before (three 10 s trials each" in results
    assert f"{realtime(before, 'composed', 'latency_ms')['median']} ms before; period jitter p99" in results
    ratios = [r["graph_lockstep"]["lean_vs_rclpy_executor"] for r in (a1, a2, before)]
    assert f"{ratios[0]}x and {ratios[1]}x after, {ratios[2]}x before (kept" in results and min(ratios) > 1.1
    codec = json.loads((ROOT / "bench/recorded/codec_vs_rclpy_idle.json").read_text())
    assert f"encoding a sensor sample {codec['encode']['sensor_sample']['speedup']}x faster" in results


def test_the_key_state_recovery_from_random_starts_is_quoted_from_its_files():
    import csv

    folder = ROOT / "docs/recovery_key_init"  # the random-start run's files as staged at 630k steps
    with open(folder / "random_init_log.csv", newline="") as f:
        returns = {int(r["env_steps"]): float(r["test_return"]) for r in csv.DictReader(f)}
    result = json.loads((folder / "random_init_eval.json").read_text())
    note = " ".join((folder / "README.md").read_text().split())
    last = max(returns)
    assert f"at 490000 steps its test return was {returns[490000]:.1f}" in note
    assert f"its best over {last} steps {max(returns.values()):.1f}" in note
    drops = result["random_drops"]
    assert f"{result['successes']}/3 test poses and {drops['successes']}/{drops['episodes']} random drops" in note
    # the continuation, as staged: its own log (on the new validation starts) and the held-out evaluation
    staged = ROOT / "policies/scratch/recovery_key"
    with open(staged / "log.csv", newline="") as f:
        now = {int(r["env_steps"]): float(r["test_return"]) for r in csv.DictReader(f)}
    evaluation = json.loads((staged / "eval.json").read_text())
    with open(ROOT / "policies/scratch/recovery_full/log.csv", newline="") as f:
        full = {int(r["env_steps"]): float(r["test_return"]) for r in csv.DictReader(f)}
    training = " ".join((ROOT / "training/README.md").read_text().split())
    drops = evaluation["random_drops"]
    assert (
        f"does not stand up after {max(now) // 1000}k steps ({evaluation['successes']}/3 test poses, "
        f"{drops['successes']}/{drops['episodes']} drops)" in training
    )
    assert f"to a best of {max(now.values()):.1f} on the validation starts" in training and min(now) > 630_000
    assert max(v for k, v in full.items() if k <= 500_000) > 2200  # "the full state passed 2200 by 500k"
    table = (ROOT / "policies/scratch/README.md").read_text()
    assert f"({evaluation['successes']}/3, {drops['successes']}/20 drops at {max(now) // 1000}k steps;" in table


def _span(values: list[float]) -> str:
    return f"{min(values)}-{max(values)}" if min(values) != max(values) else f"{values[0]}"


def test_bench_results_quote_the_session_13_graph_figures():
    import statistics

    first = _recorded("graph_session13_realtime.json")
    prefilter = _recorded("graph_session13_realtime_prefilter.json")
    together = _recorded("graph_session13_before_after.json")
    results = " ".join((ROOT / "bench/RESULTS.md").read_text().split())

    def pair(d: dict, config: str) -> str:
        after, before = (round(statistics.median(_round_medians(d, side, config)), 3) for side in ("after", "before"))
        return f"{after} ms against {before} ms"

    for d in (first, prefilter, together):
        for config in ("separate", "composed"):
            assert pair(d, config) in results, (config, pair(d, config))
    composed_after = _round_medians(together, "after", "composed")
    assert "every composed round under the 2 ms goal" in results and max(composed_after) < 2.0
    assert "no separate round under it in this run" in results
    assert min(_round_medians(together, "after", "separate")) > 2.0
    jitter = [
        together[r]["graph_realtime"][c]["period_jitter_ms"]["p99"]
        for r in together
        if r.startswith("after_")
        for c in ("separate", "composed")
    ]
    assert "jitter p99 above 2 ms" in results and max(jitter) > 2.0

    def lockstep(side: str, config: str, key: str = "rtf") -> list[float]:
        rows = [together[r]["graph_lockstep"][config] for r in together if r.startswith(side + "_")]
        return [row[key] if key == "rtf" else row["per_step_ms"][key] for row in rows]

    separate, composed = "filter_500hz", "filter_500hz_composed"
    physics = [p for side in ("after", "before") for c in (separate, composed) for p in lockstep(side, c, "physics")]
    assert f"physics took {_span(physics)} ms per control step" in results
    last = _recorded("graph_session13_lockstep.json")

    def last_col(side: str, config: str, key: str = "rtf") -> list[float]:
        rows = [last[r]["graph_lockstep"][config] for r in last if r.startswith(side + "_")]
        return [row[key] if key == "rtf" else row["per_step_ms"][key] for row in rows]

    rtf = {side: (_span(last_col(side, separate)), _span(last_col(side, composed))) for side in ("after", "before")}
    assert (
        f"{rtf['after'][0]}x separate and {rtf['after'][1]}x composed after, {rtf['before'][0]}x and"
        f" {rtf['before'][1]}x before" in results
    )
    publishing = {
        side: _span(last_col(side, separate, "publishing") + last_col(side, composed, "publishing"))
        for side in ("after", "before")
    }
    assert f"publishing {publishing['after']} ms per control step after against {publishing['before']} ms" in results
    last_physics = [
        p for side in ("after", "before") for c in (separate, composed) for p in last_col(side, c, "physics")
    ]
    assert f"with physics at {_span(last_physics)} ms per control" in results
    codec = _recorded("codec_session13.json")
    e, d = codec["encode"], codec["decode"]
    for row, words in (
        (e["sensor_samples_1"], "a one-sample batch {codec} us to pack against {rclpy} us"),
        (e["sensor_samples_20"], "twenty {codec} us against {rclpy} us"),
        (e["tf"], "`/tf` {codec} us against {rclpy} us"),
        (d["sensor_samples_1"], "decoding a batch {codec} us against {rclpy} us (one sample)"),
        (d["sensor_samples_20"], "and {codec} us against {rclpy} us (twenty)"),
    ):
        assert words.format(codec=row["codec_us"], rclpy=row["rclpy_us"]) in results and row["speedup"] > 1
    answer = (
        _span(lockstep("after", "filter_500hz", "graph_answer")),
        _span(lockstep("before", "filter_500hz", "graph_answer")),
    )
    assert f"answer per step was {answer[0]} ms separate after against {answer[1]} ms before" in results
    cost = {k: v["sim_sample_cost"] for k, v in first.items() if isinstance(v, dict)}

    def sample_cost(side: str, key: str) -> str:
        return _span([v[key] for k, v in cost.items() if k.startswith(side)])

    read_only = "physics_and_publish_batch_read_only_ms"
    assert (
        f"{sample_cost('after', read_only)} ms per sample when only the batch is read, against"
        f" {sample_cost('before', read_only)} ms before"
    ) in results
    every = "physics_and_publish_ms"
    assert (
        f"{sample_cost('after', every)} ms against {sample_cost('before', every)} ms with a reader on every topic"
        in results
    )


def test_the_light_resume_with_the_critic_hold_is_quoted_from_its_log():
    with open(ROOT / "docs/light_resume/trot_sigma05_light_resume_held_log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    moving = [r for r in rows if int(r["updates"]) > int(rows[0]["updates"])]  # the actor moves after the hold
    tests = [round(float(r["test_return"])) for r in moving]
    velocity = [float(r["test_velocity"]) for r in moving]
    doc = " ".join((ROOT / "docs/light_resume/README.md").read_text().split())
    assert f"({moving[0]['epoch']} to {moving[-1]['epoch']}): " + ", ".join(str(t) for t in tests) + ";" in doc
    assert {float(r["test_length"]) for r in moving} == {250.0}  # "every test episode lasted 250 steps (no fall)"
    assert f"velocity was {min(velocity):.3f}-{max(velocity):.3f} m/s" in doc
    assert f"({len(moving)} epochs with the actor moving)" in doc
    before = round(float(rows[[r["epoch"] for r in rows].index(moving[0]["epoch"]) - 1]["test_return"]))
    assert f"then passed {before}, what the light state's policy scored" in doc and f"(best {max(tests)})" in doc
    assert max(tests) > before
    readme = " ".join((ROOT / "training/README.md").read_text().split())
    assert (
        f"in the first {len(moving)} epochs after the hold the test return stayed at {min(tests)}-{max(tests)}"
        in readme
    )


def test_the_scratch_family_table_quotes_trot_irrelevant_s_evaluation():
    folder = ROOT / "policies/scratch/trot_irrelevant"
    result = json.loads((folder / "eval.json").read_text())
    steps = json.loads((folder / "policy.json").read_text())["produced_by"]["env_steps"]  # the staged best's
    table = (ROOT / "policies/scratch/README.md").read_text()
    speed = result["mean_metrics"]["mean_forward_velocity"]
    assert f"({result['successes']}/{result['episodes']}, {speed:.3f} m/s at {round(steps / 1000)}k steps)" in table
    speeds = [c["metrics"]["mean_forward_velocity"] for c in result["cases"]]
    turns = [c["metrics"]["heading_error_deg"] for c in result["cases"]]
    quoted = (
        f"walks at {min(speeds):.2f}-{max(speeds):.2f} m/s along its start heading but turns "
        f"{min(turns):.0f}-{max(turns):.0f} deg away from it"
    )
    readme = " ".join((ROOT / "training/README.md").read_text().split())
    assert quoted in table and quoted in readme and f"its best/ ({round(steps / 1000)}k steps)" in readme


def test_training_readme_quotes_trot_irrelevants_collapse_from_its_logs():
    folder = ROOT / "policies/scratch/trot_irrelevant"
    with (folder / "log.csv").open() as f:
        rows = list(csv.DictReader(f))
    with (folder / "reward_terms.csv").open() as f:
        terms = {r["env_steps"]: r for r in csv.DictReader(f)}
    length = [float(r["test_length"]) for r in rows]
    # the first epoch of falls after five of walking (the run's early epochs fall before they walk)
    at = next(i for i in range(5, len(rows)) if length[i] < 50 and min(length[i - 5 : i]) == 250)
    back = next(i for i in range(len(rows) - at) if length[at + i] == 250)
    fallen = [n for n in length[at : at + back] if n < 50]
    critic = (float(rows[at - 2]["critic_loss"]), float(rows[at - 1]["critic_loss"]))
    imitation = (float(terms[rows[at - 1]["env_steps"]]["imitation"]), float(terms[rows[at]["env_steps"]]["imitation"]))
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert (
        f"at {rows[at]['env_steps']} steps its test episodes fell from 250 steps to "
        f"{min(fallen):.0f}-{max(fallen):.0f} for {len(fallen)} epochs" in text
    )
    assert f"imitation reward term went from {imitation[0]:.2f} to {imitation[1]:.2f} in one epoch" in text
    assert f"critic loss had risen from {critic[0]:.3f} to {critic[1]:.3f} in the epoch before" in text
    assert f"{back} epochs after the first fall they lasted 250 steps again" in text


def test_training_readme_quotes_the_learner_comparison_as_generated():
    runs = {r["folder"]: r for r in json.loads((ROOT / "docs/recipe_comparison/summary.json").read_text())["runs"]}
    sac, crossq = runs["policies/scratch/trot_full_sigma05"], runs["policies/crossq/trot_full_sigma05"]
    text = " ".join((ROOT / "training/README.md").read_text().split())
    walk_c, walk_s = crossq["first_validation_walk"], sac["first_validation_walk"]
    assert f"after {walk_c['env_steps']:,} steps, against {walk_s['env_steps']:,} for SAC" in text
    assert f"after {walk_c['wall_h']:.2f} h, against {walk_s['wall_h']:.2f} h" in text
    assert f"collects {crossq['env_steps_per_s']:.1f} steps/s here against SAC's {sac['env_steps_per_s']:.1f}" in text
    ev = crossq["best_policy_eval"]
    assert f"best/ at {crossq['best_env_steps']:,} steps meets the criterion on {ev['successes']}/10" in text
    assert f"(overall {ev['overall']:.3f})" in text
    assert crossq["first_success"] is None and f"none of its {crossq['snapshots_checked']} snapshots" in text
    report = json.loads((ROOT / "policies/crossq/trot_full_sigma05/first_success.json").read_text())
    last, best = report["evaluated"][-1], max(report["evaluated"], key=lambda r: r["successes"])
    assert (
        f"By {last['env_steps']:,} steps ({last['wall_time_h']:.2f} h)" in text
        and f"(best {best['successes']}/10)" in text
    )
    first = sac["first_success"]
    assert f"SAC's first did at {first['env_steps']:,} steps, {first['wall_h']:.2f} h" in text


def test_each_policy_readmes_per_episode_line_is_its_evaluation():
    """The per-episode summary under each refreshed evaluation is what per_episode() makes of eval.json, and a
    gait's training-time range quotes eval_at_training.json."""
    from scripts.refresh_seeded_evaluations import AT_TRAINING, per_episode

    checked = 0
    for readme in sorted(ROOT.glob("policies/*/*/README.md")):
        text = " ".join(readme.read_text().split())
        if "Per episode on the held-out" not in text and "Per test pose:" not in text:
            continue
        result = json.loads((readme.parent / "eval.json").read_text())
        assert per_episode(result) in text, readme
        checked += 1
        then = readme.parent / AT_TRAINING
        if then.is_file() and result["task"] != "recovery" and "at training time, on the 10 validation" in text:
            cases = json.loads(then.read_text())["cases"]
            speeds = [c["metrics"]["mean_forward_velocity"] for c in cases]
            worst = max(c["metrics"]["heading_error_deg"] for c in cases)
            assert f"{min(speeds):.2f}-{max(speeds):.2f} m/s, heading error up to {worst:.1f} deg" in text, readme
    assert checked >= 17


def test_each_staged_run_readme_says_what_uses_it():
    """The status of every run staged by scripts.stage_run names the studies (and make demo) that run its policy,
    from the study files themselves: a policy added to a study, or dropped from one, changes the README."""
    from scripts.stage_run import status_lines

    staged = [r.parent for r in sorted(ROOT.glob("policies/*/*/README.md")) if "scripts.stage_run RUN" in r.read_text()]
    assert {p.parent.name for p in staged} >= {"scratch", "crossq"}
    import re

    for folder in staged:
        text = (folder / "README.md").read_text()
        kept = "--policy kept`" in text  # a continuation staged keeping the policy (and evaluation) it had
        policy = "kept" if kept else "selected" if (folder / "selection.json").exists() else "best"
        evaluated = (folder / "eval.json").exists()
        now = bool(re.search(r"stage_run RUN \S+ --evaluate", text)) if kept else evaluated
        expected = "\n".join(status_lines(folder, evaluated, policy=policy, evaluated_now=now))
        assert expected in text, folder


def test_each_staged_run_readme_says_how_far_its_run_went():
    """A staged README's first line gives the steps its staged log reached and whether that is the whole run; it
    used to say "in progress" for runs long stopped."""
    from scripts.stage_run import _rows, title_line

    staged = [r.parent for r in sorted(ROOT.glob("policies/*/*/README.md")) if "scripts.stage_run RUN" in r.read_text()]
    for folder in staged:
        config = json.loads((folder / "config.json").read_text())
        steps = int(_rows(folder / "log.csv")[-1]["env_steps"])
        expected = title_line(folder.name, config["task"], config["recipe"], steps, int(config["total_steps"]))
        assert (folder / "README.md").read_text().splitlines()[0] == expected, folder


def test_the_training_method_page_follows_from_the_studys_committed_summary():
    """docs/training_method/ and the reproduction page read one set of runs: its importance rows follow from the
    study's summary committed with the page, and its README is generated from its own summary."""
    from scripts.training_method_study import STUDY, _readme, importance_rows, study_of

    doc = json.loads((ROOT / "docs/training_method/summary.json").read_text())
    page = json.loads((ROOT / f"docs/reproduction/studies/{STUDY}.json").read_text())
    study = study_of()
    assert doc["importance"] == importance_rows(page, study), "run python -m scripts.training_method_study"
    assert set(doc["shifted_starts"]) == {s.name for s in study.settings if s.policy}
    assert doc["episodes"] == study.episodes
    assert (ROOT / "docs/training_method/README.md").read_text() == _readme(doc)


def test_readme_study_summary_is_generated_from_the_page():
    from scripts.readme_studies import BEGIN, END, PAGE, studies_block

    text = (ROOT / "README.md").read_text()
    block = text[text.index(BEGIN) : text.index(END) + len(END)]
    assert block == studies_block(json.loads(PAGE.read_text())), "run python -m scripts.readme_studies"


def test_training_readme_quotes_the_recorded_learner_speed():
    bench = json.loads((ROOT / "bench/recorded/sac_vs_sb3_session17.json").read_text())
    text = " ".join((ROOT / "training/README.md").read_text().split())
    assert (
        f"makes {bench['ours_updates_per_s']} updates/s where stable-baselines3 makes {bench['sb3_updates_per_s']} in "
        f"the same run ({bench['ratio']}x); the autograd update makes {bench['autograd_updates_per_s']} "
        f"({bench['autograd_ratio']}x)" in text
    )


def test_each_seeded_readme_says_how_its_policy_was_chosen_and_where_its_run_stopped():
    import re

    from scripts.ship_policy import SEEDED_STARTS, _state_steps, shipping_line

    for readme in sorted((ROOT / "policies/seeded").glob("*/README.md")):
        text = readme.read_text()
        chosen = re.search(r"The `([a-z]+)/` policy of that run", text).group(1)
        task = json.loads((readme.parent / "policy.json").read_text())["task"]
        starts = SEEDED_STARTS["recovery" if task == "recovery" else "gait"]
        stopped = _state_steps(readme.parent / "training_state.pt")
        assert shipping_line(f"seeded/{readme.parent.name}", chosen, stopped, starts) in text, readme
        assert f"latest state ({stopped} environment steps" in text, readme


def test_readme_quotes_the_recorded_executor_and_live_saliency_figures():
    text = " ".join((ROOT / "README.md").read_text().split())
    graph = json.loads((ROOT / "bench/recorded/graph_session11_idle_before_after.json").read_text())
    ratios = [graph[run]["graph_lockstep"]["lean_vs_rclpy_executor"] for run in ("after_1", "after_2")]
    assert f"it ran {ratios[0]}x and {ratios[1]}x as fast as rclpy's SingleThreadedExecutor" in text
    before = json.loads((ROOT / "bench/recorded/graph_realtime_idle.json").read_text())["live_saliency_ms_per_step"]
    now = [_recorded("graph_session18_idle.json")[r]["graph_realtime"] for r in ("run_1", "run_2")]
    cost = [r["live_saliency_ms_per_step"] for r in now]
    assert (
        f"(`graph_realtime`: median {cost[0]['median']} ms and {cost[1]['median']} ms, p99 {cost[0]['p99']} ms and "
        f"{cost[1]['p99']} ms in session 18's two idle runs" in text
    )
    assert f"{before['median']} ms and {before['p99']} ms on the machine before" in text
    live = [r["composed_with_live_saliency"]["period_jitter_ms"]["p99"] for r in now]
    goal = now[0]["goal"]["jitter_p99_ms"]
    assert min(live) > goal and f"jitter p99 was {live[0]} ms and {live[1]} ms, over the goal" in text


def test_training_readme_shows_the_scripted_gaits_table_as_generated():
    from scripts.scripted_gaits import table

    summary = json.loads((ROOT / "docs/scripted_gaits/summary.json").read_text())
    assert table(summary) in (ROOT / "training/README.md").read_text(), "run python -m scripts.scripted_gaits"


def test_the_scripted_trot_walks_as_its_summary_says_on_the_current_physics():
    """One cell of the table, rolled again: the summary is only as current as the simulator it was made on."""
    from scripts.scripted_gaits import open_loop

    summary = json.loads((ROOT / "docs/scripted_gaits/summary.json").read_text())
    stride, lift = summary["settings"][0]
    again = open_loop("trot", stride, lift)
    assert again == pytest.approx(summary["gaits"]["trot"][0], rel=1e-6), "run python -m scripts.scripted_gaits"


def _session13_lockstep(side: str, config: str, key: str) -> list[float]:
    last = _recorded("graph_session13_lockstep.json")
    rows = [last[r]["graph_lockstep"][config] for r in last if r.startswith(side + "_")]
    return [row[key] if key == "rtf" else row["per_step_ms"][key] for row in rows]


def _session13_physics_span() -> str:
    """Physics per control step of session 13's final code (its after rounds), 500 Hz separate and composed."""
    configs = ("filter_500hz", "filter_500hz_composed")
    return _span([p for c in configs for p in _session13_lockstep("after", c, "physics")])


def _session13_after_rtf() -> tuple[str, str]:
    return (
        _span(_session13_lockstep("after", "filter_500hz", "rtf")),
        _span(_session13_lockstep("after", "filter_500hz_composed", "rtf")),
    )


def _session18_physics(lock: list[dict]) -> list[float]:
    """Physics per control step in every lockstep configuration of session 18's runs."""
    return [
        run[k]["per_step_ms"]["physics"]
        for run in lock
        for k in run
        if isinstance(run[k], dict) and "per_step_ms" in run[k]
    ]


def test_bench_results_quote_the_session_18_graph_goals_from_their_file():
    runs = _recorded("graph_session18_idle.json")
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    lock = [runs[r]["graph_lockstep"] for r in ("run_1", "run_2")]
    real = [runs[r]["graph_realtime"] for r in ("run_1", "run_2")]

    def both(key: str) -> str:
        return f"{lock[0][key]['rtf']}x and {lock[1][key]['rtf']}x"

    assert f"{both('filter_500hz')} real time separate, {both('filter_500hz_composed')} composed" in text
    assert f"with the filters at 25 Hz {both('filter_25hz')}" in text
    ratios = " and ".join(str(run["filter_500hz_vs_25hz"]) for run in lock)
    assert f"(500 Hz against 25 Hz: {ratios})" in text
    sep13, comp13 = _session13_after_rtf()
    assert f"had physics at {_session13_physics_span()} ms and ran {sep13}x separate and {comp13}x composed" in text
    loads = [f"{runs[r]['graph_lockstep']['context']['load_average_at_start']:.2f}" for r in ("run_1", "run_2")]
    assert f"load average at the start, {loads[0]} and {loads[1]}, is that" in text
    assert f"same separate graph: {both('filter_500hz_rclpy_executor')}" in text
    assert f"LeanExecutor is {lock[0]['lean_vs_rclpy_executor']}x and {lock[1]['lean_vs_rclpy_executor']}x" in text
    slowest = min(t for t in lock[1]["filter_500hz"]["rtf_trials"])
    assert f"one separate trial of the second run ran at {slowest}x" in text
    physics = _session18_physics(lock)
    assert f"in {min(physics)}-{max(physics)} ms in the graph" in text
    for side in ("separate", "composed"):
        (a, b) = (r[side]["latency_ms"] for r in real)
        assert f"{side} {a['median']} ms and {a['p99']} ms, then {b['median']} ms and {b['p99']} ms" in text
        assert all(r[side]["steady_state_missed"] == 0 for r in real)
    jitter = [
        [r[s]["period_jitter_ms"]["p99"] for r in real] for s in ("separate", "composed", "composed_with_live_saliency")
    ]
    assert f"separate {jitter[0][0]} ms and {jitter[0][1]} ms, composed {jitter[1][0]} ms and {jitter[1][1]} ms" in text
    assert f"jitter p99 is {jitter[2][0]} ms and {jitter[2][1]} ms" in text
    # "met" stays true only while every goal figure is within its goal
    assert all(run[k]["rtf"] >= run["goal_rtf"] for run in lock for k in ("filter_500hz", "filter_500hz_composed"))
    goal = real[0]["goal"]
    for r in real:
        for side in ("separate", "composed"):
            assert r[side]["latency_ms"]["median"] < goal["latency_median_ms"]
            assert r[side]["period_jitter_ms"]["p99"] < goal["jitter_p99_ms"]


def test_readme_quotes_the_session_18_graph_figures_from_their_file():
    runs = _recorded("graph_session18_idle.json")
    text = " ".join((ROOT / "README.md").read_text().split())
    lock = [runs[r]["graph_lockstep"] for r in ("run_1", "run_2")]
    real = [runs[r]["graph_realtime"] for r in ("run_1", "run_2")]
    sep, comp = (
        (lock[0]["filter_500hz"]["rtf"], lock[1]["filter_500hz"]["rtf"]),
        (
            lock[0]["filter_500hz_composed"]["rtf"],
            lock[1]["filter_500hz_composed"]["rtf"],
        ),
    )
    assert (
        f"ran at {sep[0]}x and {sep[1]}x real time as separate processes and {comp[0]}x and {comp[1]}x composed" in text
    )
    med = {s: [r[s]["latency_ms"]["median"] for r in real] for s in ("separate", "composed")}
    assert (
        f"{med['separate'][0]} ms and {med['separate'][1]} ms separate, {med['composed'][0]} ms and "
        f"{med['composed'][1]} ms composed (goal 2 ms)" in text
    )
    assert "composed (goal 5x;" in text and lock[0]["goal_rtf"] == 5.0
    assert "with no answer missed" in text and all(r[s]["steady_state_missed"] == 0 for r in real for s in med)
    jitter = [r[s]["period_jitter_ms"]["p99"] for r in real for s in ("separate", "composed")]
    assert f"jitter p99 {min(jitter)}-{max(jitter)} ms (goal 2 ms)" in text
    ratios = [run["lean_vs_rclpy_executor"] for run in lock]
    assert f"{ratios[0]}x and {ratios[1]}x in session 18's runs" in text
    physics = _session18_physics(lock)
    assert f"physics at {_session13_physics_span()} ms against {min(physics)}-{max(physics)} ms here" in text
    sep13, comp13 = _session13_after_rtf()
    assert f"ran lockstep at {sep13}x separate and {comp13}x composed" in text
    slowest = min(lock[1]["filter_500hz"]["rtf_trials"])
    assert f"three trials; one trial of the second run's separate graph ran at {slowest}x" in text


def test_bench_results_quote_the_filter_rate_repeat_from_its_file():
    repeat = _recorded("graph_filter_rate_before_after.json")["repeat_on_same_machine_minutes_later"]
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    before, composed, separate = (
        repeat["before_filter_25hz_composed_rtf"],
        repeat["after_filter_500hz_composed_rtf"],
        repeat["after_filter_500hz_separate_rtf"],
    )
    assert (
        f"before {before}x composed with the 25 Hz filter, after {composed}x composed and {separate}x separate" in text
    )
    assert before > composed  # "the same order"


def test_the_deviations_table_says_which_policies_filter_at_which_rate():
    from a1_core.policy_metadata import PolicyMetadata

    rates: dict[str, set[float]] = {}
    for meta in sorted((ROOT / "policies").glob("**/policy.json")):
        family = meta.relative_to(ROOT / "policies").parts[0]
        loaded = PolicyMetadata.from_dict(json.loads(meta.read_text()), str(meta))
        rates.setdefault(family, set()).add(loaded.estimator.filter_rate_hz)
    assert rates["scratch"] == rates["crossq"] == {500.0}
    assert rates["seeded"] == rates["stand_full"] == {25.0}
    seeded = len(list((ROOT / "policies/seeded").glob("*/policy.json")))
    text = " ".join((ROOT / "docs/deviations.md").read_text().split())
    assert f"the {seeded} seeded policies and `policies/stand_full` filter once per 25 Hz control step" in text


@pytest.mark.parametrize(
    ("folder", "about"), [("physics_reevaluation", "PHYSICS"), ("heldout_reevaluation", "HELDOUT")]
)
def test_the_reevaluation_pages_are_their_summaries_rendered(tmp_path, folder, about):
    from scripts import reevaluate_policies

    source = ROOT / "docs" / folder
    reevaluate_policies.write_table(
        tmp_path, json.loads((source / "summary.json").read_text()), getattr(reevaluate_policies, about)
    )
    assert (tmp_path / "README.md").read_text() == (source / "README.md").read_text()


def test_bench_results_describe_the_events_executor_trial_as_recorded():
    from bench.graph import EVENTS_STOP_WAIT_S

    trial = _recorded("events_executor_session18.json")["trial"]
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    assert not trial["episode_finished"] and trial["rtf"] is None
    assert f"did not finish its {trial['episode_s']:g} s episode within {trial['limit_s']:g} s" in text
    assert not any(
        "a1_sim]" in line and "started" not in line and "mode lockstep" not in line for line in trial["sim_log_tail"]
    )
    assert "the simulator logged nothing after its start-up lines" in text
    assert trial["stop_wait_s"] == EVENTS_STOP_WAIT_S and trial["launcher_exit"] == -9
    assert f"had not stopped {trial['stop_wait_s']:g} s after its own SIGINT and was killed" in text
    left = {command.split(" -m ")[1].split()[0] for command in trial["nodes_left_running"]}
    assert left == {"a1_bag_transport.recorder_node", "a1_sim.sim_node"}
    assert "the recorder and the simulator outlived it until the trial killed them" in text


def test_bench_results_quote_the_learner_before_and_after_from_its_file():
    runs = _recorded("learner_before_after_session18.json")
    text = " ".join((ROOT / "bench/RESULTS.md").read_text().split())
    bench = {name: runs[name]["sac_vs_sb3"] for name in ("after_1", "before_1", "after_2")}
    assert runs["before"] == "15443c5" and runs["before_from_its_own_tree"]
    for key, words in (
        ("ratio", "the hand-written fast path"),
        ("autograd_ratio", "autograd update (the default since)"),
    ):
        a1, b, a2 = (bench[n][key] for n in ("after_1", "before_1", "after_2"))
        assert f"{words} {a1}x and {a2}x after, {b}x before" in text
    assert all(run["ratio"] < run["goal_ratio"] for run in bench.values())  # "met in neither"
    fast = [100 * (1 - bench[n]["ratio"] / bench["before_1"]["ratio"]) for n in ("after_1", "after_2")]
    grad = [
        100 * (bench[n]["autograd_ratio"] / bench["before_1"]["autograd_ratio"] - 1) for n in ("after_1", "after_2")
    ]
    assert f"the fast path stood {min(fast):.0f}-{max(fast):.0f}% lower" in text
    assert f"the autograd update {min(grad):.0f}-{max(grad):.0f}% higher" in text
    loads = [f"{bench[n]['context']['load_average_at_start']:.1f}" for n in ("after_1", "before_1", "after_2")]
    assert f"load average {loads[0]}, {loads[1]} and {loads[2]} at the rounds' starts" in text


def test_the_recovery_feedback_page_is_its_summary_rendered():
    from scripts import recovery_feedback

    folder = ROOT / "docs/recovery_key_feedback"
    committed = json.loads((folder / "summary.json").read_text())
    assert recovery_feedback.summarize() == committed  # the summary follows from the runs' committed files
    text = (folder / "README.md").read_text()
    assert recovery_feedback.render(committed) in text
    runs = committed["runs"]
    names = ("base_angular_velocity", "joint_velocity", "base_position", "foot_contact", "joint_torque")
    added = [runs["key + " + name.replace("_", " ")] for name in names]
    # "None of the five states tried is what the key-state run lacks": none passed the key state's best, nor stood
    assert all(r["first_above_key_best"] is None and r["test_poses"] == "0/3" and r["drops"] == "0/20" for r in added)
    prose = " ".join(text.split())
    assert (
        runs["full"]["first_above_key_best"] == 205_000
        and "the full state had passed the key state's best by 205k" in prose
    )
    walls = {}
    for name in names:
        with open(folder / f"key_plus_{name}_log.csv", newline="") as f:
            last = list(csv.DictReader(f))[-1]
        walls[name] = (int(last["env_steps"]), float(last["wall_s"]) / 3600)
    first, second, third, fourth, fifth = walls.values()
    assert f"{first[1]:.1f}" == f"{second[1]:.1f}" and f"{first[1]:.1f} h of wall time each" in prose
    assert f"the third at {third[0] / 1e6:.2f}M (alone, {third[1]:.1f} h)" in prose
    pair = f"the session-19 pair at {fourth[0] / 1e6:.2f}M and {fifth[0] / 1e6:.2f}M"
    assert f"{pair} (sharing the cores with other work: {fourth[1]:.1f} h and {fifth[1]:.1f} h)" in prose
    # the fitted key-state network's figures, and the teacher's
    distilled, full = committed["distilled"], runs["full"]
    assert (distilled["test_poses"], distilled["drops"]) == ("3/3", "17/20")
    assert "stands from all 3 test poses and from 17 of 20 random drops (the full-state policy itself: " in prose
    assert f"{full['test_poses']} and {full['drops']})" in prose
    assert f"puts {100 * distilled['teacher_key_share']:.1f}% of its attribution on those two states" in prose
    assert sorted(distilled["teacher_key_states"]) == ["gravity_vector", "joint_position"]
    stood, episodes = distilled["student_stood_at_end_last_round"].split("/")
    assert f"ended {stood} of the {episodes} random drops upright" in prose
    assert f"in each of {distilled['rounds']} rounds, {distilled['episodes'] // distilled['rounds']} episodes" in prose
    # the asymmetric run so far
    wider = runs["key, critics on the full state"]
    with open(folder / "key_full_critics_log.csv", newline="") as f:
        wall_h = float(list(csv.DictReader(f))[-1]["wall_s"]) / 3600
    best_added = max(r["best_return"] for r in added)
    assert wider["best_return"] > best_added and wider["first_above_key_best"] is not None
    assert (
        f"By {wider['steps']:,} steps ({wall_h:.1f} h of wall time, sharing the cores) it had passed the key state's "
        f"best ({committed['key_best']}) at {wider['first_above_key_best']:,} steps, the first run on the key states "
        f"to do so, and reached a best validation return of {wider['best_return']} (at {wider['best_step']:,} "
        f"steps), far above the best of every added-state run ({best_added} at most)" in prose
    )
    assert all(
        r["first_above_key_best"] is None for name, r in runs.items() if name.startswith("key") and r is not wider
    )
    assert (wider["test_poses"], wider["drops"]) == ("0/3", "0/20")
    snapshots = json.loads((ROOT / "policies/scratch/recovery_key_full_critics/first_success.json").read_text())
    assert snapshots["first_success"] is None and snapshots["from_steps"] == 0
    assert f"nor does any of its {len(snapshots['evaluated'])} snapshots from a test pose" in prose
    assert f"Stopped at {wider['steps']:,} steps in session 20" in prose
    # how they fail: upright but low
    keys = {name: r for name, r in runs.items() if name.startswith("key")}
    upright = [r["final_uprightness"] for name, r in keys.items() if name != "key + base position"]
    heights = [r["final_height"] for r in keys.values()]
    assert f"(s_phiN {min(upright)}-{max(upright)}; the one with base position " in prose
    assert f"{keys['key + base position']['final_uprightness']})" in prose
    assert f"s_hN (the final height over 0.25 m, at most 1) {min(heights)}-{max(heights)} against " in prose
    assert f"against {runs['full']['final_height']}. " in prose and max(heights) == wider["final_height"]
    reward = json.loads((folder / "reward/summary.json").read_text())["policies"]
    ends = [reward[f"policies/scratch/{n}"]["final_height_m"] for n in ("recovery_key_full_critics", "recovery_key")]
    assert f"its crouch higher ({ends[0]:.3f} m against {ends[1]:.3f} m" in prose


def test_the_trot_heading_page_is_its_summary_rendered_and_one_case_rolls_out_again():
    import numpy as np

    from scripts import heading_drift

    folder = ROOT / "docs/trot_heading"
    committed = json.loads((folder / "summary.json").read_text())
    assert list(committed["policies"]) == list(heading_drift.POLICIES)
    text = (folder / "README.md").read_text()
    assert heading_drift.render(committed) in text
    # the summary follows from the policies as committed: one start of the key-state trot, rolled out again
    policy = "policies/scratch/trot_key_sigma05"
    from a1_core.controller import PolicyController

    yaw, case, asymmetry = heading_drift.yaw_track(PolicyController.load(ROOT / policy), 3)
    figures = committed["policies"][policy]
    assert round(asymmetry, 4) == figures["mirror_asymmetry_rad"][3]
    assert [round(float(yaw[25 * s]), 2) for s in range(1, 11)] == figures["yaw_deg_each_second"][3]
    assert round(case["metrics"]["heading_error_deg"], 1) == figures["heading_error_deg"][3]
    assert round(case["metrics"]["max_yaw_drift_deg"], 1) == figures["max_yaw_drift_deg"][3]
    held = {p: r["heading_held"] for p, r in committed["policies"].items()}
    most = max(held.values())
    assert most < 10 and f"The most are {most}/10, by" in " ".join(text.split())
    assert sorted(p for p, n in held.items() if n == most) == [
        "policies/scratch/trot_key_initial_full_critics_sigma05",
        "policies/seeded/trot_full",
    ]
    framed_drift = np.median(
        committed["policies"]["policies/scratch/trot_key_initial_full_critics_sigma05"]["max_yaw_drift_deg"]
    )
    assert f"(its base turns a median {framed_drift:.1f} deg at most)" in " ".join(text.split())
    with_yaw = [
        p for p, r in committed["policies"].items() if r["yaw_feedback"] and not p.startswith("policies/seeded/")
    ]
    assert (
        all(held[p] == 0 for p in with_yaw) and held["policies/scratch/trot_key_initial_full_critics_sigma05_s1"] == 0
    )
    assert sum(
        committed["policies"][p]["successes"] == 10 for p in with_yaw
    ) + 1 == 3 and "though three of them meet" in " ".join(text.split())
    # the same starts as each policy's eval.json: the same counts there
    for name, r in committed["policies"].items():
        held = json.loads((ROOT / name / "eval.json").read_text())
        assert (r["successes"], r["heading_held"]) == (held["successes"], held["successes_heading_held"]), name
    # the prose's figures
    prose = " ".join(text.split())
    key, seeded = figures, committed["policies"]["policies/seeded/trot_key"]
    tracks = np.array(key["yaw_deg_each_second"])
    assert key["turning_right"] == 10 and "turns right from every start (10/10)" in prose
    assert f"{np.median(tracks[:, 0]):.1f} deg after 1 s, {np.median(tracks[:, 1]):.0f} deg after 2 s" in prose
    assert f"slower ({np.median(key['turn_rate_deg_s']):.1f} deg/s)" in prose
    assert f"({np.median(key['early_turn_rate_deg_s']):.1f} deg/s) it still pays" in prose
    assert f"{key['yaw_rate_term_at_median']['early']:.2f} of its most" in prose
    assert seeded["successes"] == 10 and f"{np.median(np.array(seeded['yaw_deg_each_second'])[:, -1]):.1f} deg" in prose
    wider = committed["policies"]["policies/scratch/trot_key_full_critics_sigma05"]
    at = np.array(wider["yaw_deg_each_second"])
    assert f"has a median yaw of {np.median(at[:, 3]):.1f} deg at 4 s, against {np.median(tracks[:, 3]):.1f}" in prose
    right = wider["turning_right"]
    assert f"left from {10 - right} starts and right from {right}" in prose
    rates = wider["turn_rate_deg_s"]
    assert f"at {np.median(rates):.1f} deg/s (median; {min(rates):.1f} to {max(rates):.1f})" in prose
    ends = np.abs(at[:, -1])
    assert f"ends {ends.min():.0f}-{ends.max():.0f} deg from its start heading" in prose
    assert f"meets the criterion {wider['successes']}/10" in prose
    assert f"still pays {wider['yaw_rate_term_at_median']['steady']:.2f} of its most at that rate" in prose
    asymmetry = {p: float(np.median(r["mirror_asymmetry_rad"])) for p, r in committed["policies"].items()}
    seeded_asymmetry = {round(asymmetry[f"policies/seeded/{n}"], 3) for n in ("trot_full", "trot_key")}
    assert len(seeded_asymmetry) == 1 and f"are {seeded_asymmetry.pop():.3f} rad from theirs" in prose
    scratch = [a for p, a in asymmetry.items() if not p.startswith("policies/seeded/")]
    assert f"the from-scratch trots {min(scratch):.3f}-{max(scratch):.3f} rad" in prose
    plain = asymmetry["policies/scratch/trot_key_sigma05"]
    wide = asymmetry["policies/scratch/trot_key_full_critics_sigma05"]
    assert plain > wide and f"{plain:.3f} rad and {np.median(tracks[:, -1]):.1f} deg after 10 s" in prose
    assert f"{wide:.3f} rad and {np.median(at[:, -1]):.1f} deg" in prose
    full = [asymmetry[f"policies/{f}/trot_full_sigma05"] for f in ("scratch", "crossq")]
    assert sorted(scratch)[-2:] == full[::-1] and f"({full[0]:.3f} rad SAC, {full[1]:.3f} CrossQ)" in prose
    # the trot trained with the velocity in the initial heading: nearly straight, though not symmetric
    framed = committed["policies"]["policies/scratch/trot_key_initial_full_critics_sigma05"]
    ends = np.array(framed["yaw_deg_each_second"])[:, -1]
    assert f"ends a median {np.median(ends):.1f} deg from its start heading after 10 s" in prose
    assert f"({ends.min():.1f} to {ends.max():.1f} over the 10 starts)" in prose
    rates = framed["turn_rate_deg_s"]
    assert framed["turning_right"] == 10 and "It still turns right from all 10 starts" in prose
    assert f"{np.median(rates):.1f} deg/s after 4 s (median; {min(rates):.1f} to {max(rates):.1f})" in prose
    errors = framed["heading_error_deg"]
    assert f"criterion {framed['successes']}/10, with heading errors of {min(errors):.1f}-{max(errors):.1f}" in prose
    mirror_loss = asymmetry["policies/scratch/trot_key_symmetry1_sigma05"]
    framed_asymmetry = asymmetry["policies/scratch/trot_key_initial_full_critics_sigma05"]
    assert f"{framed_asymmetry:.3f} rad from its mirror image, far less symmetric than the mirror-loss trot " in prose
    assert f"({mirror_loss:.3f})" in prose and framed_asymmetry > 10 * mirror_loss
    # the trot trained with the mirror-symmetry loss: its own mirror image, turning either way
    folder = "policies/scratch/trot_key_symmetry1_sigma05"
    symmetric = committed["policies"][folder]
    steps = json.loads((ROOT / folder / "policy.json").read_text())["produced_by"]["env_steps"]
    assert f"`--mirror-loss 1`, best/ at {round(steps / 1000)}k steps" in prose
    assert asymmetry[folder] < min(asymmetry[f"policies/seeded/{n}"] for n in ("trot_full", "trot_key"))
    assert f"{asymmetry[folder]:.3f} rad from its mirror image, nearer than the seeded trots" in prose
    assert f"keeps turning at {np.median(np.abs(symmetric['turn_rate_deg_s'])):.1f} deg/s" in prose
    right = symmetric["turning_right"]
    assert 0 < right < 10 and f"turning right after 4 s from {right} starts and left from {10 - right}" in prose
    ends = np.abs(np.array(symmetric["yaw_deg_each_second"])[:, -1])
    assert (
        f"{ends.min():.0f}-{ends.max():.0f} deg from its start heading after 10 s, {symmetric['successes']}/10" in prose
    )
    assert f"still pays {symmetric['yaw_rate_term_at_median']['steady']:.2f} of its most at the symmetric" in prose
    deviations = " ".join((ROOT / "docs/deviations.md").read_text().split())
    steady = symmetric["yaw_rate_term_at_median"]["steady"]
    assert f"pays {steady:.2f} of its most at the symmetric key-state trot's rate" in deviations


def test_the_session_19_throughput_against_stable_baselines3_is_quoted_from_its_file():
    bench = _recorded("paper_recipe_throughput_session19.json")
    sb3, two, overlap = bench["sb3_sac_2_threads"], bench["learner_2_threads"], bench["overlap_1_thread"]
    crossq, droq = bench["crossq_overlap_1_thread"], bench["droq_overlap_1_thread"]
    rate = "env_steps_per_s_end_to_end"
    for doc in ("training/README.md", "bench/RESULTS.md"):
        text = " ".join((ROOT / doc).read_text().split())
        assert f"SAC on the same trot environment {sb3[rate]} steps/s end to end" in text or (
            f"stable-baselines3 {sb3[rate]} steps/s end to end" in text
        ), doc
        assert f"{two[rate]} alternating" in text and f"{overlap[rate]} with `--overlap`" in text, doc
        assert f"{bench['end_to_end_ratio_paper_2_threads_vs_sb3']}x" in text, doc
        assert f"{bench['end_to_end_ratio_paper_overlap_vs_sb3']}x stable-baselines3" in text, doc
        assert f"CrossQ {crossq[rate]}" in text and f"{droq[rate]} steps/s" in text, doc
        assert f"{droq['hours_to_1M_steps']} h per 1M steps" in text, doc
    assert bench["droq_epoch_steps"] == bench["epoch_steps"] // 8


def test_the_recovery_reward_page_is_its_summary_rendered_and_one_policy_scores_the_same_again():
    from scripts import recovery_reward

    folder = ROOT / "docs/recovery_key_feedback/reward"
    committed = json.loads((folder / "summary.json").read_text())
    text = (folder / "README.md").read_text()
    assert recovery_reward.render(committed) in text
    assert list(committed["policies"]) == list(recovery_reward.POLICIES)
    again = recovery_reward.score("policies/scratch/recovery_key")
    assert again == {k: v for k, v in committed["policies"]["policies/scratch/recovery_key"].items() if k != "what"}
    runs = committed["policies"].values()
    full, fitted, critics, key = runs
    prose = " ".join(text.split())
    settled = ", ".join(f"{r['settled_reward_per_step']:.2f}" for r in (full, fitted))
    assert f"earn {settled.replace(', ', ' and ')} per step once settled" in prose
    assert f"at {critics['final_height_m']:.3f} m, {critics['settled_reward_per_step']:.2f}" in prose
    assert f"at {key['final_height_m']:.3f} m, {key['settled_reward_per_step']:.2f}" in prose
    whole = [f"{r['reward_per_step']:.2f}" for r in runs]
    assert f"Per 10 s episode: {whole[0]} and {whole[1]} against {whole[2]} and {whole[3]}" in prose
    heights = [f"{r['settled_terms']['height']:.3f}" for r in runs]
    assert f"the height term ({heights[0]} and {heights[1]} standing, {heights[2]} and {heights[3]} crouched" in prose
    assert all(r["settled_terms"]["foot_placement"] < 0.02 for r in runs)  # "No policy earns the foot-placement term"
    feedback = json.loads((ROOT / "docs/recovery_key_feedback/summary.json").read_text())["runs"]
    low = [r["final_height"] for name, r in feedback.items() if name.startswith("key")]
    assert f"s_hN {min(low)}-{max(low)} against the full state's {feedback['full']['final_height']})" in prose
    import numpy as np

    from training.rewards import PAPER_RECOVERY_WEIGHTS, PAPER_SCALE, SYMMETRIC_FEET_XY

    assert sum(PAPER_RECOVERY_WEIGHTS.values()) == 22 and PAPER_RECOVERY_WEIGHTS["height"] == 5  # "weight 5 of 22"
    assert PAPER_SCALE["foot_placement"] == 0.3 and np.array_equal(np.abs(SYMMETRIC_FEET_XY), [[0.18, 0.13]] * 4)
    spread = f"{full['final_foot_abs_y_m']:.3f} and {fitted['final_foot_abs_y_m']:.3f} m from the midline"
    assert spread in prose and min(full["final_foot_abs_y_m"], fitted["final_foot_abs_y_m"]) > 0.13
    feet = {f"{r['settled_feet_in_contact']:.2f}" for r in runs}
    assert feet == {"3.00"} and "all four policies stand on three feet (3.00 down on average)" in prose
    assert min(full["settled_reward_per_step"], fitted["settled_reward_per_step"]) > max(
        critics["settled_reward_per_step"], key["settled_reward_per_step"]
    )  # "Standing pays more than the crouch"
    assert critics["settled_terms"]["orientation"] > full["settled_terms"]["orientation"]
    assert critics["settled_terms"]["joint_torque"] > full["settled_terms"]["joint_torque"]


def test_the_bound_velocity_scale_row_quotes_the_velocity_term():
    from a1_core.tasks import get_task

    from training.rewards import phi

    text = " ".join((ROOT / "docs/deviations.md").read_text().split())
    bound, trot = get_task("bound").desired_velocity, get_task("trot").desired_velocity
    assert (bound, trot) == (1.0, 0.5)  # "the trot's sigma of 0.5 m/s at its 0.5 m/s target, scaled to ... 1.0 m/s"
    assert f"pays {phi(bound, 0.5):.0e} of its most for standing and {phi(bound - 0.5, 0.5):.2f} at 0.5 m/s" in text
    assert f"at 1.0 it pays {phi(bound, 1.0):.2f} standing and {phi(bound - 0.5, 1.0):.2f} at 0.5 m/s" in text


def _staged_trot(folder):
    """A staged trot's eval.json, its best/'s steps, each test start's speed and heading error, its snapshots'."""
    result = json.loads((folder / "eval.json").read_text())
    steps = json.loads((folder / "policy.json").read_text())["produced_by"]["env_steps"]
    speeds = [c["metrics"]["mean_forward_velocity"] for c in result["cases"]]
    turns = [c["metrics"]["heading_error_deg"] for c in result["cases"]]
    return result, steps, speeds, turns, json.loads((folder / "first_success.json").read_text())["evaluated"]


def test_the_scratch_family_table_quotes_the_full_critics_trot_and_the_bound_from_their_files():
    table = " ".join((ROOT / "policies/scratch/README.md").read_text().split())
    folder = ROOT / "policies/scratch/trot_key_full_critics_sigma05"
    result, steps, speeds, turns, snapshots = _staged_trot(folder)
    misses = [t for t, c in zip(turns, result["cases"], strict=True) if not c["success"]]
    assert f"its best/ at {round(steps / 1000)}k steps makes {result['successes']}/{result['episodes']}" in table
    assert f"({min(speeds):.2f}-{max(speeds):.2f} m/s, heading {min(turns):.1f}-{max(turns):.1f} deg off;" in table
    assert len(misses) == 7 and min(misses) > 15.0  # "the seven misses are all off by more than 15 deg"
    made = [s["successes"] for s in snapshots]
    assert f"its {len(snapshots)} snapshots make {min(made)}-{max(made)}/10, never 10/10" in table
    plain = json.loads((ROOT / "policies/scratch/trot_key_sigma05/first_success.json").read_text())["evaluated"]
    assert max(s["successes"] for s in plain) == 1  # "the run without full-state critics made at most 1/10"
    bound = ROOT / "policies/scratch/bound_full_sigma10"
    result = json.loads((bound / "eval.json").read_text())
    made_by = json.loads((bound / "policy.json").read_text())["produced_by"]
    config = json.loads((bound / "config.json").read_text())
    assert config["velocity_sigma"] == 1.0 and config["task"] == "bound"
    with open(bound / "log.csv", newline="") as f:
        last = list(csv.DictReader(f))[-1]
    assert (
        f"staged at {round(int(last['env_steps']) / 1000)}k steps: its validation episodes from the stand move at "
        in table
    )
    assert f"move at {float(last['test_velocity']):.1f} m/s" in table and made_by["env_steps"] <= int(last["env_steps"])
    speed = result["mean_metrics"]["mean_forward_velocity"]
    assert f"its best/ hardly moves ({speed:.3f} m/s, {result['successes']}/{result['episodes']})" in table
    training = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"by {round(int(last['env_steps']) / 1000)}k steps, but its best/ hardly moves from the held-out" in training
    assert f"moves at {float(last['test_velocity']):.1f} m/s from the stand" in training
    assert f"starts ({result['successes']}/{result['episodes']})" in training
    wider = json.loads((folder / "eval.json").read_text())
    assert (
        f"its best/ makes {wider['successes']}/{wider['episodes']} and none of its {len(snapshots)} snapshots"
        in (training)
        and max(made) < 10
    )


def test_the_trot_mirror_page_is_its_summary_rendered_and_a_staged_policy_rolls_out_again():
    from a1_core.controller import PolicyController

    from scripts import heading_drift, mirror_learning

    folder = ROOT / "docs/trot_mirror"
    committed = json.loads((folder / "summary.json").read_text())
    assert list(committed["runs"]) == list(mirror_learning.RUNS)
    assert mirror_learning.render(committed) in (folder / "README.md").read_text()
    for label, run in committed["runs"].items():
        staged = ROOT / run["staged"]
        assert run["staged"] == mirror_learning.RUNS[label][1]
        assert json.loads((staged / "policy.json").read_text())["produced_by"]["env_steps"] == run["staged_env_steps"]
        assert run["staged_measure"] == mirror_learning.medians(run["staged_starts"])
    run = committed["runs"]["key, mirrored samples"]
    yaw, _, asymmetry = heading_drift.yaw_track(PolicyController.load(ROOT / run["staged"]), 2)
    assert run["staged_starts"][2] == {
        "mirror_asymmetry_rad": round(asymmetry, 4),
        "abs_yaw_10s_deg": round(abs(yaw[-1]), 1),
    }


def test_the_mirror_loss_trot_is_quoted_from_its_files_and_its_page():
    import numpy as np

    result, steps, speeds, _, snapshots = _staged_trot(ROOT / "policies/scratch/trot_key_symmetry1_sigma05")
    page = " ".join((ROOT / "docs/trot_mirror/README.md").read_text().split())
    run = json.loads((ROOT / "docs/trot_mirror/summary.json").read_text())["runs"]["key, mirror loss 1"]
    by_k = {r["env_steps"] // 1000: r for r in run["snapshots"]}
    early = by_k[min(by_k, key=lambda k: abs(k - 100))]["mirror_asymmetry_rad"]
    late = [r for k, r in by_k.items() if k >= 250]
    asym = [r["mirror_asymmetry_rad"] for r in late]
    turned = [r["abs_yaw_10s_deg"] for r in late]
    assert (
        f"{early:.3f} rad by 100k steps, {min(asym):.3f}-{max(asym):.3f} from 250k to {round(max(by_k) / 10) * 10}k"
        in page
    )
    heading = json.loads((ROOT / "docs/trot_heading/summary.json").read_text())["policies"]
    seeded = min(
        float(np.median(heading[f"policies/seeded/{n}"]["mirror_asymmetry_rad"])) for n in ("trot_full", "trot_key")
    )
    assert max(asym) < seeded and f"nearer than the seeded trot's {seeded:.3f}" in page
    assert f"nearer than the seeded trots ({seeded:.3f})" in " ".join((ROOT / "training/README.md").read_text().split())
    assert f"{min(turned):.0f}-{max(turned):.0f} deg after 10 s over the same snapshots" in page
    assert all(s["successes"] == 0 for s in snapshots)  # "none better than 0/10"
    assert f"Its best/ ({round(steps / 1000)}k) walks at {min(speeds):.2f} to {max(speeds):.2f} m/s," in page
    assert f"m/s, {result['successes']}/{result['episodes']}; from the 10 test starts" in page
    right = heading["policies/scratch/trot_key_symmetry1_sigma05"]["turning_right"]
    assert f"it is turning right after 4 s from {right} and left from {10 - right}" in page
    training = " ".join((ROOT / "training/README.md").read_text().split())
    family = " ".join((ROOT / "policies/scratch/README.md").read_text().split())
    asymmetry_of_best = float(np.median(heading["policies/scratch/trot_key_symmetry1_sigma05"]["mirror_asymmetry_rad"]))
    span = f"{min(asym):.3f}-{max(asym):.3f} from 250k to {round(max(by_k) / 10) * 10}k"
    assert f"{early:.3f} rad from its mirror image by 100k steps and {span}" in training
    assert f"{min(turned):.0f}-{max(turned):.0f} deg after 10 s over those snapshots" in training
    assert f"turning right after 4 s from {right} of the 10 test starts and left from {10 - right}" in training
    assert f"(its best/ at {round(steps / 1000)}k: {min(speeds):.2f} to {max(speeds):.2f} m/s, 0/10)" in training
    log = (ROOT / "policies/scratch/trot_key_symmetry1_sigma05/log.csv").read_text().split()
    stopped = round(int(log[-1].split(",")[0]) / 10_000) * 10
    assert f"Stopped at {stopped}k, resumable from its light state" in training
    assert f"stopped at {stopped}k, resumable" in family
    assert f"its best/ at {round(steps / 1000)}k steps makes {result['successes']}/{result['episodes']}" in family
    assert f"({min(speeds):.2f} to {max(speeds):.2f} m/s), its {len(snapshots)} snapshots all 0/10" in family
    assert f"its own mirror image ({asymmetry_of_best:.3f} rad, nearer than the seeded trots)" in family


def test_the_trot_mirror_page_quotes_the_initial_heading_column_from_its_summary():
    run = json.loads((ROOT / "docs/trot_mirror/summary.json").read_text())["runs"][
        "key, critics on the full state, velocity in the initial heading"
    ]
    late = [r for r in run["snapshots"] if r["env_steps"] >= 400_000]
    page = " ".join((ROOT / "docs/trot_mirror/README.md").read_text().split())
    asymmetry, turned = [r["mirror_asymmetry_rad"] for r in late], [r["abs_yaw_10s_deg"] for r in late]
    assert f"Over its {len(late)} snapshots from 400k to {round(late[-1]['env_steps'] / 1000)}k" in page
    assert f"stays {min(asymmetry):.3f}-{max(asymmetry):.3f} rad from its mirror image" in page
    assert f"jumps between {min(turned):.1f} and {max(turned):.1f} deg" in page
    assert sum(r["successes"] == "10/10" for r in run["snapshots"]) == 2 and "Two of its snapshots" in page
    staged = run["staged_measure"]
    assert f"The staged one ({round(run['staged_env_steps'] / 1000)}k, chosen on the validation starts) is" in page
    staged_words = f"{staged['mirror_asymmetry_rad']:.3f} rad from its mirror image and {staged['abs_yaw_10s_deg']:.1f}"
    assert staged_words in page


def test_the_initial_heading_trot_is_quoted_from_its_files():
    folder = ROOT / "policies/scratch/trot_key_initial_full_critics_sigma05"
    result, steps, speeds, turns, snapshots = _staged_trot(folder)
    config = json.loads((folder / "config.json").read_text())
    assert (config["velocity_frame"], config["critic_states"], config["states"]) == ("initial", "full", "key")
    family = " ".join((ROOT / "policies/scratch/README.md").read_text().split())
    report = json.loads((folder / "first_success.json").read_text())
    first, met = report["first_success"], [s for s in snapshots if s["successes"] == s["episodes"]]
    assert report["every_snapshot"] and report["met_by"] == len(met) == 2
    assert f"its {round(first['env_steps'] / 1000)}k snapshot first made 10/10 ({first['wall_time_h']:.2f} h" in family
    assert f"{len(met)} of its {len(snapshots)} snapshots make 10/10" in family
    others = [s["successes"] for s in snapshots if s not in met]
    assert f"the others {min(others)}-{max(others)}/10" in family
    selection = json.loads((folder / "selection.json").read_text())
    assert selection["split"] == "validation" and selection["selected"]["env_steps"] == steps
    assert f"the policy here is its {round(steps / 1000)}k snapshot, chosen on the validation starts" in family
    assert f"makes {result['successes']}/{result['episodes']} ({min(speeds):.2f}-{max(speeds):.2f} m/s" in family
    assert f"heading {min(turns):.1f}-{max(turns):.1f} deg off)" in family and result["successes"] == 10
    full_critics = json.loads((ROOT / "policies/scratch/trot_key_full_critics_sigma05/first_success.json").read_text())
    assert max(s["successes"] for s in full_critics["evaluated"]) < 10 and full_critics["first_success"] is None
    training = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"its snapshot at {first['env_steps']} steps makes 10/10 on the held-out test starts, after" in training
    assert f"{first['wall_time_h']:.2f} h of the run's clock" in training
    at = " and ".join(f"{round(s['env_steps'] / 1000)}k" for s in met)
    assert f"{len(met)} of its {len(snapshots)} snapshots make 10/10 (at {at})" in training
    most = max(s["successes"] for s in full_critics["evaluated"])
    assert f"the run without the frame made at most {most}/10 in {len(full_critics['evaluated'])} snapshots" in training
    stopped = round(int((folder / "log.csv").read_text().split()[-1].split(",")[0]) / 1000)
    assert f"Stopped at {stopped}k steps in session 23" in training and f"stopped at {stopped}k in session 23" in family
    readme = " ".join((ROOT / "README.md").read_text().split())
    quoted = f"(10/10 held-out starts, first at {first['wall_time_h']:.2f} h; only {len(met)} of its {len(snapshots)}"
    assert quoted in readme
    deviations = " ".join((ROOT / "docs/deviations.md").read_text().split())
    assert f"though in only {len(met)} of its {len(snapshots)} snapshots" in deviations
    assert f"without the frame none of {len(full_critics['evaluated'])} did" in deviations


def test_the_initial_heading_trot_without_full_critics_is_quoted_from_its_files():
    folder = ROOT / "policies/scratch/trot_key_initial_sigma05"
    result, steps, speeds, turns, snapshots = _staged_trot(folder)
    config = json.loads((folder / "config.json").read_text())
    assert (config["velocity_frame"], config["states"], config.get("critic_states")) == ("initial", "key", None)
    report = json.loads((folder / "first_success.json").read_text())
    assert report["every_snapshot"] and report["first_success"] is None and report["met_by"] == 0
    made = [s["successes"] for s in snapshots]
    first, last = round(snapshots[0]["env_steps"] / 1000), round(snapshots[-1]["env_steps"] / 1000)
    family = " ".join((ROOT / "policies/scratch/README.md").read_text().split())
    assert f"none of its {len(snapshots)} snapshots from {first}k to {last}k steps makes 10/10" in family
    assert f"(at most {max(made)}/10, all of the nonzero ones from 1000k on;" in family
    assert min(s["env_steps"] for s in snapshots if s["successes"]) >= 1_000_000
    assert f"its best/ at {round(steps / 1000)}k steps makes {result['successes']}/{result['episodes']}" in family
    assert f"({min(speeds):.2f}-{max(speeds):.2f} m/s, heading {min(turns):.1f}-{max(turns):.1f} deg off)" in family
    framed_run = ROOT / "policies/scratch/trot_key_initial_full_critics_sigma05"
    framed = json.loads((framed_run / "first_success.json").read_text())
    assert f"made 10/10 from {round(framed['first_success']['env_steps'] / 1000)}k (the row below)" in family
    stopped = round(int((folder / "log.csv").read_text().split()[-1].split(",")[0]) / 1000)
    assert f"stopped at {stopped}k in session 24, resumable from its light state" in family
    import numpy as np

    heading = json.loads((ROOT / "docs/trot_heading/summary.json").read_text())["policies"]
    yaw = np.array(heading["policies/scratch/trot_key_initial_sigma05"]["yaw_deg_each_second"])
    rate = np.median(heading["policies/scratch/trot_key_initial_sigma05"]["turn_rate_deg_s"])
    quoted = f"median {np.median(yaw[:, 3]):.1f} deg off its start heading after 4 s and {np.median(yaw[:, 9]):.1f}"
    assert quoted in family and f"it turns at a median {rate:.1f} deg/s" in family
    training = " ".join((ROOT / "training/README.md").read_text().split())
    assert f"has none of its {len(snapshots)} snapshots from {first}k to {last}k steps at 10/10" in training
    assert f"(at most {max(made)}/10), and its best/ at {round(steps / 1000)}k steps ends" in training
    assert f"{min(turns):.1f}-{max(turns):.1f} deg off its start heading" in training
    assert f"Stopped at {stopped}k steps in session 24" in training


def test_the_mirrored_trot_is_quoted_from_its_files_and_its_page():
    import numpy as np

    result, steps, speeds, turns, snapshots = _staged_trot(ROOT / "policies/scratch/trot_key_mirror_sigma05")
    made = [s["successes"] for s in snapshots]
    table = " ".join((ROOT / "policies/scratch/README.md").read_text().split())
    assert f"its best/ at {round(steps / 1000)}k steps makes {result['successes']}/{result['episodes']}" in table
    assert f"({min(speeds):.2f}-{max(speeds):.2f} m/s, heading {min(turns):.1f}-{max(turns):.1f} deg off)" in table
    assert f"its {len(snapshots)} snapshots make at most {max(made)}/10" in table
    page = " ".join((ROOT / "docs/trot_mirror/README.md").read_text().split())
    assert f"Its best/ ({round(steps / 1000)}k) walks at {min(speeds):.2f}-{max(speeds):.2f} m/s" in page
    assert f"{min(turns):.1f}-{max(turns):.1f} deg off it" in page
    best = max(snapshots, key=lambda s: s["successes"])
    assert f"(at most {best['successes']}/10, at {round(best['env_steps'] / 1000)}k)" in page
    runs = json.loads((ROOT / "docs/trot_mirror/summary.json").read_text())["runs"]
    mirrored, wider = (
        {r["env_steps"] // 1000: r for r in runs[k]["snapshots"]}
        for k in ("key, mirrored samples", "key, critics on the full state")
    )
    at = {
        n: (mirrored[min(mirrored, key=lambda s: abs(s - n))], wider[min(wider, key=lambda s: abs(s - n))])
        for n in (200, 500)
    }
    (m200, w200), (m500, w500) = at[200], at[500]
    assert (
        f"{m200['mirror_asymmetry_rad']:.3f} against {w200['mirror_asymmetry_rad']:.3f} rad at 200k, "
        f"{m500['mirror_asymmetry_rad']:.3f} against {w500['mirror_asymmetry_rad']:.3f} at 500k" in page
    )
    by_step = {r["env_steps"] // 25_000: r["mirror_asymmetry_rad"] for r in runs["key, mirrored samples"]["snapshots"]}
    theirs_by_step = {
        r["env_steps"] // 25_000: r["mirror_asymmetry_rad"] for r in runs["key, critics on the full state"]["snapshots"]
    }
    compared = [k for k in by_step if k >= 8 and k in theirs_by_step]  # the snapshots from 200k on
    fewer = sum(by_step[k] < theirs_by_step[k] for k in compared)
    assert f"(at {fewer} of the {len(compared)} snapshots from 200k to 800k)" in page
    assert (
        f"at {fewer} of {len(compared)} snapshots from 200k to 800k, but no nearer its mirror image after 500k" in table
    )
    assert max(mirrored) == 801 and fewer >= 0.9 * len(compared)
    late, late_theirs = (
        [r["mirror_asymmetry_rad"] for k, r in runs_at.items() if 500 <= k <= 812] for runs_at in (mirrored, wider)
    )
    assert f"falling: {min(late):.3f}-{max(late):.3f} rad from 500k to 800k" in page
    deviations = " ".join((ROOT / "docs/deviations.md").read_text().split())
    assert f"stayed {min(late):.3f}-{max(late):.3f} rad from its own mirror image after 500k steps" in deviations
    assert f"against the full-critics run's {min(late_theirs):.3f}-{max(late_theirs):.3f} over the same steps" in page
    later = [r["mirror_asymmetry_rad"] for k, r in wider.items() if k >= 300]
    assert f"levelled off at {min(later):.2f}-{max(later):.2f} rad from 300k to 1.0M" in page
    turned = [r["abs_yaw_10s_deg"] for k, r in mirrored.items() if k >= 300]
    assert f"{min(turned):.0f}-{max(turned):.0f} deg after 10 s from 300k to 800k" in page
    assert f"turned {min(turned):.0f}-{max(turned):.0f} deg in 10 s" in deviations
    theirs = [r["abs_yaw_10s_deg"] for k, r in wider.items() if 300 <= k <= 812]
    assert f"(the full-critics run {min(theirs):.0f}-{max(theirs):.0f})" in page
    heading = json.loads((ROOT / "docs/trot_heading/summary.json").read_text())["policies"]
    row = heading["policies/scratch/trot_key_mirror_sigma05"]
    prose = " ".join((ROOT / "docs/trot_heading/README.md").read_text().split())
    tracks = np.array(row["yaw_deg_each_second"])
    assert f"is {np.median(row['mirror_asymmetry_rad']):.3f} rad from its mirror" in prose
    assert f"{np.median(tracks[:, -1]):.1f} deg after 10 s, left from {10 - row['turning_right']} starts" in prose


def test_the_irrelevant_information_page_is_its_summary_rendered_and_quotes_it():
    from scripts import irrelevant_information as ii

    folder = ROOT / "docs/irrelevant_information"
    summary = json.loads((folder / "summary.json").read_text())
    text = (folder / "README.md").read_text()
    assert ii.render(summary) in text
    assert summary["policy"] == ii.POLICY and list(summary["inputs"]) == list(ii.INPUT_SETS)
    prose = " ".join(text.split())
    full, foot, phase = (summary["inputs"][k] for k in ("irrelevant states + phase", "foot position", "phase"))
    net, lin = full["network"], full["ridge"]
    assert (
        f"joint position at {net['joint_position']:.3f}, gravity vector at {net['gravity_vector']:.3f} and base "
        f"linear velocity at {net['base_linear_velocity']:.3f} (network)" in prose
    )
    assert f"{lin['joint_position']:.3f}, {lin['gravity_vector']:.3f} and {lin['base_linear_velocity']:.3f}." in prose
    assert (
        f"joint position at {foot['network']['joint_position']:.3f} (linearly {foot['ridge']['joint_position']:.3f})"
        in prose
    )
    p = phase["network"]
    assert f"{p['joint_position']:.3f}, {p['gravity_vector']:.3f} and {p['base_linear_velocity']:.3f}." in prose
    shares = [ii.beyond_phase(summary, "irrelevant states + phase", k) for k in summary["key_states"]]
    assert "explains {:.1%} for joint position, {:.1%} for the gravity vector and {:.1%}".format(*shares) in prose
    assert f"{summary['fit_samples']} control steps" in prose and f"({summary['score_samples']} steps)" in prose
    # the irrelevant-state trot's figures, as the reproduction page gives them
    page = json.loads((ROOT / "docs/reproduction/reproduction.json").read_text())
    row = next(
        r for r in page["rows"] if r["figure"] == "irrelevant-state forward velocity, trot" and r["family"] == "scratch"
    )
    share, speeds = row["project"].split(" (")[0], row["project"].split(" (")[1].split(" against ")[0]
    assert f"walking at {speeds} m/s, {share} of the full state's speed" in prose and f"made {row['paper']}" in prose


def test_the_second_seed_of_the_initial_heading_trot_is_quoted_from_its_files():
    folder = ROOT / "policies/scratch/trot_key_initial_full_critics_sigma05_s1"
    result, steps, speeds, turns, snapshots = _staged_trot(folder)
    config = json.loads((folder / "config.json").read_text())
    assert (config["velocity_frame"], config["critic_states"], config["states"], config["seed"]) == (
        "initial", "full", "key", 1,
    )  # fmt: skip
    report = json.loads((folder / "first_success.json").read_text())
    first, met = report["first_success"], [s for s in snapshots if s["successes"] == s["episodes"]]
    assert report["every_snapshot"] and report["met_by"] == len(met)
    selection = json.loads((folder / "selection.json").read_text())
    assert selection["split"] == "validation" and selection["selected"]["env_steps"] == steps == first["env_steps"]
    k = round(first["env_steps"] / 1000)
    family = " ".join((ROOT / "policies/scratch/README.md").read_text().split())
    assert f"its {k}k snapshot first made 10/10 ({first['wall_time_h']:.2f} h of the run's clock" in family
    others = [s["successes"] for s in snapshots if s not in met]
    assert f"{len(met)} of its {len(snapshots)} snapshots make 10/10" in family
    assert f"the others {min(others)}-{max(others)}/10; the policy here is that {k}k snapshot" in family
    assert f"makes {result['successes']}/{result['episodes']} ({min(speeds):.2f}-{max(speeds):.2f} m/s" in family
    assert f"heading {min(turns):.1f}-{max(turns):.1f} deg off)" in family and result["successes"] == 10
    training = " ".join((ROOT / "training/README.md").read_text().split())
    assert (
        f"first makes 10/10 with its snapshot at {first['env_steps']} steps, after {first['wall_time_h']:.2f} h"
        in training
    )
    at = " and ".join(f"{round(s['env_steps'] / 1000)}k" for s in met)
    assert f"{len(met)} of its {len(snapshots)} snapshots make 10/10 (at {at})" in training
    swing = [s["successes"] for s in snapshots if s["env_steps"] >= 300_000]
    quoted = (
        f"{swing[0]}/10 at {round(snapshots[-len(swing)]['env_steps'] / 1000)}k, then "
        + ", ".join(f"{n}/10" for n in swing[1:-1])
        + f" and {swing[-1]}/10."
    )
    assert quoted in training
    assert f"The staged policy is its {k}k snapshot" in training
    stopped = round(int((folder / "log.csv").read_text().split()[-1].split(",")[0]) / 1000)
    assert f"stopped at {stopped}k in session 25, resumable from its light state" in family
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert (
        f"(`trot_key_initial_full_critics_sigma05_s1`) met it too, first at {first['wall_time_h']:.2f} h, "
        "but walks an arc" in readme
    )
    assert f"({min(speeds):.2f}-{max(speeds):.2f} m/s, heading {min(turns):.1f}-{max(turns):.1f} deg off)" in training
    import numpy as np

    heading = json.loads((ROOT / "docs/trot_heading/summary.json").read_text())["policies"]
    for seed, name in ((1, "trot_key_initial_full_critics_sigma05_s1"), (0, "trot_key_initial_full_critics_sigma05")):
        track = heading[f"policies/scratch/{name}"]
        yaw10, rate = abs(np.median(np.array(track["yaw_deg_each_second"])[:, 9])), np.median(track["turn_rate_deg_s"])
        if seed == 1:
            assert f"its yaw is a median {yaw10:.1f} deg off its start heading after 10 s" in training
            assert f"turning at a median {abs(rate):.1f} deg/s from 4 s on" in family
        else:
            assert f"where seed 0's is {yaw10:.1f} deg off and turns at {abs(rate):.1f} deg/s" in training
            assert f"(seed 0: {yaw10:.1f} deg, {abs(rate):.1f} deg/s;" in family
    # the wall time includes the pause for the test suite: the clock jumps by more than the steps take
    hours = [s["wall_time_h"] for s in snapshots]
    assert max(b - a for a, b in zip(hours, hours[1:], strict=False)) > 0.4


def test_the_full_state_initial_heading_trot_is_quoted_from_its_files():
    import numpy as np

    folder = ROOT / "policies/scratch/trot_full_initial_sigma05"
    result, steps, speeds, turns, snapshots = _staged_trot(folder)
    config = json.loads((folder / "config.json").read_text())
    assert (config["velocity_frame"], config["states"], config["seed"]) == ("initial", "full", 0)
    assert config.get("critic_states") in (None, "", config["states"])  # no asymmetric critics
    report = json.loads((folder / "first_success.json").read_text())
    first, met = report["first_success"], [s for s in snapshots if s["successes"] == s["episodes"]]
    assert report["every_snapshot"] and report["met_by"] == len(met)
    selection = json.loads((folder / "selection.json").read_text())
    assert selection["split"] == "validation" and selection["selected"]["env_steps"] == steps
    k, sk = round(first["env_steps"] / 1000), round(steps / 1000)
    others = [s["successes"] for s in snapshots if s not in met]
    run_of = [round(s["env_steps"] / 1000) for s in met]
    assert run_of == [
        round(s["env_steps"] / 1000) for s in snapshots[snapshots.index(met[0]) :][: len(met)]
    ]  # in a row
    stopped = round(int((folder / "log.csv").read_text().split()[-1].split(",")[0]) / 1000)
    family = " ".join((ROOT / "policies/scratch/README.md").read_text().split())
    assert (
        f"its {k}k snapshot first made 10/10 ({first['wall_time_h']:.2f} h of the run's clock, with no pause" in family
    )
    assert (
        f"{len(met)} of its {len(snapshots)} snapshots make 10/10, all in a row ({run_of[0]}k to {run_of[-1]}k;"
        in family
    )
    assert f"the others {min(others)}-{max(others)}/10" in family
    assert f"the policy here is its {sk}k snapshot" in family and result["successes"] == result["episodes"] == 10
    assert (
        f"makes 10/10 ({min(speeds):.2f}-{max(speeds):.2f} m/s, heading {min(turns):.1f}-{max(turns):.1f} deg off)"
        in family
    )
    assert f"stopped at {stopped}k in session 27, resumable from its light state" in family
    after = [s["successes"] for s in snapshots if s["env_steps"] > met[-1]["env_steps"]]
    zero_from = next(s for s in snapshots if s["env_steps"] > met[-1]["env_steps"] and s["successes"] == 0)
    assert all(s["successes"] == 0 for s in snapshots if s["env_steps"] >= zero_from["env_steps"])
    assert f"falling to 0/10 from {round(zero_from['env_steps'] / 1000)}k" in family
    training = " ".join((ROOT / "training/README.md").read_text().split())
    assert (
        f"with its snapshot at {first['env_steps']} steps, after {first['wall_time_h']:.2f} h of the run's clock"
        in training
    )
    assert (
        f"{len(met)} of its {len(snapshots)} snapshots make 10/10, all in a row ({run_of[0]}k to {run_of[-1]}k)"
        in training
    )
    tail = after[: after.index(0) + 1]
    quoted = (
        ", ".join(f"{n}/10" for n in tail[:-1]) + f" and {tail[-1]}/10 from {round(zero_from['env_steps'] / 1000)}k"
    )
    assert f"then {quoted} to the stop at {stopped}k" in training
    assert f"The staged policy is its {sk}k snapshot" in training
    assert f"({min(speeds):.2f}-{max(speeds):.2f} m/s, heading {min(turns):.1f}-{max(turns):.1f} deg off)" in training
    track = json.loads((ROOT / "docs/trot_heading/summary.json").read_text())["policies"][
        f"policies/scratch/{folder.name}"
    ]
    yaw = np.median(np.array(track["yaw_deg_each_second"]), axis=0)
    rate = float(np.median(track["turn_rate_deg_s"]))
    assert yaw[3] < 0 < yaw[9] and rate > 0 and track["turning_right"] == 0  # right first, then left
    assert (
        f"{abs(yaw[3]):.1f} deg to the right of its start heading after 4 s and {yaw[9]:.1f} deg to the left"
        in training
    )
    assert f"turning left at a median {rate:.1f} deg/s from 4 s on" in training
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert f"(`trot_full_initial_sigma05`) met it first at {first['wall_time_h']:.2f} h, the soonest here" in readme
    runs = json.loads((ROOT / "docs/recipe_comparison/summary.json").read_text())["runs"]
    firsts = [r["first_success"]["wall_h"] for r in runs if r.get("first_success")]
    assert min(firsts) == first["wall_time_h"]  # "the soonest here"


def test_the_snapshot_averaging_page_is_quoted_from_its_summary():
    run = json.loads((ROOT / "docs/snapshot_averaging/summary.json").read_text())["runs"]
    assert list(run) == ["trot_full_initial_sigma05_s0_w4"]
    run = run["trot_full_initial_sigma05_s0_w4"]
    page = " ".join((ROOT / "docs/snapshot_averaging/README.md").read_text().split())
    single, averaged = run["single"], run["averaged"]
    assert f"was averaged with a window of {run['window']} over its 26 snapshots" in page
    assert f"Over the {run['snapshots']} compared, the averages meet the criterion at {averaged['met_by']}" in page
    assert f"and the snapshots at {single['met_by']}" in page
    a, s = round(averaged["first_met_at_steps"] / 1000), round(single["first_met_at_steps"] / 1000)
    between = [
        r for r in run["rows"] if single["first_met_at_steps"] <= r["env_steps"] < averaged["first_met_at_steps"]
    ]
    assert f"first meet it at {a}k steps, {('two' if len(between) == 2 else len(between))} snapshots after" in page
    assert f"the snapshots do ({s}k)" in page
    rows = {round(r["env_steps"] / 1000): r for r in run["rows"]}
    span = [526, 551, 576, 601]
    assert all(k in rows for k in span)
    assert ", ".join(str(rows[k]["single"]) for k in span[:-1]) + f" and {rows[601]['single']} of 10" in page
    assert (
        "averages make " + ", ".join(str(rows[k]["averaged"]) for k in span[:-1]) + f" and {rows[601]['averaged']}"
        in page
    )
    assert all(rows[k]["averaged"] == 0 for k in (627, 637)) and "(627k and 637k) the averages make 0/10" in page
    assert f'("changes" {averaged["changes"]} against {single["changes"]})' in page
    scores = json.loads(
        (ROOT / "docs/snapshot_averaging/per_run/trot_full_initial_sigma05_s0_w4/single_first_success.json").read_text()
    )
    assert len(scores["evaluated"]) == 26


def test_the_heading_held_counts_are_quoted_from_each_trots_evaluation():
    """training/README.md's paragraph on holding the heading: each count and range from the policy's eval.json."""
    text = " ".join((ROOT / "training/README.md").read_text().split())
    paragraph = text[text.index("**Holding the heading**") :][:2000]

    def figures(folder: str) -> tuple[int, int, str]:
        result = json.loads((ROOT / "policies" / folder / "eval.json").read_text())
        if "successes_heading_held" not in result:  # it no longer reproduces, so it got no new fields; it holds
            return result["successes"], result["successes"], ""  # its heading in no more than it succeeds in
        drift = [c["metrics"]["max_yaw_drift_deg"] for c in result["cases"]]
        return result["successes"], result["successes_heading_held"], f"{min(drift):.0f}-{max(drift):.0f} deg"

    trots = sorted(p.parent for p in ROOT.glob("policies/*/trot*/eval.json"))
    held = [figures(f"{p.parent.name}/{p.name}")[1] for p in trots]
    assert max(held) < 10 and "no trot here holds its heading in all ten" in paragraph
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert f"holds it on all 10 test starts (at most {max(held)}/10; training/README.md)" in readme
    for name, quoted in {
        "trot_key_initial_full_critics_sigma05": "holds it in {held} (its base turns at most {drift} in an episode)",
        "trot_full_sigma05": "`trot_full_sigma05` in {held} ({drift})",
        "trot_key_initial_full_critics_sigma05_s1": "`trot_key_initial_full_critics_sigma05_s1` in {held} ({drift})",
        "trot_full_initial_sigma05": "`trot_full_initial_sigma05` in {held} ({drift})",
    }.items():
        successes, count, drift = figures(f"scratch/{name}")
        assert successes == 10 and quoted.format(held=count, drift=drift) in paragraph, name
    scratch_tens = [p.name for p in trots if p.parent.name == "scratch" and figures(f"scratch/{p.name}")[0] == 10]
    assert len(scratch_tens) == 4  # the four named: every from-scratch trot that makes 10/10
    report = json.loads((ROOT / "policies/scratch/trot_full_initial_sigma05/first_success.json").read_text())
    rows = report["evaluated"]
    most = max(rows, key=lambda r: r["successes_heading_held"])
    assert report["stricter"]["successes_heading_held"] == {"first": None, "met_by": 0}
    assert f"none of `trot_full_initial_sigma05`'s {len(rows)} holds its heading on all 10 test starts" in paragraph
    assert (
        f"holds it on is {most['successes_heading_held']} (its {round(most['env_steps'] / 1000)}k snapshot" in paragraph
    )
    seeded = {n: figures(f"seeded/{n}")[1] for n in ("trot_key", "trot_full")}
    assert f"`trot_key` holds it in {seeded['trot_key']} and `trot_full` in {seeded['trot_full']}" in paragraph


def test_the_evaluation_refresh_page_is_quoted_from_its_report():
    found = json.loads((ROOT / "docs/evaluation_refresh/summary.json").read_text())["policies"]
    text = " ".join((ROOT / "docs/evaluation_refresh/README.md").read_text().split())
    exact = [n for n, r in found.items() if not r["differences"] and r["largest_gap"] <= 1e-12]
    within = {n: r["largest_gap"] for n, r in found.items() if not r["differences"] and r["largest_gap"] > 1e-12}
    failed = sorted(n for n, r in found.items() if r["differences"])
    assert f"{len(found)} evaluations compared: {len(exact)} reproduce exactly" in text
    widest = max(within, key=within.__getitem__)
    assert (
        f"{len(within)} to within 2% (the largest gap {within[widest]:.4f}, `{widest}`), and {len(failed)} do not"
        in text
    )
    for name in failed:
        assert f"`{name}`" in text
        assert not json.loads((ROOT / name / "eval.json").read_text()).get("fields_added"), name  # kept as it was
    for name in exact + list(within):  # each refreshed file holds the gap it was refreshed with
        result = json.loads((ROOT / name / "eval.json").read_text())
        if "successes_heading_held" in result:
            assert result["fields_added"]["largest_gap"] == pytest.approx(found[name]["largest_gap"], abs=1e-12), name
    diffs = {n: " ".join(found[n]["differences"]) for n in failed}
    assert "cases[2].metrics.s_v: 0.3967" in diffs["policies/scratch/trot_full"] and "s_v 0.397 -> 0.380" in text
    assert "cases[8].metrics.s_v: 0.02717" in diffs["policies/seeded/bound_key"] and "s_v 0.0272 -> 0.0278" in text
    assert "stand_times[8]: nan -> 3.6" in diffs["policies/seeded/recovery_irrelevant"]
    for name in ("seeded/trot_key", "seeded/pace_key", "seeded/recovery_full", "seeded/recovery_full_s1"):
        assert f"policies/{name}" in exact


def test_the_family_page_quotes_the_recovery_key_full_critics_continuation_from_its_log():
    folder = ROOT / "policies/scratch/recovery_key_full_critics"
    with open(folder / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["env_steps"]) for r in rows]
    assert steps == sorted(steps) and steps[0] == 5000  # the joined log: from the first epoch, once each
    resumed = [r for r in rows if int(r["env_steps"]) > 610000]
    actor_back = next(int(r["env_steps"]) for r in resumed if r["actor_loss"] != "nan")
    low = min(resumed, key=lambda r: float(r["test_return"]))
    late = [float(r["test_return"]) for r in resumed if int(r["env_steps"]) >= 750000]
    best = json.loads((folder / "policy.json").read_text())["produced_by"]
    row = next(
        line
        for line in (ROOT / "policies/scratch/README.md").read_text().splitlines()
        if "`recovery_key_full_critics` |" in line
    )
    assert f"the critics trained alone to {actor_back // 1000}k" in row
    assert f"fell to {float(low['test_return']):.0f} when the actor resumed" in row
    assert f"came back to {min(late):.0f}-{max(late):.0f} from 750k on" in row
    first_above = next(int(r["env_steps"]) for r in resumed if float(r["test_return"]) > 1984.3)
    assert f"first above the old best's 1984.3 at {first_above // 1000}k" in row
    assert f"stopped at {steps[-1] // 1000}k" in row and f"the weights made at {best['env_steps'] // 1000}k" in row
    result = json.loads((folder / "eval.json").read_text())
    drops = result["random_drops"]
    assert f"(0/3, 0/{drops['episodes']} drops, overall {result['mean_metrics']['overall']:.3f} against 0.646" in row
    assert result["successes"] == 0 and drops["successes"] == 0
    assert f"crouched at {result['mean_metrics']['s_hN']:.2f} of the standing height" in row


def test_the_family_page_quotes_the_second_full_state_initial_frame_seed_from_its_files():
    folder = ROOT / "policies/scratch/trot_full_initial_sigma05_s1"
    report = json.loads((folder / "first_success.json").read_text())
    rows = report["evaluated"]
    result = json.loads((folder / "eval.json").read_text())
    best = json.loads((folder / "policy.json").read_text())["produced_by"]["env_steps"]
    with open(folder / "log.csv", newline="") as f:
        staged = int(list(csv.DictReader(f))[-1]["env_steps"])
    row = next(
        line
        for line in (ROOT / "policies/scratch/README.md").read_text().splitlines()
        if line.startswith("| `trot_full_initial_sigma05_s1` |")
    )
    assert report["first_success"] is None and all(r["successes"] == 0 for r in rows)
    assert f"none of its {len(rows)} snapshots to {round(rows[-1]['env_steps'] / 1000)}k steps" in row
    assert f"the latest at {rows[-1]['mean_forward_velocity']:.2f} m/s" in row
    speed = result["mean_metrics"]["mean_forward_velocity"]
    assert f"its best/ at {round(best / 1000)}k makes {result['successes']}/10 ({speed:.3f} m/s)" in row
    assert f"staged at {round(staged / 1000)}k" in row
    seed0 = json.loads((ROOT / "policies/scratch/trot_full_initial_sigma05/first_success.json").read_text())
    assert f"seed 0 made 10/10 first at {round(seed0['first_success']['env_steps'] / 1000)}k" in row
