"""The study runner (a1-bench): study files, local and Ray backends, resumption, both run paths."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from experiments.backends import run_specs
from experiments.execute import run_one
from experiments.study import StudyError, load_study
from experiments.summary import load_results, summarise, write_tables

ROOT = Path(__file__).resolve().parents[1]
POLICY = str(ROOT / "policies" / "seeded" / "trot_full")


def write_study(target: Path, **overrides) -> Path:
    study = {
        "name": "tiny",
        "duration": 1.0,
        "episodes": 2,
        "baseline": "full",
        "saliency": True,
        "settings": [{"name": "full", "policy": POLICY}, {"name": "replay", "open_loop_of": "full"}],
        "scenarios": [{"name": "flat"}, {"name": "heavy", "sim": {"mass_scale": 1.1}}],
    }
    study.update(overrides)
    target.write_text(yaml.safe_dump(study))
    return target


@pytest.mark.parametrize(
    "change, message",
    [
        ({"extra": 1}, "unknown keys ['extra']"),
        ({"settings": [{"name": "full", "policy": "/nowhere"}]}, "is not a policy folder"),
        ({"scenarios": [{"name": "bad", "sim": {"masss_scale": 1.1}}]}, "unknown simulator settings ['masss_scale']"),
        ({"settings": [{"name": "r", "open_loop_of": "full"}]}, "replays 'full', which is not a policy setting"),
        ({"baseline": "nobody"}, "baseline 'nobody' is not one of the settings"),
        ({"path": "carrier_pigeon"}, "path 'carrier_pigeon' must be one of rollout, graph"),
    ],
)
def test_bad_study_files_are_named_errors(tmp_path, change, message):
    path = write_study(tmp_path / "study.yaml", **change)
    with pytest.raises(StudyError, match=message.replace("[", r"\[").replace("]", r"\]").replace("(", r"\(")):
        load_study(path)
    done = subprocess.run(
        [sys.executable, "-m", "experiments.cli", "run", str(path), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "a1-bench: error:" in done.stderr


def test_study_expands_to_stable_independent_runs(tmp_path):
    study = load_study(write_study(tmp_path / "study.yaml"))
    runs = study.expand()
    assert len(runs) == 2 * 2 * 2
    assert len({r.run_id for r in runs}) == len(runs)
    assert [r.run_id for r in load_study(tmp_path / "study.yaml").expand()] == [r.run_id for r in runs]
    replay = [r for r in runs if r.setting == "replay"]
    assert all(r.open_loop and not r.saliency and r.policy == POLICY for r in replay)
    assert {r.sim.get("mass_scale") for r in runs if r.scenario == "heavy"} == {1.1}


def test_local_study_runs_summarises_and_resumes(tmp_path):
    study = load_study(write_study(tmp_path / "study.yaml"))
    out = tmp_path / "out"
    counts = run_specs(study.expand(), out, "local", workers=2, progress=False)
    assert counts == {"total": 8, "skipped": 0, "finished": 8, "failed": 0}
    records = load_results(study, out)
    summary = summarise(study, records)
    write_tables(summary, records, out)
    cells = {(c["setting"], c["scenario"]): c for c in summary["cells"]}
    assert len(cells) == 4 and all(c["runs"] == 2 for c in cells.values())
    # the stricter gait reading beside the criterion: each run's flag, counted per cell
    for (setting, scenario), cell in cells.items():
        runs = [r for r in records if (r["spec"]["setting"], r["spec"]["scenario"]) == (setting, scenario)]
        assert cell["successes_heading_held"] == sum(r["result"]["stricter"]["heading_held"] for r in runs)
        assert cell["successes_heading_held"] <= cell["successes"]
    assert cells[("full", "flat")]["s_key"] == pytest.approx(1.0)
    # a heavier robot is a different world: its metrics differ from the flat ones
    assert cells[("full", "heavy")]["metrics"]["s_tau"] != cells[("full", "flat")]["metrics"]["s_tau"]
    importance = summary["importance"]["full"]
    assert importance["runs"] == 4 and "replay" not in summary["importance"]
    assert sum(importance["relative_importance_mean"].values()) == pytest.approx(1.0)
    assert importance["key_share"] >= 0.8 - 1e-9
    # the phase share by both conventions, each run's recorded and averaged (they differ: other floors and scales)
    assert 0 < importance["phase_share_all_dims_floor_mean"] < 1
    assert importance["phase_share_all_dims_floor_mean"] != pytest.approx(importance["phase_share_mean"])
    header = (out / "results.csv").read_text().splitlines()[0]
    assert (
        header.startswith("run_id,setting,scenario,episode")
        and len((out / "results.csv").read_text().splitlines()) == 9
    )
    again = run_specs(study.expand(), out, "local", workers=2, progress=False)
    assert again["skipped"] == 8 and again["finished"] == 0


def test_cli_run_writes_report_and_open_loop_replays_the_source_targets(tmp_path):
    path = write_study(tmp_path / "study.yaml", saliency=False, episodes=1, scenarios=[{"name": "flat"}])
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "experiments.cli", "run", str(path), "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    page = (out / "report.html").read_text()
    assert "Task performance" in page and "replay" in page and "data:image/png;base64" in page
    summary = json.loads((out / "summary.json").read_text())
    full, replay = (next(c for c in summary["cells"] if c["setting"] == s) for s in ("full", "replay"))
    assert full["metrics"] != replay["metrics"]  # closing the loop matters, even for this policy


@pytest.mark.slow  # a node graph over DDS
def test_graph_path_equals_rollout_path(tmp_path):
    study = load_study(write_study(tmp_path / "study.yaml", saliency=False, episodes=1))
    spec = study.expand()[0].to_dict()
    rollout = run_one(spec, "parity-rollout")
    graph = run_one({**spec, "path": "graph"}, "parity-graph")
    assert graph["result"]["metrics"].keys() == rollout["result"]["metrics"].keys()
    for name, value in rollout["result"]["metrics"].items():
        assert graph["result"]["metrics"][name] == pytest.approx(value, abs=1e-6), name
    assert graph["result"]["fell"] == rollout["result"]["fell"]
    assert graph["result"]["success"] == rollout["result"]["success"]
    assert (
        graph["result"]["stricter"] == rollout["result"]["stricter"] and "heading_held" in graph["result"]["stricter"]
    )


@pytest.mark.slow  # starts a local Ray cluster
def test_ray_backend_matches_local(tmp_path):
    pytest.importorskip("ray")
    study = load_study(
        write_study(tmp_path / "study.yaml", saliency=False, settings=[{"name": "full", "policy": POLICY}])
    )
    specs = study.expand()
    run_specs(specs, tmp_path / "local", "local", workers=2, progress=False)
    counts = run_specs(specs, tmp_path / "ray", "ray", workers=2, progress=False)
    assert counts["finished"] == len(specs) and counts["failed"] == 0
    local = {r["run_id"]: r["result"] for r in load_results(study, tmp_path / "local")}
    remote = {r["run_id"]: r["result"] for r in load_results(study, tmp_path / "ray")}
    assert local == remote


def _gait_metrics(overall: float, **values: float) -> dict[str, float]:
    """A study cell's gait metrics: 1.0 unless given."""
    return {"s_tau": 1.0, "s_v": 1.0, "s_psi": 1.0, "s_h": 1.0, "s_phi": 1.0, **values, "overall": overall}


def _rows(summaries: dict, family: str = "seeded") -> dict[str, dict]:
    from experiments.reproduction import compare, load_policies

    return {r["figure"]: r for r in compare(summaries, load_policies()) if r["family"] == family}


def test_reproduction_rows_compare_with_the_paper_and_say_what_is_missing():
    from experiments.reproduction import PAPER_KEY_STATES

    relative = {"joint_position": 0.5, "gravity_vector": 0.2, "foot_contact": 0.2, "joint_torque": 0.1}
    importance = {
        "full_s0": {
            "key_states": ["joint_position", "gravity_vector", "foot_contact"],
            "key_share": 0.9,
            "runs": 3,
            "phase_share_mean": 0.31,
            "phase_share_all_dims_floor_mean": 0.25,
            "relative_importance_mean": relative,
        }
    }
    flat = {"setting": "full", "scenario": "flat", "metrics": _gait_metrics(0.8, s_tau=0.9, s_psi=0.8)}
    rubble_full = {"setting": "full", "scenario": "rubble", "metrics": _gait_metrics(0.6, s_v=0.8)}
    summaries = {
        "trot_importance": {"importance": importance, "cells": []},
        "recovery_importance": {"importance": {}, "cells": []},
        "trot_robustness": {"importance": {}, "cells": [flat, rubble_full]},
        "recovery_robustness": {"importance": {}, "cells": []},
    }
    rows = _rows(summaries)
    # trotting's reference is the paper's trot set (3 states), not the union of every skill's
    assert PAPER_KEY_STATES["trot"] == ["joint_position", "gravity_vector", "base_linear_velocity"]
    assert len(PAPER_KEY_STATES["recovery"]) == 2 and len(PAPER_KEY_STATES["bound"]) == 4
    # the rule's count and the share of the paper's set, not "about 80%", which the 80% rule makes true
    assert rows["key states, trot"]["paper"] == "joint position, gravity vector, base lin. vel. (3 states)"
    found = rows["key states, trot"]["project"]
    assert "full_s0: joint position, gravity vector, foot contact (3 states, 90.0%)" in found
    assert (
        "full_s0: 2 of the paper's 3; matched joint position, gravity vector; missing base lin. vel.; "
        "extra foot contact" in rows["key states, trot"]["difference"]
    )
    assert rows["phase-vector share, trot"]["difference"] == "+3.0 points"
    # the other convention beside it: the floor and scale over every input, the phase's own dimensions included
    assert rows["phase-vector share, trot"]["project"] == "31.0%; floor and scale over every input: 25.0%"
    assert "full-state rubble / flat overall: 75.0%" in rows["rubble attack, trot: key vs full (s_key)"]["project"]
    assert rows["key vs full (s_key), trot"]["project"].startswith("not measured")
    # s_key is the mean of the per-metric ratios, not the ratio of overall scores: by hand, flat:
    # s_tau 0.9/0.9, s_v 0.5/1, s_psi 0.8/0.8, s_h 1/1, s_phi 1/1 -> (1 + 0.5 + 1 + 1 + 1) / 5 = 0.9; overall 0.76/0.8
    key = {
        "setting": "key",
        "scenario": "flat",
        "runs": 10,
        "metrics": _gait_metrics(0.76, s_tau=0.9, s_v=0.5, s_psi=0.8),
    }
    # rubble: s_v 0.4/0.8, the rest 1 -> (0.5 + 4) / 5 = 0.9 as well, but from other metrics; overall 0.66/0.6
    key_rubble = {**key, "scenario": "rubble", "metrics": _gait_metrics(0.66, s_v=0.4)}
    summaries["trot_robustness"]["cells"] += [key, key_rubble]
    rows = _rows(summaries)
    assert rows["key vs full (s_key), trot"]["project"] == "90.0% (overall ratio 95.0%; 10 episodes, flat)"
    assert rows["key vs full (s_key), trot"]["difference"] == "-9.1 points"  # the paper's 0.991
    rubble = rows["rubble attack, trot: key vs full (s_key)"]
    assert rubble["project"].startswith("90.0% (overall ratio 110.0%; 10 episodes)")
    assert rubble["difference"] == "-11.3 points"  # the paper's 1.013
    assert rows["irrelevant-state forward velocity, trot"]["project"].startswith("not measured")
    key_rubble["metrics"]["s_v"] = None  # no finite value in any run: s_key is not computed from the rest
    rows = _rows(summaries)
    assert rows["rubble attack, trot: key vs full (s_key)"]["project"].startswith("not measured (a metric without")
    key_rubble["metrics"]["s_v"] = 0.4
    flat["metrics"]["mean_forward_velocity"] = 0.5
    irrelevant = {"setting": "irrelevant", "scenario": "flat", "runs": 6, "metrics": {"mean_forward_velocity": 0.05}}
    summaries["trot_robustness"]["cells"].append(irrelevant)
    rows = _rows(summaries)
    assert rows["irrelevant-state forward velocity, trot"]["project"].startswith("10.0% (0.05 against 0.50 m/s")
    assert rows["irrelevant-state forward velocity, trot"]["difference"] == "-1.7 points"


def test_each_family_reads_its_own_studies_and_the_scratch_family_comes_first():
    from experiments.reproduction import compare, load_policies

    def seed(keys):
        return {"key_states": keys, "key_share": 0.8, "runs": 3, "phase_share_mean": 0.3}

    summaries = {
        "trot_importance": {"importance": {"full_s0": seed(["joint_position"])}, "cells": []},
        "scratch_trot_importance": {"importance": {"full_s0": seed(["gravity_vector"])}, "cells": []},
    }
    rows = compare(summaries, load_policies())
    families = [r["family"] for r in rows]
    assert families == sorted(families, key=lambda f: f != "scratch") and set(families) == {"scratch", "seeded"}
    scratch, seeded = _rows(summaries, "scratch"), _rows(summaries, "seeded")
    assert scratch["key states, trot"]["project"].startswith("full_s0: gravity vector")
    assert seeded["key states, trot"]["project"].startswith("full_s0: joint position")
    assert {r["training"] for r in rows if r["family"] == "scratch"} == {"SAC from scratch (paper recipe)"}


def test_graph_runs_lease_distinct_ros_domains():
    from experiments.execute import _domain_lease

    with _domain_lease("same-key") as first, _domain_lease("same-key") as second:
        assert first != second and 1 <= first <= 100 and 1 <= second <= 100
    with _domain_lease("same-key") as again:
        assert again == first  # released when the run ends


def test_a_run_id_does_not_depend_on_where_the_checkout_lies(tmp_path):
    """A checkout moved or cloned elsewhere (CI's) names each run as this one does, so the results its output
    folder has are found, not run again."""
    import shutil

    ids = []
    for place in ("here", "there/deeper"):
        root = tmp_path / place
        shutil.copytree(POLICY, root / "policies" / "p")
        path = write_study(root / "study.yaml", settings=[{"name": "full", "policy": "policies/p"}])
        ids.append([r.run_id for r in load_study(path, root=root).expand()])
    assert ids[0] == ids[1]


def test_a_retrained_policy_in_the_same_folder_is_a_new_run(tmp_path):
    import shutil

    folder = tmp_path / "policy"
    shutil.copytree(POLICY, folder)
    path = write_study(tmp_path / "study.yaml", settings=[{"name": "full", "policy": str(folder)}])
    before = {r.run_id for r in load_study(path).expand()}
    meta = json.loads((folder / "policy.json").read_text())
    meta["produced_by"] = "a later training run"
    (folder / "policy.json").write_text(json.dumps(meta))
    after = {r.run_id for r in load_study(path).expand()}
    assert before.isdisjoint(after)


def test_reproduction_rows_pool_the_full_state_seeds():
    def seed(keys, phase):
        return {"key_states": keys, "key_share": 0.8, "runs": 3, "phase_share_mean": phase}

    importance = {
        "full_s0": seed(["joint_position", "gravity_vector"], 0.30),
        "full_s1": seed(["joint_position", "foot_contact"], 0.40),
        "key": seed(["joint_position"], 0.9),  # not a full-state seed: left out
    }
    empty = {"importance": {}, "cells": []}
    summaries = {
        "trot_importance": {"importance": importance, "cells": []},
        "recovery_importance": empty,
        "trot_robustness": empty,
        "recovery_robustness": empty,
    }
    rows = _rows(summaries)
    assert "full_s0:" in rows["key states, trot"]["project"] and "full_s1:" in rows["key states, trot"]["project"]
    difference = rows["key states, trot"]["difference"]
    assert "full_s0: 2 of the paper's 3; matched joint position, gravity vector; missing base lin. vel." in difference
    assert (
        "full_s1: 1 of the paper's 3; matched joint position; missing gravity vector, base lin. vel.; "
        "extra foot contact" in difference
    )
    assert "6 episodes of 2 full-state policies" in rows["key states, trot"]["difference"]
    assert rows["phase-vector share, trot"]["project"].startswith("35.0%")
    assert rows["phase-vector share, trot"]["difference"] == "+7.0 points"


def test_circumstance_rows_name_each_variants_change_and_history_shares(tmp_path):
    from experiments.reproduction import circumstance_of, circumstance_rows, load_policies
    from experiments.study import load_study

    assert circumstance_of({}).startswith("the shipped recipe")
    assert circumstance_of({"scenario": "rough"}) == "trained on rough terrain (0-3 cm)"
    assert circumstance_of({"history_length": 2, "history_spacing": 4}) == "history: 2 past samples, 0.16 s apart"
    assert circumstance_of({"gait_period": 0.2}) == "gait period 0.2 s (5 Hz)"
    assert "normalised contact" in circumstance_of({"contact_mode": "normalized"})
    study = tmp_path / "circumstances.yaml"
    study.write_text(
        "name: trot_circumstances\nsaliency: true\nsettings:\n  - {name: full, policy: policies/seeded/trot_full}\n"
        "  - {name: missing, policy: policies/seeded/trot_key}\nscenarios:\n  - {name: flat}\n"
    )

    def importance(history):
        return {
            "key_states": ["joint_position", "foot_contact"],
            "key_share": 0.82,
            "phase_share_mean": 0.5,
            "phase_share_swing_mean": 0.6,
            "phase_share_stance_mean": 0.4,
            "history_shares_mean": history,
        }

    cell = {"setting": "full", "scenario": "flat", "runs": 3, "successes": 2, "metrics": {"mean_forward_velocity": 0.5}}
    summary = {"importance": {"full": importance({"0": 0.7, "1": 0.2, "2": 0.1})}, "cells": [cell]}
    study = load_study(study, ROOT)
    rows = circumstance_rows(summary, study, load_policies())
    assert len(rows) == 1  # the setting without results is left out, not shown as zeros
    row = rows[0]
    assert row["successes"] == "2/3" and row["circumstance"].startswith("the shipped recipe")
    assert row["history_shares"] == {"0": 0.7, "1": 0.2, "2": 0.1}
    summary["importance"]["full"] = importance({"0": 1.0})
    assert (
        circumstance_rows(summary, study, load_policies())[0]["history_shares"] is None
    )  # no history layout, no history column


def test_bound_rows_come_from_the_bound_studies_when_they_exist():
    empty = {"importance": {}, "cells": []}
    summaries = {name: empty for name in ("trot_importance", "recovery_importance", "trot_robustness")}
    summaries["recovery_robustness"] = empty
    rows = _rows(summaries)
    assert rows["phase-vector share, bound"]["project"].startswith("not measured")
    seed = {"key_states": ["joint_position"], "key_share": 0.85, "runs": 3, "phase_share_mean": 0.42}
    flat = {"setting": "full", "scenario": "flat", "runs": 6, "metrics": _gait_metrics(0.8, s_v=0.4)}
    key = {"setting": "key", "scenario": "flat", "runs": 6, "metrics": _gait_metrics(0.76, s_v=0.3)}  # s_key 0.95
    summaries["bound_importance"] = {"importance": {"full_s0": seed}, "cells": []}
    summaries["bound_robustness"] = {"importance": {}, "cells": [flat, key]}
    rows = _rows(summaries)
    assert rows["phase-vector share, bound"]["difference"] == "+4.0 points"
    assert rows["key vs full (s_key), bound"]["project"].startswith("95.0% (overall ratio 95.0%")
    assert "key states, bound" in rows


def test_every_shipped_study_loads_with_shipped_policies_of_its_task():
    """The study files `make reproduce` runs name policies that exist, load, and were trained for the
    study's task (a bound study must not pick up a trot policy by a copy-paste slip), each of its family
    (a scratch_ study only from-scratch policies, the others none)."""
    from a1_core.controller import PolicyController

    from experiments.reproduction import REPRODUCTION_STUDIES

    files = sorted((ROOT / "studies").glob("*.yaml"))
    assert {f.stem for f in files} >= set(REPRODUCTION_STUDIES)
    for path in files:
        study = load_study(path, ROOT)
        assert study.expand(), path.name
        tasks = {PolicyController.load(s.policy).metadata.task for s in study.settings}
        scratch = path.stem.startswith("scratch_")
        assert tasks == {path.stem.removeprefix("scratch_").split("_")[0]}, (path.name, tasks)
        if path.stem != "trot_training_method":  # it compares across families
            assert all(("policies/scratch/" in s.policy) == scratch for s in study.settings), path.name


def test_the_shipped_robustness_studies_use_the_papers_rubble_patch_per_skill():
    from a1_sim.config import SimConfig

    expected = {"trot": (0.8, 0.5), "bound": (0.8, 0.5), "recovery": (0.8, 0.8)}
    for task, area in expected.items():
        study = load_study(ROOT / f"studies/{task}_robustness.yaml")
        (rubble,) = [s for s in study.scenarios if s.name == "rubble"]
        assert SimConfig.from_dict(rubble.sim).rubble_area == area, task


def test_training_method_rows_name_each_policys_training(tmp_path):
    from experiments.comparison import training_method_rows
    from experiments.reproduction import load_policies
    from experiments.study import load_study

    study = tmp_path / "method.yaml"
    study.write_text(
        "name: trot_training_method\nsaliency: true\nsettings:\n"
        "  - {name: seeded_full, policy: policies/seeded/trot_full}\n"
        "  - {name: scratch_full, policy: policies/scratch/trot_full_sigma05}\n"
        "  - {name: missing, policy: policies/scratch/trot_key_sigma05}\nscenarios:\n  - {name: flat}\n"
    )
    importance = {"key_states": ["joint_position", "base_position"], "key_share": 0.81, "phase_share_mean": 0.28}
    cells = [
        {"setting": name, "scenario": "flat", "task": "trot", "runs": 5, "successes": n, "metrics": {}}
        for name, n in (("seeded_full", 5), ("scratch_full", 4))
    ]
    summary = {"importance": {"seeded_full": importance, "scratch_full": importance}, "cells": cells}
    rows = {r["setting"]: r for r in training_method_rows(summary, load_study(study, ROOT), load_policies())}
    assert set(rows) == {"seeded_full", "scratch_full"}  # no results, no row
    assert rows["seeded_full"]["training"].startswith("cloned from 20000 scripted-gait steps, then SAC")
    assert rows["scratch_full"]["training"] == "SAC from scratch (paper recipe)"
    assert rows["scratch_full"]["policy"] == "scratch/trot_full_sigma05" and rows["scratch_full"]["successes"] == "4/5"
    assert rows["scratch_full"]["key_states"] == "joint position, base position"


def test_a_family_without_studies_gets_no_rows_and_a_partial_page_says_what_it_left_out(tmp_path):
    from experiments.reproduction import compare, load_policies, write_page

    seed = {"key_states": ["gravity_vector"], "key_share": 0.8, "runs": 3, "phase_share_mean": 0.3}
    summaries = {"scratch_trot_importance": {"importance": {"full_s0": seed}, "cells": []}}
    summaries["trot_training_method"] = {"importance": {}, "cells": []}  # not a seeded family study
    rows = compare(summaries, load_policies())
    assert rows and {r["family"] for r in rows} == {"scratch"}  # no seeded "not measured" rows
    write_page(rows, summaries, load_policies(), tmp_path)
    page = json.loads((tmp_path / "reproduction.json").read_text())
    assert "trot_importance" in page["studies_not_run"] and "scratch_trot_importance" not in page["studies_not_run"]
    assert "A partial page" in (tmp_path / "index.html").read_text()
    # the page's data beside it: its rows follow again from the summaries it wrote
    written = {p.stem: json.loads(p.read_text()) for p in (tmp_path / "studies").glob("*.json")}
    assert set(written) == set(summaries) and compare(written, load_policies()) == page["rows"]


def test_a_key_state_policy_trained_on_another_set_than_its_skills_is_labelled():
    """The paper's pace and gallop use bounding's key states; the seeded pace_key was trained on trotting's."""
    from experiments.comparison import _layout_deviation

    pace = ROOT / "policies/seeded/pace_key"
    assert json.loads((pace / "policy.json").read_text())["layout"]["states"] == [
        "joint_position",
        "gravity_vector",
        "base_linear_velocity",
    ]
    said = _layout_deviation(json.loads((pace / "policy.json").read_text()), "pace")
    assert said.startswith("; deviation: trained on joint position, gravity vector, base lin. vel.")
    assert said.endswith("base lin. vel., base ang. vel.")
    gallop = json.loads((ROOT / "policies/seeded/gallop_key/policy.json").read_text())
    assert _layout_deviation(gallop, "gallop") == ""  # trained on the bound set


def test_the_committed_page_follows_from_its_committed_study_summaries():
    """docs/reproduction/: every row, circumstance and training-method row is what the comparison computes from
    the study summaries committed beside the page (and the policies' own files), so no figure on it is orphaned."""
    from experiments.comparison import circumstance_rows, compare, training_method_rows
    from experiments.reproduction import load_policies
    from experiments.study import load_study

    policies = load_policies()
    folder = ROOT / "docs/reproduction"
    page = json.loads((folder / "reproduction.json").read_text())
    summaries = {p.stem: json.loads(p.read_text()) for p in sorted((folder / "studies").glob("*.json"))}
    assert set(summaries) == set(page["studies"])
    assert compare(summaries, policies) == page["rows"]
    if "trot_circumstances" in summaries:
        study = load_study(ROOT / "studies/trot_circumstances.yaml", ROOT)
        assert circumstance_rows(summaries["trot_circumstances"], study, policies) == page["circumstances"]
    if "trot_training_method" in summaries:
        study = load_study(ROOT / "studies/trot_training_method.yaml", ROOT)
        assert training_method_rows(summaries["trot_training_method"], study, policies) == page["training_methods"]
    for name in summaries:  # each study's runs beside its summary
        assert (folder / "studies" / f"{name}.results.csv").is_file(), name


def test_the_committed_page_is_what_its_summaries_and_todays_policy_files_render(tmp_path):
    """A restaged or re-evaluated policy leaves the page stale unless it is rendered again
    (`a1-bench reproduce --render-only`): the committed page must equal that rendering, byte for byte."""
    from experiments.reproduction import rerender

    folder = tmp_path / "reproduction"
    shutil.copytree(ROOT / "docs/reproduction", folder)
    rerender(folder)
    for name in ("reproduction.json", "index.html"):
        assert (folder / name).read_text() == (ROOT / "docs/reproduction" / name).read_text(), name


def test_render_only_without_summaries_is_one_error_line(tmp_path, capsys):
    from experiments.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["reproduce", "--render-only", "--out", str(tmp_path)])
    assert exit_.value.code != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds no study summary" in err[0] and "a1-bench reproduce --out" in err[0]
    with pytest.raises(SystemExit):
        main(["reproduce", "--render-only", "--out", str(tmp_path), "--workers", "2", "--studies"])
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "drop --studies, --workers, or drop --render-only" in err[0]


def test_a_quick_look_page_keeps_its_episodes_note_when_rendered_again(tmp_path):
    from experiments.reproduction import rerender

    folder = tmp_path / "reproduction"
    shutil.copytree(ROOT / "docs/reproduction", folder)
    page = json.loads((folder / "reproduction.json").read_text())
    (folder / "reproduction.json").write_text(json.dumps({**page, "episodes_override": 2}))
    rerender(folder)
    assert json.loads((folder / "reproduction.json").read_text())["episodes_override"] == 2
    assert (
        "Every study ran 2 episodes per setting and scenario (overridden for this page)."
        in (folder / "index.html").read_text()
    )


def test_a_recovery_studys_table_has_no_fall_column_and_a_gaits_has_one(tmp_path):
    from experiments.summary import write_tables

    def record(run_id: str, fell):
        spec = {"setting": "full", "scenario": "flat", "episode": 0, "path": "rollout"}
        return {"run_id": run_id, "spec": spec, "result": {"case": "c", "success": True, "fell": fell, "metrics": {}}}

    for name, fell in (("recovery", None), ("trot", False)):
        write_tables({"cells": [], "importance": {}}, [record("a", fell), record("b", fell)], tmp_path / name)
        header = (tmp_path / name / "results.csv").read_text().splitlines()[0].split(",")
        assert ("fell" in header) is (fell is not None), name


def test_a_study_may_analyse_a_policy_folder_outside_policies(tmp_path):
    """A setting may name a run's folder: the page reads its files beside the shipped ones (policy_files)."""
    import shutil

    from experiments.comparison import training_method_rows
    from experiments.policy_files import load_policies
    from experiments.reproduction_page import _with_settings
    from experiments.study import load_study

    best = tmp_path / "run" / "best"
    best.mkdir(parents=True)
    shutil.copy2(ROOT / "policies/scratch/trot_full_sigma05/policy.json", best / "policy.json")
    study = tmp_path / "method.yaml"
    study.write_text(
        f"name: trot_training_method\nsaliency: true\nsettings:\n  - {{name: run, policy: {best}}}\n"
        "scenarios:\n  - {name: flat}\n"
    )
    importance = {"key_states": ["joint_position"], "key_share": 0.8, "phase_share_mean": 0.3}
    cell = {"setting": "run", "scenario": "flat", "task": "trot", "runs": 2, "successes": 1, "metrics": {}}
    loaded = load_study(study, ROOT)
    rows = training_method_rows(
        {"importance": {"run": importance}, "cells": [cell]}, loaded, _with_settings(load_policies(), loaded)
    )
    assert rows[0]["policy"] == str(best.resolve()) and rows[0]["training"] == "SAC from scratch (paper recipe)"


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["flat", "box_above"])
def test_a_committed_study_result_is_what_the_current_code_gives(scenario):
    """The reproduction page's from-scratch trot rows come from results.csv files made sessions ago: one run of
    the study, made again now, equals its committed row, so a change that moves the page's figures fails here."""
    import csv

    name = "scratch_trot_robustness"
    # the row is found by what it ran: rows committed before run ids left the policy's folder out carry ids that
    # hashed the folder of the checkout that ran them
    with open(ROOT / "docs/reproduction/studies" / f"{name}.results.csv", newline="") as f:
        rows = {(row["setting"], row["scenario"], int(row["episode"])): row for row in csv.DictReader(f)}
    specs = load_study(ROOT / "studies" / f"{name}.yaml", root=ROOT).expand()
    spec = next(s for s in specs if s.setting == "key" and s.scenario == scenario and s.episode == 0)
    metrics = run_one(spec.to_dict(), spec.run_id)["result"]["metrics"]
    committed = {k: float(v) for k, v in rows[("key", scenario, 0)].items() if k in metrics}
    # the results hold the metrics of their day; a figure added since (max_yaw_drift_deg) is not in them
    assert {"s_tau", "s_v", "s_psi", "s_h", "s_phi", "overall", "heading_error_deg"} <= set(committed)
    again = {k: metrics[k] for k in committed}
    assert again == pytest.approx(committed, rel=1e-6), f"rerun the study {name}"
