"""Copy a training run's light part into the repository, with a README generated from its own files.

  python -m scripts.stage_run RUN DEST [--evaluate] [--policy selected]

DEST gets the run's chosen policy (policy.json, policy.safetensors: the run's best/, or with `--policy selected` the
run's selected/, the snapshot `a1-train select RUN` chose on the validation starts, with its selection.json),
`training_state.pt` (networks, optimisers, temperature, counters: no replay buffer), config.json, log.csv and the
learning curve, and a README whose figures all come from those files: how far the run is, how to resume it exactly
(from the run folder's state.pt, which stays outside the repository) or approximately (from training_state.pt with a
refilled buffer). Run it again to refresh DEST as the run goes on. `--evaluate` also evaluates the staged policy
(`a1-train evaluate`, with 20 random drops for recovery) into DEST/eval.json and quotes it; without it a stale
eval.json is removed, so the folder never pairs a policy with another policy's evaluation.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
from pathlib import Path

FILES = ("config.json",)  # copied as they are (the logs and first_success.json: stage_logs)
ROOT = Path(__file__).resolve().parents[1]
ALGORITHMS = {"sac": "SAC", "crossq": "CrossQ", "droq": "DroQ"}  # the learner a run's config names
# which policy a staged folder holds: the run's best/ or selected/, or (kept) the one it already holds, for a
# continuation that has not yet beaten the test return it resumed with (so it has no best/ of its own)
POLICIES = ("best", "selected", "kept")
LOGS = {"log.csv": "learning_curve.png", "reward_terms.csv": "reward_terms.png"}  # each log and its figure
SAME_RUN = (  # what a continuation's config must share with the staged one (the light state's own check is wider)
    *("task", "states", "critic_states", "phase", "history_length", "seed", "recipe", "reward", "velocity_sigma"),
    *("velocity_frame", "mirror_fraction"),
)


def _rows(log: Path) -> list[dict[str, str]]:
    with open(log, newline="") as f:
        return list(csv.DictReader(f))


def continued_rows(prior: list[dict[str, str]], rows: list[dict[str, str]]) -> list[dict[str, str]]:
    """A light-state continuation's log after the staged one: the continuation logs from where it resumed, so the
    staged rows before its first step stand, and those from that step on are the continuation's."""
    if not rows:
        return prior
    first = int(rows[0]["env_steps"])
    return [r for r in prior if int(r["env_steps"]) < first] + rows


def resumed_from(run: Path) -> Path | None:
    """The light state a run was continued from (`--resume-from` in the command its latest policy records), or None
    for a run from the start (whose first log row, a whole number of episodes, also lies past its first epoch)."""
    made = run / "policy" / "policy.json"
    words = json.loads(made.read_text()).get("produced_by", {}).get("command", "").split() if made.is_file() else []
    if "--resume-from" not in words[:-1]:
        return None
    source = Path(words[words.index("--resume-from") + 1])
    return source if source.is_absolute() else ROOT / source  # the commands name it from the repository root


def is_continuation_of(run: Path, dest: Path) -> bool:
    """Whether `run` continues the run staged in `dest`: it resumed from DEST's light state (the same task,
    layouts, seed and recipe, which the continuation checked when it started) and tested on the same validation
    starts. Then DEST's logs are the run's beginning."""
    source = resumed_from(run)
    if source is None or not (dest / "config.json").is_file() or not (dest / "log.csv").is_file():
        return False
    config, staged = (json.loads((f / "config.json").read_text()) for f in (run, dest))
    same = all(_setting(config, k) == _setting(staged, k) for k in SAME_RUN)
    return source.resolve() == (dest / "training_state.pt").resolve() and same and _same_tests(run, dest)


def _same_tests(run: Path, dest: Path) -> bool:
    """Whether the run's test returns were measured on the staged policy's validation starts (a log measured on
    other starts is another curve, and a best return from them no bar to beat)."""
    made = [f / "policy.json" for f in (run / "policy", dest)]
    if not all(p.is_file() for p in made):
        return True  # nothing to tell them apart by
    starts = {json.loads(p.read_text()).get("produced_by", {}).get("validation_starts") for p in made}
    return len(starts) == 1


def _setting(config: dict, name: str) -> object:
    """A run's setting, or its default where the run's config.json predates it (or holds null for it)."""
    import dataclasses

    from training.config import RunConfig

    if config.get(name) is not None:
        return config[name]
    field = {f.name: f for f in dataclasses.fields(RunConfig)}.get(name)
    return None if field is None or field.default is dataclasses.MISSING else field.default


def _write_rows(path: Path, rows: list[dict[str, str]]) -> None:
    fields = list(dict.fromkeys(k for r in reversed(rows) for k in r))  # the newest rows' columns first
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, restval="")
        writer.writeheader()
        writer.writerows(rows)


def stage_logs(run: Path, dest: Path) -> None:
    """Copy the run's logs, figures and first-success report into DEST, after DEST's own when the run continues
    DEST's run (the figures drawn again from the joined logs), so a restaged continuation keeps the steps before it
    resumed."""
    continued = is_continuation_of(run, dest)
    reports = [f / "first_success.json" for f in (dest, run)]
    if reports[1].is_file() and continued and reports[0].is_file():  # its snapshots after the staged run's
        from training.first_success import joined

        both = joined(*(json.loads(r.read_text()) for r in reports))
        if both is not None:  # else DEST's stands: reports made otherwise are not one report
            reports[0].write_text(json.dumps(both, indent=2) + "\n")
    elif reports[1].is_file():
        shutil.copy2(reports[1], reports[0])
    for log, figure in LOGS.items():
        if not (run / log).exists():
            continue
        if continued and (dest / log).exists():
            from training.plots import plot_learning_curve, plot_reward_terms

            _write_rows(dest / log, continued_rows(_rows(dest / log), _rows(run / log)))
            (plot_learning_curve if log == "log.csv" else plot_reward_terms)(dest / log, dest / figure)
        else:
            shutil.copy2(run / log, dest / log)
            if (run / figure).exists():
                shutil.copy2(run / figure, dest / figure)


def _with_out(command: str, folder: str) -> str:
    """`command` with its --out value replaced by `folder`, and without a continuation it began with
    (--resume-from FILE, --reset-best): the light state here replaces them."""
    words = command.split()
    if "--out" in words:
        words[words.index("--out") + 1] = folder
    if "--resume-from" in words:
        del words[words.index("--resume-from") : words.index("--resume-from") + 2]
    return " ".join(w for w in words if w != "--reset-best")


def _test_return(row: dict) -> float:
    value = row.get("test_return")
    return float(value) if value not in (None, "", "nan") else -1.0


def _repo_path(dest: Path) -> str:
    """`dest` as the studies name it (relative to the repository root), or as given when it lies outside."""
    resolved = dest.resolve()
    return resolved.relative_to(ROOT).as_posix() if resolved.is_relative_to(ROOT) else str(dest)


def used_by(dest: Path) -> list[str]:
    """What in the repository runs the policy in `dest`: the studies that list it as a setting, and `make demo`."""
    import yaml

    name = _repo_path(dest)
    users = []
    for study in sorted((ROOT / "studies").glob("*.yaml")):
        settings = (yaml.safe_load(study.read_text()) or {}).get("settings", [])
        if any(s.get("policy") == name for s in settings):
            users.append(f"`studies/{study.name}`")
    from scripts.demo import CANDIDATES

    if name == f"policies/{CANDIDATES[0]}":  # the policy make demo runs
        users.append("`make demo`")
    return users


def status_lines(
    dest: Path, evaluated: bool, finished: bool = False, policy: str = "best", evaluated_now: bool | None = None
) -> list[str]:
    """The README's status: unfinished, whether evaluated, what uses the policy as staged, and, for a recovery
    policy chosen before its validation starts differed from its test starts, that its test poses chose it."""
    users = used_by(dest)
    used = f"used by {', '.join(users)}" if users else "not used by any study yet"
    meta = json.loads((dest / "policy.json").read_text())
    chosen_on_test = (
        not (dest / "selection.json").is_file()
        and meta["task"] == "recovery"
        and "validation_starts" not in meta.get("produced_by", {})
    )
    return [
        "no demonstrations, no cloning term, no scripted controller. **"
        + ("Finished" if finished else "Not finished")
        + ("" if evaluated else ", not evaluated")
        + f"**; {used}. Staged",
        f"with `python -m scripts.stage_run RUN {_repo_path(dest)}"
        f"{' --evaluate' if (evaluated if evaluated_now is None else evaluated_now) else ''}"
        f"{f' --policy {policy}' if policy != 'best' else ''}`"
        " (RUN: the command's `--out`).",
        *(
            [
                "Its best/ was chosen before session 17, when recovery's validation starts were its three test poses, "
                "so eval.json's three poses chose it; its random drops did not."
            ]
            if chosen_on_test
            else []
        ),
    ]


def title_line(name: str, task: str, recipe: str, steps: int, total: int) -> str:
    """The README's first line: how far the run had gone when staged (a staged folder cannot tell whether its run
    is still training, so it says the steps rather than "in progress")."""
    where = "finished" if steps >= total else "unfinished"
    return f"# {name}: {task} from scratch ({recipe} recipe), {where} at {steps} of {total} steps when staged"


def selected_lines(selection: dict, produced: dict) -> list[str]:
    """What the README says of a policy `a1-train select` chose: which snapshot, among how many, on what."""
    chosen = selection["selected"]
    return [
        f"The policy here is the run's `selected/`: its `{chosen['policy']}` policy, made at {produced['env_steps']}",
        f"steps, which `a1-train select RUN --episodes {selection['episodes']}{_rank_flag(selection)}` chose among the"
        " run's",
        f"{len(selection['candidates'])} policy folders (its snapshots, `best/` and `policy/`) on {chosen['episodes']}",
        f"validation starts of {selection['duration_s']:g} s, where it met the criterion "
        f"{chosen['successes']}/{chosen['episodes']}"
        + (
            f" and also held its heading in {chosen['successes_heading_held']}"
            if selection.get("ranked_by") == "heading_held"
            else ""
        )
        + " (`selection.json`).",
        "The test starts eval.json reports chose nothing.",
    ]


def _rank_flag(selection: dict) -> str:
    """The select command's ranking flag, where it ranked by more than the criterion."""
    rank = selection.get("ranked_by", "criterion")
    return "" if rank == "criterion" else f" --rank-by {rank}"


def _first_step(dest: Path) -> int:
    """The first epoch reward_terms.csv holds (runs older than the file begin it where they resumed)."""
    return int(_rows(dest / "reward_terms.csv")[0]["env_steps"])


def _evaluate(dest: Path, task: str) -> dict:
    from a1_core.tasks import get_task

    from training.evaluate import evaluate

    result = evaluate(dest, drops=20 if get_task(task).kind_spec.starts_fallen else 0)  # random drops too
    (dest / "eval.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def _evaluation_lines(dest: Path, result: dict) -> list[str]:
    from scripts.ship_policy import evaluation_line

    lines = [evaluation_line(dest.relative_to(dest.parent.parent).as_posix(), result), ""]
    drops = result.get("random_drops")
    if drops:
        lines += [
            f"From {drops['episodes']} random-pose drops (seed {drops['seed']}) it stood within 3 s, and stayed",
            f"standing, in {drops['successes']}/{drops['episodes']}.",
            "",
        ]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(prog="stage_run", description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("dest", type=Path)
    parser.add_argument("--evaluate", action="store_true", help="evaluate the staged policy into DEST/eval.json")
    parser.add_argument(
        "--policy",
        choices=POLICIES,
        default=POLICIES[0],
        help="best: the run's best/ (its validation test return); selected: what `a1-train select RUN` chose",
    )
    args = parser.parse_args()
    run, dest = args.run.resolve(), args.dest
    kept = args.policy == "kept"
    if not (run / "state_light.pt").is_file() or not (kept or (run / "best" / "policy.json").is_file()):
        raise SystemExit(
            f"stage_run: {run} has no checkpoint yet (state_light.pt and best/); a continuation that has not beaten "
            "the test return it resumed with has no best/: stage it with --policy kept"
        )
    if kept and not ((dest / "policy.json").is_file() and is_continuation_of(run, dest)):
        raise SystemExit(
            f"stage_run: --policy kept keeps the policy staged in {dest}, so {run} must continue that run (the same "
            "task, layouts, seed and recipe, resumed from its light state); stage it with --policy best instead"
        )
    if args.policy == "selected" and not (run / "selection.json").is_file():
        raise SystemExit(f"stage_run: {run} has no selection.json; run `a1-train select {run} --episodes 10` first")
    selection = json.loads((run / "selection.json").read_text()) if args.policy == "selected" else None
    if selection is not None and selection.get("split") != "validation":
        raise SystemExit(
            f"stage_run: {run}/selection.json does not say it chose on the validation starts (made before session "
            f"23, perhaps on the test starts); run `a1-train select {run} --episodes 10` again"
        )
    if kept and (dest / "selection.json").is_file():
        selection = json.loads((dest / "selection.json").read_text())
    dest.mkdir(parents=True, exist_ok=True)
    # the kept policy's epoch is one of the staged log's (epoch numbers go on through a continuation, so the same
    # number in the continuation's rows is another epoch)
    kept_rows = _rows(dest / "log.csv") if kept else []
    stage_logs(run, dest)  # before config.json is replaced: it tells whether the run continues DEST's
    for name in FILES:
        if (run / name).exists():
            shutil.copy2(run / name, dest / name)
    if not kept:
        for name in ("policy.json", "policy.safetensors"):
            shutil.copy2(run / args.policy / name, dest / name)
        (dest / "selection.json").unlink(missing_ok=True)  # a selection is quoted only with the policy it chose
    if args.policy == "selected":
        shutil.copy2(run / "selection.json", dest / "selection.json")
    shutil.copy2(run / "state_light.pt", dest / "training_state.pt")
    config = json.loads((run / "config.json").read_text())
    produced = json.loads(((dest if kept else run / args.policy) / "policy.json").read_text())["produced_by"]
    continued_by = json.loads((run / "policy" / "policy.json").read_text())["produced_by"]["command"]
    rows = _rows(dest / "log.csv")  # the run's log, after the run it continues when it is a continuation
    last = rows[-1]
    total = int(config["total_steps"])
    # the epoch that exported best/ (after a reset of the best, an earlier epoch may have a higher return measured
    # on other starts); runs whose best/ matches no row fall back to the highest test return
    if "test_epoch" in produced:  # the epoch whose test episodes chose the weights made at its start
        exported = [r for r in kept_rows or rows if r.get("epoch") == str(produced["test_epoch"])]
    else:  # exported before best/ said so: the row that ends at the steps it states
        exported = [r for r in kept_rows or rows if int(r["env_steps"]) == int(produced["env_steps"])]
    best = exported[-1] if exported else max(kept_rows or rows, key=_test_return)
    made = (int(best["epoch"]) - 1, int(produced["env_steps"])) if "test_epoch" in produced else None
    command = produced["command"]
    import torch

    light_steps = int(torch.load(run / "state_light.pt", weights_only=True)["counters"][0])
    task, states = config["task"], config["states"]
    learner = ALGORITHMS.get(config.get("sac", {}).get("algorithm", "sac"), "SAC")
    evaluation = _evaluate(dest, task) if args.evaluate else None
    if evaluation is None and kept and (dest / "eval.json").is_file():  # the same policy: its evaluation stands
        evaluation = json.loads((dest / "eval.json").read_text())
    if evaluation is None:
        (dest / "eval.json").unlink(missing_ok=True)
    lines = [
        title_line(dest.name, task, config["recipe"], int(last["env_steps"]), total),
        "",
        f"Task `{task}`, states `{states}`"
        + (f" (its critics see `{config['critic_states']}`)" if config.get("critic_states") else "")
        + (f", {config['mirror_fraction']:g} of each replay batch mirrored" if config.get("mirror_fraction") else "")
        + (", the velocity terms in the episode's initial heading" if config.get("velocity_frame") == "initial" else "")
        + (
            f", the actor's mirror-symmetry loss at weight {config['sac']['mirror_loss']:g}"
            if config.get("sac", {}).get("mirror_loss")
            else ""
        )
        + f"; {learner} from scratch with `--recipe {config['recipe']}`",
        "(training/README.md):",
        *status_lines(dest, evaluation is not None, int(last["env_steps"]) >= total, args.policy, args.evaluate),
        "",
        "Made by:",
        "",
        "```bash",
        command,
        "```",
        "",
        *(
            [
                "Continued from that run's light state, without beating its best test return yet, by:",
                "",
                "```bash",
                continued_by,
                "```",
                "",
            ]
            if kept
            else []
        ),
        f"Progress when staged: {int(last['env_steps'])} of {total} environment steps ({int(last['updates'])} updates,",
        f"epoch {last.get('epoch', '?')}), {float(last['wall_s']) / 3600:.2f} h of wall time on the 2-core machine.",
        f"Last epoch's {config.get('test_episodes', 4)} test episodes: mean return {float(last['test_return']):.1f},",
        f"length {float(last['test_length']):.0f} steps, forward speed {float(last['test_velocity']):.3f} m/s.",
        *(
            selected_lines(selection, produced)
            if selection is not None
            else [
                ("The policy here is the continued run's `best/`" if kept else "The policy here is the run's `best/`")
                + f" (best mean test return {float(best['test_return']):.1f}, after epoch",
                f"{best.get('epoch', '?')}, {int(best['env_steps'])} steps)."
                if made is None
                else f"{best['epoch']}'s tests, of the weights made after epoch {made[0]}, at {made[1]} steps).",
            ]
        ),
        "",
        *(_evaluation_lines(dest, evaluation) if evaluation is not None else []),
        "Resume exactly (the run folder's `state.pt` holds the replay buffer, RNG states and counters; it is kept",
        "outside the repository, at the path in the command's `--out`): run the "
        + ("continuation's command again. A stopped and" if kept else "command again. A stopped and"),
        "resumed run repeats the uninterrupted one (tests/test_paper_recipe.py).",
        "",
        "If that folder is gone, continue approximately from the light state here: the replay buffer is refilled",
        "by the policy, and the critics train alone for the first 100 000 steps (`light_resume_critic_steps`: a",
        "continuation that trained the actor on the narrow refilled buffer at once collapsed, docs/light_resume/):",
        "",
        "```bash",
        f"{_with_out(command, 'NEW_RUN_FOLDER')} --resume-from {dest}/training_state.pt",
        "```",
        "",
        f"`training_state.pt` is the run's last checkpoint, at {light_steps} environment steps.",
        "",
        "![learning curve](learning_curve.png)",
        "",
        *(
            [
                f"Each reward term's mean per epoch (`reward_terms.csv`, logged from {_first_step(dest)} steps on):",
                "",
                "![reward terms](reward_terms.png)",
                "",
            ]
            if (dest / "reward_terms.png").exists()
            else []
        ),
    ]
    (dest / "README.md").write_text("\n".join(lines))
    print(f"stage_run: {run} -> {dest} at {last['env_steps']} steps")


if __name__ == "__main__":
    main()
