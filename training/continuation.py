"""Whether a saved training state continues as this run, and with which settings: a resumed run keeps the
settings it started with; a continuation from another run's state is refused when the networks would mean
something else here, and told which other settings change. Every refusal is one line naming the fix."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import torch
from a1_core.nested import flatten

from training.config import RunConfig
from training.run_state import STATE_FILE


def resumed_config(cfg: RunConfig, run_dir: Path, total_steps: int | None = None) -> RunConfig:
    """The settings of a run to resume: a folder that holds a checkpoint keeps those it started with (its
    config.json), so a later change of defaults never alters a running experiment; only `total_steps`, when the
    new command gives it, changes. A fresh folder takes `cfg`."""
    saved_path = run_dir / "config.json"
    if not (run_dir / STATE_FILE).exists() or not saved_path.exists():
        return cfg
    saved = RunConfig.from_dict(json.loads(saved_path.read_text()))
    if _what_it_learns(saved) != _what_it_learns(cfg):  # another experiment, not a changed default
        raise SystemExit(
            f"a1-train: {run_dir} holds a {describe_run(saved)} run and this command asks for a {describe_run(cfg)} "
            "one: use another --out, or the run's own command to resume it"
        )
    changed = sorted(k for k, v in cfg.to_dict().items() if k != "total_steps" and saved.to_dict().get(k) != v)
    if changed:
        print(f"a1-train: resuming {run_dir} with its own settings (the command differs in {', '.join(changed)})")
    return dataclasses.replace(saved, total_steps=saved.total_steps if total_steps is None else total_steps)


def describe_run(cfg: RunConfig) -> str:
    """task/states, the critics' states where they differ from the actor's, the mirrored share of its batches,
    the actor's mirror-symmetry weight and the velocity terms' frame: what a run learns, in words."""
    critics = f" (critics: {cfg.critic_states})" if cfg.critic_states is not None else ""
    mirrored = f" (mirrored share {cfg.mirror_fraction:g})" if cfg.mirror_fraction else ""
    symmetric = f" (mirror loss {cfg.sac.mirror_loss:g})" if cfg.sac.mirror_loss else ""
    framed = " (velocity in the initial heading)" if cfg.velocity_frame == "initial" else ""
    return f"{cfg.task}/{cfg.states}{critics}{mirrored}{symmetric}{framed}"


def _what_it_learns(cfg: RunConfig) -> tuple:
    """The settings a command names that make it another experiment: the task, the actor's and the critics'
    inputs (compared as layouts: a named layout and its list of states are one), the mirrored share, the
    mirror-symmetry weight."""
    return cfg.task, cfg.layout, cfg.env_layout, cfg.mirror_fraction, cfg.sac.mirror_loss


# the settings a continuation must share with its state: they fix what the networks' inputs and outputs mean
# (the inputs' layout, the contact model and gait period behind them, the action mapping) and which learner's
# networks the state holds; any other setting may change (a new reward, terrain or seed), and is named
NETWORK_MEANING = {"task", "contact_mode", "gait_period", "action_mapping", "sac.algorithm", "sac.hidden"}
# a continuation's own business: how long, how fast, how the refill goes
CONTINUATION_FREE = {"total_steps", "start_steps", "light_resume_critic_steps", "learner_threads", "checkpoint_every"}


def _inputs(cfg: RunConfig) -> str:
    return f"inputs {[e.label for e in cfg.layout.entries]}"


def check_continuation(saved: RunConfig, written: dict, cfg: RunConfig, path: Path) -> None:
    """Refuse a state whose networks mean something else than this run's; name the other settings the command
    changes (`written`: the settings as the state holds them; those it predates are this version's defaults)."""
    old, new = flatten(saved.to_dict()), flatten(cfg.to_dict())
    wrong = [f"{k} {old.get(k)!r} there, {new.get(k)!r} here" for k in sorted(NETWORK_MEANING) if old[k] != new[k]]
    if saved.layout != cfg.layout:  # compared as layouts: a named layout and its list of states are one
        wrong.insert(0, f"{_inputs(saved)} (states {saved.states!r}) there, {_inputs(cfg)} here")
    if saved.env_layout != cfg.env_layout:  # the critics' inputs
        wrong.append(f"critic inputs {saved.critic_states!r} there, {cfg.critic_states!r} here")
    widths = [c.sac.critic_hidden or c.sac.hidden for c in (saved, cfg)]
    if tuple(widths[0]) != tuple(widths[1]):
        wrong.append(f"critic widths {list(widths[0])} there, {list(widths[1])} here")
    if wrong:
        raise SystemExit(
            f"a1-train: {path} cannot continue as this run: its networks were trained with {'; '.join(wrong)}; "
            "give the command the state's settings, or train from scratch"
        )
    held = flatten(written)
    layout_keys = {"states", "critic_states", "phase", "history_length", "history_spacing", "sac.critic_hidden"}
    defaults = flatten(RunConfig().to_dict())  # a setting the state predates counts as this version's default
    changed = sorted(
        k
        for k in new
        if held.get(k, defaults.get(k)) != new[k] and old[k] != new[k] and k not in CONTINUATION_FREE | layout_keys
    )
    if changed:
        print(f"a1-train: continuing {path} with this command's {', '.join(changed)} (the state's differ)", flush=True)


def read_state(path: Path) -> dict:
    """A checkpoint file, or one clear line: missing, damaged (a copy cut short) or not a training state."""
    if not path.is_file():
        raise SystemExit(f"a1-train: {path} does not exist; give a run's state_light.pt or a staged training_state.pt")
    try:
        state = torch.load(path, weights_only=True)
    except Exception as err:  # noqa: BLE001 - pickle, zip and torch errors of a damaged file alike
        raise SystemExit(
            f"a1-train: {path} cannot be read as a training state ({type(err).__name__}); it may be cut short: "
            "use an intact copy (a staged training_state.pt, or the run's state_light.pt)"
        ) from None
    if not isinstance(state, dict) or not {"config", "sac", "counters"} <= state.keys():
        raise SystemExit(f"a1-train: {path} is not a training state (no config, networks and counters in it)")
    return state


def state_config(state: dict, path: Path) -> RunConfig:
    try:
        return RunConfig.from_dict(json.loads(state["config"]))
    except (TypeError, ValueError, KeyError) as err:
        raise SystemExit(f"a1-train: {path} holds settings this version cannot read ({err})") from None


def load_networks(agent, state: dict, path: Path) -> None:
    try:
        agent.load_state_dict(state["sac"])
    except (KeyError, RuntimeError, ValueError) as err:
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise SystemExit(f"a1-train: {path}: its networks do not fit this run's ({first})") from None
