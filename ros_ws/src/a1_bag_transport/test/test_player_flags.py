"""a1-play and a1-record as drop-ins for ros2 bag: --start-offset, --remap, --loop, --clock HZ, a dated default
output folder."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest
import yaml
from a1_bag.bagfile import BagWriter, qos_profile
from a1_msgs.msg import JointTargets
from a1_ros.testing import Procs, node_cmd, rclpy_context, ros_env, wait_for
from rclpy.serialization import serialize_message

pytestmark = pytest.mark.slow
PLAYER = "a1_bag_transport.player_node"
RECORDER = "a1_bag_transport.recorder_node"
REMAP = "/a1/joint_targets:=/elsewhere"


def _bag(folder):
    writer = BagWriter(folder)
    writer.add_topic("/a1/joint_targets", "a1_msgs/msg/JointTargets", [qos_profile(True, False, 10)])
    for step in range(50):  # 2 s of bag time
        msg = JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=step)
        writer.write("/a1/joint_targets", serialize_message(msg), step * 40_000_000)
    writer.close()
    return folder


def _play_to_the_end(env, executor, *args: str) -> None:
    """Run a1-play on `args` to its end while `executor` takes what it publishes, then drain."""
    cmd = [sys.executable, "-m", PLAYER, *args, "--wait-subscribers", "5"]
    player = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    end = time.monotonic() + 60
    while player.poll() is None and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
    for _ in range(20):
        executor.spin_once(timeout_sec=0.05)
    assert player.returncode == 0, player.stdout.read() if player.stdout else ""


def _listen(env, topic: str, received: list):
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    context = rclpy_context(env)
    node = rclpy.create_node("listener", context=context)
    node.create_subscription(
        JointTargets, topic, received.append, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    )
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    return context, executor


def test_start_offset_and_remap_play_the_rest_of_the_bag_on_another_topic(tmp_path):
    import rclpy

    bag = _bag(tmp_path / "bag")
    env = ros_env(tmp_path)
    received: list = []
    context, executor = _listen(env, "/elsewhere", received)
    try:
        _play_to_the_end(env, executor, str(bag), "--rate", "4", "--start-offset", "1.0", "--remap", REMAP)
    finally:
        rclpy.try_shutdown(context=context)
    assert [m.step for m in received] == list(range(25, 50))  # from 1.0 s of bag time on


def test_loop_plays_again_until_stopped(tmp_path):
    import rclpy

    bag = _bag(tmp_path / "bag")
    env = ros_env(tmp_path)
    received: list = []
    context, executor = _listen(env, "/a1/joint_targets", received)
    procs = Procs(env, tmp_path / "logs")
    try:
        cmd = [sys.executable, "-m", PLAYER, str(bag), "--rate", "10", "--loop", "--clock", "50"]
        player = procs.start("player", [*cmd, "--wait-subscribers", "5"])

        def looped() -> bool:
            executor.spin_once(timeout_sec=0.05)
            return len(received) > 60

        assert wait_for(looped, 60, period=0.0)
        procs.stop(player, signal.SIGINT)
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
    steps = [m.step for m in received]
    assert steps[:50] == list(range(50)) and steps[50:60] == list(range(10))  # the bag again from its start


def test_the_recorder_names_its_default_folder_by_date(tmp_path):
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    cmd = [sys.executable, "-u", "-m", RECORDER]
    proc = subprocess.Popen(cmd, env=env, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert wait_for(lambda: list(tmp_path.glob("rosbag2_*/metadata.yaml")), 30)
    finally:
        procs.stop(proc, signal.SIGINT)
    (folder,) = tmp_path.glob("rosbag2_*")
    assert len(folder.name) == len("rosbag2_2026_12_15-23_05_00")


def test_the_recorder_splits_by_duration_as_ros2_bag_record_d(tmp_path):
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    bag = tmp_path / "bag"
    try:
        recorder = procs.start("recorder", [sys.executable, "-u", "-m", RECORDER, "-o", str(bag), "-d", "0.5"])
        procs.start("sim", node_cmd("a1_sim.sim_node", "-p", "mode:=realtime", "-p", "wait_for_subscribers:=1"))
        assert wait_for(lambda: len(list(bag.glob("*.mcap"))) >= 3, 60), procs.log("recorder")
        assert procs.stop(recorder, signal.SIGINT) == 0, procs.log("recorder")
    finally:
        procs.stop_all()
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert len(info["relative_file_paths"]) >= 3
    assert all(f["duration"]["nanoseconds"] <= 0.5e9 for f in info["files"])


@pytest.mark.parametrize(
    "flag", [["-b", "-3"], ["-d", "nan"], ["-d", "2e9"], ["--ros-args", "-p", "flush_period:=100.0"]]
)
def test_the_recorder_refuses_a_split_that_is_not_a_size(tmp_path, flag):
    result = subprocess.run(
        [sys.executable, "-m", RECORDER, "-o", str(tmp_path / "bag"), *flag],
        env=ros_env(tmp_path),
        capture_output=True,
        text=True,
        timeout=60,
    )
    output = result.stdout + result.stderr
    assert result.returncode == 2 and "Traceback" not in output, output
    assert not (tmp_path / "bag").exists()


def test_the_clock_ticks_at_its_rate_in_wall_time_with_the_bag_time(tmp_path):
    """--clock 20 on a 2 s bag played at rate 1: /clock every 50 ms of wall time, carrying the bag time then
    (one per message would be 25 ticks 80 ms apart, and none while the bag is quiet)."""
    import rclpy
    from rosgraph_msgs.msg import Clock

    bag = _bag(tmp_path / "bag")
    env = ros_env(tmp_path)
    ticks: list = []
    context = rclpy_context(env)
    node = rclpy.create_node("clock_listener", context=context)
    node.create_subscription(Clock, "/clock", ticks.append, 100)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        _play_to_the_end(env, executor, str(bag), "--clock", "20")
    finally:
        rclpy.try_shutdown(context=context)
    stamps = [t.clock.sec * 10**9 + t.clock.nanosec for t in ticks]
    assert 36 <= len(stamps) <= 40, len(stamps)  # 1.96 s of playback at 20 Hz (the first ones may beat discovery)
    gaps = {b - a for a, b in zip(stamps, stamps[1:], strict=False)}
    assert max(gaps) - min(gaps) <= 1 and abs(min(gaps) - 50_000_000) <= 1, gaps
    assert stamps[-1] <= 49 * 40_000_000  # never past the last message
