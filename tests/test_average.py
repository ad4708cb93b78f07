"""`a1-train average` writes, for each window of consecutive snapshots, one policy whose weights are their mean, with
the last snapshot's metadata; policies that differ in anything but provenance are refused."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pytest
import torch
from a1_core.checkpoint import CheckpointError, load_policy, save_policy

from training.average import average, average_run

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "policies/scratch/trot_full_sigma05"


def _snapshot(run: Path, steps: int, value: float, hidden: tuple[int, ...] | None = None) -> Path:
    """A snapshot whose every weight and bias is `value`."""
    actor, metadata = load_policy(SOURCE)
    if hidden is not None:
        metadata = dataclasses.replace(metadata, hidden=hidden)
        actor = type(actor)(actor.obs_dim, hidden)
    with torch.no_grad():
        for tensor in actor.parameters():
            tensor.fill_(value)
    folder = run / "snapshots" / f"{steps:08d}"
    return save_policy(folder, actor, dataclasses.replace(metadata, produced_by={"env_steps": steps}))


def test_the_average_is_the_mean_of_the_weights_with_the_last_snapshots_metadata(tmp_path):
    folders = [_snapshot(tmp_path, 100, 1.0), _snapshot(tmp_path, 200, 2.0), _snapshot(tmp_path, 300, 6.0)]
    actor, metadata = average(folders)
    assert all(torch.allclose(t, torch.full_like(t, 3.0)) for t in actor.state_dict().values())
    assert metadata.produced_by["env_steps"] == 300
    averaged = metadata.produced_by["averaged"]
    assert averaged["window"] == 3 and averaged["from"] == ["00000100", "00000200", "00000300"]
    assert averaged["env_steps"] == [100, 200, 300] and len(set(averaged["sha256"])) == 3
    assert metadata.layout == load_policy(folders[-1])[1].layout


def test_policies_of_different_networks_are_refused(tmp_path):
    folders = [_snapshot(tmp_path, 100, 1.0), _snapshot(tmp_path, 200, 2.0, hidden=(64, 64))]
    with pytest.raises(CheckpointError, match="00000100: its layout, bounds, estimator or network differ"):
        average(folders)


def test_each_window_is_averaged_once_and_a_new_snapshot_adds_one(tmp_path, capsys):
    for steps, value in ((100, 1.0), (200, 3.0), (300, 5.0)):
        _snapshot(tmp_path, steps, value)
    out = average_run(tmp_path, window=2)
    made = sorted(p.name for p in (out / "snapshots").iterdir())
    assert made == ["00000200", "00000300"]  # the first snapshot has no predecessor
    actor, _ = load_policy(out / "snapshots" / "00000300")
    assert all(torch.allclose(t, torch.full_like(t, 4.0)) for t in actor.state_dict().values())
    assert "2 averaged snapshots written" in capsys.readouterr().out
    _snapshot(tmp_path, 400, 7.0)
    average_run(tmp_path, window=2)
    assert "1 averaged snapshots written, 3 in" in capsys.readouterr().out
    meta = json.loads((out / "snapshots" / "00000400" / "policy.json").read_text())
    assert meta["produced_by"]["averaged"]["from"] == ["00000300", "00000400"]


def test_an_average_of_changed_snapshots_is_remade_and_its_old_score_forgotten(tmp_path, capsys):
    for steps, value in ((100, 1.0), (200, 3.0), (300, 5.0)):
        _snapshot(tmp_path, steps, value)
    out = average_run(tmp_path, window=2)
    rows = [{"snapshot": name, "successes": 10, "episodes": 10} for name in ("00000200", "00000300")]
    (out / "first_success.json").write_text(json.dumps({"evaluated": rows}))
    _snapshot(tmp_path, 300, 9.0)  # the run restarted into the same folder: same name, other weights
    capsys.readouterr()
    average_run(tmp_path, window=2)
    assert "1 averaged snapshots written" in capsys.readouterr().out
    actor, _ = load_policy(out / "snapshots" / "00000300")
    assert all(torch.allclose(t, torch.full_like(t, 6.0)) for t in actor.state_dict().values())
    kept = json.loads((out / "first_success.json").read_text())["evaluated"]
    assert [row["snapshot"] for row in kept] == ["00000200"]  # the remade one is scored again


def test_averages_of_removed_snapshots_go_and_an_unreadable_snapshot_is_skipped(tmp_path, capsys):
    for steps, value in ((100, 1.0), (200, 3.0), (300, 5.0)):
        _snapshot(tmp_path, steps, value)
    out = average_run(tmp_path, window=2)
    shutil.rmtree(tmp_path / "snapshots" / "00000300")
    (tmp_path / "snapshots" / "00000200" / "policy.safetensors").write_bytes(b"half written")
    capsys.readouterr()
    average_run(tmp_path, window=2)
    printed = capsys.readouterr().out
    assert "skipped the window ending at 00000200" in printed and "(1 windows skipped)" in printed
    assert not (out / "snapshots" / "00000300").exists()


def test_a_window_longer_than_the_run_or_a_folder_that_is_no_run_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="has no snapshots/ folder; give a training run's --out folder"):
        average_run(tmp_path, window=2)
    _snapshot(tmp_path, 100, 1.0)
    with pytest.raises(SystemExit, match="holds 1 snapshots, fewer than --window 2"):
        average_run(tmp_path, window=2)
