"""a1-saliency on real bags recorded from the node graph, and on broken ones made from them."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from a1_bag.bagfile import BagWriter, read_messages
from a1_core.controller import PolicyController
from a1_core.kinematics import leg_points_base
from a1_core.layouts import Layout
from a1_core.rotations import quat_to_matrix
from a1_core.typestore import typestore
from a1_saliency.bagdata import load_episodes
from graph_helpers import LOCKSTEP_CONFIG, ros_env, stack_run, wobbly_policy
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("recorded")
    policy = wobbly_policy(tmp / "policy", scale=0.2)
    bag = tmp / "bag"
    # chunks close on wall time; at 4x real time a 3 s episode takes under a second, so close them every 0.1 s
    # to give the truncation test several chunks to cut between
    config = tmp / "params.yaml"
    config.write_text(LOCKSTEP_CONFIG.read_text().replace("flush_period: 0.5", "flush_period: 0.1"))
    result = stack_run(
        ros_env(tmp),
        str(config),
        "--policy",
        str(policy),
        "--duration",
        "3",
        "--record",
        str(bag),
        "--log-dir",
        str(tmp / "logs"),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return policy, bag


def saliency(*args):
    return subprocess.run([sys.executable, "-m", "a1_saliency.cli", *args], capture_output=True, text=True, timeout=300)


def assert_clean_failure(result, *phrases):
    assert result.returncode == 2, result.stdout + result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("a1-saliency: error:")]
    assert len(errors) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for phrase in phrases:
        assert phrase in errors[0], errors[0]


def rewrite(src, dst, transform):
    """Copy a bag message by message through `transform(topic, type, msg) -> (type, msg) | None`."""
    messages, _ = read_messages(src)
    store = typestore()
    writer = BagWriter(dst)
    for m in messages:
        out = transform(m.topic, m.type, store.deserialize_cdr(bytes(m.data), m.type))
        if out is None:
            continue
        type_name, msg = out
        writer.add_topic(m.topic, type_name)
        writer.write(m.topic, bytes(store.serialize_cdr(msg, type_name)), m.log_time_ns)
    writer.close()


def test_analyze_metrics_report(recorded, tmp_path):
    policy, bag = recorded
    out = tmp_path / "out"
    result = saliency("analyze", str(bag), str(bag), "--policy", str(policy), "--out", str(out))
    assert result.returncode == 0, result.stderr
    analysis = json.loads((out / "analysis.json").read_text())
    rel = analysis["aggregate"]["relative_importance_mean"]
    assert len(rel) == 9 and sum(rel.values()) == pytest.approx(1.0)
    assert analysis["bags"][0]["steps"] == 76 and analysis["input_source"] == "policy_step"
    for stem in ("doughnut", "box_states", "box_dimensions", "saliency_map_bag", "over_time_bag", "metrics"):
        assert (out / "figures" / f"{stem}.png").stat().st_size > 1000
        assert (out / "figures" / f"{stem}.svg").exists()
    assert (out / "importance.csv").read_text().count("\n") == 1 + 2 * 10
    result = saliency("metrics", str(bag), "--task", "trot", "--baseline", str(bag), "--out", str(out))
    assert result.returncode == 0, result.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["s_key"] == pytest.approx(1.0)
    assert 0 <= metrics["bags"]["bag"]["overall"] <= 1
    result = saliency("report", str(out))
    assert result.returncode == 0
    page = (out / "report.html").read_text()
    assert "data:image/png;base64" in page and "Key states" in page and "Task metrics" in page
    with Image.open(out / "figures" / "episode_bag.gif") as animation:  # 76 steps of 0.04 s, a frame per 0.2 s
        assert animation.n_frames == 16
    assert "data:image/gif;base64" in page


def test_the_animated_robot_stands_where_the_recorded_truth_puts_its_feet(recorded):
    """The animation draws the robot from the recorded joint angles and base pose: its feet land on the
    ground-truth feet of the same steps."""
    policy, bag = recorded
    (episode,) = load_episodes(bag, PolicyController.load(policy).metadata)
    trajectory = episode.trajectory
    assert trajectory.joint_position is not None and len(trajectory.joint_position) == len(trajectory.base_position)
    for i in range(len(trajectory.base_position)):
        rotation = quat_to_matrix(trajectory.base_orientation[i])
        feet = leg_points_base(trajectory.joint_position[i])[:, 3, :] @ rotation.T + trajectory.base_position[i]
        np.testing.assert_allclose(feet, trajectory.foot_positions[i], atol=1e-6)


def test_salvage_at_any_cut(recorded, tmp_path):
    """Cut anywhere (inside a chunk, an index, the summary): complete chunks are read, nothing raises."""
    _, bag = recorded
    full, _ = read_messages(bag)
    data = next(bag.glob("*.mcap")).read_bytes()
    previous = 0
    for fraction in np.linspace(0.05, 0.995, 40):
        cut = tmp_path / f"cut_{fraction:.3f}"
        cut.mkdir()
        (cut / "cut_0.mcap").write_bytes(data[: int(len(data) * fraction)])
        messages, report = read_messages(cut)
        assert not report.finalised and report.warnings
        assert previous <= len(messages) <= len(full)
        assert [bytes(m.data) for m in messages] == [bytes(m.data) for m in full[: len(messages)]]
        previous = len(messages)
    assert previous > 0.9 * len(full)


def test_truncated_bag_is_salvaged(recorded, tmp_path):
    policy, bag = recorded
    cut = tmp_path / "cut"
    shutil.copytree(bag, cut)
    mcap = next(cut.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.7)])
    result = saliency("analyze", str(cut), "--policy", str(policy), "--out", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    assert "unfinished" in result.stderr and "salvaged" in result.stderr
    steps = json.loads((tmp_path / "out" / "analysis.json").read_text())["bags"][0]["steps"]
    assert 0 < steps < 76  # how many survive depends on where the chunks fall


def test_rebuilds_observations_from_raw_topics(recorded, tmp_path):
    policy, bag = recorded
    raw_only = tmp_path / "raw_only"
    rewrite(bag, raw_only, lambda topic, t, msg: None if topic == "/a1/policy_step" else (t, msg))
    result = saliency("analyze", str(raw_only), "--policy", str(policy), "--out", str(tmp_path / "a"))
    assert result.returncode == 0, result.stderr
    assert "rebuilt from the raw topics" in result.stderr
    rebuilt = np.load(tmp_path / "a" / "saliency_raw_only.npz")["observations"]
    saliency("analyze", str(bag), "--policy", str(policy), "--out", str(tmp_path / "b"))
    exact = np.load(tmp_path / "b" / "saliency_bag.npz")["observations"]
    np.testing.assert_allclose(rebuilt, exact, atol=1e-9)


def test_a_file_that_is_not_mcap_is_one_error_line_and_no_output(tmp_path):
    fake = tmp_path / "notes.mcap"
    fake.write_text("these are my notes, not a bag\n" * 10)
    out = tmp_path / "out"
    assert_clean_failure(
        saliency("analyze", str(fake), "--policy", str(ROOT / "policies/seeded/trot_full"), "--out", str(out)),
        "not an MCAP file",
    )
    assert not out.exists()  # no half-written output


def test_missing_topics(recorded, tmp_path):
    policy, bag = recorded
    clock_only = tmp_path / "clock_only"
    rewrite(bag, clock_only, lambda topic, t, msg: (t, msg) if topic == "/clock" else None)
    assert_clean_failure(
        saliency("analyze", str(clock_only), "--policy", str(policy), "--out", str(tmp_path / "o")),
        "no /a1/policy_step",
        "/a1/joint_states",
    )
    assert_clean_failure(saliency("metrics", str(clock_only)), "no /a1/policy_step")


def test_wrong_message_type(recorded, tmp_path):
    policy, bag = recorded
    store = typestore()
    string = store.types["std_msgs/msg/String"]
    wrong = tmp_path / "wrong"
    rewrite(
        bag,
        wrong,
        lambda topic, t, msg: ("std_msgs/msg/String", string(data="x")) if topic == "/a1/policy_step" else (t, msg),
    )
    assert_clean_failure(
        saliency("analyze", str(wrong), "--policy", str(policy), "--out", str(tmp_path / "o")),
        "/a1/policy_step holds std_msgs/msg/String",
    )


def test_layout_mismatch(recorded, tmp_path):
    _, bag = recorded
    other = wobbly_policy(tmp_path / "key_policy", Layout.named("trot", phase=True))
    assert_clean_failure(
        saliency("analyze", str(bag), "--policy", str(other), "--out", str(tmp_path / "o")),
        "do not match the policy's layout",
    )


def test_nan_input(recorded, tmp_path):
    policy, bag = recorded

    def poison(topic, t, msg):
        if topic == "/a1/policy_step" and msg.step == 10:
            msg.observation = msg.observation.copy()
            msg.observation[5] = np.nan
        return t, msg

    nan_bag = tmp_path / "nan"
    rewrite(bag, nan_bag, poison)
    assert_clean_failure(
        saliency("analyze", str(nan_bag), "--policy", str(policy), "--out", str(tmp_path / "o")), "NaN", "step 10"
    )


def test_bad_paths(tmp_path):
    assert_clean_failure(
        saliency("analyze", str(tmp_path / "none"), "--policy", str(tmp_path), "--out", str(tmp_path / "o")),
        "is not a policy folder",
    )
    assert_clean_failure(saliency("metrics", str(tmp_path / "none")), "no such bag")
    assert_clean_failure(saliency("report", str(tmp_path)), "no analysis.json")


def test_a_bag_of_other_weights_with_the_same_layout_is_refused(recorded, tmp_path):
    policy, bag = recorded
    other = wobbly_policy(tmp_path / "other", seed=1, scale=0.2)  # same layout, other weights
    assert_clean_failure(
        saliency("analyze", str(bag), "--policy", str(other), "--out", str(tmp_path / "o")),
        "the recorded actions are not this policy's (largest difference",
        "--allow-other-policy",
    )
    assert not (tmp_path / "o").exists()
    deliberate = saliency(
        "analyze", str(bag), "--policy", str(other), "--out", str(tmp_path / "o"), "--allow-other-policy"
    )
    assert deliberate.returncode == 0 and "not this policy's" in deliberate.stderr
    assert saliency("analyze", str(bag), "--policy", str(policy), "--out", str(tmp_path / "own")).returncode == 0


@pytest.mark.parametrize("where", ["one", "all"])
def test_observations_of_the_wrong_length_are_one_error_line(recorded, tmp_path, where):
    policy, bag = recorded

    def shorten(topic, t, msg):
        if topic == "/a1/policy_step" and (where == "all" or msg.step == 10):
            msg.observation = msg.observation[:-1].copy()
        return t, msg

    short = tmp_path / "short"
    rewrite(bag, short, shorten)
    step = "10" if where == "one" else "0"
    result = saliency("analyze", str(short), "--policy", str(policy), "--out", str(tmp_path / "o"))
    assert_clean_failure(result, f"at control step {step} holds 65 observation values", "needs 66")


def _two_runs(src, dst, shift_s: float, change_second=None):
    """The recording twice in one bag: the second run's steps restart at 0, its stamps shifted by `shift_s`."""
    messages, _ = read_messages(src)
    store = typestore()
    writer = BagWriter(dst)
    shift = int(shift_s * 1e9)
    last = max(m.log_time_ns for m in messages)
    for run in (0, 1):
        for m in messages:
            msg = store.deserialize_cdr(bytes(m.data), m.type)
            if run and hasattr(msg, "header"):
                ns = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec + shift
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10**9)
            if run and change_second is not None and m.topic == "/a1/policy_step":
                change_second(msg)
            writer.add_topic(m.topic, m.type)
            writer.write(m.topic, bytes(store.serialize_cdr(msg, m.type)), m.log_time_ns + run * (last + 1))
    writer.close()


def test_two_runs_in_one_bag_are_analysed_one_by_one(recorded, tmp_path):
    policy, bag = recorded
    double = tmp_path / "double"
    _two_runs(bag, double, shift_s=100.0)
    result = saliency("analyze", str(double), "--policy", str(policy), "--out", str(tmp_path / "o"))
    assert result.returncode == 0, result.stderr
    assert "holds 2 episodes" in result.stderr
    names = [b["bag"] for b in json.loads((tmp_path / "o" / "analysis.json").read_text())["bags"]]
    assert names == ["double_episode1", "double_episode2"]


def test_colliding_stamps_are_an_error(recorded, tmp_path):
    policy, bag = recorded

    def nudge(msg):
        msg.observation = msg.observation + 1e-3  # a different run, at the very same stamps

    double = tmp_path / "collide"
    _two_runs(bag, double, shift_s=0.0, change_second=nudge)
    assert_clean_failure(
        saliency("analyze", str(double), "--policy", str(policy), "--out", str(tmp_path / "o"), "--allow-other-policy"),
        "share stamps",
    )


def test_a_recording_that_missed_the_start_says_so(recorded, tmp_path):
    policy, bag = recorded
    late = tmp_path / "late"
    rewrite(bag, late, lambda topic, t, msg: None if topic == "/a1/policy_step" and msg.step < 10 else (t, msg))
    result = saliency("metrics", str(late), "--task", "trot")
    assert result.returncode == 0, result.stderr
    assert "begin at control step 10, not 0" in result.stderr


def test_a_sqlite3_bag_recorded_elsewhere_gives_the_same_analysis(recorded, tmp_path):
    """rosbag2's default storage (what a robot records without -s mcap): the same messages in a .db3 bag, written
    by rosbags (an implementation of rosbag2's formats), analyse exactly as the MCAP original."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    policy, bag = recorded
    messages, _ = read_messages(bag)
    db3 = tmp_path / "db3_bag"
    with Writer(db3, version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        connections = {}
        for m in messages:
            if m.topic not in connections:
                connections[m.topic] = writer.add_connection(m.topic, m.type, typestore=typestore())
            writer.write(connections[m.topic], m.log_time_ns, bytes(m.data))
    assert not list(db3.glob("*.mcap")) and list(db3.glob("*.db3"))
    results = {}
    for name, source in (("mcap", bag), ("db3", db3)):
        out = tmp_path / f"out_{name}"
        result = saliency("analyze", str(source), "--policy", str(policy), "--out", str(out))
        assert result.returncode == 0, result.stderr
        results[name] = {k: v for k, v in json.loads((out / "analysis.json").read_text())["aggregate"].items()}
        results[name].pop("bags")  # the bag's own name
    assert results["db3"] == results["mcap"] and results["mcap"]["key_states"]


@pytest.mark.parametrize(("flag", "value"), [("--steps", "0"), ("--threshold", "0"), ("--threshold", "1.5")])
def test_saliency_settings_with_no_meaning_are_refused_before_any_work(tmp_path, flag, value):
    """--steps 0 was a traceback (and NaN saliency with --ig-method generic); --threshold was never checked."""
    result = saliency("analyze", str(tmp_path), "--policy", str(tmp_path), "--out", str(tmp_path / "o"), flag, value)
    assert result.returncode == 2 and flag in result.stderr and "Traceback" not in result.stderr
