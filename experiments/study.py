"""A study file (YAML) and its expansion into independent runs.

A study is settings x scenarios x episodes. A setting is what drives the robot: a policy folder,
or the open-loop replay of another setting's joint targets. A scenario is a set of simulator
overrides (any SimConfig field, nested for noise and box_attack). Each run gets a stable id from
its content, so a study resumes by skipping the runs whose results exist.

    name: trot_performance
    path: rollout            # rollout (non-ROS, fast) or graph (lockstep node graph, bags)
    duration: 10.0
    episodes: 10             # held-out test starts per setting and scenario (TaskSpec.evaluation_case)
    saliency: false          # integrated-gradients importance per closed-loop run
    baseline: full           # s_key ratios of every setting against this one
    settings:
      - {name: full, policy: policies/seeded/trot_full}
      - {name: open_loop_full, open_loop_of: full}
    scenarios:
      - {name: flat}
      - {name: mass_plus_10, sim: {mass_scale: 1.1}}
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml
from a1_saliency.saliency import KEY_SHARE
from a1_sim.config import SimConfig

PATHS = ("rollout", "graph")
STUDY_KEYS = {"name", "path", "duration", "episodes", "saliency", "baseline", "settings", "scenarios", "threshold"}
SETTING_KEYS = {"name", "policy", "open_loop_of", "open_loop_periods", "open_loop_start"}
SCENARIO_KEYS = {"name", "sim"}


class StudyError(ValueError):
    """A study file that cannot run; the message names the problem and the fix."""


@dataclass(frozen=True)
class Setting:
    name: str
    policy: str  # the policy folder; for open-loop settings, the policy whose targets are replayed
    open_loop_of: str | None = None
    open_loop_periods: int = 2  # gait periods of targets replayed cyclically
    open_loop_start: float = 2.0  # s into the source episode where the replayed window starts


@dataclass(frozen=True)
class Scenario:
    name: str
    sim: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RunSpec:
    """One independent episode: everything needed to run it anywhere (local process or Ray worker)."""

    study: str
    setting: str
    policy: str
    scenario: str
    sim: dict[str, Any]
    episode: int
    duration: float
    path: str
    saliency: bool
    open_loop: bool
    open_loop_periods: int
    open_loop_start: float
    threshold: float
    policy_digest: str = ""  # the policy files' content: a re-trained policy in the same folder is a new run

    @property
    def run_id(self) -> str:
        """What ran, not where: the policy's folder is left out (its content is `policy_digest`), so a checkout moved
        or cloned elsewhere finds the results its output folder already has. (Workers still load the policy by
        the driver's absolute path: a cluster needs the checkout at the same path on every machine.)"""
        identity = {k: v for k, v in asdict(self).items() if k != "policy"}
        digest = hashlib.sha1(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:10]
        return f"{self.setting}__{self.scenario}__e{self.episode:02d}__{digest}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Study:
    name: str
    settings: list[Setting]
    scenarios: list[Scenario]
    path: str = "rollout"
    duration: float = 10.0
    episodes: int = 3
    saliency: bool = False
    baseline: str | None = None
    threshold: float = KEY_SHARE
    root: Path = Path(".")

    def expand(self) -> list[RunSpec]:
        runs = []
        for setting in self.settings:
            folder = _resolve(self.root, setting.policy)
            digest = policy_digest(folder)  # once per setting: it reads the weights
            for scenario in self.scenarios:
                for episode in range(self.episodes):
                    open_loop = setting.open_loop_of is not None
                    runs.append(
                        RunSpec(
                            study=self.name,
                            setting=setting.name,
                            policy=str(folder),
                            scenario=scenario.name,
                            sim=dict(scenario.sim),
                            episode=episode,
                            duration=self.duration,
                            path="rollout" if open_loop else self.path,  # the graph has no open-loop node
                            saliency=self.saliency and not open_loop,
                            open_loop=open_loop,
                            open_loop_periods=setting.open_loop_periods,
                            open_loop_start=setting.open_loop_start,
                            threshold=self.threshold,
                            policy_digest=digest,
                        )
                    )
        return runs


def policy_digest(folder: Path) -> str:
    digest = hashlib.sha1()
    for name in ("policy.json", "policy.safetensors"):
        path = folder / name
        digest.update(path.read_bytes() if path.exists() else b"")
    return digest.hexdigest()[:12]


def _resolve(root: Path, policy: str) -> Path:
    path = Path(policy)
    return path if path.is_absolute() else (root / path).resolve()


def _unknown(data: dict, known: set[str], where: str) -> None:
    extra = set(data) - known
    if extra:
        raise StudyError(f"{where}: unknown keys {sorted(extra)}; known keys are {sorted(known)}")


def load_study(path: str | Path, root: str | Path | None = None) -> Study:
    """Parse and check a study file. Policy paths are relative to `root` (default: the current folder)."""
    path = Path(path)
    if not path.is_file():
        raise StudyError(f"study file {path} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise StudyError(f"{path} is not valid YAML ({str(err).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise StudyError(f"{path} must hold a mapping with name, settings and scenarios")
    _unknown(data, STUDY_KEYS, str(path))
    for key in ("name", "settings", "scenarios"):
        if key not in data:
            raise StudyError(f"{path}: '{key}' is missing")
    root = Path(root) if root is not None else Path.cwd()
    raw_settings = data["settings"] or []
    by_name: dict[str, dict] = {}
    for item in raw_settings:
        if not isinstance(item, dict) or "name" not in item:
            raise StudyError(f"{path}: every setting needs a name (got {item!r})")
        _unknown(item, SETTING_KEYS, f"{path}: setting '{item['name']}'")
        if item["name"] in by_name:
            raise StudyError(f"{path}: setting '{item['name']}' is given twice")
        by_name[item["name"]] = item
    settings = []
    for item in raw_settings:
        source = item.get("open_loop_of")
        if source is not None:
            if source not in by_name or by_name[source].get("open_loop_of"):
                raise StudyError(f"{path}: setting '{item['name']}' replays '{source}', which is not a policy setting")
            policy = by_name[source].get("policy")
        else:
            policy = item.get("policy")
        if not policy:
            raise StudyError(f"{path}: setting '{item['name']}' needs a policy folder (or open_loop_of)")
        if not (_resolve(root, policy) / "policy.json").is_file():
            raise StudyError(f"{path}: setting '{item['name']}': {policy} is not a policy folder (no policy.json)")
        settings.append(
            Setting(
                item["name"],
                str(policy),
                source,
                int(item.get("open_loop_periods", 2)),
                float(item.get("open_loop_start", 2.0)),
            )
        )
    scenarios = []
    for item in data["scenarios"] or []:
        if not isinstance(item, dict) or "name" not in item:
            raise StudyError(f"{path}: every scenario needs a name (got {item!r})")
        _unknown(item, SCENARIO_KEYS, f"{path}: scenario '{item['name']}'")
        sim = dict(item.get("sim") or {})
        try:
            SimConfig.from_dict(sim)
        except (TypeError, ValueError) as err:
            raise StudyError(f"{path}: scenario '{item['name']}': {err}") from None
        scenarios.append(Scenario(item["name"], sim))
    if not settings or not scenarios:
        raise StudyError(f"{path}: a study needs at least one setting and one scenario")
    study = Study(
        name=str(data["name"]),
        settings=settings,
        scenarios=scenarios,
        path=str(data.get("path", Study.path)),  # the dataclass's defaults, written once
        duration=float(data.get("duration", Study.duration)),
        episodes=int(data.get("episodes", Study.episodes)),
        saliency=bool(data.get("saliency", Study.saliency)),
        baseline=data.get("baseline"),
        threshold=float(data.get("threshold", Study.threshold)),
        root=root,
    )
    if study.path not in PATHS:
        raise StudyError(f"{path}: path '{study.path}' must be one of {', '.join(PATHS)}")
    if study.baseline is not None and study.baseline not in by_name:
        raise StudyError(f"{path}: baseline '{study.baseline}' is not one of the settings {sorted(by_name)}")
    if study.episodes < 1 or study.duration <= 0:
        raise StudyError(f"{path}: episodes must be >= 1 and duration > 0")
    return study
