"""The stack runs on LeanExecutor only where the installed rclpy is a release it was tested on: it uses rclpy's
private wait-set API, which another release may change."""

from __future__ import annotations

import pytest
import rclpy
from a1_ros import ros_io
from a1_ros.lean_executor import LeanExecutor
from rclpy.executors import SingleThreadedExecutor


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


def test_the_installed_rclpy_is_the_tested_release_and_gets_the_lean_executor(context, monkeypatch):
    monkeypatch.delenv("A1_EXECUTOR", raising=False)
    assert (ros_io.rclpy_version() or "").startswith(ros_io.LEAN_EXECUTOR_RCLPY)
    assert isinstance(ros_io.make_executor(context), LeanExecutor)


@pytest.mark.parametrize("version", ["8.0.0", None])
def test_another_rclpy_release_falls_back_to_rclpys_executor(context, monkeypatch, version):
    monkeypatch.delenv("A1_EXECUTOR", raising=False)
    monkeypatch.setattr(ros_io, "rclpy_version", lambda: version)
    assert isinstance(ros_io.make_executor(context), SingleThreadedExecutor)


def test_a1_executor_chooses_and_an_unknown_one_is_refused(context, monkeypatch):
    monkeypatch.setenv("A1_EXECUTOR", "rclpy")
    assert isinstance(ros_io.make_executor(context), SingleThreadedExecutor)
    monkeypatch.setenv("A1_EXECUTOR", "events")  # offered for the benchmark that measures it
    events = ros_io.make_executor(context)
    assert type(events).__name__ == "EventsExecutor"  # rclpy.experimental's (a factory of a C++ class)
    events.shutdown()
    monkeypatch.setenv("A1_EXECUTOR", "multi")
    with pytest.raises(SystemExit, match="'multi' is not an executor: use lean \\(the default\\) or rclpy"):
        ros_io.make_executor(context)
