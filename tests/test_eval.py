"""`faf-sim eval`: Wilson intervals, the JSON report, workers, shards, the table and videos."""

from __future__ import annotations

import json
import math

import pytest

from faf_sim.cli import main
from faf_sim.eval.success_stats import Z_95, merge_reports, task_summary, wilson_interval
from faf_sim.eval.tables import PAPER_TASK_ORDER, success_table

TASK = "ReachTarget"
# Seeds on which ReachTarget's expert succeeds (it misses some high targets, e.g. seed 2).
EXPERT_SEEDS = (0, 2)  # --seed-start, --episodes


def eval_json(tmp_path, *extra: str, name: str = "report.json") -> dict:
    path = tmp_path / name
    rc = main(["eval", "--tasks", TASK, "--json", str(path), *extra])
    assert rc == 0
    return json.loads(path.read_text())


def expert_args(*extra: str) -> list[str]:
    start, episodes = EXPERT_SEEDS
    return ["--policy", "expert", "--seed-start", str(start), "--episodes", str(episodes), *extra]


def without_wall_time(episodes: list[dict]) -> list[dict]:
    return [{k: v for k, v in e.items() if k != "wall_s"} for e in episodes]


@pytest.fixture(scope="module")
def expert_report(tmp_path_factory):
    return eval_json(tmp_path_factory.mktemp("expert"), *expert_args())


# ---------------------------------------------------------------- Wilson intervals
@pytest.mark.parametrize(
    "successes, episodes, lo, hi",
    [
        # Hand-computed with z = 1.959964: centre (p + z^2/2n) / (1 + z^2/n),
        # half-width z / (1 + z^2/n) * sqrt(p (1 - p) / n + z^2 / 4n^2).
        (0, 20, 0.0, 0.161125),  # hi = z^2 / (n + z^2) = 3.841459 / 23.841459
        (20, 20, 0.838875, 1.0),
        (10, 20, 0.299298, 0.700702),  # 0.5 -+ 1.644167 * 0.122069
        (3, 7, 0.158220, 0.749542),
    ],
)
def test_wilson_interval_matches_hand_computed_values(successes, episodes, lo, hi):
    got = wilson_interval(successes, episodes)
    assert got == pytest.approx((lo, hi), abs=1e-6)
    assert Z_95 == pytest.approx(1.959964, abs=1e-6)


def test_wilson_interval_contains_rate_and_shrinks_with_n():
    for n in (1, 5, 20, 260):
        for k in range(n + 1):
            lo, hi = wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0
    assert math.isclose(sum(wilson_interval(10, 20)), 1.0)  # symmetric about 0.5
    width = [hi - lo for lo, hi in (wilson_interval(n // 2, n) for n in (20, 80, 320))]
    assert width[0] > width[1] > width[2]


@pytest.mark.parametrize("successes, episodes", [(0, 0), (-1, 5), (6, 5)])
def test_wilson_interval_rejects_bad_counts(successes, episodes):
    with pytest.raises(ValueError, match="episodes"):
        wilson_interval(successes, episodes)


# ---------------------------------------------------------------- the JSON report
def check_schema(report: dict, policy: str, episodes: int) -> None:
    assert report["policy"] == policy
    assert list(report["tasks"]) == [TASK]
    entry = report["tasks"][TASK]
    assert isinstance(entry["episodes"], int) and entry["episodes"] == episodes
    assert isinstance(entry["successes"], int) and 0 <= entry["successes"] <= episodes
    assert entry["success_rate"] == pytest.approx(entry["successes"] / episodes)
    lo, hi = entry["ci95"]
    assert (lo, hi) == pytest.approx(wilson_interval(entry["successes"], episodes))
    assert report["average_success_rate"] == pytest.approx(entry["success_rate"])
    assert entry["mean_sim_s"] > 0 and entry["mean_wall_s"] > 0
    assert len(entry["seeds"]) == episodes
    for key in ("faf_sim_version", "git_commit", "command_line", "seeds", "shard"):
        assert key in report
    assert len(report["episodes"]) == episodes
    for e in report["episodes"]:
        assert set(e) >= {"task", "seed", "success", "steps", "sim_s", "wall_s", "success_step"}
        assert e["error"] is None
    json.dumps(report)  # plain JSON types only


def test_expert_report_schema_and_successes(expert_report):
    check_schema(expert_report, "expert", EXPERT_SEEDS[1])
    assert expert_report["tasks"][TASK]["successes"] == EXPERT_SEEDS[1]
    for e in expert_report["episodes"]:
        assert e["success_step"] == e["steps"] < 100  # terminated on success
    assert expert_report["seeds"] == [0, 1]
    assert expert_report["shard"] == {"index": 0, "count": 1}
    # the env defaults, recorded: the episodes' physics
    assert expert_report["env_physics"] == {
        "gaze": True,
        "ik_feedback": "split",
        "prop_contacts": "firm",
    }


def test_prop_contacts_override_makes_the_episodes_envs_and_is_recorded(tmp_path):
    """--prop-contacts soft: the physics of results/ made before the firm contacts, e.g. to
    reproduce results/expert_random/'s expert row at a later commit."""
    from faf_sim.eval.rollout import EpisodeRunner, PolicyRequest

    report = eval_json(tmp_path, "--policy", "expert", "--episodes", "1", "--prop-contacts", "soft")
    assert report["env_physics"]["prop_contacts"] == "soft"
    for request, made in (
        (PolicyRequest("expert", prop_contacts="soft"), "soft"),
        ("expert", "firm"),
    ):
        runner = EpisodeRunner(request)
        assert runner.env("BinPicking").unwrapped.prop_contacts == made
        runner.close()


def test_random_report_schema(tmp_path):
    report = eval_json(tmp_path, "--policy", "random", "--episodes", "2", "--seed-start", "5")
    check_schema(report, "random", 2)
    assert [e["seed"] for e in report["episodes"]] == [5, 6]
    for e in report["episodes"]:
        if not e["success"]:
            assert e["steps"] == 100 and e["success_step"] is None  # truncated
            assert e["sim_s"] == pytest.approx(100 * 0.1)


def test_two_workers_equal_one(tmp_path, expert_report):
    report = eval_json(tmp_path, *expert_args("--workers", "2"))
    assert without_wall_time(report["episodes"]) == without_wall_time(expert_report["episodes"])
    assert report["tasks"][TASK]["successes"] == expert_report["tasks"][TASK]["successes"]


def test_shards_together_equal_the_full_run(tmp_path, expert_report):
    shards = [
        eval_json(tmp_path, *expert_args("--shard", f"{i}/2"), name=f"shard{i}.json")
        for i in range(2)
    ]
    assert [s["shard"] for s in shards] == [{"index": 0, "count": 2}, {"index": 1, "count": 2}]
    assert [s["seeds"] for s in shards] == [[0], [1]]
    merged = merge_reports(shards)
    assert merged["tasks"][TASK]["successes"] == expert_report["tasks"][TASK]["successes"]
    assert merged["tasks"][TASK]["ci95"] == expert_report["tasks"][TASK]["ci95"]
    key = lambda e: e["seed"]  # noqa: E731
    assert sorted(without_wall_time(merged["episodes"]), key=key) == without_wall_time(
        expert_report["episodes"]
    )
    with pytest.raises(ValueError, match="more than one report"):
        merge_reports([shards[0], shards[0]])


# ---------------------------------------------------------------- bad arguments
def test_unknown_task_exits_2_with_message(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:  # checked where --tasks is parsed
        main(["eval", "--policy", "random", "--tasks", "NoSuchTask", "--json", str(tmp_path / "x")])
    assert exit_info.value.code == 2
    assert "unknown task 'NoSuchTask'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--episodes", "0"], "0 is not >= 1"),
        (["--episodes", "two"], "not an integer"),
        (["--workers", "0"], "0 is not >= 1"),
        (["--shard", "2/2"], "0 <= i < n"),
        (["--shard", "1-2"], "form i/n"),
        (["--shard", "a/b"], "form i/n"),
        (["--policy", "nosuch"], "invalid choice"),
    ],
)
def test_bad_arguments_exit_2(tmp_path, capsys, extra, message):
    argv = ["eval", "--policy", "random", "--tasks", TASK, "--json", str(tmp_path / "x"), *extra]
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def test_no_progress_leaves_the_bar_out_of_stderr(tmp_path, capsys):
    """`eval --no-progress`: the episodes and report as without it, no tqdm bar on stderr."""
    args = ["--policy", "random", "--episodes", "1"]
    quiet = eval_json(tmp_path, *args, "--no-progress", name="quiet.json")
    assert "eval random" not in capsys.readouterr().err
    loud = eval_json(tmp_path, *args, name="loud.json")
    assert "eval random" in capsys.readouterr().err
    assert without_wall_time(quiet["episodes"]) == without_wall_time(loud["episodes"])


def test_all_without_benchmark_tasks_says_so(tmp_path, capsys, monkeypatch):
    import faf_sim.registry as registry

    monkeypatch.setattr(registry, "resolve_task_names", lambda spec: [])
    with pytest.raises(SystemExit) as exit_info:
        main(["eval", "--policy", "random", "--tasks", "all", "--json", str(tmp_path / "x")])
    assert exit_info.value.code == 2
    assert "'all' names no task (registered: " in capsys.readouterr().err


# ---------------------------------------------------------------- table and video
def test_table_has_a_column_per_task_and_avg():
    fake = {name: task_summary(k, 20) for name, k in zip(["Extra", *PAPER_TASK_ORDER], range(14))}
    half = {name: fake[name] for name in ("PushChair", "StackBlock")}
    text = success_table({"Ours": {"tasks": fake}, "DP-Goal": {"tasks": half}}, show_ci=True)
    lines = text.splitlines()
    header = [cell.strip() for cell in lines[0].strip("|").split("|")]
    assert header == ["Method [%]", *PAPER_TASK_ORDER, "Extra", "Avg."]
    assert len(lines) == 4 and lines[2].startswith("| Ours") and lines[3].startswith("| DP-Goal")
    ours = [cell.strip() for cell in lines[2].strip("|").split("|")]
    assert ours[header.index("PushChair")] == "10 (3-30)"  # 2/20: Wilson 2.8-30.1 %
    mean = sum(v["success_rate"] for v in fake.values()) / len(fake)
    assert ours[-1] == f"{100 * mean:.0f}"
    goal = [cell.strip() for cell in lines[3].strip("|").split("|")]
    assert goal[header.index("CloseBox")] == "-"
    assert goal[-1] == f"{100 * (2 + 13) / 40:.0f}"  # mean over the tasks it has


def test_printed_table_and_markdown(tmp_path, capsys):
    eval_json(tmp_path, "--policy", "random", "--episodes", "1")
    out = capsys.readouterr().out
    assert TASK in out and "Avg." in out and "random" in out
    markdown = (tmp_path / "report.md").read_text()
    assert TASK in markdown and "Avg." in markdown and "Wilson" in markdown


def test_video_is_written_and_readable(tmp_path):
    import imageio.v2 as imageio
    import numpy as np

    videos = tmp_path / "videos"
    report = eval_json(tmp_path, *expert_args("--episodes", "1", "--video", str(videos)))
    path = videos / f"{TASK}_seed0.mp4"
    assert sorted(p.name for p in videos.iterdir()) == [path.name]
    with imageio.get_reader(str(path), format="FFMPEG") as reader:
        frames = np.stack([frame for frame in reader.iter_data()])
    assert frames.shape[0] > 1 and frames.shape[-1] == 3
    assert frames.shape[0] == report["episodes"][0]["steps"] + 1  # reset frame + one per step
    assert frames.std() > 5  # not a blank image


def test_an_episode_that_raises_counts_as_a_failure(monkeypatch):
    from faf_sim.eval import rollout

    def broken(*args, **kwargs):
        raise RuntimeError("task bug")

    monkeypatch.setattr(rollout, "run_episode", broken)
    runner = rollout.EpisodeRunner("random")
    result = runner(TASK, 3)
    runner.close()
    assert result.success is False and result.seed == 3
    assert "RuntimeError: task bug" in result.error
