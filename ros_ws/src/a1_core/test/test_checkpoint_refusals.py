"""A policy folder that cannot be what it claims is one CheckpointError line, never a traceback from deeper down:
metadata that is not UTF-8, joint names of the wrong type, weights of a type the network does not hold."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from a1_core.checkpoint import CheckpointError, load_policy, save_policy, standing_policy
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout
from a1_core.tasks import get_task
from safetensors.torch import load_file, save_file


@pytest.fixture
def policy(tmp_path) -> Path:
    from a1_core.checkpoint import PolicyMetadata

    task, layout, estimator = get_task("trot"), Layout(("gravity_vector",), False), EstimatorConfig()
    actor = standing_policy(task.name, layout, task.action_bounds, estimator)
    return save_policy(tmp_path / "policy", actor, PolicyMetadata(task.name, layout, task.action_bounds, estimator))


def _refused(folder: Path, phrase: str) -> None:
    with pytest.raises(CheckpointError) as err:
        load_policy(folder)
    assert phrase in str(err.value) and "\n" not in str(err.value)


def test_an_intact_folder_loads(policy):
    load_policy(policy)


def test_metadata_that_is_not_utf8_text(policy):
    (policy / "policy.json").write_bytes(b"\xff\xfe{not text")
    _refused(policy, "not UTF-8")


@pytest.mark.parametrize("names", [None, 5, "FR_hip_joint"])
def test_joint_names_that_are_not_a_list(policy, names):
    meta = json.loads((policy / "policy.json").read_text())
    meta["joint_names"] = names
    (policy / "policy.json").write_text(json.dumps(meta))
    _refused(policy, "joint_names")


@pytest.mark.parametrize("dtype", [torch.int64, torch.bool])
def test_weights_that_are_not_floating_point(policy, dtype):
    tensors = load_file(str(policy / "policy.safetensors"))
    tensors["net.0.weight"] = tensors["net.0.weight"].to(dtype)
    save_file(tensors, str(policy / "policy.safetensors"))
    _refused(policy, "net.0.weight")


@pytest.mark.parametrize("key", sorted(EstimatorConfig().to_dict()))
def test_an_estimator_setting_the_metadata_does_not_state(policy, key):
    """The policy owns how its inputs are made: a setting it leaves out is refused, not taken from the defaults."""
    meta = json.loads((policy / "policy.json").read_text())
    del meta["estimator"][key]
    (policy / "policy.json").write_text(json.dumps(meta))
    _refused(policy, key)


def test_the_legacy_filter_rate_name_still_states_the_rate(policy):
    """Policies saved before the filter ran at the sensor rate call it `rate_hz`; that still states it."""
    meta = json.loads((policy / "policy.json").read_text())
    meta["estimator"]["rate_hz"] = meta["estimator"].pop("filter_rate_hz")
    (policy / "policy.json").write_text(json.dumps(meta))
    assert load_policy(policy)[1].estimator.filter_rate_hz == 500.0
