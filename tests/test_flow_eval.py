"""eval-flow's statistics: a separate test set, per-task ADE, paired differences, the report."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from run_helpers import copy_run_with, load_script

from faf_sim.agents.flow.config import check_comparable, preset, with_method
from faf_sim.agents.flow.dataset import check_disjoint_seeds, load_demos
from faf_sim.agents.flow.evaluate import (
    DemoCache,
    curve_subset,
    paired_differences,
    per_task_ade,
    seed_groups,
)
from faf_sim.agents.flow.synthetic_data import write_task_file
from faf_sim.cli import main
from faf_sim.eval.flow_report import paired_table, per_task_table, report_markdown, seeds_table
from faf_sim.eval.seed_means import between_seeds, pool_seed_differences, seed_summary

R = 32  # synthetic image size [px]
ZERO_SHOT = ("StackCup",)


def _write(out, seed_start, demos=(4, 2)):
    out.mkdir(parents=True, exist_ok=True)
    write_task_file(out / "BinPicking.hdf5", "BinPicking", demos[0], R, seed_start=seed_start)
    write_task_file(out / "StackCup.hdf5", "StackCup", demos[1], R, seed_start=seed_start)
    return out


def test_a_test_set_scores_every_demo_and_must_not_repeat_training_seeds(tmp_path):
    train_dir = _write(tmp_path / "train", 0)
    test_dir = _write(tmp_path / "test", 100, demos=(5, 3))
    check_disjoint_seeds(train_dir, test_dir)  # seeds 100.. against 0..3: fine
    in_domain = load_demos(test_dir, "in_domain", 8, R, ZERO_SHOT, test_set=True)
    assert in_domain.task == ["BinPicking"] * 5  # every demo, not only mask/test
    zero_shot = load_demos(test_dir, "zero_shot", 8, R, ZERO_SHOT, test_set=True)
    assert zero_shot.task == ["StackCup"] * 3
    with pytest.raises(ValueError, match="no demos"):
        load_demos(test_dir, "train", 8, R, ZERO_SHOT, test_set=True)
    # without test_set the same file gives its mask/test demo only
    assert len(load_demos(test_dir, "in_domain", 8, R, ZERO_SHOT)) == 1
    overlapping = _write(tmp_path / "overlap", 3)  # seed 3 is a training seed
    with pytest.raises(ValueError, match=r"BinPicking: \[3\]"):
        check_disjoint_seeds(train_dir, overlapping)


def test_validation_scores_the_valid_seeds_and_refuses_a_test_set(tmp_path):
    train_dir = _write(tmp_path / "train", 0, demos=(6, 2))  # BinPicking: 4 train, 1 valid, 1 test
    cfg = dataclasses.replace(
        preset("tiny"), data=dataclasses.replace(preset("tiny").data, zero_shot_tasks=ZERO_SHOT)
    )
    valid = DemoCache(train_dir, validation=True).get(cfg, "in_domain")
    test = DemoCache(train_dir).get(cfg, "in_domain")
    assert set(valid.seed) == {4} and set(test.seed) == {5}  # demo_4 is mask/valid, demo_5 test
    # the zero-shot split is the held-out task's demos either way
    zero_shot = DemoCache(train_dir, validation=True).get(cfg, "zero_shot")
    assert set(zero_shot.task) == {"StackCup"} and set(zero_shot.seed) == {0, 1}
    with pytest.raises(ValueError, match="no test_dir"):
        DemoCache(train_dir, test_dir=train_dir, validation=True)
    args = ["eval-flow", "--runs", "x", "--data", str(train_dir), "--json", str(tmp_path / "j")]
    with pytest.raises(SystemExit) as refused:  # argparse: not allowed with --test-data
        main([*args, "--validation", "--test-data", str(train_dir)])
    assert refused.value.code == 2


@pytest.fixture(scope="module")
def three_task_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("three_tasks")
    for task in ("BinPicking", "CloseBox", "OpenDrawer"):
        write_task_file(out / f"{task}.hdf5", task, 4, R)
    return out


def test_curve_subset_keeps_every_task(three_task_dir):
    demos = load_demos(three_task_dir, "in_domain", 8, R, ZERO_SHOT, test_set=True)
    assert len(demos) == 12
    subset = demos.subset(curve_subset(demos, 4))
    assert len(subset) <= 4 and set(subset.task) == set(demos.task)
    assert curve_subset(demos, None) == slice(None)
    assert len(demos.subset(curve_subset(demos, 1000))) == len(demos)


def _scores(ade):
    ade = np.asarray(ade, dtype=float)
    return {r: {"ade": ade} for r in ("all", "ee_exact", "ee_heuristic")}


def test_per_task_ade_and_paired_differences():
    per_task = per_task_ade(_scores([1.0, 3.0, np.nan, 10.0]), ["A", "A", "B", "C"])
    assert per_task["A"]["ee_exact"] == 2.0 and per_task["B"]["ee_exact"] is None
    assert per_task["C"]["all"] == 10.0
    samples = {
        "faf": {s: _scores([1.0, 2.0, 3.0]) for s in ("in_domain", "zero_shot")},
        "static": {s: _scores([5.0, 6.0, 2.0]) for s in ("in_domain", "zero_shot")},
    }
    paired = paired_differences(samples, "faf", resamples=500, seed=0)
    assert set(paired) == {"static"}
    d = paired["static"]["in_domain"]["ee_exact"]
    assert d["diff"] == pytest.approx((4 + 4 - 1) / 3) and d["b_worse"] == 2 and d["n"] == 3
    assert d["lo"] <= d["diff"] <= d["hi"]
    results = {"paired": {"reference": "faf", "methods": paired}}
    assert "| static | +2.33 | [" in paired_table(results)
    results["per_task"] = {"faf": {"in_domain": per_task}}
    table = per_task_table(results, "in_domain")
    assert "| A | 2.00 |" in table and "| B | - |" in table


def _with_train(cfg, **values):
    return dataclasses.replace(cfg, train=dataclasses.replace(cfg.train, **values))


def test_seed_groups_join_runs_that_differ_only_in_the_seed():
    faf = preset("tiny")
    k0 = with_method(faf, "faf", k=0.0)
    configs = {
        "faf": faf,
        "faf_k0": k0,
        "faf@s1": _with_train(faf, seed=1),
        "faf@lr": _with_train(faf, seed=1, lr=1.0),  # another config, not another seed
        "faf_k0@s7": _with_train(k0, seed=7),
    }
    assert seed_groups(configs) == {
        "faf": ["faf", "faf@s1"],
        "faf_k0": ["faf_k0", "faf_k0@s7"],
        "faf@lr": ["faf@lr"],
    }


def test_seed_groups_keep_apart_other_data_and_repeated_seeds():
    faf = preset("tiny")
    configs = {
        "faf": faf,
        "faf@s1": _with_train(faf, seed=1),
        "faf@x3": faf,  # seed 0 again, trained on other data
        "faf@x3s1": _with_train(faf, seed=1),
        "faf@old": _with_train(faf, seed=2),  # no record of its data
    }
    data = {"faf": "a", "faf@s1": "a", "faf@x3": "b", "faf@x3s1": "b"}
    assert seed_groups(configs, data) == {
        "faf": ["faf", "faf@s1"],
        "faf@x3": ["faf@x3", "faf@x3s1"],
        "faf@old": ["faf@old"],
    }
    # without the data, a second seed-0 run is not a replicate of the first: a new group
    assert seed_groups({"faf": faf, "faf@s1": configs["faf@s1"], "faf@x3": faf}) == {
        "faf": ["faf", "faf@s1"],
        "faf@x3": ["faf@x3"],
    }


def test_seed_summary_averages_each_sample_over_the_seeds_before_pairing():
    splits, regions = ("in_domain",), ("all", "ee_exact")
    per_sample = {
        "faf": {"in_domain": _scores([1.0, 2.0, np.nan])},
        "faf@s1": {"in_domain": _scores([3.0, 2.0, np.nan])},
        "k0": {"in_domain": _scores([2.0, 5.0, np.nan])},
        "k0@s1": {"in_domain": _scores([2.0, 1.0, np.nan])},
    }
    groups = {"faf": ["faf", "faf@s1"], "k0": ["k0", "k0@s1"]}
    seeds = {"faf": [0, 1], "k0": [1, 0]}  # k0's runs were listed seed 1 first
    section = seed_summary(per_sample, groups, "faf", splits, regions, 200, 0, seeds)
    faf = section["groups"]["faf"]["in_domain"]["ee_exact"]
    assert faf["ade_runs"] == [1.5, 2.5] and faf["ade"] == 2.0  # NaN samples left out
    # seed-averaged samples: faf (2, 2), k0 (2, 3): the difference is 0.5 and k0 worse on one
    d = section["paired"]["k0"]["in_domain"]["ee_exact"]
    assert d["diff"] == pytest.approx(0.5) and d["b_worse"] == 1 and d["n"] == 2
    # same seed against same seed: seed 1 is runs k0 (3.5) and faf@s1 (2.5), seed 0 is runs
    # k0@s1 (1.5) and faf (1.5)
    assert d["diff_by_seed"] == {"1": pytest.approx(1.0), "0": pytest.approx(0.0)}
    # over the two runs: mean 0.5, sd 0.7071, t(0.975, 1 dof) = 12.706: 0.5 -+ 6.353
    runs = d["between_seeds"]
    assert runs["n"] == 2 and runs["positive"] == 1 and runs["mean"] == pytest.approx(0.5)
    assert (runs["lo"], runs["hi"]) == (
        pytest.approx(-5.853, abs=1e-3),
        pytest.approx(6.853, abs=1e-3),
    )
    assert "faf" not in section["paired"]
    for group in section["groups"].values():
        group["zero_shot"] = group["in_domain"]
    section["paired"]["k0"]["zero_shot"] = section["paired"]["k0"]["in_domain"]
    table = seeds_table({"seeds": section})
    assert "| faf | 0,1 | 2.00 | 1.50 / 2.50 | - | - |" in table
    assert "| k0 | 1,0 | 2.50 | 3.50 / 1.50 | +0.50 [" in table
    assert "| +1.00 / +0.00 | +0.50 [-5.85, +6.85] |" in table
    with pytest.raises(ValueError, match="reference group"):
        seed_summary(per_sample, groups, "fm", splits, regions)


def test_between_seeds_is_the_t_interval_over_training_runs():
    # mean 2, sd 1, t(0.975, 2 dof) = 4.3027: 2 -+ 4.3027 / sqrt(3) = 2 -+ 2.4841
    runs = between_seeds([1.0, 2.0, 3.0])
    assert runs["mean"] == pytest.approx(2.0) and runs["sd"] == pytest.approx(1.0)
    assert runs["lo"] == pytest.approx(-0.4841, abs=1e-4)
    assert runs["hi"] == pytest.approx(4.4841, abs=1e-4)
    assert runs["positive"] == 3
    # level 0.5, 1 dof: t(0.75) = 1 (the Cauchy quantile), sd sqrt(2): -2 -+ 1
    half = between_seeds([-1.0, -3.0], level=0.5)
    assert (half["lo"], half["hi"]) == (pytest.approx(-3.0), pytest.approx(-1.0))
    assert half["positive"] == 0
    one = between_seeds([1.5])
    assert one["n"] == 1 and one["lo"] is None and one["sd"] is None
    for bad in ([], [1.0, float("nan")]):
        with pytest.raises(ValueError, match="non-empty list"):
            between_seeds(bad)


def _seeds_json(tasks, diffs, reference="faf"):
    """An eval-flow JSON with only what pooling reads: meta and the seeds section."""
    return {
        "meta": {"zero_shot_tasks": list(tasks), "test_data": "data_test"},
        "seeds": {
            "reference": reference,
            "paired": {
                group: {"in_domain": {"ee_exact": {"diff_by_seed": by_seed}}}
                for group, by_seed in diffs.items()
            },
        },
    }


def test_pooling_counts_each_run_once_across_jsons():
    split_a = _seeds_json(("StackCup",), {"k0": {"0": 1.0, "1": 3.0}})
    later = _seeds_json(("StackCup",), {"k0": {"1": 3.0, "2": 2.0}})  # seed 1 again: same runs
    split_b = _seeds_json(("CloseBox",), {"k0": {"0": -2.0, "1": float("nan")}})
    pooled = pool_seed_differences([split_a, later, split_b], "in_domain", "ee_exact")
    k0 = pooled["groups"]["k0"]
    assert sorted(u["diff"] for u in k0["units"]) == [-2.0, 1.0, 2.0, 3.0]  # NaN: empty region
    assert k0["n"] == 4 and k0["mean"] == pytest.approx(1.0) and k0["positive"] == 3
    clash = _seeds_json(("StackCup",), {"k0": {"1": 2.5}})
    with pytest.raises(ValueError, match="not the same runs"):
        pool_seed_differences([split_a, clash], "in_domain", "ee_exact")
    with pytest.raises(ValueError, match="references differ"):
        pool_seed_differences([split_a, _seeds_json(("X",), {}, "fm")], "in_domain", "ee_exact")
    with pytest.raises(ValueError, match="neither a seeds nor a paired section"):
        pool_seed_differences([split_a, {"meta": {}}], "in_domain", "ee_exact")


def test_pooling_takes_one_seed_jsons_from_their_paired_section():
    """A JSON of one run per method (seed 3 of each) has no seeds section: its paired
    differences count where the method's run has the reference's seed."""

    def method(seed):
        return {"train": {"seed": seed}}

    def paired(diff):
        return {"in_domain": {"ee_exact": {"diff": diff}}}

    seed3 = {
        "meta": {"zero_shot_tasks": ["StackCup"], "test_data": "data_test"},
        "methods": {
            "faf": method(3),
            "k0": method(3),
            "k0@other_seed": method(4),  # not the reference's seed: no same-seed pair
            "faf@again": method(3),  # the reference's own method: never a unit
            "static": {},
        },
        "paired": {
            "reference": "faf",
            "methods": {
                "k0": paired(-0.5),
                "k0@other_seed": paired(9.0),
                "faf@again": paired(0.1),
                "static": paired(100.0),
            },
        },
    }
    earlier = _seeds_json(("StackCup",), {"k0": {"0": 1.0, "3": -0.5}})  # seed 3 scored before
    pooled = pool_seed_differences([earlier, seed3], "in_domain", "ee_exact")
    assert set(pooled["groups"]) == {"k0"}
    k0 = pooled["groups"]["k0"]
    assert sorted((u["seed"], u["diff"]) for u in k0["units"]) == [(0, 1.0), (3, -0.5)]


def test_seed_pool_script_writes_the_pooled_table(tmp_path):
    def full(tasks, by_seed):  # the same differences in every split and region
        entry = {"diff_by_seed": by_seed}
        regions = {"ee_exact": entry, "ee_heuristic": entry}
        results = _seeds_json(tasks, {})
        results["seeds"]["paired"]["k0"] = {"in_domain": regions, "zero_shot": regions}
        return results

    paths = []
    for name, tasks, by_seed in (
        ("a", ("StackCup",), {"0": -1.0, "1": 2.0}),
        ("b", ("X",), {"0": 2.0}),
    ):
        paths.append(tmp_path / f"{name}.json")
        paths[-1].write_text(json.dumps(full(tasks, by_seed)))
    out = tmp_path / "pool.json"
    assert load_script("flow_seed_pool").main([*map(str, paths), "--json", str(out)]) == 0
    k0 = json.loads(out.read_text())["regions"]["ee_exact"]["in_domain"]["groups"]["k0"]
    assert k0["n"] == 3 and k0["mean"] == pytest.approx(1.0) and k0["positive"] == 2
    text = out.with_suffix(".md").read_text()
    # mean 1, sd sqrt(3), t(0.975, 2 dof) 4.3027: 1 -+ 4.3027
    assert "| k0 | +1.00 | [-3.30, +5.30] | 2/3 |" in text
    # StackCup alone: mean 0.5, sd 2.1213, t(0.975, 1 dof) 12.706: 0.5 -+ 19.06
    assert "[StackCup] s0 -1.00, s1 +2.00: mean +0.50 [-18.56, +19.56]; [X] s0 +2.00" in text


def test_eval_flow_on_a_test_set_end_to_end(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("FAF_SIM_CACHE", str(tmp_path / "cache"))
    train_dir = _write(tmp_path / "train", 0, demos=(6, 2))
    test_dir = _write(tmp_path / "test", 100, demos=(4, 3))
    run = tmp_path / "faf"
    common = ["--data", str(train_dir), "--preset", "tiny", "--steps", "2", "--no-progress"]
    assert main(["train-flow", "--method", "faf", "--out", str(run), *common]) == 0
    cfg = json.loads((run / "config.json").read_text())
    assert "StackCup" in cfg["data"]["zero_shot_tasks"]
    run_seed1 = tmp_path / "faf_seed1"
    assert (
        main(["train-flow", "--method", "faf", "--seed", "1", "--out", str(run_seed1), *common])
        == 0
    )
    out = tmp_path / "flow.json"
    runs = f"{run},{run_seed1}"
    args = ["eval-flow", "--runs", runs, "--data", str(train_dir), "--json", str(out)]
    assert (
        main([*args, "--test-data", str(test_dir), "--timing-repeats", "1", "--resamples", "50"])
        == 0
    )
    results = json.loads(out.read_text())
    assert results["meta"]["samples"] == {"in_domain": 4, "zero_shot": 3}
    assert results["meta"]["test_data"] == str(test_dir)
    assert results["paired"]["reference"] == "faf"
    d = results["paired"]["methods"]["static"]["in_domain"]["all"]
    assert d["n"] == 4 and d["lo"] <= d["diff"] <= d["hi"]
    faf_ade = results["methods"]["faf"]["in_domain"]["all"]["ade"]
    static_ade = results["methods"]["static"]["in_domain"]["all"]["ade"]
    assert d["diff"] == pytest.approx(static_ade - faf_ade)  # the mean of the paired differences
    assert set(results["per_task"]["faf"]["zero_shot"]) == {"StackCup"}
    # the two seeds of faf: one group, whose ADE is the mean of the two runs'
    seeds = results["seeds"]["groups"]
    assert seeds["faf"]["runs"] == ["faf", "faf@faf_seed1"]
    assert seeds["faf"]["train_seeds"] == [0, 1]
    runs_ade = [results["methods"][n]["in_domain"]["all"]["ade"] for n in seeds["faf"]["runs"]]
    assert runs_ade[0] != runs_ade[1]  # another seed, another model
    assert seeds["faf"]["in_domain"]["all"]["ade_runs"] == pytest.approx(runs_ade)
    d = results["seeds"]["paired"]["static"]["in_domain"]["all"]
    assert d["diff"] == pytest.approx(static_ade - np.mean(runs_ade))
    markdown = out.with_suffix(".md").read_text()
    assert "ADE against faf, paired" in markdown and "ADE per task" in markdown
    assert "Over training seeds" in markdown
    static_reach = results["methods"]["static"]["zero_shot"]["all"]
    assert static_reach["moved"] == 0.0 and static_reach["true_moved"] > 0.0
    assert "| static | 0.00 |" in markdown  # the reach table: the static flow moves nothing
    # each run's training data, recorded by train-flow: BinPicking's 6 demos less valid and test
    data = results["methods"]["faf"]["train"]["data"]
    assert data["data_dir"] == str(train_dir.resolve()) and data["samples"] == 4
    assert data["sha256"] == results["methods"]["faf@faf_seed1"]["train"]["data"]["sha256"]
    assert f"| faf | {run} | 2 of 2 | {train_dir.resolve()} | 4 |" in markdown
    assert markdown == report_markdown(results)
    again = tmp_path / "again.md"
    assert main(["flow-report", str(out), "--markdown", str(again)]) == 0
    assert again.read_text() == markdown
    (tmp_path / "other.json").write_text("{}")
    capsys.readouterr()
    assert main(["flow-report", str(tmp_path / "other.json")]) == 2
    assert "not an eval-flow JSON" in capsys.readouterr().err
    # a test set that repeats training seeds is refused in one line before anything is written
    bad = tmp_path / "bad.json"
    bad_args = ["--runs", str(run), "--data", str(train_dir), "--json", str(bad)]
    capsys.readouterr()
    assert main(["eval-flow", *bad_args, "--test-data", str(train_dir)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("faf-sim eval-flow: error: test set ") and "repeats seeds" in err
    assert not bad.exists()
    # --validation: the same runs on the training data's mask/valid and its held-out task
    val = tmp_path / "val.json"
    val_args = ["eval-flow", "--runs", runs, "--data", str(train_dir), "--json", str(val)]
    assert main([*val_args, "--validation", "--timing-repeats", "1", "--resamples", "50"]) == 0
    val_results = json.loads(val.read_text())
    assert val_results["meta"]["in_domain_split"] == "valid"
    assert val_results["meta"]["samples"] == {"in_domain": 1, "zero_shot": 2}  # demo_4; StackCup
    assert "validation: in_domain = mask/valid" in val.with_suffix(".md").read_text()
    # a run with other held-out tasks has other zero-shot samples: refused before any scoring
    other = copy_run_with(run, tmp_path / "faf_other", "data", zero_shot_tasks=["BinPicking"])
    mixed = tmp_path / "mixed.json"
    mixed_args = ["--runs", f"{run},{other}", "--data", str(train_dir), "--json", str(mixed)]
    capsys.readouterr()
    assert main(["eval-flow", *mixed_args, "--test-data", str(test_dir)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"faf-sim eval-flow: error: {other} cannot be compared with {run}")
    assert "data.zero_shot_tasks" in err
    assert not mixed.exists()


def test_eval_flow_scores_a_run_that_holds_out_no_task_in_domain_only(tmp_path, monkeypatch):
    # the closed-loop flow runs train on every task (--zero-shot-tasks ''): no zero-shot split
    monkeypatch.setenv("FAF_SIM_CACHE", str(tmp_path / "cache"))
    train_dir = _write(tmp_path / "train", 0, demos=(6, 6))
    test_dir = _write(tmp_path / "test", 100, demos=(4, 3))
    run = tmp_path / "faf_all"
    train = ["train-flow", "--method", "faf", "--data", str(train_dir), "--preset", "tiny"]
    assert (
        main([*train, "--steps", "2", "--zero-shot-tasks", "", "--out", str(run), "--no-progress"])
        == 0
    )
    out = tmp_path / "flow.json"
    args = ["eval-flow", "--runs", str(run), "--data", str(train_dir), "--json", str(out)]
    assert (
        main([*args, "--test-data", str(test_dir), "--timing-repeats", "1", "--resamples", "50"])
        == 0
    )
    results = json.loads(out.read_text())
    assert results["meta"]["splits"] == ["in_domain"] and results["meta"]["zero_shot_tasks"] == []
    assert results["meta"]["samples"] == {"in_domain": 7}  # every test demo of both tasks
    assert "zero_shot" not in results["methods"]["faf"]
    assert set(results["per_task"]["faf"]["in_domain"]) == {"BinPicking", "StackCup"}
    assert set(results["paired"]["methods"]["static"]) == {"in_domain"}
    markdown = out.with_suffix(".md").read_text()
    assert "in_domain ADE" in markdown and "zero_shot" not in markdown
    assert markdown == report_markdown(results)


def test_check_comparable_names_every_setting_that_changes_the_samples():
    cfg = preset("tiny")
    other_seed = dataclasses.replace(cfg, train=dataclasses.replace(cfg.train, seed=3))
    k0 = with_method(cfg, "faf", k=0.0)
    check_comparable({"a": cfg, "b": other_seed, "c": k0})  # seed and method: same samples
    moved = dataclasses.replace(
        cfg,
        flow=dataclasses.replace(cfg.flow, horizon=cfg.flow.horizon + 1),
        data=dataclasses.replace(cfg.data, zero_shot_tasks=("BinPicking",)),
    )
    with pytest.raises(ValueError, match="b cannot be compared with a") as refused:
        check_comparable({"a": cfg, "b": moved})
    assert "flow.horizon" in str(refused.value) and "data.zero_shot_tasks" in str(refused.value)
    assert "metric_image_size" not in str(refused.value)  # only what differs is named
    bigger = dataclasses.replace(cfg, model=dataclasses.replace(cfg.model, image_size=64))
    check_comparable({"a": cfg, "b": bigger})  # scored on the same samples and units
    with pytest.raises(ValueError, match="model.image_size"):
        check_comparable({"a": cfg, "b": bigger}, ("model.image_size",))
