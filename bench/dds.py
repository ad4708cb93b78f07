"""What one process-to-process message costs here: the floor under the separate-process graph's answer.

A writer process publishes N feedback states (one per topic, as the estimator did before session 12, or N = 1
as the feedback message it publishes now); a reader process answers with one JointTargets once all N are in.
The round trip, timed in the writer from its first publish to its own callback on the answer (what a simulator
waiting for its targets sees), is two hops plus N - 1 extra deliveries. The separate-process graph's
answer is three hops (simulator -> estimator -> policy -> simulator) plus the nodes' own work.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from bench.graph import _env as graph_env

READER = "bench.dds_reader"
ROUNDS = 300
PERIOD_S = 0.02  # one round trip every 20 ms, as sparse as control steps


def round_trip(topic_counts: tuple[int, ...] = (1, 10), repeats: int = 2) -> dict[str, Any]:
    """Median and p90 round trip (ms) for each number of topics, `repeats` interleaved runs each."""
    out: dict[str, Any] = {}
    for _ in range(repeats):
        for count in topic_counts:
            out.setdefault(f"topics_{count}", []).append(_one(count))
    summary: dict[str, Any] = {key: _summary(runs) for key, runs in out.items()}
    summary["note"] = (
        "writer and reader are separate processes on LeanExecutor, raw CDR from the project's codec, "
        f"{ROUNDS} round trips {PERIOD_S * 1e3:g} ms apart per run, the first 20 dropped; one reliable, "
        "transient-local depth-1 topic per state (the feedback QoS) and a reliable answer (the command QoS)"
    )
    return summary


def _summary(runs: list[dict[str, float]]) -> dict[str, Any]:
    return {"median_ms": [r["median"] for r in runs], "p90_ms": [r["p90"] for r in runs]}


def _one(count: int) -> dict[str, float]:
    import rclpy
    from a1_msgs.msg import FeedbackState, JointTargets
    from a1_ros import ros_io
    from a1_ros.wire import FeedbackEncoders

    with tempfile.TemporaryDirectory() as tmp:
        env = graph_env(Path(tmp))  # a random domain, localhost discovery, ROS_HOME and logs under tmp
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]  # as the reader's
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=int(env["ROS_DOMAIN_ID"]))
        reader = subprocess.Popen([sys.executable, "-m", READER, str(count)], env=env)
        try:
            node = rclpy.create_node("bench_dds_writer", context=context)
            pubs = [node.create_publisher(FeedbackState, f"bench/state_{i}", ros_io.STATE_QOS) for i in range(count)]
            arrived: dict[int, float] = {}

            def on_answer(data: bytes) -> None:
                arrived.setdefault(ros_io.header_stamp_ns(data), time.perf_counter())

            node.create_subscription(JointTargets, "bench/answer", on_answer, ros_io.COMMAND_QOS, raw=True)
            executor = ros_io.make_executor(context)
            executor.add_node(node)
            deadline = time.monotonic() + 60
            while any(p.get_subscription_count() == 0 for p in pubs) or node.count_publishers("bench/answer") == 0:
                if time.monotonic() > deadline:
                    raise SystemExit("bench: the dds reader never matched")
                executor.spin_once(timeout_sec=0.05)
            time.sleep(1.0)  # the reader's answer publisher matches this node's subscription moments later
            encoder = FeedbackEncoders(ros_io.BASE_FRAME)
            sent: dict[int, float] = {}
            for k in range(ROUNDS):
                stamp = 10**9 + k
                data = [encoder.pack("joint_position", stamp, k, np.zeros(12)) for _ in pubs]
                sent[stamp] = time.perf_counter()
                for pub, message in zip(pubs, data, strict=True):
                    pub.publish(message)
                end = sent[stamp] + PERIOD_S
                while stamp not in arrived and time.perf_counter() < end:
                    executor.spin_once(timeout_sec=0.002)
                time.sleep(max(end - time.perf_counter(), 0.0))
            times = np.array([(arrived[s] - sent[s]) * 1e3 for s in sorted(sent) if s in arrived][20:])
            if len(times) < ROUNDS // 2:
                raise SystemExit(f"bench: only {len(times)} of {ROUNDS} round trips answered")
            return {"median": round(float(np.median(times)), 3), "p90": round(float(np.percentile(times, 90)), 3)}
        finally:
            reader.terminate()
            reader.wait(timeout=10)
            rclpy.try_shutdown(context=context)
