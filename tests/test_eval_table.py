"""`faf-sim eval-table`: reports merged per label into one table, its pictures, the success
against the flow's ADE and the training step, and the closed-loop study's targets. Synthetic
reports written by hand: no simulation, no torch."""

from __future__ import annotations

import json
import math

import cv2
import pytest

from faf_sim.cli import main
from faf_sim.eval import success_plots as plots
from faf_sim.eval.success_stats import ade_bins, wilson_interval


def episode(task: str, seed: int, ok: bool, ade=None, stats: bool = True, error=None) -> dict:
    record = {
        "task": task,
        "seed": seed,
        "success": ok,
        "steps": 10,
        "sim_s": 1.0,
        "wall_s": 2.0,
        "success_step": 10 if ok else None,
        "error": error,
    }
    if stats:
        record["stats"] = {
            "flow_ade_px": ade,
            "flow_ms": None if ade in (None, 0.0) else 30.0,
            "policy_calls": 9,
            "policy_ms": 100.0,
            "goal_success": True,
        }
    return record


def report(policy: str, task: str, successes: list[bool], seed0: int = 0) -> dict:
    """A scripted policy's report of an older eval: no label, no stats, no runs."""
    episodes = [episode(task, seed0 + i, ok, stats=False) for i, ok in enumerate(successes)]
    return {"policy": policy, "tasks": {}, "episodes": episodes, "git_commit": "abc"}


def learned(policy: str, label: str | None, episodes: list[dict], step: int | None = 1000) -> dict:
    rep = {"policy": policy, "tasks": {}, "episodes": episodes, "git_commit": "abc"}
    if label is not None:
        rep["label"] = label
    rep["runs"] = {"policy": {"run": f"runs/{label or policy}", "step": step}}
    return rep


def rate_report(policy: str, percent: int, n: int = 20, **kwargs) -> dict:
    """One task, n episodes, `percent` of them successes."""
    k = round(percent * n / 100)
    ade = 0.0 if policy == "oracle" else None if policy.startswith("dp-") else 20.0
    eps = [episode("PushChair", i, i < k, ade=ade) for i in range(n)]
    return learned(policy, policy, eps, **kwargs)


def write_all(tmp_path, reports: list[dict]) -> list[str]:
    paths = []
    for i, rep in enumerate(reports):
        path = tmp_path / f"r{i}.json"
        path.write_text(json.dumps(rep))
        paths.append(str(path))
    return paths


def eval_table(tmp_path, reports: list[dict], *extra: str) -> dict:
    out = tmp_path / "table.json"
    assert main(["eval-table", *write_all(tmp_path, reports), "--json", str(out), *extra]) == 0
    return json.loads(out.read_text())


def test_merge_two_task_sets_and_two_policies(tmp_path, capsys):
    merged = eval_table(
        tmp_path,
        [
            report("expert", "PushChair", [True, True, False, True]),
            report("expert", "StackCup", [True, True]),
            report("random", "PushChair", [False, False, False, False]),
        ],
    )["policies"]
    assert merged["expert"]["tasks"]["PushChair"]["successes"] == 3
    assert merged["expert"]["tasks"]["StackCup"]["success_rate"] == 1.0
    assert merged["random"]["tasks"]["PushChair"]["successes"] == 0
    assert len(merged["expert"]["sources"]) == 2
    text = capsys.readouterr().out
    assert "PushChair" in text and "StackCup" in text and "Avg." in text
    # 2 tables, pooled, paired and task by task (expert vs random: no faf or oracle row, so
    # the first), cost
    assert (tmp_path / "table.md").read_text().count("| expert ") == 6


def test_duplicate_episode_is_refused(tmp_path, capsys):
    path = tmp_path / "r.json"
    path.write_text(json.dumps(report("expert", "PushChair", [True])))
    assert main(["eval-table", str(path), str(path), "--json", str(tmp_path / "o.json")]) == 2
    assert "more than one report" in capsys.readouterr().err


def test_rows_by_label_and_shards_of_one_label_merged(tmp_path):
    eps = [episode("PushChair", s, s % 2 == 0, ade=0.0) for s in range(4)]
    reports = [
        learned("oracle", "oracle@step500", eps, step=500),
        learned("oracle", "oracle@step1000", eps[:2], step=1000),  # two shards of one label
        learned("oracle", "oracle@step1000", eps[2:], step=1000),
        learned("faf", None, [episode("PushChair", 0, True, ade=12.0)]),  # no label: the policy
        report("expert", "PushChair", [True]),
    ]
    result = eval_table(tmp_path, reports)
    rows = result["policies"]
    assert list(rows) == ["oracle@step500", "oracle@step1000", "faf", "expert"]
    assert rows["oracle@step1000"]["tasks"]["PushChair"]["episodes"] == 4
    assert len(rows["oracle@step1000"]["sources"]) == 2
    assert rows["oracle@step500"]["policy"] == rows["oracle@step1000"]["policy"] == "oracle"
    assert rows["oracle@step500"]["pooled"]["successes"] == 2
    colors = plots.row_colors(rows)
    assert len(set(colors.values())) == len(rows)  # snapshots get shades, not one colour
    md = (tmp_path / "table.md").read_text()
    assert "| oracle@step500 " in md and "| oracle@step1000 " in md


def test_shards_of_one_label_at_different_steps_are_refused(tmp_path, capsys):
    reports = [
        learned("oracle", None, [episode("PushChair", 0, True, ade=0.0)], step=500),
        learned("oracle", None, [episode("PushChair", 1, True, ade=0.0)], step=1000),
    ]
    paths = write_all(tmp_path, reports)
    assert main(["eval-table", *paths, "--json", str(tmp_path / "o.json")]) == 2
    err = capsys.readouterr().err
    assert "different training steps" in err and "--label" in err
    assert not list(tmp_path.glob("o*"))


def _image(path):
    image = cv2.imread(str(path))
    assert image is not None, f"{path} is not an image"
    return image


def test_pictures_exist_at_their_size(tmp_path):
    reports = [
        learned("oracle", "oracle@step500", [episode("PushChair", 0, False, ade=0.0)], step=500),
        learned("oracle", "oracle", [episode("PushChair", 0, True, ade=0.0)], step=900),
        learned("faf", "faf", [episode("StackCup", 0, True, ade=25.0)]),
        report("expert", "PushChair", [True, False]),
    ]
    result = eval_table(tmp_path, reports, "--png", str(tmp_path / "pics" / "bars.png"))
    assert _image(tmp_path / "pics" / "bars.png").shape == (
        plots.BARS_HEIGHT,
        plots.BARS_WIDTH,
        3,
    )
    assert _image(tmp_path / "table_ade.png").shape == (plots.ADE_HEIGHT, plots.ADE_WIDTH, 3)
    assert _image(tmp_path / "table_curve.png").shape == (
        plots.CURVE_HEIGHT,
        plots.CURVE_WIDTH,
        3,
    )
    assert result["pictures"]["png"] == str(tmp_path / "pics" / "bars.png")
    assert not (tmp_path / "table.png").exists()
    md = (tmp_path / "table.md").read_text()
    assert "pics/bars.png" in md and "table_ade.png" in md and "table_curve.png" in md
    ratio_line = "FaF / Oracle >= 0.9: **met** (faf 100.0%, oracle 100.0%; ratio 1.000"
    # faf on StackCup at step 1000, oracle on PushChair at step 900
    assert ratio_line + "; over different tasks; rows at different training steps" in md


def test_long_row_names_fit_in_every_picture(tmp_path):
    long = "report-faf-13-task-20k@step14400"  # a label the study wrote (32 characters)
    eps = [episode("PushChair", s, s % 2 == 0, ade=19.6) for s in range(4)]
    reports = [
        learned("faf", long, eps, step=14400),
        learned("faf", "faf", eps, step=1800),
        learned("oracle", "report-13-task-20k@step14400", eps, step=14400),
    ]
    eval_table(tmp_path, reports)
    for name in ("table.png", "table_ade.png", "table_curve.png"):
        image = _image(tmp_path / name)
        # the legend is the rightmost drawing: text cut at the border inks the last columns
        assert (image[:, -6:] == 255).all(), f"{name}: the legend runs off the picture"


def test_no_ade_picture_for_reference_flows_alone(tmp_path, capsys):
    eps = [episode("PushChair", s, s < 2, ade=1e-6) for s in range(4)]  # float rounding of 0
    out = tmp_path / "t.json"
    args = ["eval-table", *write_all(tmp_path, [learned("oracle", "oracle", eps)])]
    assert main([*args, "--json", str(out), "--ade-png", str(tmp_path / "a.png")]) == 0
    assert "only reference flows (0 px)" in capsys.readouterr().out
    result = json.loads(out.read_text())
    assert result["ade_bins"]["bins"][0]["episodes"] == 4  # the table keeps the bins
    assert result["pictures"]["ade_png"] is None and not (tmp_path / "a.png").exists()
    assert "![ade]" not in (tmp_path / "t.md").read_text()


def test_ade_bins_count_every_flow_episode_once(tmp_path):
    faf = [  # (ADE [px], success); 5.0 and 120.0 are lower edges: they open their bins
        (3.0, True),
        (5.0, True),
        (20.0, True),
        (29.9, False),
        (120.0, False),
        (math.nan, True),  # no point on the EE: no ADE, in no bin
    ]
    reports = [
        learned("oracle", "oracle", [episode("PushChair", s, s != 3, ade=0.0) for s in range(4)]),
        learned(
            "faf", "faf", [episode("PushChair", s, ok, ade=a) for s, (a, ok) in enumerate(faf)]
        ),
        learned("dp-goal", "dp-goal", [episode("PushChair", 0, True, ade=None)]),
        report("expert", "PushChair", [True, True]),
    ]
    ade = eval_table(tmp_path, reports)["ade_bins"]
    by_name = {b["name"]: b for b in ade["bins"]}
    assert list(by_name) == ["0-5", "5-15", "15-30", "30-60", "60-120", ">=120"]
    expected = {  # (episodes, successes)
        "0-5": (5, 4),  # the oracle's 4 (3 successes) and faf's 3.0 px
        "5-15": (1, 1),
        "15-30": (2, 1),
        "30-60": (0, 0),
        "60-120": (0, 0),
        ">=120": (1, 0),
    }
    assert {n: (b["episodes"], b["successes"]) for n, b in by_name.items()} == expected
    assert ade["episodes"] == sum(b["episodes"] for b in ade["bins"]) == 4 + 5
    assert by_name["0-5"]["by_row"] == {
        "oracle": {"episodes": 4, "successes": 3},
        "faf": {"episodes": 1, "successes": 1},
    }
    assert by_name["0-5"]["success_rate"] == pytest.approx(0.8)
    assert by_name["0-5"]["ci95"] == pytest.approx(list(wilson_interval(4, 5)))
    assert by_name["30-60"]["success_rate"] is None
    assert set(ade["rows"]) == {"oracle", "faf"}
    assert ade["rows"]["faf"]["mean_ade_px"] == pytest.approx((3 + 5 + 20 + 29.9 + 120) / 5)
    assert ade["rows"]["faf"]["no_ade"] == 1
    assert ade["rows"]["faf"]["success_rate"] == pytest.approx(3 / 5)
    md = (tmp_path / "table.md").read_text()
    assert "### Success against the conditioning flow's ADE" in md
    assert "oracle 3/4, faf 1/1" in md


def test_ade_bins_of_no_flow_episode_is_none():
    assert ade_bins({"expert": [episode("PushChair", 0, True, stats=False)]}) is None


def test_curve_only_when_steps_differ(tmp_path):
    def oracle(label, step):
        eps = [episode("PushChair", s, s < 2, ade=0.0) for s in range(4)]
        return learned("oracle", label, eps, step=step)

    same = eval_table(tmp_path, [oracle("a", 1000), oracle("b", 1000)])
    assert same["curves"] == {} and same["pictures"]["curve_png"] is None
    assert not (tmp_path / "table_curve.png").exists()
    assert "training step" not in (tmp_path / "table.md").read_text()

    other = tmp_path / "other"
    other.mkdir()
    differ = eval_table(other, [oracle("late", 1500), oracle("early", 500), oracle("mid", 1000)])
    points = differ["curves"]["oracle"]
    assert [(p["label"], p["step"]) for p in points] == [
        ("early", 500),
        ("mid", 1000),
        ("late", 1500),
    ]
    assert points[0]["pooled"]["ci95"] == pytest.approx(list(wilson_interval(2, 4)))
    assert (other / "table_curve.png").exists()
    assert "### Success against the training step" in (other / "table.md").read_text()


def test_common_episodes_compare_rows_on_the_seeds_they_share(tmp_path, capsys):
    final = [episode("PushChair", s, s >= 3, ade=0.0) for s in range(10)]  # 7 of 10, 0 of 0-2
    final += [episode("CloseBox", s, True, ade=0.0) for s in range(10)]  # a task only it has
    early = [episode("PushChair", s, s == 0, ade=0.0) for s in range(3)]
    reports = [learned("oracle", "late", final, step=1500), learned("oracle", "early", early, 500)]
    rows = eval_table(tmp_path, reports)["policies"]
    assert rows["late"]["pooled"]["episodes"] == 20 and rows["early"]["pooled"]["episodes"] == 3

    (tmp_path / "c").mkdir()
    common = eval_table(tmp_path / "c", reports, "--common-episodes")
    rows = common["policies"]
    assert set(rows["late"]["tasks"]) == set(rows["early"]["tasks"]) == {"PushChair"}
    assert (rows["late"]["pooled"]["successes"], rows["late"]["pooled"]["episodes"]) == (0, 3)
    assert (rows["early"]["pooled"]["successes"], rows["early"]["pooled"]["episodes"]) == (1, 3)
    assert [p["label"] for p in common["curves"]["oracle"]] == ["early", "late"]

    apart = [learned("faf", "faf", [episode("CloseBox", 5, True, ade=3.0)]), reports[1]]
    out = tmp_path / "apart.json"
    paths = write_all(tmp_path, apart)
    assert main(["eval-table", *paths, "--json", str(out), "--common-episodes"]) == 2
    assert "share no (task, seed)" in capsys.readouterr().err and not out.exists()


def _targets(tmp_path, percents: dict[str, int]) -> tuple[dict[str, str], str]:
    result = eval_table(tmp_path, [rate_report(p, pct) for p, pct in percents.items()])
    return {t["target"]: t["status"] for t in result["targets"]}, (
        tmp_path / "table.md"
    ).read_text()


STUDY = {"oracle": 65, "faf": 60, "diffusion": 50, "dp-goal": 30, "dp-lang": 40}


def test_targets_all_met(tmp_path):
    status, md = _targets(tmp_path, STUDY)
    assert set(status.values()) == {"met"}, status  # Oracle exactly 65: met
    assert len(status) == 6
    assert "- Oracle average >= 65%: **met** (oracle 65.0%)" in md
    assert "- FaF / Oracle >= 0.9: **met** (faf 60.0%, oracle 65.0%; ratio 0.923)" in md
    paper = [line for line in md.splitlines() if "Track2Act (paper, real robot)" in line]
    assert [cell.strip() for cell in paper[0].split("|")[2:-1]] == [
        "diffusion",
        "48",
        "diffusion",
        "50",
    ]


def test_targets_missed(tmp_path):
    status, md = _targets(tmp_path, {**STUDY, "oracle": 70})  # 60 / 70 = 0.857
    assert status.pop("FaF / Oracle >= 0.9") == "missed"
    assert set(status.values()) == {"met"}
    assert "- FaF / Oracle >= 0.9: **missed** (faf 60.0%, oracle 70.0%; ratio 0.857)" in md

    (tmp_path / "b").mkdir()
    status, md = _targets(tmp_path / "b", {**STUDY, "dp-goal": 50})
    assert status["FaF > diffusion > DP-Goal"] == "missed"  # 50 > 50 fails
    assert status["FaF - DP-Goal >= 15 points"] == "missed"  # +10
    assert status["FaF > DP-Lang"] == "met"
    assert "difference +10.0 points" in md


def test_targets_of_missing_rows_are_skipped_and_snapshots_stand_for_their_policy(tmp_path):
    reports = [
        rate_report("faf", 60),
        {**rate_report("oracle", 50, step=500), "label": "oracle@step500"},
        {**rate_report("oracle", 65, step=1000), "label": "oracle@step1000"},
    ]
    result = eval_table(tmp_path, reports)
    targets = {t["target"]: t for t in result["targets"]}
    assert targets["Oracle average >= 65%"]["status"] == "met"
    assert targets["Oracle average >= 65%"]["rows"] == {"oracle": "oracle@step1000"}
    assert targets["FaF > DP-Lang"]["status"] == "skipped"
    assert targets["FaF > DP-Lang"]["missing"] == ["no dp-lang row"]
    md = (tmp_path / "table.md").read_text()
    assert "oracle (oracle@step1000) 65.0%" in md
    assert "not checked, rows missing: " in md


def test_targets_say_when_the_rows_compared_trained_for_different_steps(tmp_path):
    reports = [
        rate_report("faf", 40, step=1800),
        rate_report("oracle", 50, step=14400),
        rate_report("dp-goal", 30, step=1800),
    ]
    result = eval_table(tmp_path, reports)
    targets = {t["target"]: t for t in result["targets"]}
    assert targets["FaF / Oracle >= 0.9"]["steps"] == {"faf": 1800, "oracle": 14400}
    md = (tmp_path / "table.md").read_text()
    assert "ratio 0.800; rows at different training steps (faf 1800, oracle 14400))" in md
    same = (
        "FaF - DP-Goal >= 15 points: **missed** (faf 40.0%, dp-goal 30.0%; difference +10.0 points)"
    )
    assert same in md  # both at step 1800: no note


def test_old_scripted_reports_without_label_or_stats_give_a_table(tmp_path, capsys):
    result = eval_table(
        tmp_path,
        [report("expert", "PushChair", [True, False]), report("random", "StackCup", [False])],
    )
    assert list(result["policies"]) == ["expert", "random"]
    assert result["ade_bins"] is None and result["curves"] == {}
    assert {t["status"] for t in result["targets"]} == {"skipped"}
    assert result["policies"]["expert"]["cost"]["mean_flow_ade_px"] is None
    assert _image(tmp_path / "table.png").shape == (plots.BARS_HEIGHT, plots.BARS_WIDTH, 3)
    assert not (tmp_path / "table_ade.png").exists()
    out = capsys.readouterr().out
    assert "### Conditioning and cost" in out and "### Targets" in out
    assert "| expert |        2 |                  - |" in out


def test_lifted_table_counts_episodes_that_raised_the_carried_object(tmp_path):
    eps = [episode("BinPicking", i, i in (2, 3)) for i in range(4)]
    eps.append(episode("PushChair", 0, True))
    for e, lift in zip(eps, (0.12, 0.049, 0.3)):  # 5 cm or more: lifted; seed 3: an older eval's
        e["carried_lift_m"] = lift
    result = eval_table(tmp_path, [learned("oracle", "oracle", eps)])
    entry = result["policies"]["oracle"]["tasks"]["BinPicking"]
    assert (entry["lifted"], entry["lift_episodes"], entry["lift_episode_successes"]) == (2, 3, 1)
    assert (entry["episodes"], entry["successes"]) == (4, 2)
    assert "lifted" not in result["policies"]["oracle"]["tasks"]["PushChair"]
    markdown = (tmp_path / "table.md").read_text()
    assert "### Carried objects lifted" in markdown
    lines = markdown.splitlines()
    row = next(line for line in lines if line.startswith("| oracle") and "/3" in line)
    assert [c.strip() for c in row.strip("|").split("|")] == ["oracle", "2/3 (1)", "2/3"]


def test_no_lifted_table_for_reports_without_lift_records(tmp_path):
    eval_table(tmp_path, [learned("oracle", "oracle", [episode("BinPicking", 0, False)])])
    assert "Carried objects lifted" not in (tmp_path / "table.md").read_text()


def test_mcnemar_exact_p_known_values():
    from faf_sim.eval.paired_success import mcnemar_exact_p

    assert mcnemar_exact_p(0, 0) == 1.0
    assert mcnemar_exact_p(5, 0) == pytest.approx(2 / 32)  # all five discordant one way
    assert mcnemar_exact_p(10, 0) == pytest.approx(2 / 1024)
    assert mcnemar_exact_p(3, 3) == 1.0
    assert mcnemar_exact_p(26, 17) == mcnemar_exact_p(17, 26)
    # 17 of 43 or fewer: sum of C(43, i) for i <= 17, over 2^42
    assert mcnemar_exact_p(26, 17) == pytest.approx(
        sum(math.comb(43, i) for i in range(18)) / 2**42
    )
    assert 0.2 < mcnemar_exact_p(26, 17) < 0.25
    with pytest.raises(ValueError):
        mcnemar_exact_p(-1, 2)


def test_paired_success_counts_only_the_common_episodes():
    from faf_sim.eval.paired_success import paired_success

    a = [episode("PushChair", s, ok) for s, ok in [(0, True), (1, True), (2, False), (3, True)]]
    b = [episode("PushChair", s, ok) for s, ok in [(0, True), (1, False), (2, True), (9, True)]]
    a.append(episode("StackCup", 0, False))
    b.append(episode("StackCup", 0, False))
    p = paired_success(a, b)
    assert (p["episodes"], p["tasks"]) == (4, 2)  # seeds 3 and 9 are one row's only
    assert (p["both"], p["only_a"], p["only_b"], p["neither"]) == (1, 1, 1, 1)
    assert p["rate_a"] == p["rate_b"] == 0.5 and p["difference_points"] == 0.0
    assert p["p_value"] == 1.0
    with pytest.raises(ValueError, match="twice"):
        paired_success(a + a[:1], b)


def test_eval_table_pairs_rows_against_faf_and_diffusion_against_dp_goal(tmp_path):
    result = eval_table(tmp_path, [rate_report(p, pct) for p, pct in STUDY.items()])
    pairs = [(c["a"], c["b"]) for c in result["paired"]]
    assert pairs == [
        ("faf", "oracle"),
        ("faf", "diffusion"),
        ("faf", "dp-goal"),
        ("faf", "dp-lang"),
        ("diffusion", "dp-goal"),
    ]
    goal = result["paired"][2]  # faf 12 of 20 (seeds 0-11), dp-goal 6 (seeds 0-5)
    assert (goal["both"], goal["only_a"], goal["only_b"]) == (6, 6, 0)
    assert goal["difference_points"] == pytest.approx(30.0)
    assert goal["p_value"] == pytest.approx(2 / 64)
    md = (tmp_path / "table.md").read_text()
    assert "### Paired on the same episodes" in md
    line = next(x for x in md.splitlines() if x.startswith("| faf vs dp-goal"))
    assert [c.strip() for c in line.split("|")[2:-1]] == [
        "20",
        "60",
        "30",
        "+30.0",
        "6",
        "0",
        "0.0312",
    ]


def test_pairs_against_the_oracle_split_by_the_flows_ade(tmp_path):
    # faf's flow in each episode: 3 px (seeds 0-3), 40 px (4-7), no EE point (8-9)
    faf_ade = [3.0] * 4 + [40.0] * 4 + [math.nan] * 2
    faf_ok = [True, True, True, False, False, False, False, True, True, False]
    oracle_ok = [True, True, True, True, True, True, True, False, True, True]
    faf = [episode("PushChair", s, ok, ade=a) for s, (a, ok) in enumerate(zip(faf_ade, faf_ok))]
    oracle = [episode("PushChair", s, ok, ade=0.0) for s, ok in enumerate(oracle_ok)]
    goal = [episode("PushChair", s, True) for s in range(10)]
    reports = [learned("faf", "faf", faf), learned("oracle", "oracle", oracle)]
    result = eval_table(tmp_path, [*reports, learned("dp-goal", "dp-goal", goal)])
    pairs = {(c["a"], c["b"]): c for c in result["paired"]}
    split = {g["bin"]: g for g in pairs[("faf", "oracle")]["by_ade"]}
    assert list(split) == ["0-5", "30-60", "no ADE"]
    assert [(g["episodes"], g["only_a"], g["only_b"]) for g in split.values()] == [
        (4, 0, 1),  # close flows: the Oracle wins seed 3
        (4, 1, 3),  # far: faf wins seed 7, the Oracle 4-6
        (2, 0, 1),
    ]
    assert "by_ade" not in pairs[("faf", "dp-goal")]  # only against the Oracle's exact flow
    md = (tmp_path / "table.md").read_text()
    line = next(x for x in md.splitlines() if x.startswith("| faf vs oracle") and "30-60" in x)
    assert [c.strip() for c in line.split("|")[2:-1]] == [
        "30-60",
        "4",
        "25",
        "75",
        "1",
        "3",
        "0.625",
    ]


def test_pairs_split_task_by_task(tmp_path):
    # faf and dp-goal tie overall (3 of 8 each), but faf loses every OpenDrawer episode it
    # differs on and wins every PushChair one
    faf = [episode("PushChair", s, s < 3) for s in range(4)]
    faf += [episode("OpenDrawer", s, False) for s in range(4)]
    goal = [episode("PushChair", s, False) for s in range(4)]
    goal += [episode("OpenDrawer", s, s < 3) for s in range(4)]
    goal.append(episode("StackCup", 0, True))  # no faf episode of StackCup: no column
    result = eval_table(tmp_path, [learned("faf", "faf", faf), learned("dp-goal", "dp-goal", goal)])
    (pair,) = result["paired"]
    assert (pair["only_a"], pair["only_b"], pair["difference_points"]) == (3, 3, 0.0)
    assert pair["by_task"] == {
        "OpenDrawer": {"episodes": 4, "only_a": 0, "only_b": 3},
        "PushChair": {"episodes": 4, "only_a": 3, "only_b": 0},
    }
    md = (tmp_path / "table.md").read_text()
    header = next(x for x in md.splitlines() if x.startswith("| A vs B") and "PushChair" in x)
    assert [c.strip() for c in header.split("|")[2:-1]] == ["PushChair", "OpenDrawer"]
    line = [x for x in md.splitlines() if x.startswith("| faf vs dp-goal")][-1]
    assert [c.strip() for c in line.split("|")[2:-1]] == ["3 : 0", "0 : 3"]


def test_one_row_has_no_pairs(tmp_path):
    result = eval_table(tmp_path, [rate_report("faf", 60)])
    assert result["paired"] == []
    assert "### Paired" not in (tmp_path / "table.md").read_text()


def test_reference_pairs_every_row_against_the_named_one(tmp_path, capsys):
    # a variant of faf at the same step as faf: study_row cannot tell them apart, so by
    # default every row is paired against the Oracle's; --reference pairs against the variant
    variant = learned(
        "faf", "faf-more@step1000", [episode("PushChair", s, s < 15) for s in range(20)]
    )
    base = learned("faf", "faf@step1000", [episode("PushChair", s, s < 10) for s in range(20)])
    oracle = learned(
        "oracle", "oracle@step1000", [episode("PushChair", s, s < 12) for s in range(20)]
    )
    result = eval_table(tmp_path, [variant, base, oracle])
    assert [(c["a"], c["b"]) for c in result["paired"]] == [
        ("oracle@step1000", "faf-more@step1000"),
        ("oracle@step1000", "faf@step1000"),
    ]
    (tmp_path / "r").mkdir()
    result = eval_table(tmp_path / "r", [variant, base, oracle], "--reference", "faf-more@step1000")
    pairs = {(c["a"], c["b"]): c for c in result["paired"]}
    assert list(pairs) == [
        ("faf-more@step1000", "faf@step1000"),
        ("faf-more@step1000", "oracle@step1000"),
    ]
    vs_base = pairs[("faf-more@step1000", "faf@step1000")]
    assert (vs_base["only_a"], vs_base["only_b"], vs_base["difference_points"]) == (5, 0, 25.0)
    (tmp_path / "r2").mkdir()  # repeated: against each in turn, each pair once
    refs = ["--reference", "faf-more@step1000", "--reference", "oracle@step1000"]
    result = eval_table(tmp_path / "r2", [variant, base, oracle], *refs)
    md = (tmp_path / "r2" / "table.md").read_text()
    assert "Each row against faf-more@step1000 and oracle@step1000 (--reference" in md
    assert [(c["a"], c["b"]) for c in result["paired"]] == [
        ("faf-more@step1000", "faf@step1000"),
        ("faf-more@step1000", "oracle@step1000"),
        ("oracle@step1000", "faf@step1000"),
    ]

    out = tmp_path / "bad.json"
    paths = write_all(tmp_path, [variant, base])
    assert main(["eval-table", *paths, "--json", str(out), "--reference", "faf"]) == 2
    err = capsys.readouterr().err
    assert "--reference faf: no such row" in err and "faf@step1000" in err and not out.exists()
