"""The reproduction's comparison as pure functions: study summaries, the studies' settings and the shipped
policies' files (`Policies`: each folder's policy.json and eval.json, read by `experiments.policy_files`) in, rows
beside the paper's figures out. No file is read here and nothing is drawn (experiments/reproduction_page.py)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from a1_core.estimator import EstimatorConfig
from a1_core.tasks import for_kind, get_task
from a1_saliency.figures import pretty
from a1_saliency.metrics import key_ratio, metric_names
from a1_sim.terrain import TERRAINS

from experiments.paper import PAPER, PAPER_KEY_STATES
from experiments.policy_files import Policies, policy_key
from experiments.study import Study

ROOT = Path(__file__).resolve().parents[1]
_EMPTY: dict[str, Any] = {"importance": {}, "cells": []}


def pct(value: float | None) -> str:
    return "–" if value is None else f"{100 * value:.1f}%"


def _cell(summary: dict, setting: str, scenario: str) -> dict | None:
    return next((c for c in summary["cells"] if c["setting"] == setting and c["scenario"] == scenario), None)


LEARNER_NAMES = {"sac": "SAC", "crossq": "CrossQ", "droq": "DroQ"}  # as their papers write them
SCRIPT_WORDS = {"gait": "scripted-gait", "recovery": "scripted self-righting"}  # a seeded policy's demonstrations
# the box scenario of each skill's robustness study (studies/*_robustness.yaml): dropped from above on the gaits,
# thrown from the side at the standing-up robot
PAPER_BOX_SCENARIO = {"trot": "box_above", "bound": "box_above", "recovery": "box_right"}


def training_of(meta: dict[str, Any], task: str) -> tuple[str, str]:
    """(recipe, training) of a policy, in words, from its policy.json (`meta`): the recipe of its run, and what
    the chosen snapshot of it went through."""
    made = meta.get("produced_by", {})
    run_config = made.get("run_config", {})
    demos = int(run_config.get("demo_steps", 0) or 0)
    bc_weight = float((run_config.get("sac") or {}).get("bc_weight", 0.0) or 0.0)
    script = for_kind(SCRIPT_WORDS, get_task(task), "experiments.comparison.SCRIPT_WORDS")
    recipe, training = "SAC", "SAC"
    if demos and (bc_weight or made.get("updates") == 0):
        recipe = f"cloned from {demos} {script} steps"
        if made.get("updates") == 0:  # the snapshot chosen is the cloned actor itself
            training = f"{recipe} (no SAC updates)"
        else:
            training = f"{recipe}, then SAC with a cloning term (weight {bc_weight:g})"
    elif demos:
        recipe = training = f"SAC seeded with {demos} {script} steps"
    elif run_config.get("recipe") in ("paper", "crossq", "droq"):
        name = run_config["recipe"]
        algorithm = made.get("algorithm") or ("sac" if name == "paper" else name)
        recipe = training = f"{LEARNER_NAMES.get(algorithm, algorithm)} from scratch ({name} recipe)"
    notes = []  # departures from the recipe, whatever the recipe
    if run_config.get("critic_states"):  # an asymmetric actor-critic: not its own critics
        notes.append(f"critics on the {run_config['critic_states']} state")
    if run_config.get("mirror_fraction"):  # mirrored replay samples (training/mirror.py)
        notes.append(f"{run_config['mirror_fraction']:g} of each batch mirrored")
    if run_config.get("recipe", "project") != "project" and run_config.get("velocity_frame") == "initial":
        notes.append("velocity in the initial heading")  # the recipes measure it in the current one
    if run_config.get("sac", {}).get("mirror_loss"):  # the actor's mirror-symmetry loss (training/sac.py)
        notes.append(f"mirror-symmetry loss {run_config['sac']['mirror_loss']:g}")
    if notes:
        note = ", ".join(notes)
        recipe, training = (
            w[:-1] + f", {note})" if w.endswith(" recipe)") else f"{w} ({note})" for w in (recipe, training)
        )
    return recipe, training


def policy_status(policies: Policies) -> list[dict[str, Any]]:
    """A row per evaluated policy: how it was trained and how it did on its test starts."""
    rows = []
    for name in sorted(n for n, files in policies.items() if files["eval"] is not None):
        data, meta = policies[name]["eval"], policies[name]["policy"]
        made = meta.get("produced_by", {})
        recipe, training = training_of(meta, data["task"])
        rows.append(
            {
                "policy": name,  # seeded/..., scratch/...
                "recipe": recipe,
                "training": training,
                "env_steps": made.get("env_steps"),
                "successes": f"{data['successes']}/{data['episodes']}",
                "overall": data["mean_metrics"]["overall"],
                "forward_velocity": data["mean_metrics"].get("mean_forward_velocity"),
                "task": data["task"],
                "metrics": data["mean_metrics"],
            }
        )
    return rows


def _analysed_settings(summary: dict, study: Study) -> Iterator[tuple[str, dict, dict, str]]:
    """(setting, importance, first scenario's cell, policy key) of each setting with results."""
    for setting in study.settings:
        importance = summary["importance"].get(setting.name)
        cell = _cell(summary, setting.name, study.scenarios[0].name)
        if importance is not None and cell is not None:
            yield setting.name, importance, cell, policy_key(Path(study.root) / setting.policy)


def training_method_rows(summary: dict, study: Study, policies: Policies) -> list[dict[str, Any]]:
    """Per policy of the training-method study: how it was trained, how it walks, what it relies on."""
    rows = []
    for name, importance, cell, folder in _analysed_settings(summary, study):
        rows.append(
            {
                "setting": name,
                "policy": folder,
                "training": training_of(policies[folder]["policy"], cell["task"])[1],
                "successes": f"{cell['successes']}/{cell['runs']}",
                "forward_velocity": cell["metrics"].get("mean_forward_velocity"),
                "key_states": ", ".join(pretty(n) for n in importance["key_states"]),
                "key_share": importance["key_share"],
                "phase_share": importance["phase_share_mean"],
            }
        )
    return rows


def _full_state_seeds(summary: dict) -> dict[str, dict]:
    """An importance study's full-state seeds (settings full_s0, full_s1, ...), by name."""
    return {name: imp for name, imp in sorted(summary["importance"].items()) if name.startswith("full_s")}


def _key_state_match(name: str, found: list[str], reference: list[str]) -> str:
    """One seed's key states against the paper's for the skill: how many of the paper's it found, then matched,
    missing, extra."""
    matched = [n for n in reference if n in found]
    parts = [
        f"{label} " + ", ".join(pretty(n) for n in states)
        for label, states in (
            ("matched", matched),
            ("missing", [n for n in reference if n not in found]),
            ("extra", [n for n in found if n not in reference]),
        )
        if states
    ]
    return f"{name}: {len(matched)} of the paper's {len(reference)}; " + "; ".join(parts)


# The two training families on the page. The paper's comparisons use the from-scratch one (its policies were all
# trained by SAC from scratch); the seeded family gets rows of its own, so the page shows what the training method
# changes. A family's studies are named with its prefix (studies/scratch_trot_importance.yaml, ...).
FAMILIES = (
    ("scratch", "SAC from scratch (paper recipe)", "scratch_"),
    ("seeded", "demonstration-seeded (cloned from a script, then SAC)", ""),
)


# the studies a family's rows come from (under the names without the family prefix)
FAMILY_STUDIES = frozenset(
    f"{task}_{kind}" for task in ("trot", "recovery", "bound") for kind in ("importance", "robustness")
)


def family_summaries(summaries: dict[str, dict], prefix: str) -> dict[str, dict]:
    """One family's study summaries under the names without the family prefix (trot_importance, ...)."""
    if prefix:
        return {name[len(prefix) :]: s for name, s in summaries.items() if name.startswith(prefix)}
    prefixes = [p for _, _, p in FAMILIES if p]
    return {name: s for name, s in summaries.items() if not any(name.startswith(p) for p in prefixes)}


def _successes(key: dict, full: dict) -> str:
    """How often each policy met its task's criterion in the two cells: an s_key near 100% says little when the
    key policy fails where the full one succeeds (nothing for cells summarised without the count)."""
    if "successes" not in key or "successes" not in full:
        return ""
    return f"; criterion met: key {key['successes']}/{key['runs']}, full {full['successes']}/{full['runs']}"


def s_key(key: dict, full: dict, task: str) -> float | None:
    """The paper's s_key of two study cells: the mean over the task's five metrics of key / full (None when a
    cell lacks one of them)."""
    names = metric_names(task)
    if not all(key["metrics"].get(n) is not None and full["metrics"].get(n) is not None for n in names):
        return None
    ratio = key_ratio(key["metrics"], full["metrics"], task)
    return ratio if math.isfinite(ratio) else None


def _overall_ratio(key: dict, full: dict) -> str:
    """The ratio of overall scores, an extra beside s_key (the page labels it)."""
    if not full["metrics"].get("overall") or key["metrics"].get("overall") is None:
        return ""
    return f"overall ratio {pct(key['metrics']['overall'] / full['metrics']['overall'])}; "


def compare(summaries: dict[str, dict], policies: Policies) -> list[dict[str, Any]]:
    """Every family's rows, the from-scratch family first; each row names its family and training method."""
    rows: list[dict[str, Any]] = []
    for family, training, prefix in FAMILIES:
        studies = family_summaries(summaries, prefix)
        if not FAMILY_STUDIES & set(studies):  # a partial page without this family's studies: no "not measured" rows
            continue
        for row in _family_rows(studies, family, policies):
            rows.append({**row, "family": family, "training": training})
    return rows


def _family_rows(summaries: dict[str, dict], family: str, policies: Policies) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    late_rows: list[dict[str, Any]] = []  # figures not measured yet, listed last
    for task in ("trot", "recovery", "bound"):
        seeds = _full_state_seeds(summaries.get(f"{task}_importance", _EMPTY))
        if not seeds:
            continue
        # how many states the 80% rule needs, and the share they reach (which the rule makes at least 80%)
        found = "; ".join(
            f"{name}: "
            + ", ".join(pretty(n) for n in imp["key_states"])
            + f" ({len(imp['key_states'])} states, {pct(imp['key_share'])})"
            for name, imp in seeds.items()
        )
        reference = PAPER_KEY_STATES[task]
        episodes = sum(int(imp["runs"]) for imp in seeds.values())
        rows.append(
            {
                "figure": f"key states, {task}",
                "paper": ", ".join(pretty(n) for n in reference) + f" ({len(reference)} states)",
                "project": found,
                "difference": "; ".join(
                    _key_state_match(name, imp["key_states"], reference) for name, imp in seeds.items()
                )
                + f" ({episodes} episodes of {len(seeds)} full-state {'policy' if len(seeds) == 1 else 'policies'})",
            }
        )
    for task in ("trot", "bound"):
        gait_seeds = _full_state_seeds(summaries.get(f"{task}_importance", _EMPTY))
        row = {
            "figure": f"phase-vector share, {task}",
            "paper": pct(PAPER["phase_share"][task]),
            "project": f"not measured: no {task} policy of this family analysed yet",
        }
        if gait_seeds:
            shares = [imp["phase_share_mean"] or 0.0 for imp in gait_seeds.values()]
            mean_share = sum(shares) / len(shares)
            row["project"] = pct(mean_share) + (
                f" (per policy {', '.join(pct(v) for v in shares)})" if len(shares) > 1 else ""
            )
            # the paper does not define its convention exactly: the other one beside it (floor and scale over
            # every input, the phase's dimensions included), where the runs recorded it
            others = [imp.get("phase_share_all_dims_floor_mean") for imp in gait_seeds.values()]
            recorded = [float(v) for v in others if v is not None]
            if recorded and len(recorded) == len(others):
                row["project"] += f"; floor and scale over every input: {pct(sum(recorded) / len(recorded))}"
            row["difference"] = f"{100 * (mean_share - PAPER['phase_share'][task]):+.1f} points"
        (rows if gait_seeds or task == "trot" else late_rows).append(row)
    not_yet = f"not measured: needs a {family} key-state (or irrelevant-state) policy, not shipped yet"
    measured = set()
    for task in ("trot", "recovery", "bound"):
        summary = summaries.get(f"{task}_robustness", _EMPTY)
        flat_full, flat_key = _cell(summary, "full", "flat"), _cell(summary, "key", "flat")
        value = s_key(flat_key, flat_full, task) if flat_full and flat_key else None
        if flat_full and flat_key and value is not None:
            rows.append(
                {
                    "figure": f"key vs full (s_key), {task}",
                    "paper": pct(PAPER["key_vs_full_s_key"][task]),
                    "project": f"{pct(value)} ({_overall_ratio(flat_key, flat_full)}{flat_key['runs']} episodes, flat"
                    f"{_successes(flat_key, flat_full)})",
                    "difference": f"{100 * (value - PAPER['key_vs_full_s_key'][task]):+.1f} points",
                }
            )
            measured.add(task)
        for scenario in (PAPER_BOX_SCENARIO[task], "rubble"):
            kind = "box" if scenario.startswith("box") else "rubble"
            full, key = _cell(summary, "full", scenario), _cell(summary, "key", scenario)
            if full is None:
                continue
            context = ""
            if flat_full and flat_full["metrics"].get("overall"):
                share = full["metrics"]["overall"] / flat_full["metrics"]["overall"]
                context = f"full-state {scenario} / flat overall: {pct(share)}"
            row = {"figure": f"{kind} attack, {task}: key vs full (s_key)", "paper": pct(PAPER[f"{kind}_s_key"][task])}
            value = s_key(key, full, task) if key is not None else None
            if key is not None and value is not None:
                row["project"] = f"{pct(value)} ({_overall_ratio(key, full)}{key['runs']} episodes); {context}"
                row["difference"] = f"{100 * (value - PAPER[f'{kind}_s_key'][task]):+.1f} points"
            else:
                missing = "no key-state policy" if key is None else "a metric without a finite value"
                row["project"] = f"not measured ({missing}); {context}"
                row["difference"] = "–"
            rows.append(row)
    for task, value in PAPER["key_vs_full_s_key"].items():
        if task not in measured:
            rows.append({"figure": f"key vs full (s_key), {task}", "paper": pct(value), "project": not_yet})
    for task, value in PAPER["irrelevant_forward_velocity"].items():
        row = {"figure": f"irrelevant-state forward velocity, {task}", "paper": pct(value), "project": not_yet}
        summary = summaries.get(f"{task}_robustness", {"cells": []})
        full, irrelevant = _cell(summary, "full", "flat"), _cell(summary, "irrelevant", "flat")
        if full and irrelevant and full["metrics"].get("mean_forward_velocity"):
            ratio = irrelevant["metrics"]["mean_forward_velocity"] / full["metrics"]["mean_forward_velocity"]
            row["project"] = (
                f"{pct(ratio)} ({irrelevant['metrics']['mean_forward_velocity']:.2f} against "
                f"{full['metrics']['mean_forward_velocity']:.2f} m/s, {irrelevant['runs']} episodes, flat)"
            )
            row["difference"] = f"{100 * (ratio - value):+.1f} points"
        rows.append(row)
    for task, value in PAPER["key_forward_velocity"].items():
        row = {"figure": f"key-state forward velocity, {task}", "paper": f"{value} m/s", "project": not_yet}
        shipped = policies.get(f"{family}/{task}_key", {})
        if shipped.get("eval") is not None:  # from the policy's own evaluation (a1-train evaluate), not a study
            data = shipped["eval"]
            speed = data["mean_metrics"]["mean_forward_velocity"]
            starts = "test starts" if "split" in data else "validation starts from the stand"
            where = f"policies/{family}/{task}_key, {data['episodes']} {starts}"
            row["project"] = f"{speed:.2f} m/s ({where})" + _layout_deviation(shipped["policy"], task)
            row["difference"] = f"{100 * (speed / value - 1):+.1f}%"
        rows.append(row)
    return rows + late_rows


def _layout_deviation(meta: dict[str, Any], task: str) -> str:
    """A key-state policy trained on other states than the skill's key set (tasks.py, after the paper) says so."""
    from a1_core.tasks import get_task

    trained = meta["layout"]["states"]
    wanted = list(get_task(task).key_states)
    if sorted(trained) == sorted(wanted):
        return ""
    return (
        f"; deviation: trained on {', '.join(pretty(n) for n in trained)}, not the skill's key set "
        f"{', '.join(pretty(n) for n in wanted)}"
    )


def circumstance_of(run_config: dict[str, Any], control_rate_hz: float | None = None) -> str:
    """What a training variant changed against the shipped trot recipe (the estimator's defaults), in words."""
    default = EstimatorConfig()
    rate = control_rate_hz or default.control_rate_hz
    changes = []
    scenario = run_config.get("scenario", "flat")
    if scenario != "flat":
        changes.append(f"trained on {TERRAINS[scenario].description or scenario}")
    if int(run_config.get("history_length", 0) or 0):
        step = int(run_config.get("history_spacing", 1)) / rate
        changes.append(f"history: {run_config['history_length']} past samples, {step:.2f} s apart")
    if run_config.get("contact_mode", default.contact_mode) != default.contact_mode:
        changes.append("normalised contact force instead of the sigmoid contact")
    period = float(run_config.get("gait_period") or default.gait_period)
    if abs(period - default.gait_period) > 1e-6:
        changes.append(f"gait period {period:g} s ({1.0 / period:.0f} Hz)")
    return "; ".join(changes) or (
        f"the shipped recipe (flat, {default.contact_mode} contact, {default.gait_period:g} s gait period, no history)"
    )


def circumstance_rows(summary: dict, study: Study, policies: Policies) -> list[dict[str, Any]]:
    """Per training variant of the circumstance study: what changed, how it walks, what it relies on."""
    rows = []
    for name, importance, cell, folder in _analysed_settings(summary, study):
        meta = policies[folder]["policy"]
        history = importance.get("history_shares_mean") or {}
        rows.append(
            {
                "setting": name,
                "circumstance": circumstance_of(
                    meta.get("produced_by", {}).get("run_config", {}), meta.get("rates", {}).get("control_hz")
                ),
                "successes": f"{cell['successes']}/{cell['runs']}",
                "forward_velocity": cell["metrics"].get("mean_forward_velocity"),
                "key_states": ", ".join(pretty(n) for n in importance["key_states"]),
                "key_share": importance["key_share"],
                "phase_share": importance["phase_share_mean"],
                "phase_share_swing": importance["phase_share_swing_mean"],
                "phase_share_stance": importance["phase_share_stance_mean"],
                "history_shares": history if len(history) > 1 else None,
            }
        )
    return rows


def why_notes(status: list[dict[str, Any]], episodes: int | None) -> list[str]:
    """Why the figures differ, from the policies' own evaluations (plain sentences)."""
    notes = []
    if episodes:
        notes.append(f"Every study ran {episodes} episodes per setting and scenario (overridden for this page).")
    from a1_saliency.metrics import GAIT_SPEED

    slow = [r for r in status if r["task"] in GAIT_SPEED and (r["forward_velocity"] or 0) < 0.5 * GAIT_SPEED[r["task"]]]
    if slow:
        listed = ", ".join(
            f"{r['policy']} {r['forward_velocity']:.2f} m/s (s_h {r['metrics'].get('s_h', float('nan')):.2f})"
            for r in slow
        )
        notes.append(
            "Why the gait figures differ: none of these gait policies moves forward at even half its target speed "
            f"({listed}), so key/full ratios compare ways of stepping in place, where standing taller or straighter "
            "counts for most of the overall score; the paper's policies walk."
        )

    def failing(r: dict[str, Any]) -> bool:
        done, total = (int(v) for v in r["successes"].split("/"))
        return done < total

    for task in sorted({r["task"] for r in status}):
        methods = {r["policy"]: r.get("training", "SAC") for r in status if r["task"] == task}
        if len({r.get("recipe", "SAC") for r in status if r["task"] == task}) > 1:
            listed = "; ".join(f"{name}: {how}" for name, how in sorted(methods.items()))
            notes.append(
                f"The {task} policies were trained differently ({listed}), so their ratios mix the effect of the "
                "inputs with that of the training method."
            )
    cloned = sorted({r["task"] for r in status if r.get("recipe", "SAC").startswith("cloned")})
    if "trot" in cloned:
        notes.append(
            "The trot policies were cloned from a scripted gait driven by the phase and fine-tuned with the cloning "
            "term kept; the paper's were trained by SAC from scratch, so a larger phase share here can come from "
            "the training method as much as from the task, and an irrelevant-state policy trained the same way walks "
            "on the phase alone (the paper's irrelevant-state finding rests on training from scratch)."
        )
    others = [task for task in GAIT_SPEED if task != "trot" and task in cloned]
    if others:
        notes.append(
            f"The {', '.join(others)} policies were cloned from scripted gaits found by a random search "
            "(scripts/search_gait_script.py) that follow the contact schedule but have no flight phase; where the "
            "cloned actor rated best, it ships without SAC updates, and an irrelevant-state policy cloned the same "
            "way moves on the phase alone."
        )
    if "recovery" in cloned:
        notes.append(
            "The recovery policies were cloned from a scripted self-righting routine that switches its leg poses on "
            "the gravity vector, then fine-tuned by SAC with the cloning term kept; a large gravity-vector share can "
            "come from that script as much as from the task."
        )
    if any(r["task"] == "recovery" and failing(r) for r in status):
        notes.append("The recovery policy does not stand up yet, so its importance ranking describes lying still.")
    return notes
